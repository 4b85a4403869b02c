/* SPDX-License-Identifier: GPL-2.0-or-later
 * Texture stack benchmark: stack evaluations per second, single thread.
 *   test_bench_texture           quick run (a few thousand evaluations, sanity only)
 *   test_bench_texture --bench   the figures of docs/benchmarks.md "Texture stack"
 * Stacks measured:
 *   demo_clouds: Clouds (layout) + Clouds (structure) + Blend (shape), all to Alpha,
 *                as the thesis's demo_clouds (appendix 2: three textures)
 *   perlin_d2 / perlin_d6: one Improved Perlin Clouds texture of depth 2 / 6 to Alpha. */
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "RE_scene.h"
#include "texture.h"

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

/* Evaluate the stack of material m at n points of a 3D grid spread over the
 * orco cube; returns evaluations per CPU second (and a checksum so the work stays). */
static double run_once(int m, long n, double *r_sum)
{
  int failed;
  TexStack *st = tex_stack_compile(sc, scene_data(sc, RE_DATA_MATERIAL, m), &failed);
  TexInput in;
  memset(&in, 0, sizeof(in));
  double sum = 0;
  const double t0 = now();
  for (long i = 0; i < n; i++) {
    in.orco[0] = -1.0f + 2.0f * (float)(i % 97) / 97.0f;
    in.orco[1] = -1.0f + 2.0f * (float)((i / 97) % 89) / 89.0f;
    in.orco[2] = -1.0f + 2.0f * (float)((i / 8633) % 83) / 83.0f;
    in.glob[0] = 3.0f * in.orco[0], in.glob[1] = 3.0f * in.orco[1], in.glob[2] = in.orco[2];
    TexChannels ch = {{1, 1, 1}, 0.0f, 0, 0, 0, 50, 0};
    tex_stack_eval(st, &in, &ch);
    sum += ch.alpha;
  }
  const double dt = now() - t0;
  tex_stack_free(st);
  *r_sum = sum;
  return (double)n / dt;
}

/* Best of `reps` runs (the least disturbed by other processes). */
static double run(int m, long n, int reps, double *r_sum)
{
  double best = 0;
  for (int i = 0; i < reps; i++) {
    const double r = run_once(m, n, r_sum);
    if (r > best) best = r;
  }
  return best;
}

int main(int argc, char **argv)
{
  const int bench = argc > 1 && strcmp(argv[1], "--bench") == 0;
  sc = RE_scene_new();
  /* demo_clouds-like: layout, structure, shape */
  int t1 = RE_scene_add(sc, RE_DATA_TEXTURE, "layout");
  tstr(t1, "type", "CLOUDS");
  tset(t1, "noise_scale", 0.6);
  tset(t1, "noise_depth", 2);
  int t2 = RE_scene_add(sc, RE_DATA_TEXTURE, "structure");
  tstr(t2, "type", "CLOUDS");
  tset(t2, "noise_scale", 0.15);
  tset(t2, "noise_depth", 4);
  tstr(t2, "noise_type", "HARD_NOISE");
  int t3 = RE_scene_add(sc, RE_DATA_TEXTURE, "shape");
  tstr(t3, "type", "BLEND");
  int m = RE_scene_add(sc, RE_DATA_MATERIAL, "demo_clouds");
  const char *names[3] = {"layout", "structure", "shape"};
  const char *blends[3] = {"MIX", "MULTIPLY", "MULTIPLY"};
  for (int s = 0; s < 3; s++) {
    mstr(m, s, "texture", names[s]);
    mset(m, s, "map_color", 0);
    mset(m, s, "map_alpha", 1);
    mstr(m, s, "blend_type", blends[s]);
  }
  mstr(m, 2, "mapping_x", "Z"); /* dense at the bottom, thinner upwards */
  mset(m, 2, "invert", 1);
  int tp[2], mp[2];
  const int depth[2] = {2, 6};
  for (int i = 0; i < 2; i++) {
    char name[32];
    snprintf(name, sizeof(name), "perlin_d%d", depth[i]);
    tp[i] = RE_scene_add(sc, RE_DATA_TEXTURE, name);
    tstr(tp[i], "type", "CLOUDS");
    tstr(tp[i], "noise_basis", "IMPROVED_PERLIN");
    tset(tp[i], "noise_depth", depth[i]);
    mp[i] = RE_scene_add(sc, RE_DATA_MATERIAL, name);
    mstr(mp[i], 0, "texture", name);
    mset(mp[i], 0, "map_color", 0);
    mset(mp[i], 0, "map_alpha", 1);
  }
  if (RE_scene_validate(sc) != RE_OK) {
    printf("FAIL validate: %s\n", RE_scene_error(sc));
    return 1;
  }
  const long n = bench ? 1000000L : 20000L;
  const int reps = bench ? 5 : 1;
  double sum;
  const double r1 = run(m, n, reps, &sum);
  printf("demo_clouds stack (Clouds + Clouds + Blend -> Alpha): %.3g evaluations per CPU second (mean alpha %.4f)\n", r1, sum / (double)n);
  for (int i = 0; i < 2; i++) {
    const double r = run(mp[i], n, reps, &sum);
    printf("Improved Perlin Clouds depth %d: %.3g evaluations per CPU second (mean alpha %.4f)\n", depth[i], r, sum / (double)n);
  }
  RE_scene_free(sc);
  return 0;
}
