/* SPDX-License-Identifier: GPL-2.0-or-later
 * Batch evaluation of the MTex stack (tex_stack_eval_n, texture.h): n points at
 * once, bit for bit the result of n calls of tex_stack_eval.
 *
 * Per slot, as tex_stack_eval: the texture coordinates of every point, the
 * texture at all of them, then the blend into each point's channels.  The
 * texture step runs AVX2 kernels, 8 points per vector, where the work is:
 *   noise bases  Blender Original, Original Perlin, Improved Perlin (one octave,
 *                tex_noise_generic; octaves, tex_turbulence)
 *   types        Clouds (grey and colour), Marble, Wood with noise, Stucci, and
 *                Blend but Radial (its progressions)
 * with the float operations of texture_noise.c / texture_procedural.c in the
 * same order (the build contracts nothing: -ffp-contract=off or ISO C's default,
 * and target "avx2" has no FMA); the lattice look-ups are per lane, the gradients
 * loaded as rows and transposed into vectors (see the tables).  What follows the
 * noise (BRICONT, waves with their sinf, sqrt of Marble, ramps) and the blend
 * run per point in scalar code.  Other types and bases: tex_eval per point.
 *
 * Dispatch at run time: the kernels run when __builtin_cpu_supports("avx2")
 * (which checks the OS saves the YMM state too); otherwise, or forced by the
 * test hook tex_simd_set_mode(TEX_SIMD_SCALAR), the portable fallback: tex_stack_eval point by point (the batch layout gains
 * nothing without the kernels).
 *
 * The blend and the scalar tails of the types are copies of texture_stack.c's
 * and texture_procedural.c's static functions (tests/c/test_texture_simd.c
 * checks them bit for bit against tex_stack_eval). */
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "texture.h"
#include "texture_stack.h"
#include "texture_table.h"

#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
#  define TEX_SIMD_X86 1
#  include <immintrin.h>
#  include "texture_noise_tables.h"
#endif

/* Points per chunk: the per-slot buffers live on the stack (a few KB), and a
 * multiple of the vector width. */
#define CHUNK 64
#define LANES 8

/* ------------------------------------------------------------- dispatch */

static pthread_once_t simd_once = PTHREAD_ONCE_INIT;
static int simd_have_avx2; /* CPU and OS run AVX2 */
static int simd_forced;    /* TEX_SIMD_AUTO or TEX_SIMD_SCALAR (tex_simd_set_mode) */

#ifdef TEX_SIMD_X86
/* Lattice tables laid out for the kernels (built from texture_noise_tables.h):
 * hash_pair[i] = HASH(i) | HASH(i + 1) << 8, so one look-up serves the lattice
 * points at i and i + 1; grad_rows[basis][j] = the gradient at hash input j, padded
 * to 4 floats, with row 256 = row 0, so rows j and j + 1 (mod 256: the corners at
 * z and z + 1) lie side by side.  The gradient at j is noise_grad[HASH(j)]
 * (Blender Original), noise_grad[j] (Original Perlin), improved_grad[HASH(j) & 15]
 * (Improved Perlin).  Scalar look-ups and loads: AVX2 gathers cost more than
 * the loads they replace (docs/design.md). */
enum { ROWS_BLENDER = 0, ROWS_PERLIN, ROWS_IMPROVED };
static int hash_pair[256];
static _Alignas(32) float grad_rows[3][257][4];
#endif

static void simd_init(void)
{
#ifdef TEX_SIMD_X86
  for (int i = 0; i < 256; i++) hash_pair[i] = noise_hash[i] | noise_hash[(i + 1) & 255] << 8;
  for (int j = 0; j < 257; j++) {
    const int h = noise_hash[j & 255];
    for (int c = 0; c < 3; c++) {
      grad_rows[ROWS_BLENDER][j][c] = noise_grad[h][c];
      grad_rows[ROWS_PERLIN][j][c] = noise_grad[j & 255][c];
      grad_rows[ROWS_IMPROVED][j][c] = improved_grad[h & 15][c];
    }
  }
  __builtin_cpu_init();
  simd_have_avx2 = __builtin_cpu_supports("avx2") != 0;
#endif
}

int tex_simd_set_mode(int mode)
{
  pthread_once(&simd_once, simd_init);
  const int old = simd_forced;
  simd_forced = mode == TEX_SIMD_SCALAR ? TEX_SIMD_SCALAR : TEX_SIMD_AUTO;
  return old;
}

int tex_simd_mode(void)
{
  pthread_once(&simd_once, simd_init);
  return simd_have_avx2 && simd_forced != TEX_SIMD_SCALAR ? TEX_SIMD_AVX2 : TEX_SIMD_SCALAR;
}

/* -------------------------------------------------------- AVX2 kernels */

#ifdef TEX_SIMD_X86
/* every function up to the end of the kernels is compiled for AVX2 */
#ifdef __clang__
#pragma clang attribute push(__attribute__((target("avx2"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx2")
#endif

typedef __m256 vf;                                   /* 8 floats */
typedef int vi __attribute__((vector_size(32)));     /* 8 ints */

