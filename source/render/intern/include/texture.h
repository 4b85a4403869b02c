/* SPDX-License-Identifier: GPL-2.0-or-later
 * BI procedural textures and the MTex stack.
 *
 *   texture_noise.c       noise bases, turbulence, Voronoi, Musgrave fractals
 *   texture_procedural.c  the ten procedural types (tex_eval)
 *   texture_image.c       the Image type
 *   texture_colorband.c   BRICONT, RGB factors, saturation, colour ramp
 *   texture_stack.c       MTex slots compiled per material, blended into channels
 *
 * Everything here agrees with Blender 3.4.1's Texture.evaluate (tests/test_textures.py).
 * All functions are pure (no global state) and thread-safe. */
#ifndef TEXTURE_H
#define TEXTURE_H

#include <limits.h>
#include <math.h>

#include "RE_texture.h"
#include "scene.h"

/* ---------------------------------------------------------------- noise */

/* Unsigned noise of `basis` (NOISE_*) at p, as Blender's generic noise uses it:
 * Perlin bases remapped 0.5 + 0.5 n, Blender Original clamped to 0..1, Voronoi
 * bases the distance F_i (Euclidean), Crackle min(1, 10 (F2 - F1)), cell noise 0..1. */
float tex_noise_basis(int basis, float x, float y, float z);
/* Signed noise of `basis` (about -1..1), as the Musgrave fractals and Distorted
 * Noise use it: 2u - 1 of the unsigned bases, the raw Perlin noises. */
float tex_noise_basis_signed(int basis, float x, float y, float z);
/* One octave: coordinates times 1/size (Blender Original first offset by +1),
 * hard: |2n - 1|.  BI's BLI_gNoise. */
float tex_noise_generic(float size, float x, float y, float z, int hard, int basis);
/* Turbulence: sum_{i=0..depth} n(2^i p) / 2^i times 2^depth / (2^(depth+1) - 1)
 * (BI_FACTS "Textures"), with p = coordinates / size. */
float tex_turbulence(float size, float x, float y, float z, int depth, int hard, int basis);
/* Turbulence's normalisation 2^d / (2^(d+1) - 1): the octaves' amplitudes
 * sum to 2 - 2^-d, so the sum is brought back under 1.  Powers of two are
 * exact in float, so the shift gives ldexpf's bits without its library call
 * (24 instructions a sample in the march's batches); ldexpf outside 0..30. */
static inline float tex_turbulence_norm(int depth)
{
  if (depth >= 0 && depth <= 30) return (float)(1u << depth) / ((float)(1u << (depth + 1)) - 1.0f);
  return ldexpf(1.0f, depth) / (ldexpf(1.0f, depth + 1) - 1.0f);
}
/* Voronoi at p: the four nearest feature-point distances in r_da (ascending)
 * and those points in r_pa (xyz each).  metric VOR_*, mexp the Minkowski exponent.
 * A coordinate beyond int's range searches one cell on that axis, as Blender's
 * x86-64 build: distances may stay at their start 1e10 (their point 0, 0, 0). */
void tex_voronoi(float x, float y, float z, int metric, float mexp, float r_da[4],
                 float r_pa[12]);
/* Cell noise 0..1 of the unit cell containing p. */
float tex_cell_noise(float x, float y, float z);
/* Random colour 0..1 of the unit cell containing p (Voronoi colour modes). */
void tex_cell_noise_v3(float x, float y, float z, float r_col[3]);
/* Musgrave fractals on the signed basis `basis` (BI's mg_* functions):
 * H = "dimension_max", lac = "lacunarity", oct = "octaves" (fractional part used). */
float tex_mg_fbm(float x, float y, float z, float H, float lac, float oct, int basis);
float tex_mg_multi_fractal(float x, float y, float z, float H, float lac, float oct, int basis);
float tex_mg_hetero_terrain(float x, float y, float z, float H, float lac, float oct,
                            float offset, int basis);
