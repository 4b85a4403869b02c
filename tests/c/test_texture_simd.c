/* SPDX-License-Identifier: GPL-2.0-or-later
 * The batch texture evaluation (texture_simd.c) against the scalar code, bit for bit.
 *
 *   test_texture_simd [stacks]   the checks (default 3000 random stacks)
 *   test_texture_simd --bench    evaluations per CPU second, scalar against batch
 *                                (--bench-quick: the same, one repetition per round)
 *   test_texture_simd --bench-render [--percent P] [--threads T] [--rounds R]
 *                     [--light-cache] SCENE.json...
 *                                renders each scene R times (default 5) with the AVX2
 *                                kernels and with the forced fallback, alternating
 *                                which goes first: CPU and wall time medians, the median
 *                                ratio, and whether every pass is bitwise the same
 *                                (--light-cache: the scenes after it with use_light_cache on)
 *
 * Checks, each with the run-time kernels (AVX2 on this machine) and with the
 * forced portable fallback (tex_simd_set_mode(TEX_SIMD_SCALAR)):
 * - dispatch: the kernels are AVX2 exactly when the CPU has it; forcing works;
 * - tex_turbulence_n / tex_noise_generic_n against tex_turbulence /
 *   tex_noise_generic for every basis, noise size (0 included), depth 0..8, 20..30 and
 *   hardness, at points of several kinds: spread over +-300 (every lattice hash
 *   residue, both signs), near 0, on integers and one ulp either side, far out
 *   (1e4..1e5), beyond int's range (up to 1e12; 2^23 and 2^31 and the floats
 *   either side) and around Perlin's -10000 offset, and half the time along a
 *   ray with a short step (lanes sharing one lattice cell, the kernels'
 *   shared-cell path, and crossing cells); every n from 1 to 70 (vector
 *   tails, chunk edges);
 * - tex_stack_eval_n against n calls of tex_stack_eval on random stacks: 1-6
 *   slots of every type (mostly the vectorised ones), every basis, blend mode,
 *   channel with factors of both signs, Neg, No RGB, stencil, ramp, BRICONT,
 *   texture coordinates (Orco, Global, Object with random matrices, UV,
 *   Normal, Window), projections, offsets and sizes; random channels in and
 *   random n up to 150.  TexChannels are compared with memcmp. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "RE_render.h"
#include "RE_scene.h"
#include "RE_scenefile.h"
#include "ctest.h"
#include "texture.h"
#include "texture_stack.h"

/* ---------------------------------------------------------------- random */

static uint64_t rng_state = 0x2545F4914F6CDD1Dull;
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

static int same_bits(float a, float b) { return memcmp(&a, &b, sizeof(float)) == 0; }

/* A coordinate of one of the kinds listed above, or beyond int's range: up to
 * 1e12 (times 1 / size and 2^depth, depth up to 30, far beyond 2^31: issue 16,
 * where the lattice floor is x itself and the index INT_MIN), and the edges
 * 2^23 (whole floats from there) and 2^31 (the end of int's range) and their
 * neighbouring floats. */
#define FAR_COORD 1e5f
#define HUGE_COORD_EXP 12.0

static float rand_coord(void)
{
  switch (irand(9)) {
    case 0: return frand(-2.0f, 2.0f);
    case 1: return (float)(irand(601) - 300);
    case 2: return nextafterf((float)(irand(601) - 300), chance(0.5) ? INFINITY : -INFINITY);
    case 3: return (chance(0.5) ? 1.0f : -1.0f) * frand(1e4f, FAR_COORD);
    case 4: return -10000.0f + frand(-3.0f, 3.0f);
    case 5: return chance(0.5) ? 0.0f : -0.0f;
    case 6: return (chance(0.5) ? 1.0f : -1.0f) * powf(10.0f, frand(6.0f, HUGE_COORD_EXP));
    case 7: {
      const float edge = (chance(0.5) ? 1.0f : -1.0f) * (chance(0.5) ? 0x1p23f : 0x1p31f);
      const int k = irand(3);
      return k == 0 ? edge : nextafterf(edge, k == 1 ? INFINITY : -INFINITY);
    }
    default: return frand(-300.0f, 300.0f);
  }
}

/* ------------------------------------------------------------- dispatch */

/* forced: the program was asked for the fallback (--scalar after the
 * count), so it is the mode in use from the start */