static inline vf vsel(vi mask, vf a, vf b) { return _mm256_blendv_ps(b, a, (__m256)mask); }
static inline vi vtrunc(vf x) { return (vi)_mm256_cvttps_epi32(x); } /* C's (int) */
static inline vf vabs(vf x) { return (vf)((vi)x & 0x7fffffff); }
static inline vf vload(const float *p) { return _mm256_loadu_ps(p); }
static inline vf vset(float v) { return _mm256_set1_ps(v); }

/* texture_noise.c's ffloor, floorf of every float (x itself from 2^23 up, for
 * infinities and NaN): AVX's round toward minus infinity.  vtrunc of it is
 * lattice_int: cvttps2dq gives INT_MIN outside int's range, as lattice_int. */
static inline vf vffloor(vf x) { return _mm256_round_ps(x, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC); }

/* The gradients at rows j and j + 1 for the 8 lanes, row[lane] = &rows[j]:
 * a[c] component c at j, b[c] at j + 1 (a 4 x 4 transpose per half). */
static inline __attribute__((always_inline)) void fetch_half(const float *const row[8], int e,
                                                             vf r[3])
{
  const vf m0 = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_load_ps(row[0] + e)),
                                     _mm_load_ps(row[4] + e), 1);
  const vf m1 = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_load_ps(row[1] + e)),
                                     _mm_load_ps(row[5] + e), 1);
  const vf m2 = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_load_ps(row[2] + e)),
                                     _mm_load_ps(row[6] + e), 1);
  const vf m3 = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_load_ps(row[3] + e)),
                                     _mm_load_ps(row[7] + e), 1);
  const vf t0 = _mm256_unpacklo_ps(m0, m1), t1 = _mm256_unpackhi_ps(m0, m1);
  const vf t2 = _mm256_unpacklo_ps(m2, m3), t3 = _mm256_unpackhi_ps(m2, m3);
  r[0] = _mm256_shuffle_ps(t0, t2, 0x44);
  r[1] = _mm256_shuffle_ps(t0, t2, 0xEE);
  r[2] = _mm256_shuffle_ps(t1, t3, 0x44);
}
static inline __attribute__((always_inline)) void fetch_rows(const float *const row[8], vf a[3],
                                                             vf b[3])
{
  fetch_half(row, 0, a);
  fetch_half(row, 4, b);
}

/* All 8 lanes have the same lattice indices, from which alone the kernels
 * derive the hashes and gradient rows: consecutive samples along a ray do
 * when the noise is coarse against the step, so the rows are looked up once
 * (the same values, so the same bits). */
static inline int one_cell(const int *ix, const int *iy, const int *iz)
{
  const vi x = *(const vi *)ix, y = *(const vi *)iy, z = *(const vi *)iz;
  const vi e = (x == x[0]) & (y == y[0]) & (z == z[0]);
  return _mm256_movemask_ps((vf)e) == 0xFF;
}

/* fetch_rows, or with one cell lane 0's rows broadcast: the same values. */
static inline __attribute__((always_inline)) void fetch_cell(const float *const row[8], int one,
                                                             vf a[3], vf b[3])
{
  if (one) {
    for (int c = 0; c < 3; c++) a[c] = vset(row[0][c]), b[c] = vset(row[0][4 + c]);
  }
  else {
    fetch_rows(row, a, b);
  }
}

/* g . (x, y, z) as texture_noise.c writes it: g[0] * x + g[1] * y + g[2] * z */
static inline vf dot8(const vf g[3], vf x, vf y, vf z) { return g[0] * x + g[1] * y + g[2] * z; }