float tex_mg_hybrid_multi_fractal(float x, float y, float z, float H, float lac, float oct,
                                  float offset, float gain, int basis);
float tex_mg_ridged_multi_fractal(float x, float y, float z, float H, float lac, float oct,
                                  float offset, float gain, int basis);
/* Distorted noise: basis `basis` sampled at p displaced by `distortion` times a
 * random vector made of basis `dist_basis`. */
float tex_mg_distorted(float x, float y, float z, float distortion, int dist_basis, int basis);

/* ------------------------------------------------------------- textures */

/* Result of one texture evaluation (BI's TexResult). */
typedef struct TexResult {
  float tin;         /* intensity */
  float tr, tg, tb;  /* colour (valid when TEX_RESULT_RGB is returned) */
  float ta;          /* alpha of the colour (ramp alpha, else 1) */
} TexResult;
enum { TEX_RESULT_INT = 0, TEX_RESULT_RGB = 1 };

/* Evaluate texture `tex` at texture coordinates `co` (after MTex mapping; the
 * noise size is applied inside).  Fills r (rgb zero for intensity textures)
 * and returns TEX_RESULT_RGB when the colour is meaningful.  BRICONT, the RGB
 * factors, saturation and the colour ramp are applied, as Blender's multitex.
 * `seed` feeds the Noise type (random per call in Blender; here a hash of the
 * point and the seed, so renders are reproducible).  tex->noise_size >= 1e-4:
 * Musgrave, Voronoi and Distorted Noise divide by it, as Blender; the scene API
 * refuses less (props_texture.c), as Blender's RNA allows no less. */
int tex_eval(const Tex *tex, const float co[3], unsigned seed, TexResult *r);

/* Image texture (texture_image.c): tex->ima sampled at co (texture_image.c's
 * header: the 2D map, extension, box filter, alpha, BRICONT on the colour).
 * No image (tex->ima NULL): everything 0.  Returns TEX_RESULT_RGB. */
int tex_image_eval(const Tex *tex, const float co[3], TexResult *r);
/* An SRGB image's colour made linear (tex_eval after the ramp, as
 * Texture.evaluate; a slot's colour blended into Col, as BI 2.79's stack). */
void tex_image_rgb_to_linear(const Tex *tex, float rgb[3]);
/* The image `tex` names, with pixels, or NULL. */
const Image *tex_image_find(const RE_Scene *scene, const Tex *tex);

/* Wood and Marble wave of shape TEX_WAVE_* (sine 0.5 + 0.5 sin a, saw,
 * triangle) at a, 0..1 (the saw leaves 0..1 where a / 2pi does not fit an int:
 * tex_trunc_int). */
float tex_wave(int shape, float a);

/* 2^31 as a float: floats at or above it (or below -2^31) truncate outside int. */
#define TEX_INT_LIMIT_F 2147483648.0f
/* (int)x as x86-64's CVTTSS2SI computes it, which Blender (built for x86-64)
 * relies on where BI truncates a float that may not fit an int (tex_saw, Map
 * To Hard): NaN, the infinities and values whose truncation falls outside int
 * give INT_MIN, the "integer indefinite" (Intel SDM vol. 2, CVTTSS2SI).  The
 * C cast is undefined there; this is defined for every float. */
static inline int tex_trunc_int(float x)
{
  return (x >= -TEX_INT_LIMIT_F && x < TEX_INT_LIMIT_F) ? (int)x : INT_MIN;
}

/* BRICONT on the intensity: (tin - 0.5) * contrast + bright - 0.5, clamped to
 * 0..1 when use_clamp (BI_FACTS "Textures", brightness 1 neutral).  Inline:
 * the batched kernels apply it to every point. */
