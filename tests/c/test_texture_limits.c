/* SPDX-License-Identifier: GPL-2.0-or-later
 * Float-to-int truncations at their limits, where C's cast is undefined and BI
 * relies on x86-64's CVTTSS2SI (INT_MIN for NaN, the infinities and anything
 * outside int: tex_trunc_int).
 *   test_texture_limits blender.json   Wood's Saw wave past a / 2pi = 2^31, at the
 *       infinities and NaN against Blender 3.4.1's Texture.evaluate
 *       (tests/blender/texture_wave_limits.py; "nan", "inf", "-inf" as strings).
 *   test_texture_limits                Map To Hard of a NaN, +-Inf and in-range
 *       texture value against BI's clamp-then-truncate (closed forms).
 * Prints one line per failure and "N passed, M failed"; exit 1 on any failure. */
#include <jansson.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "RE_scene.h"
#include "RE_texture.h"
#include "texture.h"
#include "texture_stack.h"

static int passed = 0, failed = 0;

/* got equals want: both NaN, the same infinity, or within a relative 1e-6
 * (the same float operations in both: only the last bit may differ). */
static void check_same(const char *what, const float co[3], float got, float want)
{
  int ok;
  if (isnan(want)) ok = isnan(got);
  else if (isinf(want)) ok = got == want;
  else ok = fabs((double)got - (double)want) <= 1e-6 * fmax(1.0, fabs((double)want));
  if (ok) {
    passed++;
    return;
  }
  failed++;
  printf("FAIL %s at (%.9g, %.9g, %.9g): ours %.9g, Blender %.9g\n", what, co[0], co[1], co[2],
         got, want);
}

/* A JSON number, or "nan" / "inf" / "-inf". */
static float num(const json_t *v)
{
  if (json_is_string(v)) return strtof(json_string_value(v), NULL);
  return (float)json_number_value(v);
}

static int set_prop(RE_Scene *sc, int id, const char *key, json_t *v)
{
  RE_StatusCode st;
  if (json_is_string(v)) st = RE_scene_set_string(sc, RE_DATA_TEXTURE, id, key, json_string_value(v));
  else if (json_is_boolean(v)) st = RE_scene_set_float(sc, RE_DATA_TEXTURE, id, key, json_is_true(v));
  else st = RE_scene_set_float(sc, RE_DATA_TEXTURE, id, key, json_number_value(v));
  if (st != RE_OK) printf("FAIL set %s: %s\n", key, RE_scene_error(sc));
  return st == RE_OK;
}

static int blender_mode(const char *path)
{
  json_error_t err;
  json_t *root = json_load_file(path, 0, &err);
  if (!root) {
    fprintf(stderr, "%s: %s\n", path, err.text);
    return 2;
  }
  size_t ci;
  json_t *c;
  json_array_foreach(json_object_get(root, "configs"), ci, c) {
    RE_Scene *sc = RE_scene_new();
    const int id = RE_scene_add(sc, RE_DATA_TEXTURE, "t");
    if (!set_prop(sc, id, "type", json_object_get(c, "type"))) return 3;
    const char *key;
    json_t *v;
    json_object_foreach(json_object_get(c, "props"), key, v) {
      if (!set_prop(sc, id, key, v)) return 3;
    }
    const json_t *pts = json_object_get(c, "points"), *vals = json_object_get(c, "values");
    for (size_t i = 0; i < json_array_size(pts); i++) {
      float co[3], ours[4];
      for (int k = 0; k < 3; k++) co[k] = num(json_array_get(json_array_get(pts, i), (size_t)k));
      if (RE_texture_evaluate(sc, id, co, ours) != RE_OK) {
        failed++;
        printf("FAIL %s: RE_texture_evaluate refused: %s\n",
               json_string_value(json_object_get(c, "name")), RE_scene_error(sc));
        continue;
      }
      for (int k = 0; k < 4; k++)
        check_same(json_string_value(json_object_get(c, "name")), co, ours[k],
                   num(json_array_get(json_array_get(vals, i), (size_t)k)));
    }
    RE_scene_free(sc);
  }
  json_decref(root);
  return 0;
}

/* Map To Hard, one Mix slot of factor 1 and DVar 1 on a material hardness of
 * 50: BI's texture_value_blend(DVar, har / 128, tin, 1) gives
 * har = 128 (tin DVar + (1 - tin) 50 / 128) = 128 tin + 50 (1 - tin), then < 1 -> 1,
 * > 511 -> 511, else (int)har; a NaN (also inf + -inf from an infinite tin)
 * passes both tests and truncates to INT_MIN on x86-64. */
static void check_hard(const char *what, float tin, float want)
{
  TexSlot s;
  memset(&s, 0, sizeof(s));
  s.blend = MTEX_BLEND_MIX;
  s.hardfac = 1.0f;
  s.def_var = 1.0f;
  TexChannels ch;
  memset(&ch, 0, sizeof(ch));
  ch.hard = 50.0f;
  TexResult r;
  memset(&r, 0, sizeof(r));
  r.tin = tin;
  float stencil = 1.0f;
  tex_slot_blend(&s, r, 0, &stencil, &ch);
  const float co[3] = {tin, 0.0f, 0.0f};
  check_same(what, co, ch.hard, want);
}

int main(int argc, char **argv)
{
  if (argc > 1) {
    const int st = blender_mode(argv[1]);
    if (st) return st;
  }
  else {
    check_hard("hard of tin 0.5 (64 + 25)", 0.5f, 89.0f);
    check_hard("hard of tin 0.3 (38.4 + 35 truncated)", 0.3f, 73.0f);
    check_hard("hard of tin 10 (1280 - 450, clamped)", 10.0f, 511.0f);
    check_hard("hard of tin -1 (-128 + 100, clamped)", -1.0f, 1.0f);
    check_hard("hard of tin +inf (inf - inf: NaN, INT_MIN)", INFINITY, (float)INT_MIN);
    check_hard("hard of tin -inf (-inf + inf: NaN, INT_MIN)", -INFINITY, (float)INT_MIN);
    check_hard("hard of tin NaN (INT_MIN)", NAN, (float)INT_MIN);
    /* the truncation itself, at and past both ends of int */
    const float z[3] = {0.0f, 0.0f, 0.0f};
    check_same("trunc 2^31 - 128", z, (float)tex_trunc_int(2147483520.0f), 2147483520.0f);
    check_same("trunc 2^31", z, (float)tex_trunc_int(2147483648.0f), (float)INT_MIN);
    check_same("trunc -2^31", z, (float)tex_trunc_int(-2147483648.0f), (float)INT_MIN);
    check_same("trunc -2^31 - 256", z, (float)tex_trunc_int(-2147483904.0f), (float)INT_MIN);
    check_same("trunc -2.9", z, (float)tex_trunc_int(-2.9f), -2.0f);
    check_same("trunc +inf", z, (float)tex_trunc_int(INFINITY), (float)INT_MIN);
    check_same("trunc NaN", z, (float)tex_trunc_int(NAN), (float)INT_MIN);
  }
  printf("%d passed, %d failed\n", passed, failed);
  return failed != 0;
}