/* Blender Original (noise_blender): cubic weights, 8 corner gradients, clamp 0..1. */
static vf noise_blender8(vf x, vf y, vf z)
{
  const vf fx = vffloor(x), fy = vffloor(y), fz = vffloor(z);
  const vf ox = x - fx, oy = y - fy, oz = z - fz;
  const vf jx = ox - 1.0f, jy = oy - 1.0f, jz = oz - 1.0f;
  _Alignas(32) int ix[8], iy[8], iz[8];
  const float(*rows)[4] = grad_rows[ROWS_BLENDER];
  const float *r00[8], *r01[8], *r10[8], *r11[8];
  _mm256_store_si256((__m256i *)ix, (__m256i)vtrunc(fx));
  _mm256_store_si256((__m256i *)iy, (__m256i)vtrunc(fy));
  _mm256_store_si256((__m256i *)iz, (__m256i)vtrunc(fz));
  /* b00 = HASH(HASH(ix) + iy), b01 = HASH(HASH(ix) + iy + 1), b10, b11 with ix + 1;
   * corner (b, z) uses gradient row (iz + b) & 255, corner (b, z + 1) the next */
  const int one = one_cell(ix, iy, iz);
  for (int k = 0; k < (one ? 1 : 8); k++) {
    const int h = hash_pair[ix[k] & 255];
    const int y = iy[k] & 255, z = iz[k] & 255; /* the low bits first: no overflow */
    const int p0 = hash_pair[((h & 255) + y) & 255], p1 = hash_pair[((h >> 8) + y) & 255];
    r00[k] = rows[(z + (p0 & 255)) & 255], r01[k] = rows[(z + (p0 >> 8)) & 255];
    r10[k] = rows[(z + (p1 & 255)) & 255], r11[k] = rows[(z + (p1 >> 8)) & 255];
  }
  vf cn1 = ox * ox, cn2 = oy * oy, cn3 = oz * oz;
  vf cn4 = jx * jx, cn5 = jy * jy, cn6 = jz * jz;
  cn1 = 1.0f - 3.0f * cn1 + 2.0f * cn1 * ox;
  cn2 = 1.0f - 3.0f * cn2 + 2.0f * cn2 * oy;
  cn3 = 1.0f - 3.0f * cn3 + 2.0f * cn3 * oz;
  cn4 = 1.0f - 3.0f * cn4 - 2.0f * cn4 * jx;
  cn5 = 1.0f - 3.0f * cn5 - 2.0f * cn5 * jy;
  cn6 = 1.0f - 3.0f * cn6 - 2.0f * cn6 * jz;
  vf n = vset(0.5f), g0[3], g1[3];
  /* the corners in texture_noise.c's order: n += w * (h . p) */
  fetch_cell(r00, one, g0, g1);
  n += cn1 * cn2 * cn3 * dot8(g0, ox, oy, oz);
  n += cn1 * cn2 * cn6 * dot8(g1, ox, oy, jz);
  fetch_cell(r01, one, g0, g1);
  n += cn1 * cn5 * cn3 * dot8(g0, ox, jy, oz);
  n += cn1 * cn5 * cn6 * dot8(g1, ox, jy, jz);
  fetch_cell(r10, one, g0, g1);
  n += cn4 * cn2 * cn3 * dot8(g0, jx, oy, oz);
  n += cn4 * cn2 * cn6 * dot8(g1, jx, oy, jz);
  fetch_cell(r11, one, g0, g1);
  n += cn4 * cn5 * cn3 * dot8(g0, jx, jy, oz);
  n += cn4 * cn5 * cn6 * dot8(g1, jx, jy, jz);
  /* if (n < 0) n = 0; else if (n > 1) n = 1;  (NaN stays) */
  return vsel(n < 0.0f, vset(0.0f), vsel(n > 1.0f, vset(1.0f), n));
}

static inline vf lerp8(vf t, vf a, vf b) { return a + t * (b - a); }

/* Original Perlin (noise_perlin), times 1.5. */
static vf noise_perlin8(vf x, vf y, vf z)
{
  vf t;
  _Alignas(32) int bx[8], by[8], bz[8];
  const float(*rows)[4] = grad_rows[ROWS_PERLIN];
  const float *r00[8], *r01[8], *r10[8], *r11[8];
  t = x + 10000.0f;
  _mm256_store_si256((__m256i *)bx, (__m256i)vtrunc(t));
  const vf rx0 = t - vffloor(t), rx1 = rx0 - 1.0f;
  t = y + 10000.0f;
  _mm256_store_si256((__m256i *)by, (__m256i)vtrunc(t));
  const vf ry0 = t - vffloor(t), ry1 = ry0 - 1.0f;
  t = z + 10000.0f;
  _mm256_store_si256((__m256i *)bz, (__m256i)vtrunc(t));
  const vf rz0 = t - vffloor(t), rz1 = rz0 - 1.0f;
  /* i = HASH(bx0), j = HASH(bx1); b00 = HASH(i + by0), b01 = HASH(i + by1), b10, b11
   * with j; corner (b, bz0) uses row (b + bz0) & 255, (b, bz1) the next */
  const int one = one_cell(bx, by, bz);
  for (int k = 0; k < (one ? 1 : 8); k++) {
    const int bx0 = bx[k] & 255, by0 = by[k] & 255, bz0 = bz[k] & 255;
    const int h = hash_pair[bx0];
    const int p0 = hash_pair[((h & 255) + by0) & 255], p1 = hash_pair[((h >> 8) + by0) & 255];
    r00[k] = rows[((p0 & 255) + bz0) & 255], r01[k] = rows[((p0 >> 8) + bz0) & 255];
    r10[k] = rows[((p1 & 255) + bz0) & 255], r11[k] = rows[((p1 >> 8) + bz0) & 255];
  }
  const vf sx = rx0 * rx0 * (3.0f - 2.0f * rx0), sy = ry0 * ry0 * (3.0f - 2.0f * ry0),
           sz = rz0 * rz0 * (3.0f - 2.0f * rz0);
  vf g00[3], g00z[3], g10[3], g10z[3], g01[3], g01z[3], g11[3], g11z[3];
  fetch_cell(r00, one, g00, g00z);
  fetch_cell(r10, one, g10, g10z);
  fetch_cell(r01, one, g01, g01z);
  fetch_cell(r11, one, g11, g11z);
  /* AT(q, rx, ry, rz) = rx * q[0] + ry * q[1] + rz * q[2] */
#define AT(q, rx, ry, rz) ((rx) * (q)[0] + (ry) * (q)[1] + (rz) * (q)[2])
  vf u, v, a, b, c, d;
  u = AT(g00, rx0, ry0, rz0);
  v = AT(g10, rx1, ry0, rz0);
  a = lerp8(sx, u, v);
  u = AT(g01, rx0, ry1, rz0);
  v = AT(g11, rx1, ry1, rz0);
  b = lerp8(sx, u, v);
  c = lerp8(sy, a, b);
  u = AT(g00z, rx0, ry0, rz1);
  v = AT(g10z, rx1, ry0, rz1);
  a = lerp8(sx, u, v);
  u = AT(g01z, rx0, ry1, rz1);
  v = AT(g11z, rx1, ry1, rz1);
  b = lerp8(sx, u, v);
  d = lerp8(sy, a, b);
#undef AT
  return 1.5f * lerp8(sz, c, d);
}

