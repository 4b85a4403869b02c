/* SPDX-License-Identifier: GPL-2.0-or-later
 * The medium inside a cloud: what the camera march (cloud_march.c), the
 * shadow march (shadow.c) and the light cache (light_cache*.c) ask of it,
 * and nothing else.  A leaf: it calls the texture stack and no march.
 *
 *  - the medium at points of a line (medium_ray_init, medium_along):
 *    extinction sigma_t = Density * A(x) (ShadDensity for shadow rays),
 *    albedo c(x), Amb and Emit, batched MEDIUM_BATCH points at a time;
 *  - a bound of the extinction over a box (medium_majorant), the majorant
 *    that lets a march skip provably empty space;
 *  - the phase function (medium_phase), one table row per kind.
 *
 * The model is pbrt-v4's density provider with its majorant.  The kinds of
 * medium are a tagged union (MediumKind in MediumRay), not a vtable: a
 * batch of points is one call either way, and the tag keeps the line's
 * precomputed affine coordinates in the same struct for every kind.
 *
 * A voxel grid (a volume object: Object.volume) is no kind of its own: it
 * enters as the first Alpha slot of the texture stack of its material's
 * variant (render_volume.c: Voxel Data on the grid, trilinear, Clip, Orco,
 * MIX 1 onto Alpha 0, then the material's slots), so it is a
 * MEDIUM_TEXTURE_STACK whose Alpha bound over a box is the grid bricks'
 * exact bound (tex_bound_voxel), and the marches, the empty-space grid and
 * the light cache take it unchanged.  A kind that needs more than the stack
 * adds a MediumKind, its branch in medium_ray_init, medium_along and
 * medium_majorant, and nothing in the marches. */
#ifndef MEDIUM_H
#define MEDIUM_H

#include "clouds.h"
#include "texture.h"

/* Points a march queues before asking for their media together
 * (tex_stack_eval_n: SIMD across the points, four AVX2 vectors); then it
 * composites them one by one.  A march that stops inside a batch (depth
 * cutoff, shadow optical depth) has evaluated the rest for nothing, a small
 * share (docs/benchmarks.md, "Vectorised stack"; smaller first batches were
 * no faster: docs/design.md).  32, not 16: a stack whose first slot zeroes
 * half the points (demo_clouds' Layout) leaves its second slot's kernels
 * fuller lanes (tools/pair_times, the same bits: demo_clouds at SampStep 0.1
 * cached x0.977, marched at quarter size x0.95, demo_dust marched x0.91,
 * demo_smoke x1.00; docs/benchmarks.md, "Session 12"). */
#define MEDIUM_BATCH 32
/* ... and along a line (medium_shadow_extinction_line: the light cache's
 * texel rays, about 20 cells each on demo_clouds): one batch a line, where
 * batches of 16 (MEDIUM_BATCH then) left the second slot's kernels a few
 * live points after the first slot's zeros (the sun maps' build 9 % faster on one thread,
 * tools/pair_times; the same bits, as batches are) */
#define MEDIUM_LINE_BATCH 64

/* The medium of one cloud at a point. */
typedef struct MediumPoint {
  float sigma;      /* extinction sigma_t (Density or ShadDensity times A) */
  float col[3];     /* albedo c */
  float amb, emit;  /* Amb and Emit channels */
} MediumPoint;

typedef enum MediumKind {
  MEDIUM_HOMOGENEOUS = 0, /* no texture: the material's values everywhere */
  MEDIUM_TEXTURE_STACK,   /* the material's texture stack, with its empty-space grid */
} MediumKind;

/* One cloud's medium along the line o + t d, prepared once per march
 * segment: the stack's coordinates and the empty-grid cell are affine in t,
 * so a point costs a few multiply-adds (double: Orco stays precise far from
 * the origin, and the outward-rounded cell bounds of cloud_cell_empty cover
 * the rounding).  Read it only through the functions below; fields other
 * than kind, stack, dens, flat, fixed and maps_other are the texture
 * stack's. */
