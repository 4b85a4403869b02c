/* SPDX-License-Identifier: GPL-2.0-or-later
 * tex_stack_alpha_bounds against tex_stack_eval (issue 8).
 *
 * Soundness: random stacks (1-5 slots of every type, blend mode, factor sign,
 * Neg, No RGB, stencil, ramp, BRICONT, coordinates Orco / Global / Object with
 * random invertible matrices, projections, offsets and scales) x random boxes
 * x points in each box (corners, faces, interior): the evaluated alpha,
 * clamped to 0..1, lies within [lo - 1e-6, hi + 1e-6], and is exactly 0
 * wherever hi == 0 (what lets the march skip).  The same for the intensity
 * bounds of each texture type, noise basis and Voronoi metric, sampled
 * densely, for colour textures' luminance seen unclamped through a Subtract
 * window, and for boxes whose corners lie at the Sphere's radius where float
 * rounding (not exact arithmetic) decides whether the value is 0.
 * Tightness: a degenerate box of a Blend stack gives lo == hi == the value;
 * Blend boxes are bounded to their sampled extremes; a Blend Sphere's (and a
 * Sphere times Clouds noise's) upper bound is 0 outside its radius; a stack
 * without slots gives lo == hi == base alpha; the smoke-control demo's
 * stack, compiled from a scene, is provably empty over most of its domain.
 * Prints the mean width hi - lo next to the sampled range, and the cost of
 * one bound in stack evaluations (no timing is asserted).
 * Usage: test_texture_bounds [random stacks, default 3000] */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "RE_scene.h"
#include "ctest.h"
#include "texture.h"
#include "texture_stack.h"

/* Allowance of the comparisons with evaluated values (the contract's). */
#define TOL 1e-6

/* ---------------------------------------------------------------- random */