static inline vf fade8(vf t) { return t * t * t * (t * (t * 6.0f - 15.0f) + 10.0f); }

/* Improved Perlin (noise_improved). */
static vf noise_improved8(vf x, vf y, vf z)
{
  const vf fx = vffloor(x), fy = vffloor(y), fz = vffloor(z);
  _Alignas(32) int X[8], Y[8], Z[8];
  const float(*rows)[4] = grad_rows[ROWS_IMPROVED];
  const float *rAA[8], *rAB[8], *rBA[8], *rBB[8];
  _mm256_store_si256((__m256i *)X, (__m256i)vtrunc(fx));
  _mm256_store_si256((__m256i *)Y, (__m256i)vtrunc(fy));
  _mm256_store_si256((__m256i *)Z, (__m256i)vtrunc(fz));
  /* A = HASH(X) + Y, AA = HASH(A) + Z, AB = HASH(A + 1) + Z, B = HASH(X + 1) + Y, BA,
   * BB likewise; grad(HASH(AA)) uses row AA & 255, grad(HASH(AA + 1)) the next */
  const int one = one_cell(X, Y, Z);
  for (int k = 0; k < (one ? 1 : 8); k++) {
    const int yy = Y[k] & 255, zz = Z[k] & 255;
    const int h = hash_pair[X[k] & 255];
    const int pa = hash_pair[((h & 255) + yy) & 255], pb = hash_pair[((h >> 8) + yy) & 255];
    rAA[k] = rows[((pa & 255) + zz) & 255], rAB[k] = rows[((pa >> 8) + zz) & 255];
    rBA[k] = rows[((pb & 255) + zz) & 255], rBB[k] = rows[((pb >> 8) + zz) & 255];
  }
  x = x - fx;
  y = y - fy;
  z = z - fz;
  const vf u = fade8(x), v = fade8(y), w = fade8(z);
  const vf x1 = x - 1.0f, y1 = y - 1.0f, z1 = z - 1.0f;
  vf gAA[3], gAA1[3], gAB[3], gAB1[3], gBA[3], gBA1[3], gBB[3], gBB1[3];
  fetch_cell(rAA, one, gAA, gAA1);
  fetch_cell(rAB, one, gAB, gAB1);
  fetch_cell(rBA, one, gBA, gBA1);
  fetch_cell(rBB, one, gBB, gBB1);
  return lerp8(w,
               lerp8(v, lerp8(u, dot8(gAA, x, y, z), dot8(gBA, x1, y, z)),
                     lerp8(u, dot8(gAB, x, y1, z), dot8(gBB, x1, y1, z))),
               lerp8(v, lerp8(u, dot8(gAA1, x, y, z1), dot8(gBA1, x1, y, z1)),
                     lerp8(u, dot8(gAB1, x, y1, z1), dot8(gBB1, x1, y1, z1))));
}

/* tex_noise_basis for the three lattice bases. */
static inline __attribute__((always_inline)) vf basis8(int basis, vf x, vf y, vf z)
{
  if (basis == NOISE_PERLIN) return 0.5f + 0.5f * noise_perlin8(x, y, z);
  if (basis == NOISE_IMPROVED) return 0.5f + 0.5f * noise_improved8(x, y, z);
  return noise_blender8(x, y, z);
}

/* tex_noise_generic / tex_turbulence's set-up: Blender Original at +1, then / size. */
static inline __attribute__((always_inline)) void prepare8(const Tex *tex, vf *x, vf *y, vf *z)
{
  if (tex->noise_basis == NOISE_BLENDER) {
    *x = *x + 1.0f;
    *y = *y + 1.0f;
    *z = *z + 1.0f;
  }
  if (tex->noise_size != 0.0f) {
    const float s = 1.0f / tex->noise_size;
    *x = *x * s;
    *y = *y * s;
    *z = *z * s;
  }
}

static inline __attribute__((always_inline)) void turbulence_avx2_basis(
    int basis, const Tex *tex, const float *px, const float *py, const float *pz, float *r, int n)
{
  const int depth = tex->noise_depth, hard = tex->noise_hard;
  const float norm = tex_turbulence_norm(depth);
  for (int i = 0; i < n; i += LANES) {
    vf x = vload(px + i), y = vload(py + i), z = vload(pz + i);
    prepare8(tex, &x, &y, &z);
    vf sum = vset(0.0f);
    float amp = 1.0f, fscale = 1.0f;
    for (int o = 0; o <= depth; o++, amp *= 0.5f, fscale *= 2.0f) {
      vf t = basis8(basis, fscale * x, fscale * y, fscale * z);
      if (hard) t = vabs(2.0f * t - 1.0f);
      sum += t * amp;
    }
    _mm256_storeu_ps(r + i, sum * norm);
  }
}

/* tex_turbulence(size, x, y, z, depth, hard, basis) of tex's noise at n points (n a
 * multiple of LANES); one specialisation per basis. */
