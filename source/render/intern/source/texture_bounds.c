/* SPDX-License-Identifier: GPL-2.0-or-later
 * Conservative bounds of the texture stack's Alpha over a box of coordinates
 * (issue 8: the march may skip only what is provably empty).
 *
 * Interval arithmetic that encloses the *float* results of texture_*.c:
 * - Every interval operation mirrors one float operation of the evaluated code.
 *   Rounding is monotone and keeps the sign, so the exact interval of the
 *   operands' result, widened outward by a relative IV_REL (more than the 2^-24
 *   of one float rounding plus the double arithmetic on the endpoints), holds
 *   the float result; an endpoint 0 stays 0 (a float result of an exact <= 0 is
 *   <= 0), which is what makes "upper bound 0" exact.
 * - Operands that are single float values are combined in float, exactly as
 *   the code does, so constants (factors, BRICONT, DVar) and degenerate boxes
 *   give exactly the evaluated value.
 * - Blend textures are bounded from the box geometry (every progression is
 *   monotone along axes, or has its extremes at corners or the point nearest
 *   the origin); noise-based textures by their value range, derived below from
 *   texture_noise.c (Voronoi's from the magnitude the noise coordinates reach,
 *   for its float rounding and the lattice beyond int's range); BRICONT, the
 *   RGB factors, saturation and the colour ramp map those ranges.  A type not
 *   listed here is any value in every channel: never provably empty.
 * - A scalar blend (texture_stack.c blend_value) is, within one branch, a
 *   multilinear polynomial in (t, |factor * stencil|, old value), so its range
 *   over a box is the hull of its eight corners; that hull, widened by a
 *   rounding allowance, is intersected with the mirrored interval evaluation
 *   (which keeps exact zeros exact). */
#include <float.h>
#include <math.h>

#include "texture.h"
#include "texture_stack.h"
#include "texture_table.h"
#include "voxel_grid.h"

/* ------------------------------------------------------------- intervals */

/* Relative outward widening per mirrored operation: 4 float roundings (2^-24). */
#define IV_REL 0x1p-22
/* Absolute widening of a nonzero endpoint: above the 2^-149 error of a
 * subnormal float result. */
#define IV_TINY 0x1p-140

/* min / max without libm's NaN handling (NaN endpoints become full intervals
 * in iv_round before they reach these) */
static inline double dmin(double a, double b) { return a < b ? a : b; }
static inline double dmax(double a, double b) { return a > b ? a : b; }

static inline Ival iv(double lo, double hi)
{
  Ival r = {lo, hi};
  return r;
}
static inline Ival iv_pt(double v) { return iv(v, v); }
static inline Ival iv_full(void) { return iv(-INFINITY, INFINITY); }
/* A single float value: combined in float, as the evaluated code does. */
static inline int iv_fpt(Ival a) { return a.lo == a.hi && (double)(float)a.lo == a.lo; }
static inline double iv_mag(Ival a) { return dmax(fabs(a.lo), fabs(a.hi)); }
static inline int iv_finite(Ival a) { return isfinite(a.lo) && isfinite(a.hi); }

static inline double round_up(double h)
{
  if (h == 0.0 || isinf(h)) return h;
  if (h > 0.0) return h + h * IV_REL + IV_TINY;
  const double r = h - h * IV_REL + IV_TINY; /* h < 0: towards 0, never past it */
  return r > 0.0 ? 0.0 : r;
}
static inline double round_down(double l) { return -round_up(-l); }

static inline Ival iv_round(double lo, double hi)
{
  if (isnan(lo) || isnan(hi)) return iv_full();
  return iv(round_down(lo), round_up(hi));
}

static Ival iv_hull(Ival a, Ival b) { return iv(dmin(a.lo, b.lo), dmax(a.hi, b.hi)); }
static Ival iv_clamp(Ival a, double lo, double hi)
{
  return iv(dmin(dmax(a.lo, lo), hi), dmin(dmax(a.hi, lo), hi));
}
static Ival iv_clamp01(Ival a) { return iv_clamp(a, 0.0, 1.0); }
static Ival iv_max0(Ival a) { return iv(dmax(a.lo, 0.0), dmax(a.hi, 0.0)); }
static Ival iv_min(Ival a, Ival b) { return iv(dmin(a.lo, b.lo), dmin(a.hi, b.hi)); }
static Ival iv_max(Ival a, Ival b) { return iv(dmax(a.lo, b.lo), dmax(a.hi, b.hi)); }
/* Widen by an absolute allowance e >= 0. */
static Ival iv_widen(Ival a, double e) { return iv(a.lo - e, a.hi + e); }

static Ival iv_add(Ival a, Ival b)
{
  if (iv_fpt(a) && iv_fpt(b)) {
    const float r = (float)a.lo + (float)b.lo;
    return iv_pt(r);
  }
  return iv_round(a.lo + b.lo, a.hi + b.hi);
}

static Ival iv_sub(Ival a, Ival b)
{
  if (iv_fpt(a) && iv_fpt(b)) {
    const float r = (float)a.lo - (float)b.lo;
    return iv_pt(r);
  }
  return iv_round(a.lo - b.hi, a.hi - b.lo);
}

/* Endpoint product: 0 times an infinite endpoint is 0 (the values are finite). */
static inline double mul0(double x, double y) { return (x == 0.0 || y == 0.0) ? 0.0 : x * y; }

static Ival iv_mul(Ival a, Ival b)
{
  if (iv_fpt(a) && iv_fpt(b)) {
    const float r = (float)a.lo * (float)b.lo;
    return iv_pt(r);
  }
  const double p0 = mul0(a.lo, b.lo), p1 = mul0(a.lo, b.hi);
  const double p2 = mul0(a.hi, b.lo), p3 = mul0(a.hi, b.hi);
  return iv_round(dmin(dmin(p0, p1), dmin(p2, p3)), dmax(dmax(p0, p1), dmax(p2, p3)));
}

static inline double div0(double x, double y) { return x == 0.0 ? 0.0 : x / y; }

static Ival iv_div(Ival a, Ival b)
{
  if (iv_fpt(a) && iv_fpt(b) && b.lo != 0.0) {
    const float r = (float)a.lo / (float)b.lo;
    return iv_pt(r);
  }
  if (!(b.lo > 0.0 || b.hi < 0.0)) return iv_full();
  const double q[4] = {div0(a.lo, b.lo), div0(a.lo, b.hi), div0(a.hi, b.lo), div0(a.hi, b.hi)};
  double lo = q[0], hi = q[0];
  for (int i = 0; i < 4; i++) {
    if (isnan(q[i])) return iv_full();
    lo = dmin(lo, q[i]);
    hi = dmax(hi, q[i]);
  }
  return iv_round(lo, hi);
}

/* x * x of one value (its range is that of the square, not of a product). */
static Ival iv_sqr(Ival a)
{
  if (iv_fpt(a)) {
    const float r = (float)a.lo * (float)a.lo;
    return iv_pt(r);
  }
  const double m = (a.lo <= 0.0 && a.hi >= 0.0) ? 0.0 : dmin(fabs(a.lo), fabs(a.hi));
  const double M = iv_mag(a);
  return iv_round(m * m, M * M);
}

static Ival iv_sqrt(Ival a)
{
  if (iv_fpt(a)) return iv_pt(sqrtf((float)a.lo));
  if (a.hi < 0.0) return iv_full();
  return iv_round(sqrt(dmax(a.lo, 0.0)), sqrt(a.hi));
}