static void test_dispatch(int forced)
{
  __builtin_cpu_init();
  const int avx2 = __builtin_cpu_supports("avx2") != 0;
  const int mode = tex_simd_mode();
  printf("kernels: %s (cpu avx2 %s%s)\n", mode == TEX_SIMD_AVX2 ? "avx2" : "scalar",
         avx2 ? "yes" : "no", forced ? ", forced scalar" : "");
  CHECK(mode == ((avx2 && !forced) ? TEX_SIMD_AVX2 : TEX_SIMD_SCALAR), "mode %d", mode);
  const int old = tex_simd_set_mode(TEX_SIMD_SCALAR);
  CHECK(tex_simd_mode() == TEX_SIMD_SCALAR, "forced scalar: mode %d", tex_simd_mode());
  tex_simd_set_mode(TEX_SIMD_AUTO);
  CHECK(tex_simd_mode() == (avx2 ? TEX_SIMD_AVX2 : TEX_SIMD_SCALAR), "auto again");
  tex_simd_set_mode(old);
  CHECK(tex_simd_mode() == mode, "restored: mode %d", tex_simd_mode());
}

/* ---------------------------------------------------------------- noise */

#define NOISE_MAX 70

static Tex tex_default; /* the props defaults */

/* Groups of 8 consecutive points (the kernels' lanes) whose lattice cells at
 * the first octave are all one: the kernels' shared-cell path. */
static long shared_groups;

static void count_shared(const Tex *t, const float *x, const float *y, const float *z, int n)
{
  const float o = t->noise_basis == NOISE_BLENDER ? 1.0f : 0.0f;
  const float s = t->noise_size != 0.0f ? 1.0f / t->noise_size : 1.0f;
  for (int g = 0; g + 8 <= n; g += 8) {
    int same = 1;
    for (int i = g + 1; i < g + 8; i++) {
      same &= floorf((x[i] + o) * s) == floorf((x[g] + o) * s) &&
              floorf((y[i] + o) * s) == floorf((y[g] + o) * s) &&
              floorf((z[i] + o) * s) == floorf((z[g] + o) * s);
    }
    shared_groups += same;
  }
}

/* Random points, or (half the time) points along a ray with a short step, as
 * a march takes them: runs of lanes in one lattice cell, and cell crossings. */
static void rand_points(float *x, float *y, float *z, int n)
{
  if (chance(0.5)) {
    for (int i = 0; i < n; i++) x[i] = rand_coord(), y[i] = rand_coord(), z[i] = rand_coord();
    return;
  }
  const float o[3] = {frand(-50.0f, 50.0f), frand(-50.0f, 50.0f), frand(-50.0f, 50.0f)};
  const float d[3] = {frand(-1.0f, 1.0f), frand(-1.0f, 1.0f), frand(-1.0f, 1.0f)};
  const float step = frand(1e-3f, 0.3f);
  for (int i = 0; i < n; i++) {
    x[i] = o[0] + (float)i * step * d[0];
    y[i] = o[1] + (float)i * step * d[1];
    z[i] = o[2] + (float)i * step * d[2];
  }
}

/* One noise configuration at `npts` points, both batch functions; returns mismatches. */
static long check_noise(const Tex *t, int npts)
{
  float x[NOISE_MAX], y[NOISE_MAX], z[NOISE_MAX], r[NOISE_MAX];
  long bad = 0;
  rand_points(x, y, z, npts);
  count_shared(t, x, y, z, npts);
  tex_turbulence_n(t, x, y, z, r, npts);
  for (int i = 0; i < npts; i++) {
    const float e = tex_turbulence(t->noise_size, x[i], y[i], z[i], t->noise_depth,
                                   t->noise_hard, t->noise_basis);
    if (!same_bits(r[i], e)) {
      if (bad++ < 5)
        fprintf(stderr, "turbulence basis %d size %g depth %d hard %d at (%.9g %.9g %.9g): "
                "%.9g != %.9g\n", t->noise_basis, (double)t->noise_size, t->noise_depth,
                t->noise_hard, (double)x[i], (double)y[i], (double)z[i], (double)r[i], (double)e);
    }
  }
  tex_noise_generic_n(t, x, y, z, r, npts);
  for (int i = 0; i < npts; i++) {
    const float e = tex_noise_generic(t->noise_size, x[i], y[i], z[i], t->noise_hard,
                                      t->noise_basis);
    if (!same_bits(r[i], e)) {
      if (bad++ < 5)
        fprintf(stderr, "generic basis %d size %g hard %d at (%.9g %.9g %.9g): %.9g != %.9g\n",
                t->noise_basis, (double)t->noise_size, t->noise_hard, (double)x[i],
                (double)y[i], (double)z[i], (double)r[i], (double)e);
    }
  }
  return bad;
}