static void turbulence_avx2(const Tex *tex, const float *x, const float *y, const float *z,
                            float *r, int n)
{
  switch (tex->noise_basis) {
    case NOISE_PERLIN: turbulence_avx2_basis(NOISE_PERLIN, tex, x, y, z, r, n); break;
    case NOISE_IMPROVED: turbulence_avx2_basis(NOISE_IMPROVED, tex, x, y, z, r, n); break;
    default: turbulence_avx2_basis(NOISE_BLENDER, tex, x, y, z, r, n); break;
  }
}

/* tex_noise_generic(size, x, y, z, hard, basis) of tex's noise at n points. */
static void noise_generic_avx2(const Tex *tex, const float *px, const float *py,
                               const float *pz, float *r, int n)
{
  const int basis = tex->noise_basis;
  for (int i = 0; i < n; i += LANES) {
    vf x = vload(px + i), y = vload(py + i), z = vload(pz + i);
    prepare8(tex, &x, &y, &z);
    vf t = basis8(basis, x, y, z);
    if (tex->noise_hard) t = vabs(2.0f * t - 1.0f);
    _mm256_storeu_ps(r + i, t);
  }
}

/* tex_blend's progression value t (before BRICONT), all but Radial. */
static void blend_avx2(const Tex *tex, const float *px, const float *py, const float *pz,
                       float *r, int n)
{
  const float *xs = tex->flip_axis ? py : px, *ys = tex->flip_axis ? px : py;
  const vf zero = vset(0.0f), one = vset(1.0f);
  for (int i = 0; i < n; i += LANES) {
    const vf x = vload(xs + i), y = vload(ys + i), z = vload(pz + i);
    vf t;
    switch (tex->progression) {
      case TEX_BLEND_QUAD:
        t = (1.0f + x) / 2.0f;
        t = vsel(t < 0.0f, zero, t * t);
        break;
      case TEX_BLEND_EASE: {
        t = (1.0f + x) / 2.0f;
        const vf t2 = t * t;
        const vf e = 3.0f * t2 - 2.0f * t2 * t;
        t = vsel(t <= 0.0f, zero, vsel(t >= 1.0f, one, e));
        break;
      }
      case TEX_BLEND_DIAG: t = (2.0f + x + y) / 4.0f; break;
      case TEX_BLEND_SPHERE:
      case TEX_BLEND_HALO:
        t = 1.0f - _mm256_sqrt_ps(x * x + y * y + z * z);
        t = vsel(t < 0.0f, zero, t);
        if (tex->progression == TEX_BLEND_HALO) t *= t;
        break;
      case TEX_BLEND_LIN:
      default: t = (1.0f + x) / 2.0f; break;
    }
    _mm256_storeu_ps(r + i, t);
  }
}

/* tex_bricont on n values in place (n a multiple of LANES): the same
 * operations in the same order, so the same bits; NaN stays NaN. */
static void bricont_avx2(const Tex *tex, float *v, int n)
{
  const vf contrast = vset(tex->contrast), bright = vset(tex->bright);
  const vf zero = vset(0.0f), one = vset(1.0f);
  for (int i = 0; i < n; i += LANES) {
    vf t = (vload(v + i) - 0.5f) * contrast + bright - 0.5f;
    if (tex->use_clamp) t = vsel(t < 0.0f, zero, vsel(t > 1.0f, one, t));
    _mm256_storeu_ps(v + i, t);
  }
}

#ifdef __clang__
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif
#endif /* TEX_SIMD_X86 */

/* ---------------------------------------------------------- batch noise */

static int basis_vectorised(int basis)
{
  return basis == NOISE_BLENDER || basis == NOISE_PERLIN || basis == NOISE_IMPROVED;
}

#ifdef TEX_SIMD_X86
static int round_lanes(int n) { return (n + LANES - 1) / LANES * LANES; }

/* n points through a kernel working on whole vectors: the tail is padded. */
typedef void (*Kernel)(const Tex *, const float *, const float *, const float *, float *, int);

static void run_kernel(Kernel k, const Tex *tex, const float *x, const float *y, const float *z,
                       float *r, int n)
{
  for (int b = 0; b < n; b += CHUNK) {
    const int m = n - b < CHUNK ? n - b : CHUNK;
    const int m8 = round_lanes(m);
    if (m8 == m) {
      k(tex, x + b, y + b, z + b, r + b, m);
      continue;
    }
    _Alignas(32) float bx[CHUNK], by[CHUNK], bz[CHUNK], br[CHUNK];
    for (int i = 0; i < m8; i++) {
      bx[i] = i < m ? x[b + i] : 0.0f;
      by[i] = i < m ? y[b + i] : 0.0f;
      bz[i] = i < m ? z[b + i] : 0.0f;
    }
    k(tex, bx, by, bz, br, m8);
    memcpy(r + b, br, sizeof(float) * (size_t)m);
  }
}

#endif

void tex_turbulence_n(const Tex *tex, const float *x, const float *y, const float *z, float *r,
                      int n)
{
#ifdef TEX_SIMD_X86
  if (tex_simd_mode() == TEX_SIMD_AVX2 && basis_vectorised(tex->noise_basis)) {
    run_kernel(turbulence_avx2, tex, x, y, z, r, n);
    return;
  }
#endif
  for (int i = 0; i < n; i++)
    r[i] = tex_turbulence(tex->noise_size, x[i], y[i], z[i], tex->noise_depth, tex->noise_hard,
                          tex->noise_basis);
}