static Ival iv_abs(Ival a)
{
  if (a.lo >= 0.0) return a;
  if (a.hi <= 0.0) return iv(-a.hi, -a.lo);
  return iv(0.0, dmax(-a.lo, a.hi));
}

static inline Ival ivf(float v) { return iv_pt(v); }

/* Float endpoints enclosing a (for calls into float code). */
static float float_down(double v)
{
  float f = (float)v;
  if ((double)f > v) f = nextafterf(f, -INFINITY);
  return f;
}
static float float_up(double v)
{
  float f = (float)v;
  if ((double)f < v) f = nextafterf(f, INFINITY);
  return f;
}

/* ------------------------------------------------------ noise value ranges */

/* The gradient tables hold unit vectors rounded to six decimals, so their
 * lengths are within sqrt(3) * 5e-7 of 1. */
#define GRAD_NORM_MAX 1.000001
/* Gradient noise sum_c W_c g_c . r_c (W_c the trilinear weights of the eight
 * lattice corners, r_c the offsets): |n| <= |g|max sum_c W_c |r_c| <=
 * |g|max sqrt(sum_c W_c |r_c|^2) = |g|max sqrt(sum_axes (1 - s)u^2 + s(1 - u)^2),
 * and (1 - s(u))u^2 + s(u)(1 - u)^2 <= 1/4 on [0, 1] for Perlin's cubic and
 * quintic fades (<=> u + 1/2 <= 2 s(u) on [1/2, 1]: equality at 1/2, concave
 * difference, 1/2 at u = 1), so |n| <= |g|max sqrt(3) / 2.
 * Original Perlin is scaled by 1.5; Improved Perlin's gradients have length sqrt 2. */
#define SQRT3_2 0.86602540378443865
#define PERLIN_ORIG_MAX (1.5 * GRAD_NORM_MAX * SQRT3_2)
#define PERLIN_IMPROVED_MAX (1.41421356237309505 * SQRT3_2)
/* Voronoi F1 <= the distance to the own cell's feature point (both in one unit
 * cell): 1 per axis.  F2..F4: the 2x2x2 cells nearest to the point (per axis
 * the own cell and the neighbour on the point's nearer side) hold eight
 * feature points within 1.5 per axis, so F1..F4 <= the metric of (1.5, 1.5,
 * 1.5).  In float the feature point's coordinate p + index rounds by half an
 * ulp of the coordinates' magnitude R, and the difference once more: per axis
 * at most R 2^-23 more (vor_axis_err).  From VOR_REACH_INT up a lattice index
 * may be INT_MIN, where tex_voronoi visits one index on that axis (texture_noise.c):
 * then only "a distance is never above VORONOI_FAR, its start" holds. */
#define VOR_F1_AXIS 1.0
#define VOR_AXIS_MAX 1.5
#define VOR_ROUND_REL 0x1p-23
#define VOR_REACH_INT 0x1p30
#define VORONOI_FAR 1e10 /* texture_noise.c: no distance is above it */

static double vor_axis_err(double reach) { return reach * VOR_ROUND_REL; }
/* whether the noise coordinates (magnitude up to reach) may leave int's range */
static int vor_beyond_int(double reach) { return !(reach < VOR_REACH_INT); }
/* Rounding allowance of a noise value (a few dozen float operations on values
 * of order 1), relative to 1 + its magnitude. */
#define NOISE_MARGIN 1e-5

static Ival noise_margin(Ival a) { return iv_widen(a, NOISE_MARGIN * (1.0 + iv_mag(a))); }

/* tex_noise_basis: the unsigned bases, at noise coordinates of magnitude up to
 * `reach` (infinite or NaN: unknown). */
static Ival basis_unsigned(int basis, double reach)
{
  const double e = vor_axis_err(reach);
  const int far = vor_beyond_int(reach);
  switch (basis) {
    case NOISE_PERLIN:
      return noise_margin(iv(0.5 - 0.5 * PERLIN_ORIG_MAX, 0.5 + 0.5 * PERLIN_ORIG_MAX));
    case NOISE_IMPROVED:
      return noise_margin(iv(0.5 - 0.5 * PERLIN_IMPROVED_MAX, 0.5 + 0.5 * PERLIN_IMPROVED_MAX));
    case NOISE_VORONOI_F1:
      if (far) return iv(0.0, VORONOI_FAR);
      return noise_margin(iv(0.0, sqrt(3.0) * (VOR_F1_AXIS + e)));
    case NOISE_VORONOI_F2:
    case NOISE_VORONOI_F3:
    case NOISE_VORONOI_F4:
      if (far) return iv(0.0, VORONOI_FAR);
      return noise_margin(iv(0.0, sqrt(3.0) * (VOR_AXIS_MAX + e)));
    case NOISE_VORONOI_F2F1: /* F2 - F1 <= F2; with no cell, or one index, visited: >= 0 */
      if (far) return iv(0.0, VORONOI_FAR);
      return noise_margin(iv(0.0, sqrt(3.0) * (VOR_AXIS_MAX + e)));
    case NOISE_VORONOI_CRACKLE:
    case NOISE_CELL:
    case NOISE_BLENDER:
    default: return iv(0.0, 1.0); /* clamped (Blender Original), saturated, or u / 2^32 */
  }
}

/* tex_noise_basis_signed. */
static Ival basis_signed(int basis, double reach)
{
  switch (basis) {
    case NOISE_PERLIN: return noise_margin(iv(-PERLIN_ORIG_MAX, PERLIN_ORIG_MAX));
    case NOISE_IMPROVED: return noise_margin(iv(-PERLIN_IMPROVED_MAX, PERLIN_IMPROVED_MAX));
    default: {
      const Ival u = basis_unsigned(basis, reach);
      return noise_margin(iv(2.0 * u.lo - 1.0, 2.0 * u.hi - 1.0));
    }
  }
}

/* tex_noise_generic, and tex_turbulence (a weighted mean of such octaves:
 * the weights 2^-i times 2^d / (2^(d+1) - 1) sum to 1). */
static Ival noise_generic(int basis, int hard, double reach)
{
  const Ival u = basis_unsigned(basis, reach);
  if (!hard) return u;
  return noise_margin(iv_abs(iv(2.0 * u.lo - 1.0, 2.0 * u.hi - 1.0)));
}
static Ival turbulence(int basis, int hard, double reach)
{
  return noise_margin(noise_generic(basis, hard, reach));
}

/* Blender Original's +1 before the noise size (texture_noise.c) */
#define BOUND_BLENDER_OFFSET 1.0

/* Magnitude of the noise coordinates of tex_noise_generic (octave_scale 1) and
 * tex_turbulence (octave_scale 2^depth) over texture coordinates up to m. */
static double noise_reach(const Tex *tex, double m, double octave_scale)
{
  double r = m + BOUND_BLENDER_OFFSET;
  if (tex->noise_size != 0.0f) r /= fabs((double)tex->noise_size);
  r *= octave_scale;
  return isnan(r) ? INFINITY : r * (1.0 + IV_REL);
}