static void test_noise(int rounds, const char *label)
{
  long bad = 0, points = 0;
  shared_groups = 0;
  for (int k = 0; k < rounds; k++) {
    Tex t = tex_default;
    t.noise_basis = chance(0.8) ? irand(3) : irand(NOISE_BASES); /* the lattice bases mostly */
    const double c = urand();
    t.noise_size = c < 0.05 ? 0.0f : c < 0.2 ? 1.0f : frand(0.05f, 3.0f);
    t.noise_depth = chance(0.1) ? 20 + irand(11) : irand(9); /* up to 30, the panel's maximum */
    t.noise_hard = irand(2);
    const int npts = 1 + k % NOISE_MAX;
    bad += check_noise(&t, npts);
    points += npts;
  }
  printf("noise (%s): %ld points, %ld mismatches, %ld groups of 8 in one cell\n", label,
         points, bad, shared_groups);
  CHECK(bad == 0, "%ld noise values differ from the scalar ones (%s)", bad, label);
  CHECK(shared_groups > rounds / 10, "the shared-cell path was hardly tested (%s)", label);
}

/* ----------------------------------------------------------------- stacks */

static void random_ramp(Tex *t)
{
  t->use_ramp = 1;
  t->ramp_interp = irand(5);
  t->ramp_color_mode = chance(0.5) ? RAMP_RGB : 1 + irand(2); /* HSV, HSL */
  t->ramp_hue_interp = irand(4);
  const int n = chance(0.1) ? 0 : 1 + irand(5);
  t->ramp_count = n;
  t->ramp_color_count = 4 * n;
  for (int i = 0; i < n; i++) {
    t->ramp_pos[i] = frand(0, 1);
    for (int c = 0; c < 4; c++) t->ramp_col[4 * i + c] = frand(0, 1);
  }
}

static const int vector_types[] = {TEX_CLOUDS, TEX_BLEND, TEX_MARBLE, TEX_WOOD, TEX_STUCCI};

static void random_tex(Tex *t)
{
  *t = tex_default;
  t->type = chance(0.75) ? vector_types[irand(5)] : 1 + irand(TEX_DISTNOISE);
  if (chance(0.6)) {
    t->bright = frand(0, 2);
    t->contrast = frand(-1, 5);
  }
  if (chance(0.3)) t->saturation = frand(0, 2);
  if (chance(0.3)) t->rfac = frand(0, 2), t->gfac = frand(0, 2), t->bfac = frand(0, 2);
  t->use_clamp = chance(0.7);
  if (chance(0.25)) random_ramp(t);
  /* size 0 only where the code guards it (tex_turbulence, tex_noise_generic):
   * Musgrave, Voronoi and Distorted Noise divide by it */
  const int guarded = t->type == TEX_CLOUDS || t->type == TEX_MARBLE || t->type == TEX_WOOD ||
                      t->type == TEX_STUCCI;
  t->noise_size = guarded && chance(0.03) ? 0.0f : frand(0.05f, 2.0f);
  t->noise_depth = irand(7);
  t->noise_basis = chance(0.8) ? irand(3) : irand(NOISE_BASES);
  t->noise_hard = irand(2);
  t->cloud_type = irand(2);
  t->progression = irand(7);
  t->flip_axis = irand(2);
  t->turbulence = frand(0, 10);
  t->wood_type = irand(4);
  t->wave = irand(3);
  t->marble_type = irand(3);
  t->stucci_type = irand(3);
  for (int i = 0; i < 4; i++) t->vn_w[i] = frand(-2, 2);
  t->vn_mexp = frand(0.3f, 5);
  t->vn_metric = irand(7);
  t->vn_coltype = irand(4);
  t->ns_outscale = frand(0, 3);
  t->mg_type = irand(5);
  t->mg_H = frand(0.1f, 2);
  t->mg_lacunarity = frand(1, 4);
  t->mg_octaves = frand(0, 6);
  t->mg_offset = frand(0, 2);
  t->mg_gain = frand(0, 3);
  t->dist_amount = frand(0, 5);
  t->dist_basis = irand(NOISE_BASES);
}

static float rand_fac(void)
{
  const double f = urand();
  return f < 0.5 ? 0.0f : f < 0.75 ? 1.0f : f < 0.85 ? -1.0f : frand(-2, 2);
}

