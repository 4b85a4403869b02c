/* SPDX-License-Identifier: GPL-2.0-or-later
 * biclouds_bench_clouds: the figures of the Cloud material (docs/benchmarks.md "Clouds").
 *   biclouds_bench_clouds [--quick] [--runs N] [--images PREFIX]
 * Measured side by side in one run, repetitions interleaved, medians printed:
 *  1. renderer cost per volume sample (time / volume_samples) of a cloud lit by
 *     one sun without shadows, against the bare texture stack (tex_stack_eval_n in the
 *     renderer's batches of 16, at as many random points in the cloud): the overhead in %;
 *  2. volume samples per second (1 thread, all threads), lit and shadow-march
 *     samples per second with the sun's sharp shadows on (the cloud shadows itself);
 *  3. a surface-only scene rendered (a) with use_clouds off, (b) with use_clouds
 *     on and a Cloud object off every camera and shadow ray: time ratio b / a,
 *     b's cloud counters (all 0) and the image difference (0); and (c) use_clouds
 *     off with the same Cloud object, which parts the extra geometry (c / a)
 *     from the cloud code (b / c).
 * --quick: tiny images and one run (for tests/test_bench_clouds.py);
 * --images PREFIX: write the last run's images as PREFIX<scene>.png to look at;
 * --profile N: render only the cloud scene N times (to run under perf). */
#include <math.h>
#include <pthread.h>
#include <sched.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "RE_imageio.h"
#include "RE_render.h"
#include "RE_scene.h"
#include "texture.h"

/* Repetitions of the full run: the median of 5 shrugs off two disturbed runs
 * on the shared machine. */
#define RUNS_DEFAULT 5
#define RUNS_MAX 15
/* Random points the bare stack is evaluated at, reused in turn: 3 MB of inputs,
 * read in order, so fetching them costs next to nothing against a 400 ns stack. */
#define BARE_POINTS (1 << 16)
/* The machine's load changes within seconds: each figure compared is measured
 * in short pairs (25-100 ms each side: the overhead pairs' scene is 64 x 48,
 * 250 k samples; at 32 x 24, 6 ms a side, their quartiles spread from 20 % to
 * 43 %) back to back, in alternating order,
 * this many pairs per run (triples a, b, c for the surface scenes, each first
 * in turn), and the median of the pairs' ratios is printed. */
#define OVERHEAD_PAIRS 24
#define SURFACE_PAIRS 3
/* The speed-up from 1 thread to all: pairs of renders long enough (~0.1 s
 * on two threads) that starting the threads and the last tile weigh little. */
#define THREAD_PAIRS 6
#define PAIRS_MAX 24
_Static_assert(OVERHEAD_PAIRS <= PAIRS_MAX && SURFACE_PAIRS <= PAIRS_MAX &&
                   THREAD_PAIRS <= PAIRS_MAX, "pair arrays");
/* The goal for the renderer's overhead over the bare stack. */
#define OVERHEAD_GOAL_PERCENT 25.0