/* Voronoi texture: the metric of (1.5, 1.5, 1.5), plus the rounding, bounds F1..F4. */
static double voronoi_dist_max(int metric, float mexp, double reach)
{
  if (vor_beyond_int(reach)) return VORONOI_FAR;
  const double a = VOR_AXIS_MAX + vor_axis_err(reach);
  switch (metric) {
    case VOR_DIST_SQUARED: return 3.0 * a * a;
    case VOR_MANHATTAN: return 3.0 * a;
    case VOR_CHEBYCHEV: return a;
    case VOR_MINK_HALF: return 9.0 * a; /* (3 sqrt a)^2 */
    case VOR_MINK_FOUR: return a * pow(3.0, 0.25);
    case VOR_MINKOVSKY: {
      if (!(mexp > 0.0f)) return INFINITY;
      const double d = a * pow(3.0, 1.0 / (double)mexp);
      /* tex_voronoi starts from "no distance yet" 1e10: beyond it, unbounded */
      return d < 1e9 ? d : INFINITY;
    }
    case VOR_DIST:
    default: return sqrt(3.0) * a;
  }
}

/* Wood and Marble waves of an argument within [-amax, amax]: sin in [0, 1]
 * exactly; saw and tri lose up to a few ulps of a / 2pi at rounding ties.
 * Beyond WAVE_SAFE_ARG saw's (int)(a / 2pi) is near overflow: unbounded. */
#define WAVE_SAFE_ARG 1e8
#define WAVE_ULPS 0x1p-20

static Ival wave_range(int shape, double amax)
{
  if (!(amax <= WAVE_SAFE_ARG)) return iv_full();
  if (shape != TEX_WAVE_SAW && shape != TEX_WAVE_TRI) return iv(0.0, 1.0);
  const double m = WAVE_ULPS * (1.0 + amax);
  return iv(-m, 1.0 + m);
}

/* ------------------------------------------------------ BRICONT and colours */

static Ival bricont(const Tex *tex, Ival tin)
{
  /* (tin - 0.5) * contrast + bright - 0.5, clamped to 0..1 when use_clamp */
  Ival t = iv_add(iv_mul(iv_sub(tin, ivf(0.5f)), ivf(tex->contrast)), ivf(tex->bright));
  t = iv_sub(t, ivf(0.5f));
  return tex->use_clamp ? iv_clamp01(t) : t;
}

/* Saturation through HSV: c' = v + sat (c - v), v = max(c), so every
 * component stays within [L, U] (the hull of the components) for sat in
 * [0, 1], within [U - sat (U - L), U] above 1, [L, U + |sat| (U - L)] below 0.
 * The HSV round trip rounds to ~1e-6 of the magnitude. */
#define HSV_MARGIN 1e-5

static void bricont_rgb(const Tex *tex, Ival c[3])
{
  const float fac[3] = {tex->rfac, tex->gfac, tex->bfac};
  for (int i = 0; i < 3; i++) {
    Ival t = iv_add(iv_mul(iv_sub(c[i], ivf(0.5f)), ivf(tex->contrast)), ivf(tex->bright));
    t = iv_mul(ivf(fac[i]), iv_sub(t, ivf(0.5f)));
    c[i] = tex->use_clamp ? iv_max0(t) : t;
  }
  const double sat = tex->saturation;
  if (sat == 1.0) return;
  const double L = dmin(c[0].lo, dmin(c[1].lo, c[2].lo));
  const double U = dmax(c[0].hi, dmax(c[1].hi, c[2].hi));
  Ival r;
  if (sat >= 0.0 && sat <= 1.0) r = iv(L, U);
  else if (sat > 1.0) r = iv(U - sat * (U - L), U);
  else r = iv(L, U - sat * (U - L));
  r = iv_widen(r, HSV_MARGIN * (1.0 + fabs(sat)) * dmax(fabs(L), fabs(U)));
  if (!iv_finite(iv(L, U))) r = iv_full();
  for (int i = 0; i < 3; i++) c[i] = (sat > 1.0 && tex->use_clamp) ? iv_max0(r) : r;
}

/* Colour ramp keys as tex_colorband_eval sees them. */
typedef struct RampKeys {
  int tot;
  float pos[TEX_MAX_RAMP];
  float col[TEX_MAX_RAMP][4];
} RampKeys;

static void ramp_keys(const Tex *tex, RampKeys *k)
{
  int tot = tex->ramp_count;
  if (tex->ramp_color_count / 4 < tot) tot = tex->ramp_color_count / 4;
  if (tot <= 0) { /* Blender's default: transparent black at 0 to opaque white at 1 */
    k->tot = 2;
    k->pos[0] = 0.0f, k->pos[1] = 1.0f;
    for (int i = 0; i < 4; i++) k->col[0][i] = 0.0f, k->col[1][i] = 1.0f;
    return;
  }
  k->tot = tot;
  for (int i = 0; i < tot; i++) { /* stable insertion sort by position */
    const float p = tex->ramp_pos[i];
    int j = i;
    while (j > 0 && k->pos[j - 1] > p) {
      k->pos[j] = k->pos[j - 1];
      for (int c = 0; c < 4; c++) k->col[j][c] = k->col[j - 1][c];
      j--;
    }
    k->pos[j] = p;
    for (int c = 0; c < 4; c++) k->col[j][c] = tex->ramp_col[4 * i + c];
  }
}

/* Number of keys at or left of x: tex_colorband_eval's segment index. */
static int ramp_index(const RampKeys *k, float x)
{
  int a = 0;
  while (a < k->tot && k->pos[a] <= x) a++;
  return a;
}

/* What the stack takes from a ramp colour: its alpha, or the luminance
 * 0.35 R + 0.45 G + 0.2 B of the colour (Neg: of 1 - colour). */
enum { RAMP_ALPHA = 0, RAMP_LUM };
static const float lum_w[3] = {0.35f, 0.45f, 0.2f};

static double ramp_f(const float c[4], int kind, int neg)
{
  if (kind == RAMP_ALPHA) return c[3];
  double f = 0.0;
  for (int i = 0; i < 3; i++) f += lum_w[i] * (neg ? 1.0 - (double)c[i] : (double)c[i]);
  return f;
}
/* The same in float, as texture_stack.c computes it. */
static float ramp_f_float(const float c[4], int kind, int neg)
{
  if (kind == RAMP_ALPHA) return c[3];
  float r = c[0], g = c[1], b = c[2];
  if (neg) r = 1.0f - r, g = 1.0f - g, b = 1.0f - b;
  return lum_w[0] * r + lum_w[1] * g + lum_w[2] * b;
}

/* Rounding allowance of a ramp value (a blend of two keys, then the functional). */
#define RAMP_ULPS 0x1p-20
/* Cardinal spline tension (texture_colorband.c) and the largest magnitude of
 * its two negative weights on [0, 1]: fc t (1 - t)^2 and fc t^2 (1 - t), 4/27 fc. */
#define RAMP_CARDINAL_TENSION 0.71
#define RAMP_CARDINAL_UNDERSHOOT (4.0 / 27.0 * RAMP_CARDINAL_TENSION)

/* Luminance of an HSV / HSL ramp, any position: the components blend in HSV
 * (HSL), so the colour leaves the keys' hull.  HSV: each component of
 * ((n - 1) s + 1) v, n in [0, 1], lies in [v (1 - s), v], within [0, max v]
 * for keys with v >= 0 and s in [0, 1] (colours >= 0); HSL: (n - 1/2) chroma
 * + l with |chroma| <= |s| for l in [0, 1], within l -+ max |s| / 2.  Otherwise
 * (key colours outside those ranges) any value. */
#define RAMP_HSX_MARGIN 1e-5