static void random_slot(TexSlot *s, int i)
{
  memset(s, 0, sizeof(*s));
  random_tex(&s->tex);
  s->talpha = s->tex.use_ramp;
  s->texco = irand(TEXCO_WINDOW + 1);
  if (s->texco == TEXCO_OBJECT) {
    for (int a = 0; a < 3; a++) {
      for (int b = 0; b < 4; b++) s->imat[a][b] = frand(-1.5f, 1.5f);
    }
    s->imat[3][3] = 1.0f;
  }
  for (int k = 0; k < 3; k++) {
    s->ofs[k] = chance(0.5) ? 0.0f : frand(-1, 1);
    s->size[k] = chance(0.5) ? 1.0f : frand(-3, 3);
    s->proj[k] = chance(0.7) ? k + 1 : irand(4);
    s->color[k] = frand(0, 1);
  }
  s->blend = irand(MTEX_BLEND_COLOR + 1);
  s->neg = chance(0.25);
  s->no_rgb = chance(0.25);
  s->stencil = chance(0.2);
  s->def_var = chance(0.5) ? 1.0f : frand(0, 1);
  s->colfac = rand_fac(), s->alphafac = rand_fac(), s->emitfac = rand_fac();
  s->reffac = rand_fac(), s->specfac = rand_fac(), s->hardfac = rand_fac();
  s->ambfac = rand_fac();
  if (chance(0.3)) s->alphafac = 1.0f; /* the clouds' channel */
  s->seed = (unsigned)i;
}

#define STACK_MAX_POINTS 150

static void random_input(TexInput *in, TexChannels *ch)
{
  const float scale = chance(0.7) ? 1.5f : 200.0f;
  for (int k = 0; k < 3; k++) {
    in->glob[k] = frand(-scale, scale);
    /* lattice points now and then (Musgrave's octaves scale by up to 4^6,
     * so no far-out coordinates here: the scalar (int) casts must stay defined) */
    in->orco[k] = chance(0.05) ? (float)(irand(21) - 10) : frand(-1.2f, 1.2f);
    in->normal[k] = frand(-1, 1);
    ch->col[k] = frand(0, 1);
  }
  for (int k = 0; k < 2; k++) in->uv[k] = frand(0, 1), in->window[k] = frand(-1, 1);
  ch->alpha = frand(0, 1), ch->emit = frand(0, 2), ch->ref = frand(0, 1);
  ch->spec = frand(0, 1), ch->hard = (float)(1 + irand(511)), ch->amb = frand(0, 1);
}

static void test_stacks(int nstacks, const char *label)
{
  static TexInput in[STACK_MAX_POINTS];
  static TexChannels ref[STACK_MAX_POINTS], got[STACK_MAX_POINTS];
  long bad = 0, points = 0;
  for (int k = 0; k < nstacks; k++) {
    const int len = 1 + irand(6);
    TexStack *st = calloc(1, sizeof(TexStack) + sizeof(TexSlot) * (size_t)len);
    st->len = len;
    for (int i = 0; i < len; i++) random_slot(&st->slots[i], i);
    tex_stack_finish(st); /* flags and the Alpha tail, as compiled stacks have */
    const int n = chance(0.2) ? 1 + irand(8) : 1 + irand(STACK_MAX_POINTS);
    for (int i = 0; i < n; i++) random_input(&in[i], &ref[i]);
    memcpy(got, ref, sizeof(TexChannels) * (size_t)n);
    for (int i = 0; i < n; i++) tex_stack_eval(st, &in[i], &ref[i]);
    tex_stack_eval_n(st, in, got, n);
    for (int i = 0; i < n; i++) {
      if (memcmp(&ref[i], &got[i], sizeof(TexChannels)) != 0) {
        if (bad++ < 5)
          fprintf(stderr, "stack %d (%d slots, first type %d basis %d) point %d of %d: "
                  "alpha %a != %a, col0 %a != %a\n", k, len, st->slots[0].tex.type,
                  st->slots[0].tex.noise_basis, i, n, (double)got[i].alpha,
                  (double)ref[i].alpha, (double)got[i].col[0], (double)ref[i].col[0]);
      }
    }
    points += n;
    free(st);
  }
  printf("stacks (%s): %d stacks, %ld points, %ld mismatches\n", label, nstacks, points, bad);
  CHECK(bad == 0, "%ld points differ from tex_stack_eval (%s)", bad, label);
  tex_stack_eval_n(NULL, in, got, 4); /* no stack: nothing, no crash */
}

/* ---------------------------------------------------------------- bench */

static RE_Scene *sc;

