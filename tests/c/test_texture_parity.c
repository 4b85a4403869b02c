/* SPDX-License-Identifier: GPL-2.0-or-later
 * Parity of our textures with Blender 3.4.1's Texture.evaluate.
 * Usage: test_texture_parity blender_output.json
 * (made by tests/blender/texture_parity.py).  For every configuration it sets
 * the same fields through RE_scene_add / RE_scene_set_*, evaluates the same
 * points with RE_texture_evaluate and prints one JSON line per configuration:
 * {"name", "maxdiff", "worst": {"co", "ours", "blender"}}; then one line with
 * the statistics of our Noise type.  Exit 0 unless the input is unreadable or
 * a field is refused (pytest judges the differences). */
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "RE_scene.h"
#include "RE_texture.h"

/* A number, or a non-finite one written as a string ("inf", "-inf", "nan"). */
static float json_float(json_t *v)
{
  if (json_is_string(v)) return strtof(json_string_value(v), NULL);
  return (float)json_number_value(v);
}

/* v as JSON: a number, or a string for inf / nan (JSON has neither). */
static void json_number(char buf[40], float v)
{
  if (isfinite(v)) snprintf(buf, 40, "%.9g", (double)v);
  else snprintf(buf, 40, "\"%s\"", isnan(v) ? "nan" : v > 0 ? "inf" : "-inf");
}

static int set_prop(RE_Scene *sc, int id, const char *key, json_t *v)
{
  RE_StatusCode st;
  if (json_is_string(v)) st = RE_scene_set_string(sc, RE_DATA_TEXTURE, id, key, json_string_value(v));
  else if (json_is_boolean(v)) st = RE_scene_set_float(sc, RE_DATA_TEXTURE, id, key, json_is_true(v));
  else st = RE_scene_set_float(sc, RE_DATA_TEXTURE, id, key, json_number_value(v));
  if (st != RE_OK) {
    fprintf(stderr, "set %s: %s\n", key, RE_scene_error(sc));
    return 0;
  }
  return 1;
}

static int set_ramp(RE_Scene *sc, int id, json_t *ramp)
{
  if (!ramp || json_is_null(ramp)) return 1;
  if (!set_prop(sc, id, "use_color_ramp", json_true())) return 0;
  if (!set_prop(sc, id, "color_ramp_interpolation", json_object_get(ramp, "interpolation")))
    return 0;
  json_t *els = json_object_get(ramp, "elements");
  if (!els || json_is_null(els)) return 1; /* Blender's default ramp */
  float pos[32], col[128];
  int n = (int)json_array_size(els);
  for (int i = 0; i < n && i < 32; i++) {
    json_t *e = json_array_get(els, (size_t)i);
    pos[i] = (float)json_number_value(json_array_get(e, 0));
    for (int k = 0; k < 4; k++) col[4 * i + k] = (float)json_number_value(json_array_get(e, (size_t)k + 1));
  }
  if (RE_scene_set_floatv(sc, RE_DATA_TEXTURE, id, "color_ramp_positions", pos, n) != RE_OK ||
      RE_scene_set_floatv(sc, RE_DATA_TEXTURE, id, "color_ramp_colors", col, 4 * n) != RE_OK) {
    fprintf(stderr, "ramp: %s\n", RE_scene_error(sc));
    return 0;
  }
  return 1;
}

int main(int argc, char **argv)
{
  if (argc < 2) return 2;
  json_error_t err;
  json_t *root = json_load_file(argv[1], 0, &err);
  if (!root) {
    fprintf(stderr, "%s: %s\n", argv[1], err.text);
    return 2;
  }
  json_t *cfgs = json_object_get(root, "configs");
  size_t ci;
  json_t *c;
  json_array_foreach(cfgs, ci, c) {
    RE_Scene *sc = RE_scene_new();
    int id = RE_scene_add(sc, RE_DATA_TEXTURE, "t");
    if (!set_prop(sc, id, "type", json_object_get(c, "type"))) return 3;
    const char *key;
    json_t *v;
    json_object_foreach(json_object_get(c, "props"), key, v) {
      if (!set_prop(sc, id, key, v)) return 3;
    }
    if (!set_ramp(sc, id, json_object_get(c, "ramp"))) return 3;
    json_t *pts = json_object_get(c, "points"), *vals = json_object_get(c, "values");
    double maxd = 0;
    float wco[3] = {0, 0, 0}, wours[4] = {0, 0, 0, 0}, wbl[4] = {0, 0, 0, 0};
    for (size_t i = 0; i < json_array_size(pts); i++) {
      float co[3], ours[4], bl[4];
      for (int k = 0; k < 3; k++) co[k] = (float)json_number_value(json_array_get(json_array_get(pts, i), (size_t)k));
      for (int k = 0; k < 4; k++) bl[k] = json_float(json_array_get(json_array_get(vals, i), (size_t)k));
      RE_texture_evaluate(sc, id, co, ours);
      double d = 0;
      for (int k = 0; k < 4; k++) {
        /* equal values (infinities included) and NaN against NaN agree */
        double e = (ours[k] == bl[k] || (isnan(ours[k]) && isnan(bl[k])))
                       ? 0.0
                       : fabs((double)ours[k] - (double)bl[k]);
        if (!(e <= 1e30)) e = 1e30; /* NaN */
        if (e > d) d = e;
      }
      if (d > maxd || i == 0) {
        maxd = d > maxd ? d : maxd;
        memcpy(wco, co, sizeof(co));
        memcpy(wours, ours, sizeof(ours));
        memcpy(wbl, bl, sizeof(bl));
      }
    }
    char f[11][40];
    const float show[11] = {wco[0], wco[1], wco[2], wours[0], wours[1], wours[2], wours[3],
                            wbl[0], wbl[1], wbl[2], wbl[3]};
    for (int k = 0; k < 11; k++) json_number(f[k], show[k]);
    printf("{\"name\": \"%s\", \"maxdiff\": %.9g, \"worst\": {\"co\": [%s, %s, %s], "
           "\"ours\": [%s, %s, %s, %s], \"blender\": [%s, %s, %s, %s]}}\n",
           json_string_value(json_object_get(c, "name")), maxd, f[0], f[1], f[2], f[3], f[4],
           f[5], f[6], f[7], f[8], f[9], f[10]);
    RE_scene_free(sc);
  }
  /* our Noise type, depth 2, over many points: mean, min, max and distinct values */
  RE_Scene *sc = RE_scene_new();
  int id = RE_scene_add(sc, RE_DATA_TEXTURE, "n");
  RE_scene_set_string(sc, RE_DATA_TEXTURE, id, "type", "NOISE");
  double sum = 0, mn = 1e9, mx = -1e9;
  const int N = 20000;
  for (int i = 0; i < N; i++) {
    float co[3] = {0.1f * (float)i, 0.3f, -0.2f}, r[4];
    RE_texture_evaluate(sc, id, co, r);
    sum += r[3];
    if (r[3] < mn) mn = r[3];
    if (r[3] > mx) mx = r[3];
  }
  printf("{\"noise\": {\"depth\": 2, \"mean\": %.9g, \"min\": %.9g, \"max\": %.9g}}\n", sum / N, mn, mx);
  RE_scene_free(sc);
  json_decref(root);
  return 0;
}