static Ival ramp_hsx_lum(const Tex *tex, const RampKeys *k, int neg)
{
  double clo = INFINITY, chi = -INFINITY, smax = 0.0;
  for (int i = 0; i < k->tot; i++) {
    const float *c = k->col[i];
    const double cmax = dmax(dmax(c[0], c[1]), c[2]), cmin = dmin(dmin(c[0], c[1]), c[2]);
    if (!(cmin >= 0.0) || !isfinite(cmax)) return iv_full();
    if (tex->ramp_color_mode == RAMP_HSV) {
      clo = 0.0, chi = dmax(chi, cmax); /* v = max, s in [0, 1] */
    }
    else {
      const double l = dmin(1.0, (cmax + cmin) / 2.0), d = cmax - cmin;
      double s = 0.0;
      if (d > 0.0) s = l > 0.5 ? d / (2.0 - cmax - cmin) : d / (cmax + cmin);
      if (!isfinite(s)) return iv_full();
      smax = dmax(smax, fabs(s));
      clo = dmin(clo, l), chi = dmax(chi, l);
    }
  }
  if (tex->ramp_color_mode != RAMP_HSV) clo -= smax / 2.0, chi += smax / 2.0;
  Ival c = iv(clo, chi);
  if (neg) c = iv(1.0 - chi, 1.0 - clo);
  /* 0.35 R + 0.45 G + 0.2 B of components in c */
  return iv_widen(c, RAMP_HSX_MARGIN * (1.0 + iv_mag(c)));
}

/* Range of F(ramp(x)) over x in `in`.  Linear, Ease and Constant ramps are
 * monotone between key positions and take the key colours there, so the hull
 * of F at both ends and at every key inside is exact (up to rounding).  Spline
 * ramps are weighted sums of the four keys around each segment, weights
 * summing to 1 (B-spline: all >= 0; cardinal: two >= -4/27 fc), clamped to 0..1. */
static Ival ramp_functional(const Tex *tex, Ival in, int kind, int neg)
{
  static const float w_alpha[4] = {0.0f, 0.0f, 0.0f, 1.0f};
  static const float w_lum[4] = {0.35f, 0.45f, 0.2f, 0.0f};
  const float *w = kind == RAMP_ALPHA ? w_alpha : w_lum;
  if (iv_fpt(in)) {
    float c[4];
    tex_colorband_eval(tex, (float)in.lo, c);
    return iv_pt(ramp_f_float(c, kind, neg));
  }
  RampKeys k;
  ramp_keys(tex, &k);
  const float lo = float_down(in.lo), hi = float_up(in.hi);
  if (isnan(lo) || isnan(hi)) return iv_full();
  if (kind == RAMP_LUM && tex->ramp_color_mode != RAMP_RGB) return ramp_hsx_lum(tex, &k, neg);
  /* HSV and HSL blend linearly (texture_colorband.c), alpha too */
  const int ip = tex->ramp_color_mode == RAMP_RGB ? tex->ramp_interp : RAMP_LINEAR;
  const int spline = (ip == RAMP_BSPLINE || ip == RAMP_CARDINAL) && k.tot > 1;
  const int alo = ramp_index(&k, lo), ahi = ramp_index(&k, hi);
  double wsum = 0.0;
  for (int i = 0; i < 4; i++) wsum += fabs(w[i]);
  if (!spline) {
    float c[4];
    tex_colorband_eval(tex, lo, c);
    Ival r = iv_pt(ramp_f(c, kind, neg));
    tex_colorband_eval(tex, hi, c);
    r = iv_hull(r, iv_pt(ramp_f(c, kind, neg)));
    double mag = 0.0;
    const int i0 = alo > 0 ? alo - 1 : 0, i1 = ahi < k.tot ? ahi : k.tot - 1;
    for (int i = i0; i <= i1; i++) {
      if (k.pos[i] >= lo && k.pos[i] <= hi) r = iv_hull(r, iv_pt(ramp_f(k.col[i], kind, neg)));
      for (int j = 0; j < 4; j++)
        if (w[j] != 0.0f) mag = dmax(mag, fabs(k.col[i][j]) + ((neg && j < 3) ? 1.0 : 0.0));
    }
    return iv_widen(r, RAMP_ULPS * wsum * mag);
  }
  const int i0 = alo - 2 > 0 ? alo - 2 : 0, i1 = ahi + 1 < k.tot - 1 ? ahi + 1 : k.tot - 1;
  Ival comp[4];
  for (int j = 0; j < 4; j++) {
    double m = k.col[i0][j], M = m;
    for (int i = i0; i <= i1; i++) m = dmin(m, k.col[i][j]), M = dmax(M, k.col[i][j]);
    const double over = ip == RAMP_CARDINAL ? 2.0 * RAMP_CARDINAL_UNDERSHOOT * (M - m) : 0.0;
    comp[j] = iv_clamp01(iv_widen(iv(m - over, M + over), RAMP_ULPS * dmax(fabs(m), fabs(M))));
  }
  Ival r = iv_pt(0.0);
  double mag = 0.0;
  for (int j = 0; j < 4; j++) {
    if (w[j] == 0.0f) continue;
    const Ival c = (neg && j < 3) ? iv(1.0 - comp[j].hi, 1.0 - comp[j].lo) : comp[j];
    r = iv(r.lo + dmin(w[j] * c.lo, w[j] * c.hi), r.hi + dmax(w[j] * c.lo, w[j] * c.hi));
    mag = dmax(mag, iv_mag(c));
  }
  return iv_widen(r, RAMP_ULPS * wsum * mag);
}

/* ------------------------------------------------------------ texture types */

/* Bounds of one tex_eval. */
static float ease_f(float t) /* tex_blend's EASING on a clamped t */
{
  if (t <= 0.0f) return 0.0f;
  if (t >= 1.0f) return 1.0f;
  const float t2 = t * t;
  return 3.0f * t2 - 2.0f * t2 * t;
}
/* 3t^2 - 2t^3 rounds to a few ulps of its terms (<= 3). */
#define EASE_ULPS 0x1p-20

#define TWO_PI_F 6.28318530717958647692f
/* atan2f and the division by 2pi round to ~2 ulps of pi. */
#define RADIAL_MARGIN 1e-6

/* atan2(y, x) / 2pi + 0.5 over a box.  The angle of a box that neither
 * contains the origin nor meets the cut (x < 0, y = +-0) has its extremes at
 * corners; otherwise every value 0..1 may occur. */
static Ival radial(Ival x, Ival y)
{
  const Ival full = iv(-RADIAL_MARGIN, 1.0 + RADIAL_MARGIN);
  if (y.lo <= 0.0 && y.hi >= 0.0 && x.lo <= 0.0) return full;
  if (!(x.lo <= x.hi && y.lo <= y.hi)) return full;
  double lo = INFINITY, hi = -INFINITY;
  for (int i = 0; i < 4; i++) {
    const double a = atan2((i & 1) ? y.hi : y.lo, (i & 2) ? x.hi : x.lo);
    lo = dmin(lo, a), hi = dmax(hi, a);
  }
  if (isnan(lo) || isnan(hi)) return full;
  return iv_widen(iv(lo / (double)TWO_PI_F + 0.5, hi / (double)TWO_PI_F + 0.5), RADIAL_MARGIN);
}