void tex_noise_generic_n(const Tex *tex, const float *x, const float *y, const float *z,
                         float *r, int n)
{
#ifdef TEX_SIMD_X86
  if (tex_simd_mode() == TEX_SIMD_AVX2 && basis_vectorised(tex->noise_basis)) {
    run_kernel(noise_generic_avx2, tex, x, y, z, r, n);
    return;
  }
#endif
  for (int i = 0; i < n; i++)
    r[i] = tex_noise_generic(tex->noise_size, x[i], y[i], z[i], tex->noise_hard,
                             tex->noise_basis);
}

/* ------------------------------------------------- scalar type tails */

/* Whether the batch kernels cover these settings (the table's batch_covers). */
int tex_batch_covers_basis(const Tex *t) { return basis_vectorised(t->noise_basis); }

int tex_batch_covers_wood(const Tex *t)
{
  return (t->wood_type == TEX_WOOD_BANDNOISE || t->wood_type == TEX_WOOD_RINGNOISE) &&
         basis_vectorised(t->noise_basis);
}

int tex_batch_covers_blend(const Tex *t) { return t->progression != TEX_BLEND_RAD; }

#ifdef TEX_SIMD_X86
void tex_batch_clouds(const Tex *tex, const float *x, const float *y, const float *z,
                      TexResult *r, int *rgb, int n)
{
  _Alignas(32) float a[CHUNK], b[CHUNK], c[CHUNK];
  run_kernel(turbulence_avx2, tex, x, y, z, a, n);
  if (tex->cloud_type != TEX_CLOUD_COLOR) {
    for (int i = 0; i < n; i++) r[i].tin = tex_bricont(tex, a[i]);
    return;
  }
  /* R = tin, G at (y, x, z), B at (y, z, x); no BRICONT on the intensity */
  run_kernel(turbulence_avx2, tex, y, x, z, b, n);
  run_kernel(turbulence_avx2, tex, y, z, x, c, n);
  for (int i = 0; i < n; i++) {
    float col[3] = {a[i], b[i], c[i]};
    tex_bricont_rgb(tex, col);
    r[i].tin = a[i];
    r[i].tr = col[0], r[i].tg = col[1], r[i].tb = col[2];
    rgb[i] = TEX_RESULT_RGB;
  }
}

void tex_batch_blend(const Tex *tex, const float *x, const float *y, const float *z,
                     TexResult *r, int *rgb, int n)
{
  (void)rgb; /* intensity */
  _Alignas(32) float a[CHUNK];
  run_kernel(blend_avx2, tex, x, y, z, a, n);
  for (int i = 0; i < n; i++) r[i].tin = tex_bricont(tex, a[i]);
}

void tex_batch_marble(const Tex *tex, const float *x, const float *y, const float *z,
                      TexResult *r, int *rgb, int n)
{
  (void)rgb; /* intensity */
  _Alignas(32) float a[CHUNK];
  run_kernel(turbulence_avx2, tex, x, y, z, a, n);
  for (int i = 0; i < n; i++) {
    const float nn = 5.0f * (x[i] + y[i] + z[i]);
    float mi = nn + tex->turbulence * a[i];
    mi = tex_wave(tex->wave, mi);
    if (tex->marble_type == TEX_MARBLE_SHARP) mi = sqrtf(mi);
    else if (tex->marble_type == TEX_MARBLE_SHARPER) mi = sqrtf(sqrtf(mi));
    r[i].tin = tex_bricont(tex, mi);
  }
}

void tex_batch_wood(const Tex *tex, const float *x, const float *y, const float *z,
                    TexResult *r, int *rgb, int n)
{
  (void)rgb; /* intensity */
  _Alignas(32) float a[CHUNK];
  run_kernel(noise_generic_avx2, tex, x, y, z, a, n);
  for (int i = 0; i < n; i++) {
    const float nn = tex->turbulence * a[i];
    float w;
    if (tex->wood_type == TEX_WOOD_BANDNOISE) w = tex_wave(tex->wave, (x[i] + y[i] + z[i]) * 10.0f + nn);
    else w = tex_wave(tex->wave, sqrtf(x[i] * x[i] + y[i] * y[i] + z[i] * z[i]) * 20.0f + nn);
    r[i].tin = tex_bricont(tex, w);
  }
}

/* Stucci: the second noise sample is offset by turbulence / 200 along z (texture_procedural.c). */
#define STUCCI_OFS_DIV 200.0f