static inline float tex_bricont(const Tex *tex, float tin)
{
  tin = (tin - 0.5f) * tex->contrast + tex->bright - 0.5f;
  if (tex->use_clamp) {
    if (tin < 0.0f) tin = 0.0f;
    else if (tin > 1.0f) tin = 1.0f;
  }
  return tin;
}
/* BRICONT with the RGB factors and saturation on rgb (clamped below 0 only). */
void tex_bricont_rgb(const Tex *tex, float rgb[3]);
/* Colour ramp of `tex` at position `in` into r_rgba; returns 0 if the texture
 * has no usable ramp. */
int tex_colorband_eval(const Tex *tex, float in, float r_rgba[4]);

/* ---------------------------------------------------------------- stack */

typedef struct TexStack TexStack; /* compiled slots of one material */

/* The coordinates of one evaluation point (glob, orco, normal, uv, window) and
 * the material channels the stack blends into (col, alpha, emit, ref, spec,
 * hard, amb) are the public API's structs, so RE_texture_stack_eval_n hands
 * the caller's arrays to tex_stack_eval_n as they are. */
typedef RE_TexPoint TexInput;
typedef RE_TexChannels TexChannels;

enum {
  TEX_NEEDS_ORCO = 1 << 0,
  TEX_NEEDS_GLOB = 1 << 1, /* Global and Object coordinates */
  TEX_NEEDS_NORMAL = 1 << 2,
  TEX_NEEDS_UV = 1 << 3,
  TEX_NEEDS_WINDOW = 1 << 4,
  TEX_MAPS_COL = 1 << 8,
  TEX_MAPS_ALPHA = 1 << 9,
  TEX_MAPS_EMIT = 1 << 10,
  TEX_MAPS_REF = 1 << 11,
  TEX_MAPS_SPEC = 1 << 12,
  TEX_MAPS_HARD = 1 << 13,
  TEX_MAPS_AMB = 1 << 14,
};

/* Compile material `ma`'s slots (after scene_resolve: mtex->texture_id /
 * object_id are set).  Slots with use = 0, no texture, a texture of type NONE,
 * or zero factor on every mapped channel are dropped.  Image slots get their
 * image (none: a warning, the slot gives 0) and keep their size and offset
 * for the image's own mapping (slot size 1, offset 0); fields not evaluated
 * (filter_type other than BOX) give a warning naming the texture and field.  Object-mapped slots
 * keep their object's inverse matrix (no object: Global).  Returns NULL with
 * *r_failed = 0 when no slot is in use (nothing to do), NULL with *r_failed = 1
 * and the scene error set (scene_error) on failure (out of memory, a singular
 * mapping object). */
TexStack *tex_stack_compile(RE_Scene *scene, const Material *ma, int *r_failed);
/* As tex_stack_compile, with the slot `first` on texture first_tex (a Tex
 * not in the scene, e.g. a volume object's grid: render_volume.c) before
 * ma's slots.  The material's slots keep their numbers in messages and take
 * the seeds of a material whose slot 0 were `first` and whose slot i + 1 is
 * its slot i, so both render alike bit for bit. */
TexStack *tex_stack_compile_first(RE_Scene *scene, const Material *ma, const MTex *first,
                                  const Tex *first_tex, int *r_failed);
/* Free a compiled stack (NULL allowed). */
void tex_stack_free(TexStack *st);
/* Number of slots kept by tex_stack_compile (0 for NULL). */
int tex_stack_len(const TexStack *st);
/* TEX_NEEDS_* | TEX_MAPS_* of the kept slots (0 for NULL). */
unsigned tex_stack_flags(const TexStack *st);
/* Blend the stack into ch, which the caller initialised with the material's own
 * values (col, alpha, emit, ref, spec, hard, amb).  BI MTex semantics
 * (BI_FACTS "MTex stack").  Thread-safe, no allocation, no string compares.
 * st NULL: ch unchanged. */
void tex_stack_eval(const TexStack *st, const TexInput *in, TexChannels *ch);