static Ival blend_tex(const Tex *tex, const Ival v[3])
{
  const Ival x = tex->flip_axis ? v[1] : v[0], y = tex->flip_axis ? v[0] : v[1];
  const Ival one = ivf(1.0f), two = ivf(2.0f);
  Ival t;
  switch (tex->progression) {
    case TEX_BLEND_QUAD: /* t < 0 ? 0 : t^2, t = (1 + x) / 2 */
      t = iv_sqr(iv_max0(iv_div(iv_add(one, x), two)));
      break;
    case TEX_BLEND_EASE: { /* monotone: its values at the ends, to rounding */
      t = iv_div(iv_add(one, x), two);
      if (iv_fpt(t)) {
        t = iv_pt(ease_f((float)t.lo));
        break;
      }
      const float lo = float_down(t.lo), hi = float_up(t.hi);
      t = iv(dmax(0.0, ease_f(lo) - EASE_ULPS), ease_f(hi) + (hi > 0.0f ? EASE_ULPS : 0.0));
      break;
    }
    case TEX_BLEND_DIAG: t = iv_div(iv_add(iv_add(two, x), y), ivf(4.0f)); break;
    case TEX_BLEND_RAD:
      if (iv_fpt(x) && iv_fpt(y)) t = iv_pt(atan2f((float)y.lo, (float)x.lo) / TWO_PI_F + 0.5f);
      else t = radial(x, y);
      break;
    case TEX_BLEND_SPHERE:
    case TEX_BLEND_HALO: /* 1 - |v| clamped at 0 (squared for the halo) */
      t = iv_add(iv_add(iv_sqr(x), iv_sqr(y)), iv_sqr(v[2]));
      t = iv_max0(iv_sub(one, iv_sqrt(t)));
      if (tex->progression == TEX_BLEND_HALO) t = iv_sqr(t);
      break;
    case TEX_BLEND_LIN:
    default: t = iv_div(iv_add(one, x), two); break;
  }
  return bricont(tex, t);
}

/* Largest |component| of a box, for the waves' argument bounds. */
static double box_mag(const Ival v[3])
{
  return dmax(iv_mag(v[0]), dmax(iv_mag(v[1]), iv_mag(v[2])));
}

static Ival wood_tex(const Tex *tex, const Ival v[3])
{
  const double m = box_mag(v);
  double amax = 0.0;
  switch (tex->wood_type) {
    case TEX_WOOD_RINGS:
    case TEX_WOOD_RINGNOISE: amax = 20.0 * sqrt(3.0) * m; break;
    default: amax = 10.0 * 3.0 * m; break;
  }
  if (tex->wood_type == TEX_WOOD_BANDNOISE || tex->wood_type == TEX_WOOD_RINGNOISE)
    amax += fabs(tex->turbulence) *
            iv_mag(noise_generic(tex->noise_basis, tex->noise_hard, noise_reach(tex, m, 1.0)));
  return bricont(tex, wave_range(tex->wave, amax * (1.0 + NOISE_MARGIN)));
}

static Ival marble_tex(const Tex *tex, const Ival v[3])
{
  /* 5 (x + y + z) + turbulence * turb */
  const double turb = iv_mag(turbulence(tex->noise_basis, tex->noise_hard,
                                        noise_reach(tex, box_mag(v), ldexp(1.0, tex->noise_depth))));
  const double amax = (15.0 * box_mag(v) + fabs(tex->turbulence) * turb) * (1.0 + NOISE_MARGIN);
  Ival mi = wave_range(tex->wave, amax);
  if (tex->marble_type == TEX_MARBLE_SHARP) mi = iv_sqrt(mi);
  else if (tex->marble_type == TEX_MARBLE_SHARPER) mi = iv_sqrt(iv_sqrt(mi));
  return bricont(tex, mi);
}

/* Magic: with depth > 0 every component is (a sine or cosine) * turb and is
 * divided by 2 turb: within +-1/2 (|fl(s t)| <= |t| for |s| <= 1); depth 0:
 * the first sines / (2 turb); turb 0: not divided (depth > 0: all zero). */
#define MAGIC_MARGIN 1e-6

static void magic_tex(const Tex *tex, TexBound *r)
{
  const float turb = tex->turbulence / 5.0f;
  Ival x;
  if (turb == 0.0f) x = tex->noise_depth > 0 ? iv_pt(0.0) : iv(-1.0, 1.0);
  else if (tex->noise_depth > 0) x = iv(-0.5, 0.5);
  else {
    const double a = 1.0 / (2.0 * fabs((double)turb));
    x = iv(-a, a);
  }
  Ival c = iv(0.5 - x.hi, 0.5 - x.lo);
  if (!iv_fpt(c)) c = iv_widen(c, MAGIC_MARGIN * (1.0 + iv_mag(c)));
  r->tin = iv_mul(ivf(1.0f / 3.0f), iv_add(iv_add(c, c), c));
  r->col[0] = r->col[1] = r->col[2] = c;
  bricont_rgb(tex, r->col);
  r->rgb = 1;
}

/* Stucci's second sample is offset by turbulence / 200 along z */
#define STUCCI_OFS_BOUND (1.0 / 200.0)

static Ival stucci_tex(const Tex *tex, const Ival v[3])
{
  const double m = box_mag(v) + fabs(tex->turbulence) * STUCCI_OFS_BOUND;
  Ival tin = noise_generic(tex->noise_basis, tex->noise_hard, noise_reach(tex, m, 1.0));
  if (tex->stucci_type == TEX_STUCCI_WALLOUT) tin = iv_sub(ivf(1.0f), tin);
  return iv_max0(tin);
}

/* Noise coordinates of the direct divisions v / noise_size (Musgrave, Voronoi,
 * Distorted Noise) over texture coordinates up to m, after `scale`. */
static double divided_reach(const Tex *tex, double m, double scale)
{
  const double r = m / fabs((double)tex->noise_size) * scale;
  return isnan(r) ? INFINITY : r * (1.0 + IV_REL);
}

/* Hybrid multifractal's bound over the signed noise bound n: octaves of
 * (n + ofs) pwr weighted by the running weight (gain times the previous
 * signal, clamped to [MG_HYBRID_MIN_WEIGHT, 1]; texture_noise.c), pwr
 * falling by pwHL per octave, noct whole octaves and the remainder rmd of a
 * last one.  The loop
 * stops once the weight is <= MG_HYBRID_MIN_WEIGHT: the result is the hull
 * over every possible stopping octave. */
static Ival musgrave_hybrid(Ival n, float ofs, float gain, float pwHL, int noct, float rmd)
{
  const double min_weight = 0.001f;
  float pwr = pwHL;
  Ival result = iv_add(n, ivf(ofs));
  Ival weight = iv_mul(ivf(gain), result);
  Ival stop_r = iv(INFINITY, -INFINITY), stop_p = stop_r;
  int running = 1;
  for (int i = 1; i < noct; i++) {
    if (weight.lo <= min_weight) {
      stop_r = iv_hull(stop_r, result);
      stop_p = iv_hull(stop_p, iv_pt(pwr));
    }
    if (weight.hi <= min_weight) {
      running = 0;
      break;
    }
    weight = iv(dmin(dmax(weight.lo, min_weight), 1.0), dmin(weight.hi, 1.0));
    const Ival signal = iv_mul(iv_add(n, ivf(ofs)), ivf(pwr));
    pwr *= pwHL;
    result = iv_add(result, iv_mul(weight, signal));
    weight = iv_mul(weight, iv_mul(ivf(gain), signal));
  }
  if (running) {
    stop_r = iv_hull(stop_r, result);
    stop_p = iv_hull(stop_p, iv_pt(pwr));
  }
  Ival value = stop_r;
  if (rmd != 0.0f) value = iv_add(value, iv_mul(ivf(rmd), iv_mul(iv_add(n, ivf(ofs)), stop_p)));
  return value;
}

