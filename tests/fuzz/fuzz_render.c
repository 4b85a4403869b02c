/* SPDX-License-Identifier: GPL-2.0-or-later
 * libFuzzer target: the render path.  A scene file is read and validated as
 * fuzz_scenefile.c does; a scene that passes is then rendered at most
 * FUZZ_MAX_SIDE pixels square on one thread, with its march steps and shadow
 * samples bounded (cap_work), under a time budget given to the cancel
 * callback (RE_render_new with a cancel callback for the light cache build,
 * RE_render_frame for the tiles).  Any failure must come with a message, and
 * every value of every pass must be finite, both as computed (the render's
 * nonfinite_replaced counter, of the values the renderer replaced) and as
 * stored: abort() otherwise, naming the count or the pass and the pixel.
 * Built by the clang-ubsan variant (bin/fuzz_render, ASan + UBSan with
 * float-cast-overflow), run by tests/test_fuzz.py on the corpus in
 * tests/fuzz/corpus_render. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "RE_render.h"
#include "RE_scene.h"
#include "RE_scenefile.h"

/* Image side cap: 64 pixels reach every stage (tiles, filter border, OSA) and
 * keep one input to milliseconds for the scenes the corpus holds. */
#define FUZZ_MAX_SIDE 8
/* Light cache nodes per axis cap (the field's minimum is 3): its build is the
 * longest part of preparing a cloud at 8 x 8. */
#define FUZZ_MAX_LIGHT_CACHE 8
/* Ray-march steps across the largest object, at least: SampStep and ShadStep
 * are raised to its world diagonal over this, so that a camera ray marches
 * no more than about this many samples per cloud and a shadow ray as many
 * (the render's cancel is polled between bands of 8 rows, the whole image
 * here, so it cannot stop one input's march early). */
#define FUZZ_MIN_STEPS_ACROSS 64.0
/* Shadow samples per axis of soft lamps, at most (N x N rays a shading point). */
#define FUZZ_MAX_SHADOW_SAMPLES 2
/* Seconds an input may render before it is cancelled (well under the
 * -timeout that tests/test_fuzz.py gives libFuzzer, UNIT_TIMEOUT = 60 s). */
#define FUZZ_BUDGET_S 1.0

static double now_s(void)
{
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int over_budget(void *user)
{
  return now_s() > *(const double *)user;
}

/* A failure without a message is a bug. */
static void need_message(const char *where, const char *msg)
{
  if (!msg || msg[0] == '\0') {
    fprintf(stderr, "fuzz_render: %s failed without a message\n", where);
    abort();
  }
}

static void check_passes(const RE_Render *r)
{
  const int w = RE_render_width(r), h = RE_render_height(r);
  if (w < 1 || h < 1 || w > FUZZ_MAX_SIDE || h > FUZZ_MAX_SIDE) {
    fprintf(stderr, "fuzz_render: image %d x %d outside 1..%d\n", w, h, FUZZ_MAX_SIDE);
    abort();
  }
  for (int p = 0; p < RE_render_pass_count(r); p++) {
    const char *name = RE_render_pass_name(r, p);
    int ch = 0;
    const float *px = RE_render_pass(r, name, &ch);
    if (!px || ch < 1) {
      fprintf(stderr, "fuzz_render: pass %s has no pixels\n", name);
      abort();
    }
    for (int i = 0; i < w * h * ch; i++) {
      if (!isfinite(px[i])) {
        fprintf(stderr, "fuzz_render: pass %s pixel (%d, %d) channel %d is %g\n", name,
                (i / ch) % w, (i / ch) / w, i % ch, (double)px[i]);
        abort();
      }
    }
  }
}

static void cap_float(RE_Scene *scene, RE_DataType type, int id, const char *field, double cap)
{
  double v;
  if (RE_scene_get_float(scene, type, id, field, &v) == RE_OK && v > cap)
    RE_scene_set_float(scene, type, id, field, cap);
}

/* Largest world-space bounding box diagonal of the objects' meshes (affine
 * part of their matrices), 0 if none. */
static double largest_diagonal(const RE_Scene *scene)
{
  double best = 0.0;
  for (int o = 0; o < RE_scene_count(scene, RE_DATA_OBJECT); o++) {
    const char *name = RE_scene_get_string(scene, RE_DATA_OBJECT, o, "mesh");
    const int mesh = name ? RE_scene_find(scene, RE_DATA_MESH, name) : -1;
    float m[16];
    int totvert = 0, tottri = 0;
    const float *co = NULL;
    const int *tris = NULL, *mat_index = NULL;
    if (mesh < 0 || RE_scene_get_floatv(scene, RE_DATA_OBJECT, o, "matrix", m, 16) != RE_OK ||
        RE_scene_get_mesh(scene, mesh, &totvert, &co, &tottri, &tris, &mat_index) != RE_OK)
      continue;
    double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    for (int v = 0; v < totvert; v++) {
      for (int r = 0; r < 3; r++) {
        const double w = (double)m[4 * r] * co[3 * v] + (double)m[4 * r + 1] * co[3 * v + 1] +
                         (double)m[4 * r + 2] * co[3 * v + 2] + (double)m[4 * r + 3];
        lo[r] = w < lo[r] ? w : lo[r];
        hi[r] = w > hi[r] ? w : hi[r];
      }
    }
    if (totvert > 0) {
      const double d = sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                            (hi[2] - lo[2]) * (hi[2] - lo[2]));
      if (isfinite(d) && d > best) best = d;
    }
  }
  return best;
}