static void tset(int t, const char *f, double v) { RE_scene_set_float(sc, RE_DATA_TEXTURE, t, f, v); }
static void tstr(int t, const char *f, const char *v) { RE_scene_set_string(sc, RE_DATA_TEXTURE, t, f, v); }
static void mset(int m, int s, const char *f, double v) { RE_scene_set_float(sc, RE_DATA_MTEX, m * RE_MAX_MTEX + s, f, v); }
static void mstr(int m, int s, const char *f, const char *v) { RE_scene_set_string(sc, RE_DATA_MTEX, m * RE_MAX_MTEX + s, f, v); }

static double now(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts); /* CPU time: the machine may be shared */
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* A one-slot material with texture `name` of `type` to Alpha; returns the texture id. */
static int one_slot(const char *name, const char *type, int *r_mat)
{
  const int t = RE_scene_add(sc, RE_DATA_TEXTURE, name);
  tstr(t, "type", type);
  const int m = RE_scene_add(sc, RE_DATA_MATERIAL, name);
  mstr(m, 0, "texture", name);
  mset(m, 0, "map_color", 0);
  mset(m, 0, "map_alpha", 1);
  *r_mat = m;
  return t;
}

#define BENCH_POINTS 4096
#define BENCH_ROUNDS 9

static TexInput bench_in[BENCH_POINTS];
static TexChannels bench_ch[BENCH_POINTS];

/* Evaluations per CPU second over BENCH_POINTS points: batch 0 = n calls of
 * tex_stack_eval, else tex_stack_eval_n in batches of `batch`. */
static double bench_once(const TexStack *st, int batch, double *sink)
{
  const TexChannels ch0 = {{1, 1, 1}, 0.0f, 0, 0, 0, 50, 0};
  for (int i = 0; i < BENCH_POINTS; i++) bench_ch[i] = ch0;
  const double t0 = now();
  if (batch == 0) {
    for (int i = 0; i < BENCH_POINTS; i++) tex_stack_eval(st, &bench_in[i], &bench_ch[i]);
  }
  else {
    for (int i = 0; i < BENCH_POINTS; i += batch) {
      const int m = BENCH_POINTS - i < batch ? BENCH_POINTS - i : batch;
      tex_stack_eval_n(st, &bench_in[i], &bench_ch[i], m);
    }
  }
  const double dt = now() - t0;
  for (int i = 0; i < BENCH_POINTS; i++) *sink += bench_ch[i].alpha;
  return (double)BENCH_POINTS / dt;
}

static int dcmp(const void *a, const void *b)
{
  const double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}