static Ival musgrave_tex(const Tex *tex, const Ival v[3])
{
  const float H = tex->mg_H, lac = tex->mg_lacunarity, oct = tex->mg_octaves;
  /* the coordinates are multiplied by lac after each of up to (int)oct + 1 samples */
  const double lac_max = fabs((double)lac) > 1.0 ? fabs((double)lac) : 1.0;
  const double octs = oct >= 0.0f ? floor((double)oct) + 1.0 : 1.0;
  const Ival n = basis_signed(tex->noise_basis, divided_reach(tex, box_mag(v), pow(lac_max, octs)));
  const float ofs = tex->mg_offset, gain = tex->mg_gain;
  const float pwHL = powf(lac, -H), rmd = oct - floorf(oct);
  const int noct = (int)oct;
  Ival value;
  float pwr;
  switch (tex->mg_type) {
    case TEX_MG_FBM:
      value = iv_pt(0.0), pwr = 1.0f;
      for (int i = 0; i < noct; i++, pwr *= pwHL) value = iv_add(value, iv_mul(n, ivf(pwr)));
      if (rmd != 0.0f) value = iv_add(value, iv_mul(iv_mul(ivf(rmd), n), ivf(pwr)));
      break;
    case TEX_MG_HETERO: {
      pwr = pwHL;
      value = iv_add(ivf(ofs), n);
      for (int i = 1; i < noct; i++, pwr *= pwHL)
        value = iv_add(value, iv_mul(iv_mul(iv_add(n, ivf(ofs)), ivf(pwr)), value));
      if (rmd != 0.0f) {
        const Ival inc = iv_mul(iv_mul(iv_add(n, ivf(ofs)), ivf(pwr)), value);
        value = iv_add(value, iv_mul(ivf(rmd), inc));
      }
      break;
    }
    case TEX_MG_HYBRID: value = musgrave_hybrid(n, ofs, gain, pwHL, noct, rmd); break;
    case TEX_MG_RIDGED: {
      pwr = pwHL;
      Ival signal = iv_sqr(iv_sub(ivf(ofs), iv_abs(n)));
      value = signal;
      for (int i = 1; i < noct; i++, pwr *= pwHL) {
        const Ival weight = iv_clamp01(iv_mul(signal, ivf(gain)));
        signal = iv_mul(iv_sqr(iv_sub(ivf(ofs), iv_abs(n))), weight);
        value = iv_add(value, iv_mul(signal, ivf(pwr)));
      }
      break;
    }
    case TEX_MG_MULTI:
    default:
      value = iv_pt(1.0), pwr = 1.0f;
      for (int i = 0; i < noct; i++, pwr *= pwHL)
        value = iv_mul(value, iv_add(iv_mul(ivf(pwr), n), ivf(1.0f)));
      if (rmd != 0.0f)
        value = iv_mul(value, iv_add(iv_mul(iv_mul(ivf(rmd), n), ivf(pwr)), ivf(1.0f)));
      break;
  }
  return bricont(tex, iv_mul(ivf(tex->ns_outscale), value));
}

/* Voronoi colour modes: outline factor min(1, 10 (F2 - F1)) */
#define VORONOI_OUTLINE_GAIN 10.0

static void voronoi_tex(const Tex *tex, const Ival v[3], TexBound *r)
{
  const float aw[4] = {fabsf(tex->vn_w[0]), fabsf(tex->vn_w[1]), fabsf(tex->vn_w[2]),
                       fabsf(tex->vn_w[3])};
  float sc = aw[0] + aw[1] + aw[2] + aw[3];
  const float awsum = sc;
  if (sc != 0.0f) sc = tex->ns_outscale / sc;
  const double dmax =
      voronoi_dist_max(tex->vn_metric, tex->vn_mexp, divided_reach(tex, box_mag(v), 1.0));
  /* |sum w_i F_i| <= sum |w_i| Fmax */
  const Ival wd = awsum == 0.0f ? iv_pt(0.0) : noise_margin(iv(0.0, (double)awsum * dmax));
  const Ival tin = iv_mul(ivf(sc), wd);
  if (tex->vn_coltype == VOR_COL_INTENSITY) {
    r->tin = bricont(tex, tin);
    return;
  }
  r->tin = tin;
  /* colour: sum_k |w_k| (cell colour in 0..1) times t1 */
  const Ival rgb = noise_margin(iv(0.0, awsum));
  Ival t1 = ivf(sc);
  if (tex->vn_coltype >= VOR_COL_OUTLINE) {
    const Ival o = iv(0.0, dmin(1.0, VORONOI_OUTLINE_GAIN * dmax) * (1.0 + NOISE_MARGIN));
    t1 = iv_mul(o, tex->vn_coltype == VOR_COL_OUTLINE_INTENSITY ? tin : ivf(sc));
  }
  for (int i = 0; i < 3; i++) r->col[i] = iv_mul(rgb, t1);
  bricont_rgb(tex, r->col);
  r->rgb = 1;
}

/* Distorted Noise: the basis at v / size displaced by distortion times the
 * signed distortion basis sampled at v / size and +-13.5 from it. */
#define DIST_NOISE_OFFSET_BOUND 13.5

static Ival distnoise_tex(const Tex *tex, const Ival v[3])
{
  const double r0 = divided_reach(tex, box_mag(v), 1.0);
  const Ival d = basis_signed(tex->dist_basis, (r0 + DIST_NOISE_OFFSET_BOUND) * (1.0 + IV_REL));
  const double r1 = (r0 + fabs((double)tex->dist_amount) * iv_mag(d)) * (1.0 + IV_REL);
  return bricont(tex, basis_signed(tex->noise_basis, isnan(r1) ? INFINITY : r1));
}

/* Any value in every channel. */
static void tex_bound_any(TexBound *r)
{
  r->tin = r->ta = iv_full();
  r->col[0] = r->col[1] = r->col[2] = iv_full();
  r->rgb = 1;
  r->ramp = 0;
}

/* ---- the table's bound functions (texture_table.h): r arrives as intensity 0,
 * alpha 1, no colour, no ramp */

void tex_bound_clouds(const Tex *tex, const Ival v[3], TexBound *r)
{
  const Ival n = turbulence(tex->noise_basis, tex->noise_hard,
                            noise_reach(tex, box_mag(v), ldexp(1.0, tex->noise_depth)));
  if (tex->cloud_type == TEX_CLOUD_COLOR) {
    r->tin = n; /* no BRICONT on the intensity of colour clouds */
    r->col[0] = r->col[1] = r->col[2] = n;
    bricont_rgb(tex, r->col);
    r->rgb = 1;
  }
  else r->tin = bricont(tex, n);
}