void tex_batch_stucci(const Tex *tex, const float *x, const float *y, const float *z,
                      TexResult *r, int *rgb, int n)
{
  (void)rgb; /* intensity */
  _Alignas(32) float a[CHUNK], b[CHUNK], c[CHUNK];
  run_kernel(noise_generic_avx2, tex, x, y, z, a, n);
  for (int i = 0; i < n; i++) {
    float ofs = tex->turbulence / STUCCI_OFS_DIV; /* divided, as Blender: not * (1 / 200) */
    if (tex->stucci_type != TEX_STUCCI_PLASTIC) ofs *= (a[i] * a[i]);
    c[i] = z[i] + ofs;
  }
  run_kernel(noise_generic_avx2, tex, x, y, c, b, n);
  for (int i = 0; i < n; i++) {
    float tin = b[i];
    if (tex->stucci_type == TEX_STUCCI_WALLOUT) tin = 1.0f - tin;
    if (tin < 0.0f) tin = 0.0f;
    r[i].tin = tin; /* no BRICONT (texture_procedural.c) */
  }
}
#endif

/* tex_eval at the n points (x[i], y[i], z[i]) into r[i], returning rgb[i]: the
 * type's batch kernel where the table has one covering these settings (the AVX2
 * kernels run: tex_stack_eval_n checked), else tex_eval per point. */
static void tex_eval_batch(const Tex *tex, const float *x, const float *y, const float *z,
                           unsigned seed, TexResult *r, int *rgb, int n)
{
  const TexTypeDef *def = tex_type_def(tex->type);
  if (!def || !def->batch || !def->batch_covers(tex)) {
    for (int i = 0; i < n; i++) {
      const float co[3] = {x[i], y[i], z[i]};
      rgb[i] = tex_eval(tex, co, seed, &r[i]);
    }
    return;
  }
  for (int i = 0; i < n; i++) {
    r[i].tin = r[i].tr = r[i].tg = r[i].tb = 0.0f;
    r[i].ta = 1.0f;
    rgb[i] = TEX_RESULT_INT;
  }
  def->batch(tex, x, y, z, r, rgb, n);
  if (tex->use_ramp) {
    for (int i = 0; i < n; i++) {
      float col[4];
      if (tex_colorband_eval(tex, r[i].tin, col)) {
        r[i].tr = col[0], r[i].tg = col[1], r[i].tb = col[2], r[i].ta = col[3];
        rgb[i] = TEX_RESULT_RGB;
      }
    }
  }
}

/* Below this many points the vector kernels cost more than they save (most
 * lanes idle; tests/c/test_texture_simd.c --bench measures it, figures in
 * docs/benchmarks.md): the points go through tex_stack_eval one by one. */
#define SIMD_MIN_POINTS 4

static int all_intensity(const int *rgb, int m)
{
  int any = 0;
  for (int j = 0; j < m; j++) any |= rgb[j];
  return !any;
}

/* tex_slot_blend of an intensity result into Alpha, for a slot that maps
 * Alpha only and is no stencil (the same operations, so the same bits); mode
 * is s->blend, a constant where the caller hoists the common one. */
static inline void blend_alpha(const TexSlot *s, int mode, const TexResult *r,
                               const float *stencil, const int *live, TexChannels *ch, int m)
{
  for (int j = 0; j < m; j++) {
    const int i = live[j];
    const float t = s->neg ? 1.0f - r[j].tin : r[j].tin;
    ch[i].alpha =
        tex_clamp01(tex_blend_value(mode, s->def_var, ch[i].alpha, t, s->alphafac * stencil[i]));
  }
}

/* A slot mapping Alpha only whose texture is an intensity from one kernel
 * (Clouds in grey, Blend but Radial) with no ramp: tex_eval_batch's result
 * is BRICONT of the kernel's output, so the intensity can go from the kernel
 * through BRICONT into Alpha without a TexResult per point. */
static int slot_direct(const TexSlot *s)
{
  const Tex *t = &s->tex;
  if (!s->alpha_only || t->use_ramp) return 0;
  if (t->type == TEX_CLOUDS) {
    return t->cloud_type == TEX_CLOUD_GREY && basis_vectorised(t->noise_basis);
  }
  return t->type == TEX_BLEND && t->progression != TEX_BLEND_RAD;
}

#ifdef TEX_SIMD_X86
/* slot_direct's evaluation at the m points tv into Alpha: the kernel, BRICONT
 * and blend_alpha's operations, in that order. */
static void slot_direct_eval(const TexSlot *s, float tv[3][CHUNK], const float *stencil,
                             const int *live, TexChannels *ch, int m)
{
  const Tex *tex = &s->tex;
  _Alignas(32) float tin[CHUNK];
  /* the last vector's idle lanes padded in place (tv holds CHUNK), so the
   * kernel runs on tv itself, without run_kernel's copy */
  const int m8 = round_lanes(m);
  for (int k = 0; k < 3; k++) {
    for (int j = m; j < m8; j++) tv[k][j] = 0.0f;
  }
  if (tex->type == TEX_CLOUDS) turbulence_avx2(tex, tv[0], tv[1], tv[2], tin, m8);
  else blend_avx2(tex, tv[0], tv[1], tv[2], tin, m8);
  bricont_avx2(tex, tin, m8);
  const float dvar = s->def_var, fac = s->alphafac;
  const int neg = s->neg;
  if (s->blend == MTEX_BLEND_MUL) {
    for (int j = 0; j < m; j++) {
      const int i = live[j];
      const float t = neg ? 1.0f - tin[j] : tin[j];
      ch[i].alpha =
          tex_clamp01(tex_blend_value(MTEX_BLEND_MUL, dvar, ch[i].alpha, t, fac * stencil[i]));
    }
    return;
  }
  for (int j = 0; j < m; j++) {
    const int i = live[j];
    const float t = neg ? 1.0f - tin[j] : tin[j];
    ch[i].alpha = tex_clamp01(tex_blend_value(s->blend, dvar, ch[i].alpha, t, fac * stencil[i]));
  }
}
#endif