static uint64_t rng_state = 0x9E3779B97F4A7C15ull;
static uint64_t rng_u64(void) /* splitmix64 */
{
  uint64_t z = (rng_state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
static double urand(void) { return (double)(rng_u64() >> 11) * 0x1p-53; }
static float frand(float a, float b) { return (float)(a + (b - a) * urand()); }
static int irand(int n) { return (int)(rng_u64() % (uint64_t)n); }
static int chance(double p) { return urand() < p; }

static float clamp01f(float v) { return v < 0.0f ? 0.0f : (v > 1.0f ? 1.0f : v); }

/* ------------------------------------------------------------- textures */

static RE_Scene *sc;
static Tex tex_default; /* the props defaults (Blender's) */

static void ok(RE_StatusCode st) { CHECK(st == RE_OK, "scene call: %s", RE_scene_error(sc)); }

static void random_ramp(Tex *t)
{
  t->use_ramp = 1;
  t->ramp_interp = irand(5);
  t->ramp_color_mode = chance(0.5) ? RAMP_RGB : 1 + irand(2); /* HSV, HSL */
  t->ramp_hue_interp = irand(4);
  const int n = chance(0.1) ? 0 : 1 + irand(5); /* 0: Blender's default ramp */
  t->ramp_count = n;
  t->ramp_color_count = 4 * n;
  for (int i = 0; i < n; i++) {
    t->ramp_pos[i] = chance(0.15) ? (i > 0 ? t->ramp_pos[i - 1] : 0.0f) : frand(0, 1);
    for (int c = 0; c < 3; c++) t->ramp_col[4 * i + c] = chance(0.2) ? 0.0f : frand(0, 1.3f);
    t->ramp_col[4 * i + 3] = chance(0.3) ? 0.0f : frand(0, 1);
  }
}

static void random_tex(Tex *t, int type)
{
  *t = tex_default;
  t->type = type;
  if (chance(0.6)) {
    t->bright = frand(0, 2);
    t->contrast = chance(0.05) ? frand(-1, 0) : frand(0, 5);
  }
  if (chance(0.3)) t->saturation = frand(0, 2);
  if (chance(0.3)) t->rfac = frand(0, 2), t->gfac = frand(0, 2), t->bfac = frand(0, 2);
  t->use_clamp = chance(0.7);
  if (chance(0.3)) random_ramp(t);
  t->noise_size = frand(0.05f, 2.0f);
  t->noise_depth = irand(5);
  t->noise_basis = irand(NOISE_BASES);
  t->noise_hard = irand(2);
  t->cloud_type = irand(2);
  t->progression = irand(7);
  t->flip_axis = irand(2);
  t->turbulence = chance(0.1) ? 0.0f : frand(0, 10);
  t->wood_type = irand(4);
  t->wave = irand(3);
  t->marble_type = irand(3);
  t->stucci_type = irand(3);
  for (int i = 0; i < 4; i++) t->vn_w[i] = chance(0.3) ? 0.0f : frand(-2, 2);
  t->vn_mexp = frand(0.3f, 5);
  t->vn_metric = irand(7);
  t->vn_coltype = irand(4);
  t->ns_outscale = frand(0, 3);
  t->mg_type = irand(5);
  t->mg_H = frand(0.1f, 2);
  t->mg_lacunarity = frand(1, 4);
  t->mg_octaves = chance(0.3) ? (float)irand(7) : frand(0, 6);
  t->mg_offset = frand(0, 2);
  t->mg_gain = frand(0, 3);
  t->dist_amount = frand(0, 5);
  t->dist_basis = irand(NOISE_BASES);
}

/* ----------------------------------------------------------------- stacks */

static TexStack *stack_new(int n)
{
  TexStack *st = calloc(1, sizeof(TexStack) + sizeof(TexSlot) * (size_t)n);
  st->len = n;
  return st;
}

static void random_matrix(float m[4][4])
{
  for (;;) {
    for (int i = 0; i < 3; i++) {
      for (int j = 0; j < 3; j++) m[i][j] = frand(-1.5f, 1.5f);
      m[i][3] = frand(-2, 2);
    }
    m[3][0] = m[3][1] = m[3][2] = 0.0f, m[3][3] = 1.0f;
    const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                       m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                       m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    if (fabs(det) > 0.05) return; /* comfortably invertible */
  }
}

/* A slot of texture type `type` mapping Alpha (or only stencilling). */
static void random_slot(TexSlot *s, int type, int i)
{
  memset(s, 0, sizeof(*s));
  random_tex(&s->tex, type);
  s->talpha = s->tex.use_ramp;
  const double c = urand();
  s->texco = c < 0.4 ? TEXCO_ORCO : c < 0.7 ? TEXCO_GLOBAL : c < 0.95 ? TEXCO_OBJECT
           : TEXCO_UV + irand(3);
  if (s->texco == TEXCO_OBJECT) random_matrix(s->imat);
  for (int k = 0; k < 3; k++) {
    s->ofs[k] = chance(0.5) ? 0.0f : frand(-1, 1);
    s->size[k] = chance(0.5) ? 1.0f : frand(-3, 3);
    s->proj[k] = chance(0.7) ? k + 1 : irand(4);
  }
  s->blend = irand(MTEX_BLEND_COLOR + 1);
  s->neg = chance(0.25);
  s->no_rgb = chance(0.25);
  s->stencil = chance(0.2);
  s->def_var = chance(0.5) ? 1.0f : frand(0, 1);
  const double f = urand();
  s->alphafac = f < 0.45 ? 1.0f : f < 0.6 ? -1.0f : f < 0.9 ? frand(-2, 2) : 0.0f;
  if (s->alphafac == 0.0f) s->stencil = 1;
  s->seed = (unsigned)i;
}

static const int noise_types[] = {TEX_CLOUDS, TEX_WOOD, TEX_MARBLE, TEX_MAGIC, TEX_STUCCI,
                                  TEX_NOISE, TEX_MUSGRAVE, TEX_VORONOI, TEX_DISTNOISE};

static int random_type(void)
{
  return chance(0.4) ? TEX_BLEND : noise_types[irand((int)(sizeof(noise_types) / sizeof(int)))];
}

/* A smoke-control-like stack: spheres Added (or Mixed) from alpha 0, then
 * noise Multiplied; or noise first and a sphere Multiplied. */
static TexStack *smoke_stack(float *r_base)
{
  const int nsph = 1 + irand(3), noise_first = chance(0.3);
  TexStack *st = stack_new(nsph + 1);
  for (int i = 0; i <= nsph; i++) {
    const int is_noise = noise_first ? i == 0 : i == nsph;
    TexSlot *s = &st->slots[i];
    random_slot(s, is_noise ? noise_types[irand(9)] : TEX_BLEND, i);
    s->stencil = 0;
    s->neg = 0;
    if (!is_noise) {
      s->tex.progression = chance(0.7) ? TEX_BLEND_SPHERE : TEX_BLEND_HALO;
      s->tex.use_ramp = s->talpha = 0;
      s->tex.bright = 1.0f, s->tex.contrast = 1.0f;
      if (s->texco > TEXCO_OBJECT) s->texco = TEXCO_ORCO;
      s->alphafac = chance(0.8) ? 1.0f : frand(0.2f, 1.5f);
      s->blend = noise_first ? MTEX_BLEND_MUL : (chance(0.7) ? MTEX_BLEND_ADD : MTEX_BLEND_MIX);
      if (noise_first) s->alphafac = 1.0f;
    }
    else {
      s->blend = noise_first ? MTEX_BLEND_MIX : MTEX_BLEND_MUL;
      s->alphafac = 1.0f;
      s->def_var = 1.0f;
    }
  }
  *r_base = 0.0f;
  return st;
}

static TexStack *random_stack(float *r_base)
{
  if (chance(0.25)) return smoke_stack(r_base);
  const int n = 1 + irand(5);
  TexStack *st = stack_new(n);
  for (int i = 0; i < n; i++) random_slot(&st->slots[i], random_type(), i);
  *r_base = chance(0.3) ? 0.0f : chance(0.3) ? 1.0f : frand(-0.2f, 1.2f);
  return st;
}

/* ------------------------------------------------------------------ boxes */

typedef struct Box {
  float mn[3], mx[3];
} Box;

static void random_box(Box *b, float centre_range)
{
  for (int k = 0; k < 3; k++) {
    const float c = frand(-centre_range, centre_range);
    const float h = chance(0.1) ? 0.0f : (float)exp(log(1e-3) + (log(2.0) - log(1e-3)) * urand());
    b->mn[k] = c - h;
    b->mx[k] = c + h;
  }
}

/* Point j of a box: 0..7 corners, 8..13 on faces (one axis at a bound), then interior. */
static void box_point(const Box *b, int j, float p[3])
{
  for (int k = 0; k < 3; k++) {
    float v;
    if (j < 8) v = (j >> k) & 1 ? b->mx[k] : b->mn[k];
    else if (j < 14 && k == (j - 8) / 2) v = (j & 1) ? b->mx[k] : b->mn[k];
    else v = frand(b->mn[k], b->mx[k]);
    p[k] = v < b->mn[k] ? b->mn[k] : (v > b->mx[k] ? b->mx[k] : v);
  }
}

static float eval_alpha(const TexStack *st, const float orco[3], const float glob[3], float base)
{
  TexInput in;
  memset(&in, 0, sizeof(in));
  memcpy(in.orco, orco, sizeof(in.orco));
  memcpy(in.glob, glob, sizeof(in.glob));
  TexChannels ch = {{0.8f, 0.8f, 0.8f}, base, 0.0f, 0.8f, 0.5f, 50.0f, 0.5f};
  tex_stack_eval(st, &in, &ch);
  return isnan(ch.alpha) ? ch.alpha : clamp01f(ch.alpha);
}

/* ---------------------------------------------------------- random tests */

#define POINTS_PER_BOX 30
#define BOXES_PER_STACK 3

/* Category of a stack for the tightness summary: only Blend slots or not. */
static int blend_only(const TexStack *st)
{
  for (int i = 0; i < st->len; i++)
    if (st->slots[i].tex.type != TEX_BLEND) return 0;
  return 1;
}

static void test_random_stacks(int nstacks)
{
  long points = 0, violations = 0, zero_violations = 0, nans = 0, zero_boxes = 0;
  long boxes[2] = {0, 0};
  double width[2] = {0, 0}, seen[2] = {0, 0};
  for (int s = 0; s < nstacks; s++) {
    float base;
    TexStack *st = random_stack(&base);
    const int cat = blend_only(st);
    for (int bi = 0; bi < BOXES_PER_STACK; bi++) {
      Box ob, gb;
      const int far = chance(0.1); /* noise far from the origin too */
      random_box(&ob, far ? 60.0f : 1.5f);
      random_box(&gb, far ? 60.0f : 3.0f);
      float lo, hi;
      tex_stack_alpha_bounds(st, ob.mn, ob.mx, gb.mn, gb.mx, base, &lo, &hi);
      CHECK(lo >= 0.0f && hi <= 1.0f && lo <= hi, "stack %d box %d: [%g, %g]", s, bi, lo, hi);
      boxes[cat]++;
      zero_boxes += hi == 0.0f;
      float amin = INFINITY, amax = -INFINITY;
      for (int j = 0; j < POINTS_PER_BOX; j++) {
        float po[3], pg[3];
        box_point(&ob, j, po);
        box_point(&gb, j < 14 ? j : 14 + irand(1000), pg);
        const float a = eval_alpha(st, po, pg, base);
        points++;
        if (isnan(a)) {
          nans++;
          continue;
        }
        amin = fminf(amin, a), amax = fmaxf(amax, a);
        if (!(a >= lo - TOL && a <= hi + TOL)) {
          if (violations++ < 10)
            fprintf(stderr, "stack %d box %d point %d: alpha %.9g outside [%.9g, %.9g]\n", s,
                    bi, j, a, lo, hi);
        }
        if (hi == 0.0f && a != 0.0f) zero_violations++;
      }
      width[cat] += hi - lo;
      if (amax >= amin) seen[cat] += amax - amin;
    }
    free(st);
  }
  const long nbox = boxes[0] + boxes[1];
  CHECK(violations == 0, "%ld of %ld points outside their bounds", violations, points);
  CHECK(zero_violations == 0, "%ld points nonzero where hi == 0", zero_violations);
  CHECK(zero_boxes > nbox / 50, "only %ld of %ld boxes provably empty", zero_boxes, nbox);
  printf("random stacks: %d stacks, %ld boxes, %ld points (%ld NaN skipped): %ld outside, "
         "%ld nonzero under hi == 0; hi == 0 in %.1f%% of boxes\n",
         nstacks, nbox, points, nans, violations, zero_violations,
         100.0 * (double)zero_boxes / (double)nbox);
  static const char *const cat_name[2] = {"with noise slots", "Blend slots only"};
  for (int c = 1; c >= 0; c--)
    printf("random stacks, %-16s: %5ld boxes, mean hi - lo %.4f, mean sampled range %.4f\n",
           cat_name[c], boxes[c], width[c] / (double)boxes[c], seen[c] / (double)boxes[c]);
  printf("random stacks, %-16s: %5ld boxes, mean hi - lo %.4f, mean sampled range %.4f\n", "all",
         nbox, (width[0] + width[1]) / (double)nbox, (seen[0] + seen[1]) / (double)nbox);
}

/* Degenerate boxes of Blend-only stacks: every operation is the evaluated one. */
static void test_point_boxes(int nstacks)
{
  long mismatches = 0, n = 0;
  for (int s = 0; s < nstacks; s++) {
    const int len = 1 + irand(5);
    TexStack *st = stack_new(len);
    for (int i = 0; i < len; i++) {
      random_slot(&st->slots[i], TEX_BLEND, i);
      if (st->slots[i].texco > TEXCO_OBJECT) st->slots[i].texco = TEXCO_GLOBAL;
    }
    const float base = frand(-0.2f, 1.2f);
    for (int j = 0; j < 4; j++) {
      float po[3], pg[3], lo, hi;
      for (int k = 0; k < 3; k++) po[k] = frand(-2, 2), pg[k] = frand(-3, 3);
      tex_stack_alpha_bounds(st, po, po, pg, pg, base, &lo, &hi);
      const float a = eval_alpha(st, po, pg, base);
      n++;
      if (!isnan(a) && !(lo == a && hi == a)) {
        if (mismatches++ < 5)
          fprintf(stderr, "point box stack %d: alpha %.9g, bounds [%.9g, %.9g]\n", s, a, lo, hi);
      }
    }
    free(st);
  }
  CHECK(mismatches == 0, "%ld of %ld point boxes not exact", mismatches, n);
  printf("point boxes (Blend stacks): %ld of %ld give lo == hi == alpha\n", n - mismatches, n);
}

/* One Blend slot, Orco, identity projection, Mix with factor 1 from alpha 0:
 * A = clamp01(bricont(t)).  Its extremes over a box are at corners (monotone
 * progressions, Radial away from the origin and the cut) or at the point
 * nearest the texture origin (Sphere, Halo): the bounds must match them. */
static void test_blend_tightness(int nboxes)
{
  double excess_max = 0.0, excess_sum = 0.0;
  long n = 0;
  for (int i = 0; i < nboxes; i++) {
    TexStack *st = stack_new(1);
    TexSlot *s = &st->slots[0];
    random_slot(s, TEX_BLEND, 0);
    s->texco = TEXCO_ORCO;
    for (int k = 0; k < 3; k++) s->proj[k] = k + 1;
    s->blend = MTEX_BLEND_MIX, s->alphafac = 1.0f, s->def_var = 1.0f;
    s->neg = s->stencil = s->no_rgb = 0;
    s->tex.use_ramp = s->talpha = 0;
    Box b, g = {{0, 0, 0}, {0, 0, 0}};
    random_box(&b, 1.5f);
    float lo, hi;
    tex_stack_alpha_bounds(st, b.mn, b.mx, g.mn, g.mx, 0.0f, &lo, &hi);
    /* critical points: corners and the point nearest the texture origin */
    float amin = INFINITY, amax = -INFINITY;
    for (int j = 0; j < 9; j++) {
      float p[3];
      for (int k = 0; k < 3; k++) {
        if (j < 8) p[k] = (j >> k) & 1 ? b.mx[k] : b.mn[k];
        else p[k] = fminf(fmaxf(-s->ofs[k], b.mn[k]), b.mx[k]);
      }
      const float a = eval_alpha(st, p, g.mn, 0.0f);
      amin = fminf(amin, a), amax = fmaxf(amax, a);
    }
    int cut = 0; /* Radial boxes meeting the cut take every value: not compared */
    if (s->tex.progression == TEX_BLEND_RAD) {
      const int xa = s->tex.flip_axis ? 1 : 0, ya = 1 - xa;
      const float x0 = s->size[xa] * (b.mn[xa] + s->ofs[xa]);
      const float x1 = s->size[xa] * (b.mx[xa] + s->ofs[xa]);
      const float y0 = s->size[ya] * (b.mn[ya] + s->ofs[ya]);
      const float y1 = s->size[ya] * (b.mx[ya] + s->ofs[ya]);
      cut = fminf(y0, y1) <= 0.0f && fmaxf(y0, y1) >= 0.0f && fminf(x0, x1) <= 0.0f;
    }
    CHECK(lo <= amin + TOL && hi >= amax - TOL, "blend box %d: [%g, %g] vs [%g, %g]", i, lo, hi,
          amin, amax);
    if (!cut) {
      const double excess = (hi - lo) - (amax - amin);
      excess_max = fmax(excess_max, excess);
      excess_sum += excess;
      n++;
    }
    free(st);
  }
  /* Rounding allowances only: a few 1e-6. */
  CHECK(excess_max < 1e-4, "blend bounds wider than their extremes by %g", excess_max);
  printf("blend tightness: %ld boxes, bounds wider than the extremes by mean %.2e, max %.2e\n", n,
         excess_sum / (double)n, excess_max);
}

/* The intensity bounds of every type against dense sampling. */
static void test_intensity_ranges(int ntex)
{
  long outside = 0, n = 0;
  for (int i = 0; i < ntex; i++) {
    Tex t;
    random_tex(&t, TEX_CLOUDS + i % (TEX_DISTNOISE - TEX_CLOUDS + 1));
    if (i % 2) { /* raw values: neutral BRICONT, no clamp */
      t.bright = 1.0f, t.contrast = 1.0f, t.use_clamp = 0;
      t.ns_outscale = 1.0f;
    }
    Box b;
    random_box(&b, chance(0.5) ? 3.0f : 100.0f);
    float lo, hi;
    tex_intensity_bounds(&t, b.mn, b.mx, &lo, &hi);
    for (int j = 0; j < 200; j++) {
      float p[3];
      box_point(&b, j, p);
      TexResult r;
      tex_eval(&t, p, (unsigned)j, &r);
      n++;
      if (isnan(r.tin)) continue;
      if (!(r.tin >= lo - TOL && r.tin <= hi + TOL) && outside++ < 5)
        fprintf(stderr, "type %d: tin %.9g outside [%.9g, %.9g]\n", t.type, r.tin, lo, hi);
    }
  }
  CHECK(outside == 0, "%ld of %ld texture values outside their intensity bounds", outside, n);
  printf("intensity bounds: %d textures, %ld samples, %ld outside\n", ntex, n, outside);
}

/* Issue 16: the intensity bounds where the noise coordinates grow large (up
 * to and beyond int's range: float-rounded Voronoi feature points, lattice
 * indices INT_MIN) with ordinary settings: noise size 1e-4 at up to 4e5 BU,
 * Clouds / Marble depth 20..30, Musgrave lacunarity up to 6 with 8 octaves at
 * up to 6000 BU; every type with noise and every basis. */
static void test_far_intensity_ranges(int ntex)
{
  static const int types[] = {TEX_CLOUDS, TEX_WOOD, TEX_MARBLE, TEX_STUCCI, TEX_MUSGRAVE,
                              TEX_VORONOI, TEX_DISTNOISE};
  long outside = 0, n = 0, above_int = 0;
  for (int i = 0; i < ntex; i++) {
    Tex t;
    random_tex(&t, types[i % 7]);
    t.noise_basis = (i / 7) % NOISE_BASES;
    if (i % 2) t.bright = 1.0f, t.contrast = 1.0f, t.use_clamp = 0, t.ns_outscale = 1.0f;
    float range;
    switch (irand(3)) {
      case 0: t.noise_size = 1e-4f, range = frand(1e3f, 4e5f); break;
      case 1: t.noise_depth = 20 + irand(11), range = frand(1.0f, 300.0f); break;
      default:
        t.mg_lacunarity = frand(3.0f, 6.0f), t.mg_octaves = 8.0f, range = frand(100.0f, 6000.0f);
        break;
    }
    Box b;
    random_box(&b, range);
    float lo, hi;
    tex_intensity_bounds(&t, b.mn, b.mx, &lo, &hi);
    if (hi > 1e9f) above_int++;
    for (int j = 0; j < 100; j++) {
      float p[3];
      box_point(&b, j, p);
      TexResult r;
      tex_eval(&t, p, (unsigned)j, &r);
      n++;
      if (isnan(r.tin)) continue;
      const double tol = TOL * (1.0 + fabs((double)r.tin));
      if (!(r.tin >= lo - tol && r.tin <= hi + tol) && outside++ < 5)
        fprintf(stderr, "far: type %d basis %d size %g depth %d lac %g: tin %.9g outside "
                "[%.9g, %.9g]\n", t.type, t.noise_basis, (double)t.noise_size, t.noise_depth,
                (double)t.mg_lacunarity, r.tin, lo, hi);
    }
  }
  CHECK(outside == 0, "%ld of %ld far texture values outside their intensity bounds", outside, n);
  CHECK(above_int > 0, "no bound reached the Voronoi values beyond int's range");
  printf("far intensity bounds: %d textures, %ld samples, %ld outside, %ld bounds above 1e9\n",
         ntex, n, outside, above_int);
}

/* A texture type the bounds do not know (a type added to tex_eval later) is
 * "any value", never provably empty: alone in a stack over Alpha 0 (Mix,
 * factor 1) it leaves the upper bound at 1. */
static void test_unknown_type(void)
{
  Tex t = tex_default;
  t.type = TEX_TYPES; /* past every known type */
  const float mn[3] = {-1, -1, -1}, mx[3] = {1, 1, 1};
  float lo, hi;
  tex_intensity_bounds(&t, mn, mx, &lo, &hi);
  CHECK(lo == -INFINITY && hi == INFINITY, "unknown type: intensity [%g, %g], not any value",
        lo, hi);
  TexStack *st = stack_new(1);
  TexSlot *s = &st->slots[0];
  memset(s, 0, sizeof(*s));
  s->tex = t;
  s->texco = TEXCO_ORCO;
  for (int k = 0; k < 3; k++) s->size[k] = 1.0f, s->proj[k] = k + 1;
  s->blend = MTEX_BLEND_MIX, s->alphafac = 1.0f, s->def_var = 1.0f;
  for (int talpha = 0; talpha < 2; talpha++) {
    s->talpha = talpha;
    tex_stack_alpha_bounds(st, mn, mx, mn, mx, 0.0f, &lo, &hi);
    CHECK(lo == 0.0f && hi == 1.0f, "unknown type in a stack (talpha %d): alpha [%g, %g]",
          talpha, lo, hi);
  }
  free(st);
  /* None: tex_eval gives intensity 0, exactly 0; Image: its pixels, any value
   * (texture_image.c), never provably empty */
  t.type = TEX_NONE;
  tex_intensity_bounds(&t, mn, mx, &lo, &hi);
  CHECK(lo == 0.0f && hi == 0.0f, "None: intensity [%g, %g], tex_eval gives 0", lo, hi);
  t.type = TEX_IMAGE;
  tex_intensity_bounds(&t, mn, mx, &lo, &hi);
  CHECK(lo <= 0.0f && hi >= 1.0f, "Image: intensity [%g, %g], any value", lo, hi);
  printf("unknown texture type: any value\n");
}

/* Colour textures seen through a window: No RGB (t = luminance of the
 * colour, or Neg and RGB: t = luminance of 1 - colour) and Subtract with
 * factor 0.05 from alpha 0.5, so A = 0.5 - 0.05 t shows t in -10..10
 * unclamped: BRICONT without clamp, RGB factors, saturation above 1. */
static void test_colour_window(int ntex)
{
  static const int rgb_types[] = {TEX_MAGIC, TEX_CLOUDS, TEX_VORONOI};
  long outside = 0, n = 0;
  double width = 0.0, seen = 0.0;
  for (int i = 0; i < ntex; i++) {
    TexStack *st = stack_new(1);
    TexSlot *s = &st->slots[0];
    random_slot(s, rgb_types[i % 3], 0);
    s->tex.cloud_type = TEX_CLOUD_COLOR;
    if (s->tex.vn_coltype == VOR_COL_INTENSITY) s->tex.vn_coltype = VOR_COL_POSITION;
    s->tex.use_clamp = chance(0.3);
    s->tex.saturation = frand(0, 2);
    s->tex.contrast = frand(0, 3);
    s->tex.use_ramp = s->talpha = chance(0.2);
    s->texco = TEXCO_GLOBAL;
    s->no_rgb = chance(0.5);
    s->stencil = 0;
    s->blend = MTEX_BLEND_SUB, s->alphafac = 0.05f, s->def_var = 1.0f;
    Box b, o = {{0, 0, 0}, {0, 0, 0}};
    random_box(&b, 3.0f);
    float lo, hi, amin = INFINITY, amax = -INFINITY;
    tex_stack_alpha_bounds(st, o.mn, o.mx, b.mn, b.mx, 0.5f, &lo, &hi);
    for (int j = 0; j < 100; j++) {
      float p[3];
      box_point(&b, j, p);
      const float a = eval_alpha(st, o.mn, p, 0.5f);
      n++;
      if (isnan(a)) continue;
      amin = fminf(amin, a), amax = fmaxf(amax, a);
      if (!(a >= lo - TOL && a <= hi + TOL) && outside++ < 5)
        fprintf(stderr, "colour window type %d: alpha %.9g outside [%.9g, %.9g]\n", s->tex.type,
                a, lo, hi);
    }
    width += hi - lo, seen += amax - amin;
    free(st);
  }
  CHECK(outside == 0, "%ld of %ld colour window values outside their bounds", outside, n);
  printf("colour window: %d textures, %ld samples, %ld outside; mean width %.4f, sampled %.4f\n",
         ntex, n, outside, width / ntex, seen / ntex);
}

/* Noise bases: the derived ranges against what the noise reaches. */
static void test_basis_ranges(int samples)
{
  static const char *const names[NOISE_BASES] = {"Blender", "Perlin", "Improved", "F1", "F2",
                                                 "F3", "F4", "F2-F1", "Crackle", "Cell"};
  printf("noise bases: bound [lo, hi] vs sampled [min, max] over %d points\n", samples);
  for (int basis = 0; basis < NOISE_BASES; basis++) {
    Tex t = tex_default;
    t.type = TEX_CLOUDS;
    t.noise_basis = basis, t.noise_depth = 0, t.noise_hard = 0, t.noise_size = 1.0f;
    t.bright = 1.0f, t.contrast = 1.0f, t.use_clamp = 0;
    const float mn[3] = {-50, -50, -50}, mx[3] = {50, 50, 50};
    float lo, hi, smin = INFINITY, smax = -INFINITY;
    tex_intensity_bounds(&t, mn, mx, &lo, &hi);
    for (int j = 0; j < samples; j++) {
      const float p[3] = {frand(-50, 50), frand(-50, 50), frand(-50, 50)};
      TexResult r;
      tex_eval(&t, p, 0u, &r);
      smin = fminf(smin, r.tin), smax = fmaxf(smax, r.tin);
    }
    CHECK(smin >= lo - TOL && smax <= hi + TOL, "basis %s: [%g, %g] outside [%g, %g]",
          names[basis], smin, smax, lo, hi);
    printf("  %-8s [%8.4f, %8.4f] vs [%8.4f, %8.4f]\n", names[basis], lo, hi, smin, smax);
  }
  /* Voronoi texture: F4 alone (the largest distance) under every metric */
  static const char *const metrics[] = {"dist", "dist^2", "manhattan", "chebychev",
                                        "mink 1/2", "mink 4", "mink 0.7"};
  printf("voronoi F4: bound hi vs sampled max over %d points\n", samples);
  for (int metric = 0; metric <= VOR_MINKOVSKY; metric++) {
    Tex t = tex_default;
    t.type = TEX_VORONOI;
    t.vn_metric = metric, t.vn_mexp = 0.7f, t.vn_coltype = VOR_COL_INTENSITY;
    t.vn_w[0] = t.vn_w[1] = t.vn_w[2] = 0.0f, t.vn_w[3] = 1.0f;
    t.ns_outscale = 1.0f, t.noise_size = 1.0f;
    t.bright = 1.0f, t.contrast = 1.0f, t.use_clamp = 0;
    const float mn[3] = {-50, -50, -50}, mx[3] = {50, 50, 50};
    float lo, hi, smax = -INFINITY;
    tex_intensity_bounds(&t, mn, mx, &lo, &hi);
    for (int j = 0; j < samples; j++) {
      const float p[3] = {frand(-50, 50), frand(-50, 50), frand(-50, 50)};
      TexResult r;
      tex_eval(&t, p, 0u, &r);
      smax = fmaxf(smax, r.tin);
    }
    CHECK(smax <= hi + TOL, "voronoi %s: F4 %g above %g", metrics[metric], smax, hi);
    printf("  %-9s %8.4f vs %8.4f\n", metrics[metric], hi, smax);
  }
}

/* --------------------------------------------------- tightness: zeros */

static void sphere_slot(TexSlot *s, int progression, int blend)
{
  memset(s, 0, sizeof(*s));
  s->tex = tex_default;
  s->tex.type = TEX_BLEND;
  s->tex.progression = progression;
  s->texco = TEXCO_ORCO;
  for (int k = 0; k < 3; k++) s->size[k] = 1.0f, s->proj[k] = k + 1;
  s->blend = blend, s->alphafac = 1.0f, s->def_var = 1.0f;
}

static void clouds_slot(TexSlot *s, int blend)
{
  memset(s, 0, sizeof(*s));
  s->tex = tex_default;
  s->tex.type = TEX_CLOUDS;
  s->tex.noise_depth = 3, s->tex.noise_size = 0.3f, s->tex.contrast = 1.5f;
  s->texco = TEXCO_GLOBAL;
  for (int k = 0; k < 3; k++) s->size[k] = 1.0f, s->proj[k] = k + 1;
  s->blend = blend, s->alphafac = 1.0f, s->def_var = 1.0f;
}

static void test_zero_bounds(void)
{
  const float out_mn[3] = {1.05f, -0.2f, 0.1f}, out_mx[3] = {2.0f, 0.5f, 0.9f};
  const float in_mn[3] = {0.5f, -0.2f, 0.1f}, in_mx[3] = {1.2f, 0.5f, 0.9f};
  const float g_mn[3] = {-3, -3, -3}, g_mx[3] = {3, 3, 3};
  float lo, hi;
  for (int p = TEX_BLEND_SPHERE; p <= TEX_BLEND_HALO; p++) {
    TexStack *st = stack_new(1);
    sphere_slot(&st->slots[0], p, MTEX_BLEND_MIX); /* Mix from alpha 0 */
    tex_stack_alpha_bounds(st, out_mn, out_mx, g_mn, g_mx, 0.0f, &lo, &hi);
    CHECK(lo == 0.0f && hi == 0.0f, "sphere %d mix outside: [%g, %g]", p, lo, hi);
    tex_stack_alpha_bounds(st, in_mn, in_mx, g_mn, g_mx, 0.0f, &lo, &hi);
    CHECK(hi > 0.0f, "sphere %d mix crossing the radius: hi %g", p, hi);
    st->slots[0].blend = MTEX_BLEND_MUL; /* Multiply of alpha 1 */
    tex_stack_alpha_bounds(st, out_mn, out_mx, g_mn, g_mx, 1.0f, &lo, &hi);
    CHECK(hi == 0.0f, "sphere %d multiply outside: hi %g", p, hi);
    free(st);
  }
  /* Clouds noise (Mix from 0) times a sphere, and a sphere (Add from 0) times noise */
  TexStack *st = stack_new(2);
  clouds_slot(&st->slots[0], MTEX_BLEND_MIX);
  sphere_slot(&st->slots[1], TEX_BLEND_SPHERE, MTEX_BLEND_MUL);
  tex_stack_alpha_bounds(st, out_mn, out_mx, g_mn, g_mx, 0.0f, &lo, &hi);
  CHECK(hi == 0.0f, "clouds x sphere outside: hi %g", hi);
  tex_stack_alpha_bounds(st, in_mn, in_mx, g_mn, g_mx, 0.0f, &lo, &hi);
  CHECK(hi > 0.0f, "clouds x sphere crossing: hi %g", hi);
  sphere_slot(&st->slots[0], TEX_BLEND_SPHERE, MTEX_BLEND_ADD);
  clouds_slot(&st->slots[1], MTEX_BLEND_MUL);
  tex_stack_alpha_bounds(st, out_mn, out_mx, g_mn, g_mx, 0.0f, &lo, &hi);
  CHECK(hi == 0.0f, "sphere x clouds outside: hi %g", hi);
  free(st);
  /* no slots, and a slot that maps only colour */
  tex_stack_alpha_bounds(NULL, out_mn, out_mx, g_mn, g_mx, 0.3f, &lo, &hi);
  CHECK(lo == 0.3f && hi == 0.3f, "no stack: [%g, %g]", lo, hi);
  st = stack_new(1);
  clouds_slot(&st->slots[0], MTEX_BLEND_MIX);
  st->slots[0].alphafac = 0.0f, st->slots[0].colfac = 1.0f;
  tex_stack_alpha_bounds(st, out_mn, out_mx, g_mn, g_mx, 0.7f, &lo, &hi);
  CHECK(lo == 0.7f && hi == 0.7f, "colour-only stack: [%g, %g]", lo, hi);
  tex_stack_alpha_bounds(st, out_mn, out_mx, g_mn, g_mx, 1.5f, &lo, &hi);
  CHECK(lo == 1.0f && hi == 1.0f, "colour-only stack, alpha 1.5: [%g, %g]", lo, hi);
  free(st);
}

/* Float rounding at the sphere's radius: corners whose exact |v|^2 is >= 1
 * but whose float x^2 + y^2 + z^2 rounds below 1, so the evaluated Sphere is
 * a few 1e-8 above 0 there.  Exact interval arithmetic would call the box
 * empty; the bounds must not. */
static void test_radius_rounding(void)
{
  int found = 0, caught = 0;
  TexStack *st = stack_new(1);
  sphere_slot(&st->slots[0], TEX_BLEND_SPHERE, MTEX_BLEND_MIX);
  const float g[3] = {0, 0, 0};
  for (int tries = 0; tries < 200000 && found < 50; tries++) {
    const double th = urand() * 1.5, ph = urand() * 1.5, r = 1.0 + (urand() - 0.5) * 4e-7;
    const float p[3] = {(float)(r * cos(th) * cos(ph)), (float)(r * sin(th) * cos(ph)),
                        (float)(r * sin(ph))};
    const double exact = (double)p[0] * p[0] + (double)p[1] * p[1] + (double)p[2] * p[2];
    if (!(exact >= 1.0 && eval_alpha(st, p, g, 0.0f) > 0.0f)) continue;
    found++;
    const float mx[3] = {p[0] + 0.01f, p[1] + 0.01f, p[2] + 0.01f};
    float lo, hi;
    tex_stack_alpha_bounds(st, p, mx, g, g, 0.0f, &lo, &hi);
    caught += hi > 0.0f;
  }
  free(st);
  CHECK(found >= 10, "only %d rounding corners found", found);
  CHECK(caught == found, "%d of %d boxes at rounding corners called empty", found - caught, found);
  printf("radius rounding: %d corners with exact |v| >= 1 but alpha > 0, all bounded above 0: %s\n",
         found, caught == found ? "yes" : "no");
}

/* ------------------------------------------- the smoke-control demo stack */

/* demos/make_demos.py demo_smoke_control: alpha 0, four Blend Sphere slots
 * (Object coordinates of four Empties, Add), Clouds (Global, Multiply); the
 * domain cube at (0, 0, 2.4) scaled (1.7, 1.3, 2.4).  A grid of cells over the
 * domain: the fraction whose upper bound is 0, checked at points inside. */
#define SMOKE_GRID 24

static void test_smoke_control(void)
{
  static const float balls[4][4] = {{0.0f, 0.0f, 0.8f, 0.95f}, {0.55f, 0.0f, 1.8f, 0.8f},
                                    {0.25f, 0.0f, 2.8f, 0.9f}, {-0.45f, 0.0f, 3.6f, 1.05f}};
  int m = RE_scene_add(sc, RE_DATA_MATERIAL, "ShapedSmoke");
  ok(RE_scene_set_string(sc, RE_DATA_MATERIAL, m, "type", "CLOUD"));
  ok(RE_scene_set_float(sc, RE_DATA_MATERIAL, m, "alpha", 0.0));
  for (int i = 0; i < 5; i++) {
    char name[32];
    snprintf(name, sizeof(name), i < 4 ? "Ball%d" : "Structure", i + 1);
    const int t = RE_scene_add(sc, RE_DATA_TEXTURE, name);
    const int mt = m * RE_MAX_MTEX + i;
    ok(RE_scene_set_string(sc, RE_DATA_MTEX, mt, "texture", name));
    ok(RE_scene_set_float(sc, RE_DATA_MTEX, mt, "map_color", 0));
    ok(RE_scene_set_float(sc, RE_DATA_MTEX, mt, "map_alpha", 1));
    if (i < 4) {
      ok(RE_scene_set_string(sc, RE_DATA_TEXTURE, t, "type", "BLEND"));
      ok(RE_scene_set_string(sc, RE_DATA_TEXTURE, t, "progression", "SPHERICAL"));
      snprintf(name, sizeof(name), "Shape%d", i + 1);
      const int ob = RE_scene_add(sc, RE_DATA_OBJECT, name);
      const float r = balls[i][3];
      const float M[16] = {r, 0, 0, balls[i][0], 0, r, 0, balls[i][1],
                           0, 0, r, balls[i][2], 0, 0, 0, 1};
      ok(RE_scene_set_floatv(sc, RE_DATA_OBJECT, ob, "matrix", M, 16));
      ok(RE_scene_set_string(sc, RE_DATA_MTEX, mt, "texture_coords", "OBJECT"));
      ok(RE_scene_set_string(sc, RE_DATA_MTEX, mt, "object", name));
      ok(RE_scene_set_string(sc, RE_DATA_MTEX, mt, "blend_type", "ADD"));
    }
    else {
      ok(RE_scene_set_string(sc, RE_DATA_TEXTURE, t, "type", "CLOUDS"));
      ok(RE_scene_set_float(sc, RE_DATA_TEXTURE, t, "noise_scale", 0.3));
      ok(RE_scene_set_float(sc, RE_DATA_TEXTURE, t, "noise_depth", 3));
      ok(RE_scene_set_float(sc, RE_DATA_TEXTURE, t, "contrast", 1.5));
      ok(RE_scene_set_string(sc, RE_DATA_MTEX, mt, "texture_coords", "GLOBAL"));
      ok(RE_scene_set_string(sc, RE_DATA_MTEX, mt, "blend_type", "MULTIPLY"));
    }
  }
  ok(RE_scene_validate(sc));
  int failed = 0;
  TexStack *st = tex_stack_compile(sc, scene_data(sc, RE_DATA_MATERIAL, m), &failed);
  CHECK(!failed && tex_stack_len(st) == 5, "smoke control stack: %d slots", tex_stack_len(st));
  if (!st) return;
  const float dmn[3] = {-1.7f, -1.3f, 0.0f}, dmx[3] = {1.7f, 1.3f, 4.8f};
  long empty = 0, cells = 0, wrong = 0;
  for (int i = 0; i < SMOKE_GRID; i++)
    for (int j = 0; j < SMOKE_GRID; j++)
      for (int k = 0; k < SMOKE_GRID; k++) {
        const int c[3] = {i, j, k};
        Box g, o;
        for (int a = 0; a < 3; a++) {
          const float w = (dmx[a] - dmn[a]) / SMOKE_GRID;
          g.mn[a] = dmn[a] + w * (float)c[a];
          g.mx[a] = dmn[a] + w * (float)(c[a] + 1);
          /* Orco of the unit-cube domain: (p - loc) / size, unused by the stack */
          o.mn[a] = -1.0f, o.mx[a] = 1.0f;
        }
        float lo, hi;
        tex_stack_alpha_bounds(st, o.mn, o.mx, g.mn, g.mx, 0.0f, &lo, &hi);
        cells++;
        if (hi != 0.0f) continue;
        empty++;
        for (int j2 = 0; j2 < 10; j2++) {
          float pg[3];
          box_point(&g, j2 < 8 ? j2 : 14 + j2, pg);
          wrong += eval_alpha(st, o.mn, pg, 0.0f) != 0.0f;
        }
      }
  CHECK(wrong == 0, "%ld points of provably empty cells have alpha > 0", wrong);
  /* cost of one bound against one evaluation of the stack, side by side */
  double t_bound = 0.0, t_eval = 0.0, sink = 0.0;
  for (int pass = 0; pass < 2; pass++) {
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (int c = 0; c < SMOKE_GRID * SMOKE_GRID * SMOKE_GRID; c++) {
      float mn[3], mx[3], lo, hi;
      for (int a = 0; a < 3; a++) {
        const int stride = a == 0 ? 1 : a == 1 ? SMOKE_GRID : SMOKE_GRID * SMOKE_GRID;
        const int ci = (c / stride) % SMOKE_GRID;
        const float w = (dmx[a] - dmn[a]) / SMOKE_GRID;
        mn[a] = dmn[a] + w * (float)ci, mx[a] = mn[a] + w;
      }
      if (pass == 0) {
        tex_stack_alpha_bounds(st, mn, mx, mn, mx, 0.0f, &lo, &hi);
        sink += hi;
      }
      else sink += eval_alpha(st, mn, mn, 0.0f);
    }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    const double dt = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
    if (pass == 0) t_bound = dt;
    else t_eval = dt;
  }
  printf("smoke control: one bound costs %.2f stack evaluations (%.0f ns vs %.0f ns; sum %g)\n",
         t_bound / t_eval, 1e9 * t_bound / (double)cells, 1e9 * t_eval / (double)cells, sink);
  /* the four spheres fill about a fifth of the domain's 26.5 units^3 */
  CHECK(empty > cells / 2, "only %ld of %ld cells provably empty", empty, cells);
  printf("smoke control: %ld of %ld cells (%d^3 over the domain) provably empty (%.1f%%)\n",
         empty, cells, SMOKE_GRID, 100.0 * (double)empty / (double)cells);
  tex_stack_free(st);
}

int main(int argc, char **argv)
{
  const int nstacks = argc > 1 ? atoi(argv[1]) : 3000;
  sc = RE_scene_new();
  const int t = RE_scene_add(sc, RE_DATA_TEXTURE, "defaults");
  tex_default = *(const Tex *)scene_data(sc, RE_DATA_TEXTURE, t);
  test_zero_bounds();
  test_radius_rounding();
  test_smoke_control();
  test_point_boxes(nstacks / 3);
  test_blend_tightness(nstacks);
  test_intensity_ranges(nstacks / 3);
  test_far_intensity_ranges(nstacks / 3);
  test_unknown_type();
  test_colour_window(nstacks / 3);
  test_basis_ranges(20000);
  test_random_stacks(nstacks);
  RE_scene_free(sc);
  return ctest_finish();
}