void tex_bound_blend(const Tex *tex, const Ival v[3], TexBound *r) { r->tin = blend_tex(tex, v); }
void tex_bound_wood(const Tex *tex, const Ival v[3], TexBound *r) { r->tin = wood_tex(tex, v); }
void tex_bound_marble(const Tex *tex, const Ival v[3], TexBound *r) { r->tin = marble_tex(tex, v); }
void tex_bound_magic(const Tex *tex, const Ival v[3], TexBound *r)
{
  (void)v; /* its sines are bounded everywhere */
  magic_tex(tex, r);
}
void tex_bound_stucci(const Tex *tex, const Ival v[3], TexBound *r) { r->tin = stucci_tex(tex, v); }
void tex_bound_noise(const Tex *tex, const Ival v[3], TexBound *r)
{
  (void)v;
  r->tin = bricont(tex, iv(0.0, 1.0)); /* prod(bits) / 3^k */
}
void tex_bound_musgrave(const Tex *tex, const Ival v[3], TexBound *r)
{
  r->tin = musgrave_tex(tex, v);
}
void tex_bound_voronoi(const Tex *tex, const Ival v[3], TexBound *r) { voronoi_tex(tex, v, r); }
void tex_bound_distnoise(const Tex *tex, const Ival v[3], TexBound *r)
{
  r->tin = distnoise_tex(tex, v);
}
void tex_bound_image(const Tex *tex, const Ival v[3], TexBound *r)
{
  (void)tex, (void)v; /* pixels de-premultiplied, BRICONT, colour space: any value */
  r->tin = r->ta = r->col[0] = r->col[1] = r->col[2] = iv_full();
  r->rgb = 1;
}

/* Voxel Data: the bricks' bound of the grid over the box (voxel_grid_bound),
 * times the intensity, then BRICONT as tex_eval_voxel; a colour's mean lies
 * within the bound of the channels. */
void tex_bound_voxel(const Tex *tex, const Ival v[3], TexBound *r)
{
  const VoxelGrid *g = tex->vox;
  if (!g) return; /* tex_eval_voxel: intensity 0 */
  const double lo[3] = {v[0].lo, v[1].lo, v[2].lo}, hi[3] = {v[0].hi, v[1].hi, v[2].hi};
  Ival a;
  voxel_grid_bound(g, lo, hi, tex->vox_interp, tex->vox_extension, &a.lo, &a.hi);
  a = iv_mul(ivf(tex->vox_intensity), a);
  r->tin = bricont(tex, a);
  if (g->channels == 1) return;
  r->rgb = 1;
  r->col[0] = r->col[1] = r->col[2] = a;
  bricont_rgb(tex, r->col);
  if (g->channels == 4) r->ta = iv(a.lo, a.hi);
}

/* Bounds of tex_eval over texture coordinates in the box v: the type's row of
 * the table, then the ramp as tex_eval applies it. */
static void tex_bound(const Tex *tex, const Ival v[3], TexBound *r)
{
  r->rgb = 0;
  r->ramp = 0;
  r->tin = iv_pt(0.0);
  r->ta = iv_pt(1.0);
  r->col[0] = r->col[1] = r->col[2] = iv_pt(0.0);
  const TexTypeDef *def = tex_type_def(tex->type);
  if (def && !def->eval) return; /* tex_eval: intensity 0 everywhere, before the ramp */
  if (!def || !def->bound) { /* a type without a bound: any value, never "empty" */
    tex_bound_any(r);
    return;
  }
  def->bound(tex, v, r);
  if (tex->use_ramp) {
    r->ta = ramp_functional(tex, r->tin, RAMP_ALPHA, 0);
    /* an image's ramp colour changes colour space after (tex_eval) */
    r->ramp = !(def->flags & TEX_TYPE_IMAGE_COLOR);
    r->rgb = 1;
  }
}

/* Luminance 0.35 R + 0.45 G + 0.2 B of the texture colour (Neg: of 1 - colour). */
static Ival luminance(const Tex *tex, const TexBound *b, int neg)
{
  if (b->ramp) return ramp_functional(tex, b->tin, RAMP_LUM, neg);
  Ival c[3];
  for (int i = 0; i < 3; i++) c[i] = neg ? iv_sub(ivf(1.0f), b->col[i]) : b->col[i];
  return iv_add(iv_add(iv_mul(ivf(lum_w[0]), c[0]), iv_mul(ivf(lum_w[1]), c[1])),
                iv_mul(ivf(lum_w[2]), c[2]));
}

void tex_intensity_bounds(const Tex *tex, const float co_min[3], const float co_max[3],
                          float *r_lo, float *r_hi)
{
  Ival v[3];
  for (int k = 0; k < 3; k++) v[k] = iv(co_min[k], co_max[k]);
  TexBound b;
  tex_bound(tex, v, &b);
  *r_lo = float_down(b.tin.lo);
  *r_hi = float_up(b.tin.hi);
}

/* ----------------------------------------------------------- scalar blend */

/* blend_value of texture_stack.c on real numbers, t the texture value, g =
 * |factor * stencil|, o the old value, d DVar; `br` picks the branch of
 * Overlay (0: o < 0.5) and Difference (0: o <= d). */
static double blend_real(int mode, double d, double o, double t, double g, int flip, int br)
{
  double f = t * g, fm = 1.0 - f;
  if (flip) {
    const double c = f;
    f = fm, fm = c;
  }
  const double gm = 1.0 - g;
  switch (mode) {
    case MTEX_BLEND_MUL: return (gm + f * d) * o;
    case MTEX_BLEND_SCREEN: return 1.0 - (gm + f * (1.0 - d)) * (1.0 - o);
    case MTEX_BLEND_OVERLAY:
      return br == 0 ? o * (gm + 2.0 * f * d) : 1.0 - (gm + 2.0 * f * (1.0 - d)) * (1.0 - o);
    case MTEX_BLEND_SUB: return o - f * d;
    case MTEX_BLEND_ADD: return o + f * d;
    case MTEX_BLEND_DIV: return d != 0.0 ? fm * o + f * o / d : o;
    case MTEX_BLEND_DIFF: return fm * o + f * (br == 0 ? d - o : o - d);
    default: return f * d + fm * o; /* Mix, Value */
  }
}

/* blend_value mirrored on intervals (o within the branch `br` as above). */
static Ival blend_mirror(int mode, float d, Ival o, Ival t, Ival g, int flip, int br)
{
  const Ival one = ivf(1.0f), D = ivf(d);
  Ival f = iv_mul(t, g), fm = iv_sub(one, f);
  if (flip) {
    const Ival c = f;
    f = fm, fm = c;
  }
  const Ival gm = iv_sub(one, g);
  switch (mode) {
    case MTEX_BLEND_MUL: return iv_mul(iv_add(gm, iv_mul(f, D)), o);
    case MTEX_BLEND_SCREEN:
      return iv_sub(one, iv_mul(iv_add(gm, iv_mul(f, iv_sub(one, D))), iv_sub(one, o)));
    case MTEX_BLEND_OVERLAY: {
      const Ival f2 = iv_mul(ivf(2.0f), f);
      if (br == 0) return iv_mul(o, iv_add(gm, iv_mul(f2, D)));
      return iv_sub(one, iv_mul(iv_add(gm, iv_mul(f2, iv_sub(one, D))), iv_sub(one, o)));
    }
    case MTEX_BLEND_SUB: return iv_sub(o, iv_mul(f, D));
    case MTEX_BLEND_ADD: return iv_add(o, iv_mul(f, D));
    case MTEX_BLEND_DIV:
      return d != 0.0f ? iv_add(iv_mul(fm, o), iv_div(iv_mul(f, o), D)) : o;
    case MTEX_BLEND_DIFF: return iv_add(iv_mul(fm, o), iv_mul(f, iv_abs(iv_sub(D, o))));
    case MTEX_BLEND_DARK: return iv_min(iv_mul(f, D), o);
    case MTEX_BLEND_LIGHT: return iv_max(iv_mul(f, D), o);
    case MTEX_BLEND_HUE:
    case MTEX_BLEND_SAT:
    case MTEX_BLEND_COLOR: return o;
    default: return iv_add(iv_mul(f, D), iv_mul(fm, o)); /* Mix, Value */
  }
}