/* The live points live[0..m-1] whose Alpha is not 0, kept in order in
 * live (as tex_stack_eval, a point whose Alpha is 0 stops at the stack's
 * tail); returns their count. */
static inline int live_nonzero(const TexChannels *ch, int *live, int m)
{
  int k = 0;
  for (int j = 0; j < m; j++) { /* branch-free: the test is data-dependent */
    const int i = live[j];
    live[k] = i;
    k += ch[i].alpha != 0.0f;
  }
  return k;
}

/* Slot s's texture coordinates of the live points live[0..m-1] into
 * tv[axis][j]: tex_slot_coords without the switch, axis by axis, for a
 * coordinate read in place (co_byte) or Object's imat * Glob row by row as
 * mat4_mul_point; tex_slot_coords itself for the others. */
static inline void chunk_coords(const TexSlot *s, const TexInput *in, const int *live, int m,
                                float tv[3][CHUNK])
{
  if (s->co_byte < 0 && s->texco != TEXCO_OBJECT) {
    for (int j = 0; j < m; j++) {
      float v[3];
      tex_slot_coords(s, &in[live[j]], v);
      for (int k = 0; k < 3; k++) tv[k][j] = v[k];
    }
    return;
  }
  const char *base = (const char *)in + (s->co_byte >= 0 ? s->co_byte : 0);
  for (int k = 0; k < 3; k++) {
    const float size = s->size[k], ofs = s->ofs[k];
    float *out = tv[k];
    if (!s->proj[k]) {
      const float v = size * (0.0f + ofs);
      for (int j = 0; j < m; j++) out[j] = v;
      continue;
    }
    const int p = s->proj[k] - 1;
    if (s->co_byte >= 0) {
      for (int j = 0; j < m; j++) {
        const float *co = (const float *)(base + (size_t)live[j] * sizeof(TexInput));
        out[j] = size * (co[p] + ofs);
      }
      continue;
    }
    const float *row = s->imat[p];
    for (int j = 0; j < m; j++) {
      const float *g = in[live[j]].glob;
      const float co = row[0] * g[0] + row[1] * g[1] + row[2] * g[2] + row[3];
      out[j] = size * (co + ofs);
    }
  }
}

/* Slot s's texture at the live points' coordinates tv into r, rgb: point by
 * point below SIMD_MIN_POINTS, else as a batch. */
static inline void chunk_textures(const TexSlot *s, float tv[3][CHUNK], int m, TexResult *r,
                                  int *rgb)
{
  if (m < SIMD_MIN_POINTS) {
    for (int j = 0; j < m; j++) {
      const float co[3] = {tv[0][j], tv[1][j], tv[2][j]};
      rgb[j] = tex_eval(&s->tex, co, s->seed, &r[j]);
    }
    return;
  }
  tex_eval_batch(&s->tex, tv[0], tv[1], tv[2], s->seed, r, rgb, m);
}

static void stack_chunk(const TexStack *st, const TexInput *in, TexChannels *ch, int n)
{
  float stencil[CHUNK];
  float tv[3][CHUNK];
  TexResult r[CHUNK];
  int rgb[CHUNK];
  int live[CHUNK], m = n; /* the points still evaluated: live[j] */
  for (int i = 0; i < n; i++) stencil[i] = 1.0f, live[i] = i;
  const int tail = tex_stack_tail_start(st);
  for (int si = 0; si < st->len && m > 0; si++) {
    const TexSlot *s = &st->slots[si];
    if (si >= tail) m = live_nonzero(ch, live, m);
    chunk_coords(s, in, live, m, tv);
#ifdef TEX_SIMD_X86
    if (m >= SIMD_MIN_POINTS && slot_direct(s)) {
      slot_direct_eval(s, tv, stencil, live, ch, m);
      continue;
    }
#endif
    chunk_textures(s, tv, m, r, rgb);
    if (s->alpha_only && all_intensity(rgb, m)) {
      if (s->blend == MTEX_BLEND_MUL) blend_alpha(s, MTEX_BLEND_MUL, r, stencil, live, ch, m);
      else blend_alpha(s, s->blend, r, stencil, live, ch, m);
    }
    else {
      for (int j = 0; j < m; j++) {
        const int i = live[j];
        tex_slot_blend(s, r[j], rgb[j], &stencil[i], &ch[i]);
      }
    }
  }
}


void tex_stack_eval_n(const TexStack *st, const TexInput *in, TexChannels *ch, int n)
{
  if (!st || n <= 0) return;
  if (n < SIMD_MIN_POINTS || tex_simd_mode() != TEX_SIMD_AVX2) {
    /* the portable fallback: no kernels, nothing to gain from the batch */
    for (int i = 0; i < n; i++) tex_stack_eval(st, &in[i], &ch[i]);
    return;
  }
  for (int b = 0; b < n; b += CHUNK) stack_chunk(st, in + b, ch + b, n - b < CHUNK ? n - b : CHUNK);
}