typedef struct MediumRay {
  MediumKind kind;
  const TexStack *stack; /* MEDIUM_TEXTURE_STACK: the stack (else NULL) */
  const unsigned char *empty; /* the cloud's empty grid for this material, or NULL */
  const CloudObject *co;      /* whose grid cloud_cell_empty reads */
  int glob;                   /* the stack reads Global (or Object) coordinates */
  float dens;                 /* Density or ShadDensity */
  double o[3], d[3];          /* world position */
  double orco0[3], orcod[3];  /* its Orco: orco0 + t orcod */
  double cell0[3], celld[3];  /* its empty-grid coordinate */
  double cellt[3];            /* 1 / celld (0 where celld is 0): t per cell */
  MediumPoint flat;  /* MEDIUM_HOMOGENEOUS: the medium everywhere */
  TexChannels ch0;   /* the channels' starting values: the material's own */
  int maps_other;    /* the stack maps a channel besides Alpha */
  MediumPoint fixed; /* then the channels but Alpha as ch0 gives them (sigma unset) */
  /* the empty-grid cell of the last point looked up: until t reaches
   * cell_end the ray stays in it, and it is empty or not (cell_empty) */
  double cell_start, cell_end;
  int cell_empty;
  TexInput in[MEDIUM_BATCH]; /* the stack's inputs of one batch */
} MediumRay;

/* Prepare r for the medium of cloud `cloud` (material mr, the render's
 * re->clouds) along o + t d; shadow: ShadDensity instead of Density.  d need
 * not be unit (t is in units of d) and may be 0 (one point). */
void medium_ray_init(const RE_Render *re, int cloud, const MaterialRen *mr, const double o[3],
                     const double d[3], int shadow, MediumRay *r);

/* The medium at the n <= MEDIUM_BATCH points o + t[c] d (t increasing
 * within and across calls on one r) into out[c]: the points not provably
 * empty evaluated in one tex_stack_eval_n, as n calls of tex_stack_eval
 * would give them, bit for bit.  A NaN Alpha gives sigma_t 0 (counted in
 * shi->stats.nonfinite_march); colour and Emit are at least 0.  Counts
 * texture_evals, empty_grid_lookups and samples_proven_empty in shi->stats. */
void medium_along(ShadeInput *shi, MediumRay *r, const double *t, int n, MediumPoint *out);

/* The shadow extinction (ShadDensity * A) of cloud `cloud` (material mr) at
 * the n points o + t[i] d (t increasing) into r_sigma[i], in batches of
 * MEDIUM_LINE_BATCH (the light cache's rows). */
void medium_shadow_extinction_line(ShadeInput *shi, int cloud, const MaterialRen *mr,
                                   const double o[3], const double d[3], const double *t, int n,
                                   float *r_sigma);

/* A bound of the extinction sigma_t (Density * A, ShadDensity * A when
 * shadow) of cloud co's medium with material mr over the world box
 * [lo, hi]: no point of the box has more (texture_bounds.c's interval bound
 * of A over the box's Orco hull, rounded outward); 0 proves the box empty
 * (at a positive density).  Pure; a few microseconds per call with textures. */
float medium_majorant(const CloudObject *co, const MaterialRen *mr, int shadow,
                      const double lo[3], const double hi[3]);
/* The bound of Alpha A behind medium_majorant (its upper end, before the
 * density): 0 proves the box empty at any density (the empty-space grid). */
float medium_alpha_bound(const CloudObject *co, const MaterialRen *mr, const double lo[3],
                         const double hi[3]);

/* ---- phase functions */

/* Phase function of material ma for cos_theta = dot(light propagation
 * direction, direction toward the viewer), clamped to [-1, 1], normalised
 * so that its mean over the sphere is 1 (isotropic: 1); an unknown
 * ma->phase is isotropic.  The kinds (medium.c's table):
 *   Rayleigh 3/4 (1 + cos^2), Henyey-Greenstein (1 - g^2) / (1 + g^2 - 2 g cos)^1.5,
 *   Schlick (1 - k^2) / (1 - k cos)^2 with k = 1.55 g - 0.55 g^3. */
float medium_phase(const Material *ma, float cos_theta);
/* medium_phase with the asymmetry g in place of ma's (the octaves of
 * multiple scattering, cloud_ms.h): medium_phase(ma, c) is
 * medium_phase_g(ma, ma->asymmetry, c), bit for bit. */
float medium_phase_g(const Material *ma, float g, float cos_theta);

/* Whether ma's phase function is 1 in every direction (the march then
 * skips the per-lamp angle). */
int medium_phase_isotropic(const Material *ma);

#endif