static double now_wall(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* CPU time of the whole process: the render's worker threads and this one
 * (the calling thread sleeps on a condition variable while workers run). */
static double now_cpu(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Run this process's threads (and those it starts) on CPU `cpu` only, or on
 * every CPU with cpu < 0.  The overhead pairs compare a render's worker
 * thread with the bare stack on the calling thread: on one CPU both run on
 * the same core, whose speed a virtual machine's host may change from the
 * other's (measured: pair ratios spread twice as wide unpinned). */
static void pin_to(int cpu, int cpus)
{
  cpu_set_t set;
  CPU_ZERO(&set);
  for (int c = 0; c < cpus; c++) {
    if (cpu < 0 || c == cpu) CPU_SET(c, &set);
  }
  sched_setaffinity(0, sizeof(set), &set);
}

static double load_average(void)
{
  double l = -1.0;
  FILE *f = fopen("/proc/loadavg", "r");
  if (f) {
    if (fscanf(f, "%lf", &l) != 1) l = -1.0;
    fclose(f);
  }
  return l;
}

/* ------------------------------------------------------------ scene parts */

/* Object/camera/lamp matrix at `eye` whose local -Z looks at `target` and
 * whose local +Y leans to world +Z (row-major, axes in the columns). */
static void look_at(float m[16], const float eye[3], const float target[3])
{
  float f[3] = {target[0] - eye[0], target[1] - eye[1], target[2] - eye[2]};
  const float lf = sqrtf(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
  for (int k = 0; k < 3; k++) f[k] /= lf;
  /* up: world +Z, or +Y when looking straight up or down */
  const int vertical = fabsf(f[2]) > 0.999f;
  const float up[3] = {0.0f, vertical ? 1.0f : 0.0f, vertical ? 0.0f : 1.0f};
  /* x = f cross up, y = x cross f, z = -f */
  float x[3] = {f[1] * up[2] - f[2] * up[1], f[2] * up[0] - f[0] * up[2], f[0] * up[1] - f[1] * up[0]};
  const float lx = sqrtf(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
  for (int k = 0; k < 3; k++) x[k] /= lx;
  const float y[3] = {x[1] * f[2] - x[2] * f[1], x[2] * f[0] - x[0] * f[2], x[0] * f[1] - x[1] * f[0]};
  for (int r = 0; r < 3; r++) {
    m[4 * r + 0] = x[r];
    m[4 * r + 1] = y[r];
    m[4 * r + 2] = -f[r];
    m[4 * r + 3] = eye[r];
  }
  m[12] = m[13] = m[14] = 0.0f;
  m[15] = 1.0f;
}

static void translation(float m[16], float x, float y, float z)
{
  memset(m, 0, 16 * sizeof(float));
  m[0] = m[5] = m[10] = m[15] = 1.0f;
  m[3] = x, m[7] = y, m[11] = z;
}

/* A closed cube of half size s, faces counter-clockwise seen from outside. */
static void add_cube_mesh(RE_Scene *sc, const char *name, float s)
{
  const float v[24] = {-s, -s, -s, s, -s, -s, s, s, -s, -s, s, -s,
                       -s, -s, s,  s, -s, s,  s, s, s,  -s, s, s};
  const int quads[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                           {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  int t[36];
  for (int q = 0; q < 6; q++) {
    const int *a = quads[q];
    const int tri[6] = {a[0], a[1], a[2], a[0], a[2], a[3]};
    memcpy(&t[6 * q], tri, sizeof(tri));
  }
  RE_scene_set_mesh(sc, RE_scene_add(sc, RE_DATA_MESH, name), 8, v, 12, t, NULL);
}

/* A UV sphere of radius r: seg segments, rings rings. */
static void add_sphere_mesh(RE_Scene *sc, const char *name, float r, int seg, int rings)
{
  const int nv = 2 + (rings - 1) * seg, nt = 2 * seg * (rings - 1);
  float *v = malloc(sizeof(float) * 3 * (size_t)nv);
  int *t = malloc(sizeof(int) * 3 * (size_t)nt);
  int k = 0, n = 0;
  v[k++] = 0.0f, v[k++] = 0.0f, v[k++] = r;
  for (int i = 1; i < rings; i++) {
    for (int j = 0; j < seg; j++) {
      const double th = M_PI * i / rings, ph = 2.0 * M_PI * j / seg;
      v[k++] = (float)(r * sin(th) * cos(ph));
      v[k++] = (float)(r * sin(th) * sin(ph));
      v[k++] = (float)(r * cos(th));
    }
  }
  v[k++] = 0.0f, v[k++] = 0.0f, v[k++] = -r;
  for (int j = 0; j < seg; j++) t[n++] = 0, t[n++] = 1 + j, t[n++] = 1 + (j + 1) % seg;
  for (int i = 0; i < rings - 2; i++) {
    for (int j = 0; j < seg; j++) {
      const int a = 1 + i * seg + j, b = a + seg, a1 = 1 + i * seg + (j + 1) % seg, b1 = a1 + seg;
      t[n++] = a, t[n++] = b, t[n++] = b1, t[n++] = a, t[n++] = b1, t[n++] = a1;
    }
  }
  const int last = 1 + (rings - 2) * seg;
  for (int j = 0; j < seg; j++) t[n++] = last + j, t[n++] = nv - 1, t[n++] = last + (j + 1) % seg;
  RE_scene_set_mesh(sc, RE_scene_add(sc, RE_DATA_MESH, name), nv, v, nt, t, NULL);
  free(v);
  free(t);
}

static int add_object(RE_Scene *sc, const char *name, const char *mesh, const char *material,
                      const float m[16])
{
  const int ob = RE_scene_add(sc, RE_DATA_OBJECT, name);
  RE_scene_set_string(sc, RE_DATA_OBJECT, ob, "mesh", mesh);
  RE_scene_set_floatv(sc, RE_DATA_OBJECT, ob, "matrix", m, 16);
  RE_scene_set_object_materials(sc, ob, 1, &material);
  return ob;
}

static void add_sun(RE_Scene *sc, const float toward[3], int shadow)
{
  const int la = RE_scene_add(sc, RE_DATA_LAMP, "Sun");
  RE_scene_set_string(sc, RE_DATA_LAMP, la, "type", "SUN");
  const float eye[3] = {0.0f, 0.0f, 0.0f};
  float m[16];
  look_at(m, eye, toward);
  RE_scene_set_floatv(sc, RE_DATA_LAMP, la, "matrix", m, 16);
  RE_scene_set_float(sc, RE_DATA_LAMP, la, "use_shadow", shadow);
  RE_scene_set_float(sc, RE_DATA_LAMP, la, "shadow_soft_size", 0.0); /* sharp: one ray */
}

static void set_camera(RE_Scene *sc, const float eye[3], const float target[3])
{
  float m[16];
  look_at(m, eye, target);
  RE_scene_set_floatv(sc, RE_DATA_CAMERA, 0, "matrix", m, 16);
}

static void settings(RE_Scene *sc, int w, int h, int threads, int clouds)
{
  RE_scene_set_float(sc, RE_DATA_SETTINGS, 0, "resolution_x", w);
  RE_scene_set_float(sc, RE_DATA_SETTINGS, 0, "resolution_y", h);
  RE_scene_set_float(sc, RE_DATA_SETTINGS, 0, "threads", threads);
  RE_scene_set_float(sc, RE_DATA_SETTINGS, 0, "use_clouds", clouds);
  /* 16-pixel tiles: enough tiles that two threads share the cloud evenly */
  RE_scene_set_float(sc, RE_DATA_SETTINGS, 0, "tile_x", 16);
  RE_scene_set_float(sc, RE_DATA_SETTINGS, 0, "tile_y", 16);
}

/* The demo_clouds-like stack of the texture benchmark (tests/c/test_bench_texture.c,
 * docs/benchmarks.md "Texture stack"): Clouds (size 0.6, depth 2) Mix to Alpha,
 * Clouds (size 0.15, depth 4, hard) Multiply to Alpha, Blend along Z, Neg,
 * Multiply to Alpha; on a Cloud material.  Returns the material id. */
static int add_demo_clouds_material(RE_Scene *sc, const char *name, float samp_step,
                                    float shad_step)
{
  const int t1 = RE_scene_add(sc, RE_DATA_TEXTURE, "layout");
  RE_scene_set_string(sc, RE_DATA_TEXTURE, t1, "type", "CLOUDS");
  RE_scene_set_float(sc, RE_DATA_TEXTURE, t1, "noise_scale", 0.6);
  RE_scene_set_float(sc, RE_DATA_TEXTURE, t1, "noise_depth", 2);
  const int t2 = RE_scene_add(sc, RE_DATA_TEXTURE, "structure");
  RE_scene_set_string(sc, RE_DATA_TEXTURE, t2, "type", "CLOUDS");
  RE_scene_set_float(sc, RE_DATA_TEXTURE, t2, "noise_scale", 0.15);
  RE_scene_set_float(sc, RE_DATA_TEXTURE, t2, "noise_depth", 4);
  RE_scene_set_string(sc, RE_DATA_TEXTURE, t2, "noise_type", "HARD_NOISE");
  const int t3 = RE_scene_add(sc, RE_DATA_TEXTURE, "shape");
  RE_scene_set_string(sc, RE_DATA_TEXTURE, t3, "type", "BLEND");
  const int m = RE_scene_add(sc, RE_DATA_MATERIAL, name);
  RE_scene_set_string(sc, RE_DATA_MATERIAL, m, "type", "CLOUD");
  RE_scene_set_float(sc, RE_DATA_MATERIAL, m, "samp_step", samp_step);
  RE_scene_set_float(sc, RE_DATA_MATERIAL, m, "shad_step", shad_step);
  const char *names[3] = {"layout", "structure", "shape"};
  const char *blends[3] = {"MIX", "MULTIPLY", "MULTIPLY"};
  if (getenv("STEP")) RE_scene_set_float(sc, RE_DATA_MATERIAL, m, "samp_step", atof(getenv("STEP")));
  for (int s = 0; s < (getenv("FLAT") ? 0 : 3); s++) {
    const int id = m * RE_MAX_MTEX + s;
    RE_scene_set_string(sc, RE_DATA_MTEX, id, "texture", names[s]);
    RE_scene_set_float(sc, RE_DATA_MTEX, id, "map_color", 0);
    RE_scene_set_float(sc, RE_DATA_MTEX, id, "map_alpha", 1);
    RE_scene_set_string(sc, RE_DATA_MTEX, id, "blend_type", blends[s]);
  }
  if (!getenv("FLAT")) {
  RE_scene_set_string(sc, RE_DATA_MTEX, m * RE_MAX_MTEX + 2, "mapping_x", "Z");
  RE_scene_set_float(sc, RE_DATA_MTEX, m * RE_MAX_MTEX + 2, "invert", 1);}
  return m;
}

/* Cloud scene: a 2 x 2 x 2 cube of the demo_clouds medium filling the view
 * (every camera ray crosses it), one sun from above and the side. */
#define CLOUD_HALF 1.0f
#define CLOUD_SAMP_STEP 0.02f /* ~100 samples per camera ray: per-ray costs amortised */
#define CLOUD_SHAD_STEP 0.1f  /* the default ShadStep */

static RE_Scene *cloud_scene(int w, int h, int threads, int shadows, int *r_material)
{
  RE_Scene *sc = RE_scene_new();
  settings(sc, w, h, threads, 1);
  const float eye[3] = {0.0f, -3.5f, 0.0f}, target[3] = {0.0f, 0.0f, 0.0f};
  set_camera(sc, eye, target);
  *r_material = add_demo_clouds_material(sc, "demo_clouds", CLOUD_SAMP_STEP, CLOUD_SHAD_STEP);
  add_cube_mesh(sc, "Cube", CLOUD_HALF);
  float m[16];
  translation(m, 0.0f, 0.0f, 0.0f);
  add_object(sc, "Cloud", "Cube", "demo_clouds", m);
  const float toward[3] = {0.6f, 0.4f, -1.0f};
  add_sun(sc, toward, shadows);
  return sc;
}

/* Surface scene: five UV spheres on a plane under a sun with sharp shadows,
 * seen from above; with_cloud adds a demo_clouds cube behind the camera, where
 * no camera ray (they go +Y) and no shadow ray (toward the sun, +Y too) reaches it. */
static RE_Scene *surface_scene(int w, int h, int with_cloud, int use_clouds)
{
  RE_Scene *sc = RE_scene_new();
  settings(sc, w, h, 1, use_clouds);
  const float eye[3] = {0.0f, -6.0f, 3.0f}, target[3] = {0.0f, 0.0f, 0.3f};
  set_camera(sc, eye, target);
  const int mat = RE_scene_add(sc, RE_DATA_MATERIAL, "Surface");
  const float col[3] = {0.8f, 0.7f, 0.6f};
  RE_scene_set_floatv(sc, RE_DATA_MATERIAL, mat, "color", col, 3);
  RE_scene_set_float(sc, RE_DATA_MATERIAL, mat, "spec", 0.5);
  const float quad[12] = {-10, -10, 0, 10, -10, 0, 10, 10, 0, -10, 10, 0};
  const int tris[6] = {0, 1, 2, 0, 2, 3};
  RE_scene_set_mesh(sc, RE_scene_add(sc, RE_DATA_MESH, "Plane"), 4, quad, 2, tris, NULL);
  add_sphere_mesh(sc, "Sphere", 0.5f, 32, 16);
  float m[16];
  translation(m, 0.0f, 0.0f, 0.0f);
  add_object(sc, "Plane", "Plane", "Surface", m);
  for (int i = 0; i < 5; i++) {
    char name[24];
    snprintf(name, sizeof(name), "Sphere%d", i);
    translation(m, -2.0f + 1.0f * i, 0.6f * (i % 2), 0.5f);
    add_object(sc, name, "Sphere", "Surface", m);
  }
  const float toward[3] = {0.8f, -0.4f, -1.5f}; /* shadow rays go toward the sun: +Y, up */
  add_sun(sc, toward, 1);
  if (with_cloud) {
    add_demo_clouds_material(sc, "demo_clouds", CLOUD_SAMP_STEP, CLOUD_SHAD_STEP);
    add_cube_mesh(sc, "Cube", CLOUD_HALF);
    translation(m, 0.0f, -20.0f, 2.0f);
    add_object(sc, "Cloud", "Cube", "demo_clouds", m);
  }
  return sc;
}

/* ---------------------------------------------------------------- running */

typedef struct Run {
  RE_Stats st;
  double wall; /* time_render */
  double cpu;  /* process CPU seconds of RE_render_frame */
} Run;

static RE_Render *prepare(RE_Scene *sc, const char *what)
{
  RE_Render *re = RE_render_new(sc, NULL);
  if (!re) {
    fprintf(stderr, "%s: %s\n", what, RE_scene_error(sc));
    exit(1);
  }
  for (int i = 0; i < RE_scene_warning_count(sc); i++) {
    printf("warning (%s): %s\n", what, RE_scene_warning(sc, i));
  }
  return re;
}

static Run render(RE_Render *re)
{
  Run r;
  const double c0 = now_cpu();
  if (RE_render_frame(re, NULL) != RE_OK) {
    fprintf(stderr, "render failed: %s\n", RE_render_error(re));
    exit(1);
  }
  r.cpu = now_cpu() - c0;
  RE_render_stats(re, &r.st);
  r.wall = r.st.time_render;
  return r;
}

/* Random points uniform in the cloud cube: Orco = object = world coordinates
 * (identity matrix, auto texture space of a cube of half size 1). */
static TexInput *bare_points(void)
{
  TexInput *in = calloc(BARE_POINTS, sizeof(TexInput));
  unsigned s = 2463534242u;
  for (int i = 0; i < BARE_POINTS; i++) {
    for (int k = 0; k < 3; k++) {
      s ^= s << 13, s ^= s >> 17, s ^= s << 5; /* xorshift32 */
      in[i].orco[k] = CLOUD_HALF * (2.0f * (float)(s >> 8) / 16777216.0f - 1.0f);
      in[i].glob[k] = in[i].orco[k];
    }
  }
  return in;
}

typedef struct Bare {
  double wall, cpu, mean_alpha;
} Bare;

/* The renderer evaluates its march samples in batches of this many
 * (clouds.c); the bare stack is timed the same way, so the overhead compares
 * like with like. */
#define BARE_BATCH 16

/* n evaluations of the stack through tex_stack_eval_n in batches of
 * BARE_BATCH, the channels started from the material's own values as the
 * renderer starts them. */
static Bare bare_stack(const TexStack *st, const Material *ma, const TexInput *pts, uint64_t n)
{
  Bare b;
  double sum = 0.0;
  TexChannels ch[BARE_BATCH];
  const double w0 = now_wall(), c0 = now_cpu();
  for (uint64_t i = 0; i < n; i += BARE_BATCH) {
    const int m = n - i < BARE_BATCH ? (int)(n - i) : BARE_BATCH;
    const uint64_t at = i & (BARE_POINTS - 1);
    for (int j = 0; j < m; j++) {
      ch[j] = (TexChannels){{ma->color[0], ma->color[1], ma->color[2]}, ma->alpha, ma->emit,
                            ma->ref, ma->spec, (float)ma->hard, ma->amb};
    }
    tex_stack_eval_n(st, &pts[at], ch, m);
    for (int j = 0; j < m; j++) sum += ch[j].alpha;
  }
  b.cpu = now_cpu() - c0;
  b.wall = now_wall() - w0;
  b.mean_alpha = n ? sum / (double)n : 0.0;
  return b;
}

/* The machine's own scaling, the control of the thread pairs: the bare stack
 * over n points on this thread alone, then on `threads` threads at once, each
 * the same n points.  No tiles, no queue, nothing shared but the read-only
 * stack: threads x wall(1) / wall(all) is what the extra cores give this
 * work here, and the CPU time per unit of work, all / 1, how much slower each
 * core runs while the others do. */
typedef struct ControlJob {
  const TexStack *st;
  const Material *ma;
  const TexInput *pts;
  uint64_t n;
} ControlJob;

static void *control_thread(void *arg)
{
  const ControlJob *j = arg;
  bare_stack(j->st, j->ma, j->pts, j->n);
  return NULL;
}

#define CONTROL_THREADS_MAX 64

static void machine_control(const TexStack *st, const Material *ma, const TexInput *pts,
                            uint64_t n, int threads, double *r_speedup, double *r_cpu)
{
  if (threads > CONTROL_THREADS_MAX) threads = CONTROL_THREADS_MAX;
  const double w0 = now_wall(), c0 = now_cpu();
  bare_stack(st, ma, pts, n);
  const double w1 = now_wall() - w0, c1 = now_cpu() - c0;
  const ControlJob job = {st, ma, pts, n};
  pthread_t tid[CONTROL_THREADS_MAX];
  int started = 0;
  const double w2 = now_wall(), c2 = now_cpu();
  for (int i = 0; i < threads; i++) {
    if (pthread_create(&tid[i], NULL, control_thread, (void *)&job) != 0) break;
    started++;
  }
  for (int i = 0; i < started; i++) pthread_join(tid[i], NULL);
  const double wn = now_wall() - w2, cn = now_cpu() - c2;
  *r_speedup = started > 0 ? started * w1 / wn : 0.0;
  *r_cpu = started > 0 ? cn / (started * c1) : 0.0;
}

static int cmp_double(const void *a, const void *b)
{
  const double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : (x > y);
}

static double median(const double *v, int n)
{
  double s[RUNS_MAX * PAIRS_MAX];
  memcpy(s, v, sizeof(double) * (size_t)n);
  qsort(s, (size_t)n, sizeof(double), cmp_double);
  return n % 2 ? s[n / 2] : 0.5 * (s[n / 2 - 1] + s[n / 2]);
}

/* The q-quantile of n values (linear between the sorted neighbours). */
static double quantile(const double *v, int n, double q)
{
  double s[RUNS_MAX * PAIRS_MAX];
  memcpy(s, v, sizeof(double) * (size_t)n);
  qsort(s, (size_t)n, sizeof(double), cmp_double);
  const double x = q * (n - 1);
  const int i = (int)x;
  return i + 1 < n ? s[i] + (x - i) * (s[i + 1] - s[i]) : s[n - 1];
}

/* Least of n values: noise on a shared machine only adds time, so the best
 * times of two codes compare them too. */
static double least(const double *v, int n)
{
  double m = v[0];
  for (int i = 1; i < n; i++) m = v[i] < m ? v[i] : m;
  return m;
}

static void print_counters(const char *what, const RE_Stats *s)
{
  printf("counters %s: threads=%d camera_samples=%llu cloud_segments=%llu volume_samples=%llu "
         "lit_samples=%llu empty_samples_skipped=%llu texture_evals=%llu shadow_rays=%llu "
         "shadow_march_samples=%llu surface_shades=%llu\n",
         what, s->threads, (unsigned long long)s->camera_samples,
         (unsigned long long)s->cloud_segments, (unsigned long long)s->volume_samples,
         (unsigned long long)s->lit_samples, (unsigned long long)s->empty_samples_skipped,
         (unsigned long long)s->texture_evals, (unsigned long long)s->shadow_rays,
         (unsigned long long)s->shadow_march_samples, (unsigned long long)s->surface_shades);
}

static double image_max_diff(const RE_Render *a, const RE_Render *b)
{
  int ca, cb;
  const float *pa = RE_render_pass(a, "Combined", &ca), *pb = RE_render_pass(b, "Combined", &cb);
  const size_t n = (size_t)RE_render_width(a) * (size_t)RE_render_height(a) * (size_t)ca;
  double d = 0.0;
  for (size_t i = 0; i < n; i++) {
    const double e = fabs((double)pa[i] - (double)pb[i]);
    if (!(e <= d)) d = e; /* a NaN shows as NaN */
  }
  return d;
}

int main(int argc, char **argv)
{
  int quick = 0, runs = RUNS_DEFAULT, profile = 0;
  const char *images = NULL;
  for (int i = 1; i < argc; i++) {
    if (strcmp(argv[i], "--quick") == 0) quick = 1, runs = 1;
    else if (strcmp(argv[i], "--runs") == 0 && i + 1 < argc) runs = atoi(argv[++i]);
    else if (strcmp(argv[i], "--images") == 0 && i + 1 < argc) images = argv[++i];
    else if (strcmp(argv[i], "--profile") == 0 && i + 1 < argc) profile = atoi(argv[++i]);
    else {
      fprintf(stderr, "usage: %s [--quick] [--runs N] [--images PREFIX] [--profile N]\n",
              argv[0]);
      return 2;
    }
  }
  if (runs < 1) runs = 1;
  if (runs > RUNS_MAX) runs = RUNS_MAX;
  const int cpus = (int)sysconf(_SC_NPROCESSORS_ONLN);
  /* image sizes: 0.2 to 1 s per render on one thread of the development machine */
  const int cw = quick ? 32 : 80, ch = quick ? 24 : 60; /* cloud, no shadows */
  /* the overhead pairs: the same view, smaller, so a pair lasts ~30 ms */
  const int ow_px = quick ? 16 : 64, oh_px = quick ? 12 : 48;
  const int sw = quick ? 16 : 64, sh = quick ? 12 : 48;   /* cloud with shadows */
  const int tw = quick ? 32 : 160, th = quick ? 24 : 120; /* thread scaling */
  const int pw = quick ? 64 : 480, ph = quick ? 48 : 360; /* surfaces */
  if (profile > 0) {
    int mat;
    RE_Scene *sc = cloud_scene(cw, ch, 1, 0, &mat);
    RE_Render *re = prepare(sc, "cloud");
    double cpu = 0.0;
    uint64_t vs = 0;
    for (int i = 0; i < profile; i++) {
      const Run r = render(re);
      cpu += r.cpu;
      vs += r.st.volume_samples;
    }
    const Material *ma = scene_data(sc, RE_DATA_MATERIAL, mat);
    int failed;
    TexStack *stack = tex_stack_compile(sc, ma, &failed);
    TexInput *pts = bare_points();
    const Bare b = stack ? bare_stack(stack, ma, pts, vs) : (Bare){0, 0, 0};
    printf("per camera ray: %.1f ns, %.2f samples\n", 1e9 * cpu / (profile * 4800.0), vs / (profile * 4800.0));
    printf("profile: %d renders of the cloud scene, %.1f ns CPU per volume sample; bare stack "
           "%.1f ns CPU\n",
           profile, 1e9 * cpu / (double)vs, 1e9 * b.cpu / (double)vs);
    free(pts);
    tex_stack_free(stack);
    RE_render_free(re);
    RE_scene_free(sc);
    return 0;
  }
  printf("machine: %d cpus, load average %.2f; %d run%s, medians\n", cpus, load_average(), runs,
         runs > 1 ? "s" : "");

  int mat, mat2;
  RE_Scene *sc_c1 = cloud_scene(cw, ch, 1, 0, &mat), *sc_cn = cloud_scene(cw, ch, 0, 0, &mat2);
  RE_Scene *sc_o = cloud_scene(ow_px, oh_px, 1, 0, &mat2);
  RE_Scene *sc_s1 = cloud_scene(sw, sh, 1, 1, &mat2), *sc_sn = cloud_scene(sw, sh, 0, 1, &mat2);
  RE_Scene *sc_a = surface_scene(pw, ph, 0, 0), *sc_b = surface_scene(pw, ph, 1, 1);
  RE_Scene *sc_x = surface_scene(pw, ph, 1, 0);
  RE_Render *c1 = prepare(sc_c1, "cloud"), *cn = prepare(sc_cn, "cloud");
  RE_Render *o1 = prepare(sc_o, "cloud overhead");
  RE_Scene *sc_t1 = cloud_scene(tw, th, 1, 0, &mat2), *sc_tn = cloud_scene(tw, th, 0, 0, &mat2);
  RE_Render *t1 = prepare(sc_t1, "thread scaling"), *tn = prepare(sc_tn, "thread scaling");
  RE_Render *s1 = prepare(sc_s1, "cloud shadows"), *sn = prepare(sc_sn, "cloud shadows");
  RE_Render *pa = prepare(sc_a, "surface a"), *pb = prepare(sc_b, "surface b");
  RE_Render *px = prepare(sc_x, "surface c");
  int failed;
  const Material *ma = scene_data(sc_c1, RE_DATA_MATERIAL, mat);
  TexStack *stack = tex_stack_compile(sc_c1, ma, &failed);
  TexInput *pts = bare_points();
  if (!stack || !pts) {
    fprintf(stderr, "stack: %s\n", failed ? RE_scene_error(sc_c1) : "no slot compiled");
    return 1;
  }

  /* warm-up: page in code and tables, settle the CPU clock */
  render(c1);
  render(pa);
  render(pb);
  render(px);

  enum { N = RUNS_MAX * PAIRS_MAX };
  double ns_wall[N], ns_cpu[N], bare_wall[N], bare_cpu[N], ovh_wall[N], ovh_cpu[N];
  double vs1[N], vs1c[N], vsn[RUNS_MAX], speedup[N], cpu_more[N], ctl_speedup[N], ctl_cpu[N];
  double lit1[RUNS_MAX], litn[RUNS_MAX], sm1[RUNS_MAX], smn[RUNS_MAX];
  double lit1c[RUNS_MAX], sm1c[RUNS_MAX];
  double ta[RUNS_MAX * SURFACE_PAIRS], tb[RUNS_MAX * SURFACE_PAIRS];
  double ratio[RUNS_MAX * SURFACE_PAIRS], ratio_cpu[RUNS_MAX * SURFACE_PAIRS];
  double ca[RUNS_MAX * SURFACE_PAIRS], cb[RUNS_MAX * SURFACE_PAIRS], cx[RUNS_MAX * SURFACE_PAIRS];
  double ratio_ca[RUNS_MAX * SURFACE_PAIRS], ratio_bc[RUNS_MAX * SURFACE_PAIRS];
  Run rc1, rcn, rs1, rsn, ra, rb, rx, rt1, rtn;
  uint64_t bare_n = 0;
  Bare bare;
  for (int r = 0; r < runs; r++) {
    pin_to(0, cpus);
    Run ro = render(o1); /* a first render: the pairs below start settled */
    for (int i = 0; i < OVERHEAD_PAIRS; i++) {
      const int k = r * OVERHEAD_PAIRS + i;
      /* the bare stack evaluates as many points as the render took samples:
       * the counts do not change from one render of a scene to the next */
      if (k % 2) bare = bare_stack(stack, ma, pts, ro.st.volume_samples), ro = render(o1);
      else ro = render(o1), bare = bare_stack(stack, ma, pts, ro.st.volume_samples);
      const double vs = (double)ro.st.volume_samples;
      bare_n = ro.st.volume_samples;
      ns_wall[k] = 1e9 * ro.wall / vs;
      ns_cpu[k] = 1e9 * ro.cpu / vs;
      bare_wall[k] = 1e9 * bare.wall / vs;
      bare_cpu[k] = 1e9 * bare.cpu / vs;
      ovh_wall[k] = 100.0 * (ns_wall[k] / bare_wall[k] - 1.0);
      ovh_cpu[k] = 100.0 * (ns_cpu[k] / bare_cpu[k] - 1.0);
    }
    pin_to(-1, cpus); /* the rest runs where the system puts it */
    rc1 = render(c1);
    vs1[r] = (double)rc1.st.volume_samples / rc1.wall;
    vs1c[r] = (double)rc1.st.volume_samples / rc1.cpu;
    rcn = render(cn);
    vsn[r] = (double)rcn.st.volume_samples / rcn.wall;
    for (int i = 0; i < THREAD_PAIRS; i++) {
      const int k = r * THREAD_PAIRS + i;
      if (k % 2) rt1 = render(t1), rtn = render(tn);
      else rtn = render(tn), rt1 = render(t1);
      speedup[k] = rt1.wall / rtn.wall;
      cpu_more[k] = rtn.cpu / rt1.cpu; /* above 1: the threads work slower, not wait */
      if (stack) {
        machine_control(stack, ma, pts, rt1.st.volume_samples, rtn.st.threads, &ctl_speedup[k],
                        &ctl_cpu[k]);
      }
      else {
        ctl_speedup[k] = ctl_cpu[k] = 0.0;
      }
    }
    rs1 = render(s1);
    lit1[r] = (double)rs1.st.lit_samples / rs1.wall;
    sm1[r] = (double)rs1.st.shadow_march_samples / rs1.wall;
    lit1c[r] = (double)rs1.st.lit_samples / rs1.cpu;
    sm1c[r] = (double)rs1.st.shadow_march_samples / rs1.cpu;
    rsn = render(sn);
    litn[r] = (double)rsn.st.lit_samples / rsn.wall;
    smn[r] = (double)rsn.st.shadow_march_samples / rsn.wall;
    /* a, b and c back to back, each first in turn */
    for (int i = 0; i < SURFACE_PAIRS; i++) {
      const int k = r * SURFACE_PAIRS + i;
      for (int j = 0; j < 3; j++) {
        switch ((k + j) % 3) {
          case 0: ra = render(pa); break;
          case 1: rb = render(pb); break;
          default: rx = render(px); break;
        }
      }
      ta[k] = ra.wall;
      tb[k] = rb.wall;
      ratio[k] = rb.wall / ra.wall;
      ratio_cpu[k] = rb.cpu / ra.cpu;
      ca[k] = ra.cpu;
      cb[k] = rb.cpu;
      cx[k] = rx.cpu;
      ratio_ca[k] = rx.cpu / ra.cpu;
      ratio_bc[k] = rb.cpu / rx.cpu;
    }
  }
  const int pairs = runs * SURFACE_PAIRS, opairs = runs * OVERHEAD_PAIRS;

  const RE_Stats *c = &rc1.st;
  printf("cloud scene: cube 2 x 2 x 2 filling the view, demo_clouds stack (3 slots), SampStep %g, "
         "sun without shadows, %dx%d, %.1f volume samples per camera ray\n",
         (double)CLOUD_SAMP_STEP, cw, ch, (double)c->volume_samples / (double)c->camera_samples);
  print_counters("cloud 1 thread", c);
  const double ow = median(ovh_wall, opairs), oc = median(ovh_cpu, opairs);
  printf("overhead pairs: the same scene at %dx%d (%llu volume samples), 1 thread, pinned with "
         "the bare stack to one CPU, %d pairs\n",
         ow_px, oh_px, (unsigned long long)bare_n, opairs);
  printf("per volume sample: render %.1f ns wall (time_render / volume_samples), %.1f ns CPU | "
         "bare stack %.1f ns wall, %.1f ns CPU per evaluation (tex_stack_eval_n, batches of 16, "
         "random points, mean alpha %.4f)\n",
         median(ns_wall, opairs), median(ns_cpu, opairs), median(bare_wall, opairs),
         median(bare_cpu, opairs), bare.mean_alpha);
  const double obest = 100.0 * (least(ns_cpu, opairs) / least(bare_cpu, opairs) - 1.0);
  printf("renderer overhead over the bare stack: %.1f %% wall, %.1f %% CPU (goal <= %.0f %%: %s); "
         "pairs' CPU overheads: quartiles %.1f %% / %.1f %% / %.1f %%; best CPU times: %.1f %%\n",
         ow, oc, OVERHEAD_GOAL_PERCENT,
         (ow <= OVERHEAD_GOAL_PERCENT && oc <= OVERHEAD_GOAL_PERCENT) ? "met" : "NOT met",
         quantile(ovh_cpu, opairs, 0.25), oc, quantile(ovh_cpu, opairs, 0.75), obest);
  printf("volume samples per second (%dx%d): threads 1: %.3g (%.3g per CPU second) | threads %d: "
         "%.3g | speedup %.2f\n",
         cw, ch, median(vs1, runs), median(vs1c, runs), rcn.st.threads, median(vsn, runs),
         median(vsn, runs) / median(vs1, runs));
  const int tpairs = runs * THREAD_PAIRS;
  printf("thread scaling: the cloud scene at %dx%d (%llu volume samples), 1 thread against %d, "
         "%d pairs back to back: speedup %.2f (median of the pairs; quartiles %.2f / %.2f); "
         "CPU time %d threads / 1 thread %.3f\n",
         tw, th, (unsigned long long)rt1.st.volume_samples, rtn.st.threads, tpairs,
         median(speedup, tpairs), quantile(speedup, tpairs, 0.25),
         quantile(speedup, tpairs, 0.75), rtn.st.threads, median(cpu_more, tpairs));
  printf("machine control: the bare stack over as many points, 1 thread against each of %d "
         "threads doing as much, after each pair: speedup %.2f (quartiles %.2f / %.2f); CPU time "
         "per unit of work %d threads / 1 thread %.3f\n",
         rtn.st.threads, median(ctl_speedup, tpairs), quantile(ctl_speedup, tpairs, 0.25),
         quantile(ctl_speedup, tpairs, 0.75), rtn.st.threads, median(ctl_cpu, tpairs));
  printf("cloud scene with shadows: the same cube, sun with sharp ray shadows (the cloud shadows "
         "itself), ShadStep %g, %dx%d, %.2f shadow rays and %.1f shadow-march samples per lit sample\n",
         (double)CLOUD_SHAD_STEP, sw, sh,
         (double)rs1.st.shadow_rays / (double)rs1.st.lit_samples,
         (double)rs1.st.shadow_march_samples / (double)rs1.st.lit_samples);
  print_counters("shadows 1 thread", &rs1.st);
  printf("shadows: threads 1: %.3g lit samples/s, %.3g shadow-march samples/s (per CPU second: "
         "%.3g, %.3g) | threads %d: %.3g lit samples/s, %.3g shadow-march samples/s\n",
         median(lit1, runs), median(sm1, runs), median(lit1c, runs), median(sm1c, runs),
         rsn.st.threads, median(litn, runs), median(smn, runs));
  printf("surface scene: 5 UV spheres (32 x 16) on a plane, sun with sharp shadows, %dx%d, "
         "1 thread\n", pw, ph);
  print_counters("surface a", &ra.st);
  print_counters("surface b", &rb.st);
  print_counters("surface c", &rx.st);
  printf("surface only: (a) use_clouds off %.4f s | (b) use_clouds on + Cloud object off every ray "
         "%.4f s | ratio b/a %.3f wall, %.3f CPU (%d triples); best CPU times: %.3f\n",
         median(ta, pairs), median(tb, pairs), median(ratio, pairs), median(ratio_cpu, pairs), pairs,
         least(cb, pairs) / least(ca, pairs));
  printf("surface control: (c) use_clouds off + the same Cloud object | ratio c/a %.3f CPU, "
         "b/c %.3f CPU (%d triples); best CPU times: c/a %.3f, b/c %.3f\n",
         median(ratio_ca, pairs), median(ratio_bc, pairs), pairs, least(cx, pairs) / least(ca, pairs),
         least(cb, pairs) / least(cx, pairs));
  printf("surface image max |b - a|: %g, |c - a|: %g\n", image_max_diff(pa, pb),
         image_max_diff(pa, px));
  printf("load average at the end: %.2f\n", load_average());

  RE_Render *res[7] = {c1, cn, s1, sn, pa, pb, px};
  RE_Scene *scs[7] = {sc_c1, sc_cn, sc_s1, sc_sn, sc_a, sc_b, sc_x};
  const char *names[7] = {"cloud", "cloud_threads", "shadows", "shadows_threads", "surface_a",
                          "surface_b", "surface_c"};
  for (int i = 0; images && i < 7; i++) {
    char path[4096], err[256];
    snprintf(path, sizeof(path), "%s%s.png", images, names[i]);
    if (RE_image_write(res[i], path, RE_IMAGE_PNG8, err, sizeof(err)) != RE_OK) {
      fprintf(stderr, "%s: %s\n", path, err);
      return 1;
    }
  }
  free(pts);
  tex_stack_free(stack);
  RE_Render *more[3] = {o1, t1, tn};
  RE_Scene *more_sc[3] = {sc_o, sc_t1, sc_tn};
  for (int i = 0; i < 3; i++) {
    RE_render_free(more[i]);
    RE_scene_free(more_sc[i]);
  }
  for (int i = 0; i < 7; i++) {
    RE_render_free(res[i]);
    RE_scene_free(scs[i]);
  }
  return 0;
}