/* Rounding allowance of the corner hull: each of the <= 10 float operations
 * rounds by 2^-24 of an intermediate no larger than the product of (1 + each
 * operand's magnitude), errors carried through factors of the same bound. */
#define BLEND_CORNER_ULPS 0x1p-19

/* One branch: the mirrored enclosure met with the widened corner hull. */
static Ival blend_branch(int mode, float d, Ival o, Ival t, Ival g, int flip, int br)
{
  Ival r = blend_mirror(mode, d, o, t, g, flip, br);
  if (mode == MTEX_BLEND_DARK || mode == MTEX_BLEND_LIGHT || mode == MTEX_BLEND_HUE ||
      mode == MTEX_BLEND_SAT || mode == MTEX_BLEND_COLOR)
    return r;
  if (!iv_finite(t) || !iv_finite(g) || !iv_finite(o) || (mode == MTEX_BLEND_DIV && d == 0.0f))
    return r;
  double lo = INFINITY, hi = -INFINITY;
  for (int i = 0; i < 8; i++) {
    const double v = blend_real(mode, d, (i & 1) ? o.hi : o.lo, (i & 2) ? t.hi : t.lo,
                                (i & 4) ? g.hi : g.lo, flip, br);
    lo = dmin(lo, v), hi = dmax(hi, v);
  }
  double mag = 2.0 * (1.0 + iv_mag(g)) * (1.0 + iv_mag(t)) * (1.0 + fabs(d)) * (1.0 + iv_mag(o));
  if (mode == MTEX_BLEND_DIV) mag *= 1.0 + 1.0 / fabs(d);
  const Ival c = iv_widen(iv(lo, hi), BLEND_CORNER_ULPS * mag);
  const Ival m = iv(dmax(r.lo, c.lo), dmin(r.hi, c.hi));
  return m.lo <= m.hi ? m : r;
}

/* Range of blend_value(mode, d, o, t, facg) over o in O, t in T, facg in FG
 * (its sign picks Map To -1). */
static Ival blend_bounds(int mode, float d, Ival O, Ival T, Ival FG)
{
  Ival r = iv(INFINITY, -INFINITY);
  for (int flip = 0; flip < 2; flip++) {
    Ival g; /* fabsf(facg) of the facg with this sign (-0 is not negative) */
    if (!flip) {
      if (!(FG.hi >= 0.0)) continue;
      g = iv(dmax(FG.lo, 0.0), FG.hi);
    }
    else {
      if (!(FG.lo < 0.0)) continue;
      g = iv(dmax(-FG.hi, (double)FLT_TRUE_MIN), -FG.lo);
    }
    if (mode == MTEX_BLEND_OVERLAY) { /* branch 0: o < 0.5, branch 1: o >= 0.5 */
      const double below = nextafterf(0.5f, 0.0f);
      if (O.lo < 0.5)
        r = iv_hull(r, blend_branch(mode, d, iv(O.lo, dmin(O.hi, below)), T, g, flip, 0));
      if (O.hi >= 0.5)
        r = iv_hull(r, blend_branch(mode, d, iv(dmax(O.lo, 0.5), O.hi), T, g, flip, 1));
    }
    else if (mode == MTEX_BLEND_DIFF) { /* |d - o|: branch 0: o <= d, branch 1: o >= d */
      if (O.lo <= d) r = iv_hull(r, blend_branch(mode, d, iv(O.lo, dmin(O.hi, d)), T, g, flip, 0));
      if (O.hi >= d) r = iv_hull(r, blend_branch(mode, d, iv(dmax(O.lo, d), O.hi), T, g, flip, 1));
    }
    else r = iv_hull(r, blend_branch(mode, d, O, T, g, flip, 0));
  }
  if (r.lo > r.hi) return iv_full();
  return r;
}

/* ------------------------------------------------------------------ stack */

/* The slot's coordinates over the boxes (UV, Normal, Window: any value). */
static void slot_coords(const TexSlot *s, const Ival orco[3], const Ival glob[3], Ival co[3])
{
  switch (s->texco) {
    case TEXCO_GLOBAL:
      for (int k = 0; k < 3; k++) co[k] = glob[k];
      break;
    case TEXCO_OBJECT: /* mat4_mul_point: m[i][0] x + m[i][1] y + m[i][2] z + m[i][3] */
      for (int i = 0; i < 3; i++) {
        Ival t = iv_mul(ivf(s->imat[i][0]), glob[0]);
        t = iv_add(t, iv_mul(ivf(s->imat[i][1]), glob[1]));
        t = iv_add(t, iv_mul(ivf(s->imat[i][2]), glob[2]));
        co[i] = iv_add(t, ivf(s->imat[i][3]));
      }
      break;
    case TEXCO_UV:
    case TEXCO_WINDOW:
      co[0] = co[1] = iv_full();
      co[2] = iv_pt(0.0);
      break;
    case TEXCO_NORMAL: co[0] = co[1] = co[2] = iv_full(); break;
    case TEXCO_ORCO:
    default:
      for (int k = 0; k < 3; k++) co[k] = orco[k];
      break;
  }
}

void tex_stack_alpha_bounds(const TexStack *st, const float orco_min[3], const float orco_max[3],
                            const float glob_min[3], const float glob_max[3], float base_alpha,
                            float *r_lo, float *r_hi)
{
  Ival orco[3], glob[3];
  for (int k = 0; k < 3; k++) {
    orco[k] = iv(orco_min[k], orco_max[k]);
    glob[k] = iv(glob_min[k], glob_max[k]);
  }
  Ival A = ivf(base_alpha), S = ivf(1.0f);
  const int n = tex_stack_len(st);
  for (int si = 0; si < n; si++) {
    const TexSlot *s = tex_stack_slot(st, si);
    if (s->alphafac == 0.0f && !s->stencil) continue;
    Ival co[3], tv[3];
    slot_coords(s, orco, glob, co);
    for (int k = 0; k < 3; k++) /* size * (co[proj] + ofs) */
      tv[k] = iv_mul(ivf(s->size[k]), iv_add(s->proj[k] ? co[s->proj[k] - 1] : ivf(0.0f),
                                             ivf(s->ofs[k])));
    TexBound b;
    tex_bound(&s->tex, tv, &b);
    int rgb = b.rgb;
    Ival tin = b.tin;
    if (rgb && s->no_rgb) {
      tin = luminance(&s->tex, &b, 0);
      rgb = 0;
    }
    if (s->neg) tin = iv_sub(ivf(1.0f), tin);
    const Ival S_slot = S;
    if (s->stencil) S = iv_mul(S, rgb ? b.ta : tin);
    if (s->alphafac == 0.0f) continue;
    Ival t = tin;
    if (rgb) t = s->talpha ? b.ta : luminance(&s->tex, &b, s->neg);
    const Ival facg = iv_mul(ivf(s->alphafac), S_slot);
    A = iv_clamp01(blend_bounds(s->blend, s->def_var, A, t, facg));
  }
  A = iv_clamp01(A);
  *r_lo = fmaxf(float_down(A.lo), 0.0f);
  *r_hi = fminf(float_up(A.hi), 1.0f);
}