/* Orco texture space of a mesh: with auto_texspace the centre and half size
 * of the vertex bounds (an axis of zero extent, or a mesh without vertices,
 * uses size 1; a half size below 1e-5 becomes 1e-5: both as Blender 3.4,
 * tests/blender/texture_texspace.py), otherwise the mesh's texspace_location/size. */
void tex_mesh_texspace(const Mesh *me, float r_loc[3], float r_size[3]);

/* ---- bounds (texture_bounds.c) */

/* Bounds of the Alpha channel tex_stack_eval gives over every point whose Orco coordinates lie in
 * [orco_min, orco_max] and Global coordinates in [glob_min, glob_max] (both boxes given: the caller
 * knows both), starting from the material's alpha `base_alpha`; after clamping to [0, 1].
 * Conservative: lo <= A(x) <= hi for every such x, where A(x) = clamp01(ch->alpha) for the float
 * TexInput the caller builds (its in->orco and in->glob, rounded to float, must lie in the boxes).
 * An upper bound of exactly 0 therefore means A(x) == 0 at every such point: a march may skip it.
 * UV, Normal and Window coordinates are taken as unknown (any value); so is a texture type the
 * bounds do not know.  Any coordinates are covered (noise coordinates beyond int's range included,
 * where Voronoi distances reach 1e10).  Not covered: points where A(x) is NaN (clouds.c treats
 * those as 0, so a skipped NaN changes nothing).
 * Pure and thread-safe; st NULL: lo = hi = clamp01(base_alpha). */
void tex_stack_alpha_bounds(const TexStack *st, const float orco_min[3], const float orco_max[3],
                            const float glob_min[3], const float glob_max[3], float base_alpha,
                            float *r_lo, float *r_hi);

/* Bounds of the intensity tex_eval gives (TexResult.tin, before the stack's No RGB and Neg) for
 * texture coordinates in [co_min, co_max] (after MTex mapping).  Conservative as above. */
void tex_intensity_bounds(const Tex *tex, const float co_min[3], const float co_max[3],
                          float *r_lo, float *r_hi);

/* ---- batch evaluation (texture_simd.c) */

/* n points at once: in[i] into ch[i] for i < n, bit for bit as n calls of
 * tex_stack_eval (SIMD kernels for the common noises and types, see texture_simd.c).
 * Thread-safe, no allocation.  st NULL or n <= 0: nothing. */
void tex_stack_eval_n(const TexStack *st, const TexInput *in, TexChannels *ch, int n);
/* r[i] = tex_turbulence(tex->noise_size, x[i], y[i], z[i], tex->noise_depth,
 * tex->noise_hard, tex->noise_basis) for i < n, bit for bit. */
void tex_turbulence_n(const Tex *tex, const float *x, const float *y, const float *z, float *r,
                      int n);
/* r[i] = tex_noise_generic(tex->noise_size, x[i], y[i], z[i], tex->noise_hard,
 * tex->noise_basis) for i < n, bit for bit. */
void tex_noise_generic_n(const Tex *tex, const float *x, const float *y, const float *z,
                         float *r, int n);

/* Kernels of the batch functions: chosen at run time (AVX2 when the CPU has it),
 * TEX_SIMD_SCALAR when forced by tex_simd_set_mode (then tex_stack_eval point by point, tex_turbulence and
 * tex_noise_generic call by call). */
enum { TEX_SIMD_AUTO = 0, TEX_SIMD_SCALAR, TEX_SIMD_AVX2 };
/* Force the portable fallback (TEX_SIMD_SCALAR) or return to the run-time choice
 * (TEX_SIMD_AUTO: AVX2 if the CPU has it); returns the previous setting.  A test
 * hook, process-wide (the library reads no environment): the C tests and benchmarks
 * linked with the static library call it while no other thread evaluates. */
int tex_simd_set_mode(int mode);
/* The kernels in use now: TEX_SIMD_AVX2 or TEX_SIMD_SCALAR. */
int tex_simd_mode(void);

#endif