static double median(double *v, int n)
{
  qsort(v, (size_t)n, sizeof(double), dcmp);
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* One stack: per round, scalar then each batch size with the AVX2 kernels and
 * with the forced fallback, interleaved; medians of rates and of per-round ratios. */
static void bench_stack(const char *label, int mat, int reps)
{
  static const int batches[] = {1, 2, 3, 4, 8, 16, 64};
  enum { NB = sizeof(batches) / sizeof(int) };
  int failed;
  TexStack *st = tex_stack_compile(sc, scene_data(sc, RE_DATA_MATERIAL, mat), &failed);
  double scalar[BENCH_ROUNDS], rate[NB][BENCH_ROUNDS], ratio[NB][BENCH_ROUNDS];
  double fb_rate[BENCH_ROUNDS], fb_ratio[BENCH_ROUNDS], sink = 0.0;
  const int simd = tex_simd_mode() == TEX_SIMD_AVX2;
  for (int r = 0; r < BENCH_ROUNDS; r++) {
    double s = 0.0, b[NB] = {0}, f = 0.0;
    for (int k = 0; k < reps; k++) {
      s += bench_once(st, 0, &sink);
      for (int j = 0; j < NB; j++) b[j] += bench_once(st, batches[j], &sink);
      tex_simd_set_mode(TEX_SIMD_SCALAR);
      f += bench_once(st, 16, &sink);
      tex_simd_set_mode(TEX_SIMD_AUTO);
    }
    scalar[r] = s / reps;
    for (int j = 0; j < NB; j++) rate[j][r] = b[j] / reps, ratio[j][r] = rate[j][r] / scalar[r];
    fb_rate[r] = f / reps, fb_ratio[r] = fb_rate[r] / scalar[r];
  }
  printf("%s: scalar %.3g evals/s", label, median(scalar, BENCH_ROUNDS));
  for (int j = 0; j < NB; j++)
    printf(" | batch %d %.3g (x%.2f)", batches[j], median(rate[j], BENCH_ROUNDS),
           median(ratio[j], BENCH_ROUNDS));
  printf(" | fallback batch 16 %.3g (x%.2f)%s (checksum %.6g)\n", median(fb_rate, BENCH_ROUNDS),
         median(fb_ratio, BENCH_ROUNDS), simd ? "" : " [no AVX2: batch = fallback]", sink);
  tex_stack_free(st);
}

/* The noise alone: tex_turbulence_n on 64 points against 64 tex_turbulence
 * calls, interleaved rounds; ns per point and octave, medians. */
static void bench_turbulence(int basis, const char *label, int reps)
{
  enum { NP = 64, DEPTH = 2 };
  Tex t = tex_default;
  t.noise_basis = basis, t.noise_depth = DEPTH, t.noise_size = 0.25f;
  float x[NP], y[NP], z[NP], r[NP];
  double sc[BENCH_ROUNDS], bt[BENCH_ROUNDS], ratio[BENCH_ROUNDS], sink = 0.0;
  for (int i = 0; i < NP; i++) x[i] = 0.03f * i, y[i] = 0.7f - 0.02f * i, z[i] = 0.0011f * i * i;
  const long calls = 2000L * reps;
  for (int k = 0; k < BENCH_ROUNDS; k++) {
    double t0 = now();
    for (long c = 0; c < calls; c++) {
      for (int i = 0; i < NP; i++)
        r[i] = tex_turbulence(t.noise_size, x[i], y[i], z[i], DEPTH, 0, basis);
      sink += r[c & (NP - 1)];
      x[c & (NP - 1)] += 1e-3f;
    }
    double t1 = now();
    for (long c = 0; c < calls; c++) {
      tex_turbulence_n(&t, x, y, z, r, NP);
      sink += r[c & (NP - 1)];
      x[c & (NP - 1)] += 1e-3f;
    }
    double t2 = now();
    const double per = 1e9 / ((double)calls * NP * (DEPTH + 1));
    sc[k] = (t1 - t0) * per, bt[k] = (t2 - t1) * per, ratio[k] = sc[k] / bt[k];
  }
  printf("turbulence %s: scalar %.1f ns per point and octave | batch of 64 %.1f ns (x%.2f) "
         "(checksum %.6g)\n", label, median(sc, BENCH_ROUNDS), median(bt, BENCH_ROUNDS),
         median(ratio, BENCH_ROUNDS), sink);
}

static int bench(int full)
{
  sc = RE_scene_new();
  /* demo_clouds-like: layout, structure, shape (tests/c/test_bench_texture.c) */
  const char *names[3] = {"layout", "structure", "shape"};
  int t = RE_scene_add(sc, RE_DATA_TEXTURE, names[0]);
  tstr(t, "type", "CLOUDS"), tset(t, "noise_scale", 0.6), tset(t, "noise_depth", 2);
  t = RE_scene_add(sc, RE_DATA_TEXTURE, names[1]);
  tstr(t, "type", "CLOUDS"), tset(t, "noise_scale", 0.15), tset(t, "noise_depth", 4);
  tstr(t, "noise_type", "HARD_NOISE");
  t = RE_scene_add(sc, RE_DATA_TEXTURE, names[2]);
  tstr(t, "type", "BLEND");
  const int demo = RE_scene_add(sc, RE_DATA_MATERIAL, "demo_clouds");
  const char *blends[3] = {"MIX", "MULTIPLY", "MULTIPLY"};
  for (int s = 0; s < 3; s++) {
    mstr(demo, s, "texture", names[s]);
    mset(demo, s, "map_color", 0);
    mset(demo, s, "map_alpha", 1);
    mstr(demo, s, "blend_type", blends[s]);
  }
  mstr(demo, 2, "mapping_x", "Z");
  mset(demo, 2, "invert", 1);
  int m_blender2, m_improved2, m_improved6, m_perlin2, m_marble, m_stucci, m_sphere, m_voronoi;
  t = one_slot("blender_d2", "CLOUDS", &m_blender2);
  t = one_slot("improved_d2", "CLOUDS", &m_improved2);
  tstr(t, "noise_basis", "IMPROVED_PERLIN"), tset(t, "noise_depth", 2);
  t = one_slot("improved_d6", "CLOUDS", &m_improved6);
  tstr(t, "noise_basis", "IMPROVED_PERLIN"), tset(t, "noise_depth", 6);
  t = one_slot("perlin_d2", "CLOUDS", &m_perlin2);
  tstr(t, "noise_basis", "ORIGINAL_PERLIN"), tset(t, "noise_depth", 2);
  t = one_slot("marble", "MARBLE", &m_marble);
  t = one_slot("stucci", "STUCCI", &m_stucci);
  t = one_slot("sphere", "BLEND", &m_sphere);
  tstr(t, "progression", "SPHERICAL");
  t = one_slot("voronoi", "VORONOI", &m_voronoi);
  if (RE_scene_validate(sc) != RE_OK) {
    printf("FAIL validate: %s\n", RE_scene_error(sc));
    return 1;
  }
  for (int i = 0; i < BENCH_POINTS; i++) { /* a grid over the orco cube */
    TexInput *in = &bench_in[i];
    memset(in, 0, sizeof(*in));
    in->orco[0] = -1.0f + 2.0f * (float)(i % 17) / 17.0f;
    in->orco[1] = -1.0f + 2.0f * (float)((i / 17) % 16) / 16.0f;
    in->orco[2] = -1.0f + 2.0f * (float)(i / 272) / 16.0f;
    for (int k = 0; k < 3; k++) in->glob[k] = 3.0f * in->orco[k];
  }
  const int reps = full ? 8 : 1;
  printf("kernels: %s; %d points per measurement, %d rounds of %d, medians; "
         "CPU time of one thread\n", tex_simd_mode() == TEX_SIMD_AVX2 ? "avx2" : "scalar",
         BENCH_POINTS, BENCH_ROUNDS, reps);
  bench_turbulence(NOISE_BLENDER, "Blender Original", reps);
  bench_turbulence(NOISE_PERLIN, "Original Perlin", reps);
  bench_turbulence(NOISE_IMPROVED, "Improved Perlin", reps);
  bench_stack("demo_clouds stack (Clouds d2 + Clouds d4 hard + Blend -> Alpha)", demo, reps);
  bench_stack("Clouds Blender Original d2", m_blender2, reps);
  bench_stack("Clouds Improved Perlin d2", m_improved2, reps);
  bench_stack("Clouds Improved Perlin d6", m_improved6, reps);
  bench_stack("Clouds Original Perlin d2", m_perlin2, reps);
  bench_stack("Marble (Blender Original d2, sine)", m_marble, reps);
  bench_stack("Stucci (Blender Original)", m_stucci, reps);
  bench_stack("Blend Spherical", m_sphere, reps);
  bench_stack("Voronoi (per-point fallback)", m_voronoi, reps);
  RE_scene_free(sc);
  return 0;
}

/* ---------------------------------------------------------------- renders */

#define RENDER_ROUNDS_MAX 15

static double now_process(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts); /* the render's worker threads too */
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}
static double now_wall(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Every pass of `re` concatenated (malloc'd), its length in *r_n floats. */
static float *render_passes(const RE_Render *re, size_t *r_n)
{
  size_t n = 0;
  const size_t pix = (size_t)RE_render_width(re) * (size_t)RE_render_height(re);
  for (int i = 0; i < RE_render_pass_count(re); i++) {
    int ch;
    RE_render_pass(re, RE_render_pass_name(re, i), &ch);
    n += pix * (size_t)ch;
  }
  float *all = malloc(sizeof(float) * (n ? n : 1)), *p = all;
  for (int i = 0; i < RE_render_pass_count(re); i++) {
    int ch;
    const float *px = RE_render_pass(re, RE_render_pass_name(re, i), &ch);
    memcpy(p, px, sizeof(float) * pix * (size_t)ch);
    p += pix * (size_t)ch;
  }
  *r_n = n;
  return all;
}

/* One scene file: `rounds` renders per kernel mode (0 AVX2, 1 fallback). */
static int bench_render(const char *path, int percent, int threads, int rounds, int light_cache)
{
  RE_Scene *scene;
  char err[512];
  if (RE_scenefile_read(path, &scene, err, sizeof(err)) != RE_OK) {
    printf("FAIL reading %s: %s\n", path, err);
    return 1;
  }
  if (percent > 0) RE_scene_set_float(scene, RE_DATA_SETTINGS, 0, "percentage", percent);
  RE_scene_set_float(scene, RE_DATA_SETTINGS, 0, "threads", threads);
  if (light_cache) RE_scene_set_float(scene, RE_DATA_SETTINGS, 0, "use_light_cache", 1);
  double cpu[2][RENDER_ROUNDS_MAX], wall[2][RENDER_ROUNDS_MAX], rc[RENDER_ROUNDS_MAX],
      rw[RENDER_ROUNDS_MAX];
  float *first[2] = {NULL, NULL};
  size_t nfirst = 0;
  int same = 1, w = 0, h = 0, passes = 0;
  RE_Stats st[2];
  for (int r = 0; r < rounds; r++) {
    for (int j = 0; j < 2; j++) {
      const int mode = r % 2 ? 1 - j : j;
      tex_simd_set_mode(mode ? TEX_SIMD_SCALAR : TEX_SIMD_AUTO);
      const double c0 = now_process(), w0 = now_wall();
      RE_Render *re = RE_render_new(scene, NULL);
      if (!re || RE_render_frame(re, NULL) != RE_OK) {
        printf("FAIL rendering %s: %s\n", path, re ? RE_render_error(re) : RE_scene_error(scene));
        RE_render_free(re);
        RE_scene_free(scene);
        return 1;
      }
      cpu[mode][r] = now_process() - c0, wall[mode][r] = now_wall() - w0;
      size_t n;
      float *img = render_passes(re, &n);
      RE_render_stats(re, &st[mode]);
      w = RE_render_width(re), h = RE_render_height(re), passes = RE_render_pass_count(re);
      if (!first[mode]) first[mode] = img, nfirst = n;
      else {
        same = same && n == nfirst && memcmp(img, first[mode], sizeof(float) * n) == 0;
        free(img);
      }
      RE_render_free(re);
    }
    rc[r] = cpu[1][r] / cpu[0][r], rw[r] = wall[1][r] / wall[0][r];
  }
  tex_simd_set_mode(TEX_SIMD_AUTO);
  same = same && memcmp(first[0], first[1], sizeof(float) * nfirst) == 0;
  const int evals_same = st[0].texture_evals == st[1].texture_evals;
  const char *name = strrchr(path, '/') ? strrchr(path, '/') + 1 : path;
  printf("render %s%s %dx%d threads %d: avx2 CPU %.3f s (wall %.3f s) | fallback CPU %.3f s "
         "(wall %.3f s) | speed-up x%.2f CPU, x%.2f wall (medians of %d pairs) | images "
         "identical: %s (%d passes) | texture evals %llu%s\n",
         name, light_cache ? " (light cache)" : "", w, h, threads, median(cpu[0], rounds), median(wall[0], rounds),
         median(cpu[1], rounds), median(wall[1], rounds), median(rc, rounds), median(rw, rounds),
         rounds, same ? "yes" : "NO", passes, (unsigned long long)st[0].texture_evals,
         evals_same ? "" : " (DIFFER between modes)");
  free(first[0]);
  free(first[1]);
  RE_scene_free(scene);
  return same && evals_same ? 0 : 1;
}

static int bench_renders(int argc, char **argv)
{
  int percent = 0, threads = 1, rounds = 5, light_cache = 0, fail = 0;
  printf("kernels: %s; each render timed from RE_render_new to the end of RE_render_frame\n",
         tex_simd_mode() == TEX_SIMD_AVX2 ? "avx2" : "scalar (no AVX2: both modes the same)");
  for (int i = 2; i < argc; i++) {
    if (strcmp(argv[i], "--percent") == 0 && i + 1 < argc) percent = atoi(argv[++i]);
    else if (strcmp(argv[i], "--threads") == 0 && i + 1 < argc) threads = atoi(argv[++i]);
    else if (strcmp(argv[i], "--rounds") == 0 && i + 1 < argc) {
      rounds = atoi(argv[++i]);
      if (rounds < 1) rounds = 1;
      if (rounds > RENDER_ROUNDS_MAX) rounds = RENDER_ROUNDS_MAX;
    }
    else if (strcmp(argv[i], "--light-cache") == 0) light_cache = 1;
    else fail |= bench_render(argv[i], percent, threads, rounds, light_cache);
  }
  return fail;
}

int main(int argc, char **argv)
{
  sc = RE_scene_new();
  const int t = RE_scene_add(sc, RE_DATA_TEXTURE, "defaults");
  tex_default = *(const Tex *)scene_data(sc, RE_DATA_TEXTURE, t);
  RE_scene_free(sc);
  if (argc > 1 && strcmp(argv[1], "--bench-render") == 0) return bench_renders(argc, argv);
  if (argc > 1 && strcmp(argv[1], "--bench") == 0) return bench(1);
  if (argc > 1 && strcmp(argv[1], "--bench-quick") == 0) return bench(0);
  const int nstacks = argc > 1 ? atoi(argv[1]) : 3000;
  const int forced = argc > 2 && strcmp(argv[2], "--scalar") == 0;
  if (forced) tex_simd_set_mode(TEX_SIMD_SCALAR);
  test_dispatch(forced);
  test_noise(20000, "run-time kernels");
  test_stacks(nstacks, "run-time kernels");
  const int old = tex_simd_set_mode(TEX_SIMD_SCALAR);
  test_noise(2000, "forced fallback");
  test_stacks(nstacks / 3, "forced fallback");
  tex_simd_set_mode(old);
  return ctest_finish();
}