/* Bound one input's work (see the constants above). */
static void cap_work(RE_Scene *scene)
{
  const double step = largest_diagonal(scene) / FUZZ_MIN_STEPS_ACROSS;
  for (int i = 0; i < RE_scene_count(scene, RE_DATA_MATERIAL); i++) {
    static const char *const fields[] = {"samp_step", "shad_step"};
    for (int f = 0; f < 2; f++) {
      double v;
      if (step > 0.0 && RE_scene_get_float(scene, RE_DATA_MATERIAL, i, fields[f], &v) == RE_OK &&
          v < step)
        RE_scene_set_float(scene, RE_DATA_MATERIAL, i, fields[f], step);
    }
  }
  for (int i = 0; i < RE_scene_count(scene, RE_DATA_LAMP); i++) {
    cap_float(scene, RE_DATA_LAMP, i, "shadow_ray_samples", FUZZ_MAX_SHADOW_SAMPLES);
    cap_float(scene, RE_DATA_LAMP, i, "shadow_ray_samples_y", FUZZ_MAX_SHADOW_SAMPLES);
  }
}

static void cap_field(RE_Scene *scene, const char *field, double cap)
{
  cap_float(scene, RE_DATA_SETTINGS, 0, field, cap);
}

static void render_scene(RE_Scene *scene)
{
  RE_scene_set_float(scene, RE_DATA_SETTINGS, 0, "percentage", 100);
  cap_field(scene, "resolution_x", FUZZ_MAX_SIDE);
  cap_field(scene, "resolution_y", FUZZ_MAX_SIDE);
  RE_scene_set_float(scene, RE_DATA_SETTINGS, 0, "threads", 1);
  cap_field(scene, "light_cache_resolution", FUZZ_MAX_LIGHT_CACHE);
  cap_work(scene);
  if (RE_scene_validate(scene) != RE_OK) {
    need_message("RE_scene_validate", RE_scene_error(scene));
    return;
  }
  double deadline = now_s() + FUZZ_BUDGET_S;
  RE_Callbacks cb = {NULL, NULL, over_budget, &deadline};
  RE_Render *r = RE_render_new(scene, &(RE_RenderOptions){.callbacks = &cb});
  if (!r) {
    need_message("RE_render_new", RE_scene_error(scene));
    return;
  }
  const RE_StatusCode st = RE_render_frame(r, &cb);
  if (st != RE_OK && st != RE_ERROR_CANCELLED) need_message("RE_render_frame", RE_render_error(r));
  RE_Stats stats;
  RE_render_stats(r, &stats);
  if (stats.nonfinite_replaced > 0) {
    /* the renderer replaced them before they reached a pass: still a bug */
    fprintf(stderr, "fuzz_render: %llu pass values came out NaN or infinite\n",
            (unsigned long long)stats.nonfinite_replaced);
    abort();
  }
  check_passes(r);
  RE_render_free(r);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
  char *text = malloc(size + 1);
  if (!text) return 0;
  memcpy(text, data, size);
  text[size] = '\0';
  char err[512];
  err[0] = '\0';
  RE_Scene *scene = NULL;
  if (RE_scenefile_read_string(text, &scene, err, sizeof(err)) == RE_OK) {
    render_scene(scene);
    RE_scene_free(scene);
  }
  else {
    need_message("RE_scenefile_read_string", err);
  }
  free(text);
  return 0;
}
