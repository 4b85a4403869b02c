/* SPDX-License-Identifier: GPL-2.0-or-later
 * The texture-type table: one row per TEX_* type, the only place that names
 * what a type does at each extension point.
 *
 *   eval    scalar evaluation (texture_procedural.c, texture_image.c): fills the
 *           type's own TexResult before the ramp; tex_eval zeroes r first and
 *           applies the ramp (and an image's colour space) after.  NULL: the
 *           texture gives exactly intensity 0 and no ramp, everywhere (TEX_NONE;
 *           the stack drops such slots, and batch and bound are not asked).
 *   batch   SIMD evaluation of n points (texture_simd.c), bit for bit `eval`
 *           at each point; runs only where `batch_covers` accepts the settings.
 *           NULL (or no AVX2 in the build): `eval` point by point.
 *   bound   interval bound over a box of coordinates (texture_bounds.c),
 *           conservative for `eval`.  NULL: any value in every channel, so a
 *           march never skips it ("never empty").
 *   flags   TEX_TYPE_*.
 *
 * Adding a type: an enum value in texture_types.h, its "type" item in
 * props_texture.c, its row in texture_table.c, its eval (and, when wanted,
 * batch / bound) function; docs/design.md "Adding a texture type". */
#ifndef TEXTURE_TABLE_H
#define TEXTURE_TABLE_H

#include "texture.h"

/* An interval of real numbers lo..hi (texture_bounds.c's arithmetic). */
typedef struct Ival {
  double lo, hi;
} Ival;

/* Bounds of one texture evaluation (TexResult's channels) over a box. */
typedef struct TexBound {
  int rgb;      /* TEX_RESULT_RGB */
  Ival tin, ta;
  Ival col[3];  /* the colour, when rgb and not from the ramp */
  int ramp;     /* colour and ta from the ramp at tin */
} TexBound;

typedef int (*TexEvalFn)(const Tex *tex, const float co[3], unsigned seed, TexResult *r);
/* r[i], rgb[i] arrive as tex_eval leaves them before the type (0, alpha 1, INT). */
typedef void (*TexBatchFn)(const Tex *tex, const float *x, const float *y, const float *z,
                           TexResult *r, int *rgb, int n);
typedef int (*TexBatchCoversFn)(const Tex *tex);
/* r arrives as "intensity 0, alpha 1, no colour, no ramp"; the caller adds the ramp. */
typedef void (*TexBoundFn)(const Tex *tex, const Ival v[3], TexBound *r);

enum {
  /* the colour is an image's: made linear after the ramp (tex_eval, the stack), so the
   * ramp's colour is not the final colour (its bound keeps "any value") */
  TEX_TYPE_IMAGE_COLOR = 1 << 0,
};

typedef struct TexTypeDef {
  const char *name; /* the "type" item of props_texture.c */
  TexEvalFn eval;
  TexBatchFn batch;
  TexBatchCoversFn batch_covers;
  TexBoundFn bound;
  unsigned flags;
} TexTypeDef;

/* The row of `type`, or NULL outside 0..TEX_TYPES-1. */
const TexTypeDef *tex_type_def(int type);

/* ---- the implementations the table names */

/* texture_procedural.c */
int tex_eval_clouds(const Tex *tex, const float co[3], unsigned seed, TexResult *r);
int tex_eval_blend(const Tex *tex, const float co[3], unsigned seed, TexResult *r);
int tex_eval_wood(const Tex *tex, const float co[3], unsigned seed, TexResult *r);
int tex_eval_marble(const Tex *tex, const float co[3], unsigned seed, TexResult *r);
int tex_eval_magic(const Tex *tex, const float co[3], unsigned seed, TexResult *r);
int tex_eval_stucci(const Tex *tex, const float co[3], unsigned seed, TexResult *r);
int tex_eval_noise(const Tex *tex, const float co[3], unsigned seed, TexResult *r);
int tex_eval_musgrave(const Tex *tex, const float co[3], unsigned seed, TexResult *r);
int tex_eval_voronoi(const Tex *tex, const float co[3], unsigned seed, TexResult *r);
int tex_eval_distnoise(const Tex *tex, const float co[3], unsigned seed, TexResult *r);
/* texture_image.c (tex_image_eval without the seed) */
int tex_eval_image(const Tex *tex, const float co[3], unsigned seed, TexResult *r);
/* texture_voxel.c */
int tex_eval_voxel(const Tex *tex, const float co[3], unsigned seed, TexResult *r);

/* texture_simd.c: the AVX2 kernels (defined where the build targets x86) */
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
#  define TEX_TABLE_SIMD(fn) fn
void tex_batch_clouds(const Tex *, const float *, const float *, const float *, TexResult *,
                      int *, int);
void tex_batch_blend(const Tex *, const float *, const float *, const float *, TexResult *,
                     int *, int);
void tex_batch_wood(const Tex *, const float *, const float *, const float *, TexResult *,
                    int *, int);
void tex_batch_marble(const Tex *, const float *, const float *, const float *, TexResult *,
                      int *, int);
void tex_batch_stucci(const Tex *, const float *, const float *, const float *, TexResult *,
                      int *, int);
#else
#  define TEX_TABLE_SIMD(fn) NULL
#endif
int tex_batch_covers_basis(const Tex *tex); /* Clouds, Marble, Stucci: the noise basis */
int tex_batch_covers_wood(const Tex *tex);
int tex_batch_covers_blend(const Tex *tex);

/* texture_bounds.c */
void tex_bound_clouds(const Tex *tex, const Ival v[3], TexBound *r);
void tex_bound_blend(const Tex *tex, const Ival v[3], TexBound *r);
void tex_bound_wood(const Tex *tex, const Ival v[3], TexBound *r);
void tex_bound_marble(const Tex *tex, const Ival v[3], TexBound *r);
void tex_bound_magic(const Tex *tex, const Ival v[3], TexBound *r);
void tex_bound_stucci(const Tex *tex, const Ival v[3], TexBound *r);
void tex_bound_noise(const Tex *tex, const Ival v[3], TexBound *r);
void tex_bound_musgrave(const Tex *tex, const Ival v[3], TexBound *r);
void tex_bound_voronoi(const Tex *tex, const Ival v[3], TexBound *r);
void tex_bound_distnoise(const Tex *tex, const Ival v[3], TexBound *r);
void tex_bound_image(const Tex *tex, const Ival v[3], TexBound *r);
void tex_bound_voxel(const Tex *tex, const Ival v[3], TexBound *r);

#endif
