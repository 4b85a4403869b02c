/* SPDX-License-Identifier: GPL-2.0-or-later
 * MTex stack semantics against closed forms (BI_FACTS "MTex stack"): every
 * colour and scalar blend mode, Map To -1, stencil chaining, Neg, No RGB,
 * RGB textures (alpha as factor), DVar, factors, Hard, Object coordinates of a
 * rotated, scaled, moved object, Orco, slot dropping and flags, and the stop
 * at an Alpha of 0 before slots that only multiply it.
 * The textures used have closed forms: Blend Linear gives tin = (1 + x) / 2,
 * and a two-stop linear ramp on it gives rgba = lerp(c0, c1, tin).
 * `test_texture_stack --texspace blender.json` instead compares tex_mesh_texspace
 * with Blender's texture spaces (tests/blender/texture_texspace.py). */
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "RE_scene.h"
#include "RE_texture.h"
#include "texture.h"
#include "texture_stack.h"

static int failures = 0, checks = 0;

static void check(const char *what, double got, double want, double tol)
{
  checks++;
  if (!(fabs(got - want) <= tol)) {
    failures++;
    printf("FAIL %s: got %.9g want %.9g\n", what, got, want);
  }
}

/* ---------------------------------------------------------- independent HSV */
static void hsv_of(const double c[3], double hsv[3])
{
  double mx = fmax(c[0], fmax(c[1], c[2])), mn = fmin(c[0], fmin(c[1], c[2]));
  double d = mx - mn, h = 0;
  if (d > 0) {
    if (mx == c[0]) h = fmod((c[1] - c[2]) / d + 6.0, 6.0);
    else if (mx == c[1]) h = (c[2] - c[0]) / d + 2.0;
    else h = (c[0] - c[1]) / d + 4.0;
  }
  hsv[0] = h / 6.0;
  hsv[1] = mx > 0 ? d / mx : 0;
  hsv[2] = mx;
}
static void rgb_of(double h, double s, double v, double c[3])
{
  h = fmod(h, 1.0) * 6.0;
  int i = (int)floor(h);
  double f = h - i, p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  double r[6][3] = {{v, t, p}, {q, v, p}, {p, v, t}, {p, q, v}, {t, p, v}, {v, p, q}};
  for (int k = 0; k < 3; k++) c[k] = r[i % 6][k];
}

/* ------------------------------------------------------------ scene helpers */
static RE_Scene *sc;

static void ok(RE_StatusCode st)
{
  if (st != RE_OK) {
    printf("FAIL api: %s\n", RE_scene_error(sc));
    failures++;
  }
}
static int mtex_id(int mat, int slot) { return mat * RE_MAX_MTEX + slot; }
static void sf(int mat, int slot, const char *f, double v) { ok(RE_scene_set_float(sc, RE_DATA_MTEX, mtex_id(mat, slot), f, v)); }
static void ss(int mat, int slot, const char *f, const char *v) { ok(RE_scene_set_string(sc, RE_DATA_MTEX, mtex_id(mat, slot), f, v)); }
static void sv(int mat, int slot, const char *f, float a, float b, float c)
{
  const float v[3] = {a, b, c};
  ok(RE_scene_set_floatv(sc, RE_DATA_MTEX, mtex_id(mat, slot), f, v, 3));
}

/* Blend Linear texture "lin"; "ramp": the same with a two-stop ramp c0 -> c1. */
static const float C0[4] = {0.1f, 0.8f, 0.3f, 0.2f}, C1[4] = {0.9f, 0.2f, 0.6f, 1.0f};

static void make_textures(void)
{
  int t = RE_scene_add(sc, RE_DATA_TEXTURE, "lin");
  ok(RE_scene_set_string(sc, RE_DATA_TEXTURE, t, "type", "BLEND"));
  t = RE_scene_add(sc, RE_DATA_TEXTURE, "ramp");
  ok(RE_scene_set_string(sc, RE_DATA_TEXTURE, t, "type", "BLEND"));
  ok(RE_scene_set_float(sc, RE_DATA_TEXTURE, t, "use_color_ramp", 1));
  const float pos[2] = {0, 1};
  float col[8];
  memcpy(col, C0, sizeof(C0));
  memcpy(col + 4, C1, sizeof(C1));
  ok(RE_scene_set_floatv(sc, RE_DATA_TEXTURE, t, "color_ramp_positions", pos, 2));
  ok(RE_scene_set_floatv(sc, RE_DATA_TEXTURE, t, "color_ramp_colors", col, 8));
}

/* A fresh material named `name` (slots empty). */
static int new_material(const char *name) { return RE_scene_add(sc, RE_DATA_MATERIAL, name); }

/* Slot with texture `tex`, Global coordinates. */
static void slot_global(int m, int s, const char *tex)
{
  ss(m, s, "texture", tex);
  ss(m, s, "texture_coords", "GLOBAL");
}

static const Material *mat(int m) { return scene_data(sc, RE_DATA_MATERIAL, m); }

static TexChannels base_channels(void)
{
  TexChannels ch = {{0.6f, 0.3f, 0.8f}, 0.4f, 0.25f, 0.5f, 0.35f, 50.0f, 0.45f};
  return ch;
}

/* Evaluate material m's stack at global x (y = z = 0) from base channels. */
static TexChannels eval_at(int m, float x, int *r_len)
{
  ok(RE_scene_validate(sc));
  int failed = 0;
  TexStack *st = tex_stack_compile(sc, mat(m), &failed);
  if (failed) printf("FAIL compile: %s\n", RE_scene_error(sc)), failures++;
  TexInput in;
  memset(&in, 0, sizeof(in));
  in.glob[0] = x;
  TexChannels ch = base_channels();
  tex_stack_eval(st, &in, &ch);
  if (r_len) *r_len = tex_stack_len(st);
  tex_stack_free(st);
  return ch;
}

static const char *BLENDS[] = {"MIX", "ADD", "SUBTRACT", "MULTIPLY", "SCREEN", "OVERLAY",
                               "DIVIDE", "DIFFERENCE", "DARKEN", "LIGHTEN", "HUE",
                               "SATURATION", "VALUE", "COLOR"};

/* Closed form of a colour blend (BI_FACTS): f = fact * g, g = slot factor. */
static void want_rgb(int mode, const double O[3], const double T[3], double fact, double g,
                     double r[3])
{
  double f = fact * g, fm = 1 - f, ho[3], ht[3], tmp[3];
  hsv_of(O, ho);
  hsv_of(T, ht);
  for (int i = 0; i < 3; i++) {
    switch (mode) {
      case 0: r[i] = f * T[i] + fm * O[i]; break;
      case 1: r[i] = O[i] + f * T[i]; break;
      case 2: r[i] = O[i] - f * T[i]; break;
      case 3: r[i] = (1 - g + f * T[i]) * O[i]; break;
      case 4: r[i] = 1 - (1 - g + f * (1 - T[i])) * (1 - O[i]); break;
      case 5: r[i] = O[i] < 0.5 ? O[i] * (1 - g + 2 * f * T[i]) : 1 - (1 - g + 2 * f * (1 - T[i])) * (1 - O[i]); break;
      case 6: r[i] = fm * O[i] + f * O[i] / T[i]; break;
      case 7: r[i] = fm * O[i] + f * fabs(T[i] - O[i]); break;
      case 8: r[i] = fmin(f * T[i], O[i]); break;
      case 9: r[i] = fmax(f * T[i], O[i]); break;
      default: break;
    }
  }
  switch (mode) {
    case 10: rgb_of(ht[0], ho[1], ho[2], tmp); for (int i = 0; i < 3; i++) r[i] = fm * O[i] + f * tmp[i]; break;
    case 11: rgb_of(ho[0], fm * ho[1] + f * ht[1], ho[2], r); break;
    case 12: rgb_of(ho[0], ho[1], fm * ho[2] + f * ht[2], r); break;
    case 13: rgb_of(ht[0], ht[1], ho[2], tmp); for (int i = 0; i < 3; i++) r[i] = fm * O[i] + f * tmp[i]; break;
    default: break;
  }
}

/* Closed form of a scalar blend of DVar d into old o, t = texture value, g factor. */
static double want_val(int mode, double d, double o, double t, double g, int neg)
{
  double f = t * g, fm = 1 - f;
  if (neg) { double c = f; f = fm; fm = c; }
  switch (mode) {
    case 0: case 12: return f * d + fm * o;
    case 1: return o + f * d;
    case 2: return o - f * d;
    case 3: return (1 - g + f * d) * o;
    case 4: return 1 - (1 - g + f * (1 - d)) * (1 - o);
    case 5: return o < 0.5 ? o * (1 - g + 2 * f * d) : 1 - (1 - g + 2 * f * (1 - d)) * (1 - o);
    case 6: return fm * o + f * o / d;
    case 7: return fm * o + f * fabs(d - o);
    case 8: return fmin(f * d, o);
    case 9: return fmax(f * d, o);
    default: return o; /* Hue, Saturation, Color: no meaning for a scalar */
  }
}

static double clamp01(double v) { return v < 0 ? 0 : (v > 1 ? 1 : v); }

static void test_blend_modes(void)
{
  const double O[3] = {0.6, 0.3, 0.8}, T[3] = {0.2, 0.9, 0.5};
  const float x = 0.4f; /* tin = 0.7 */
  char what[128];
  for (int mode = 0; mode < 14; mode++) {
    char name[32];
    snprintf(name, sizeof(name), "col_%s", BLENDS[mode]);
    int m = new_material(name);
    slot_global(m, 0, "lin");
    ss(m, 0, "blend_type", BLENDS[mode]);
    sv(m, 0, "color", (float)T[0], (float)T[1], (float)T[2]);
    sf(m, 0, "color_factor", 0.8);
    TexChannels ch = eval_at(m, x, NULL);
    double r[3];
    want_rgb(mode, O, T, 0.7, 0.8, r);
    for (int i = 0; i < 3; i++) {
      snprintf(what, sizeof(what), "colour blend %s [%d]", BLENDS[mode], i);
      check(what, ch.col[i], r[i], 2e-6);
    }
    /* scalar: alpha, DVar 0.9, old 0.4, factor 0.6, and Map To -1 on Emit */
    snprintf(name, sizeof(name), "val_%s", BLENDS[mode]);
    m = new_material(name);
    slot_global(m, 0, "lin");
    ss(m, 0, "blend_type", BLENDS[mode]);
    sf(m, 0, "map_color", 0);
    sf(m, 0, "map_alpha", 1);
    sf(m, 0, "map_emit", -1);
    sf(m, 0, "default_value", 0.9);
    sf(m, 0, "alpha_factor", 0.6);
    sf(m, 0, "emit_factor", 0.5);
    ch = eval_at(m, x, NULL);
    snprintf(what, sizeof(what), "alpha blend %s", BLENDS[mode]);
    check(what, ch.alpha, clamp01(want_val(mode, 0.9, 0.4, 0.7, 0.6, 0)), 2e-6);
    snprintf(what, sizeof(what), "emit blend %s negative", BLENDS[mode]);
    check(what, ch.emit, fmax(0.0, want_val(mode, 0.9, 0.25, 0.7, 0.5, 1)), 2e-6);
  }
}

static void test_stencil_neg_norgb(void)
{
  /* stencil slot (maps nothing) with tin 0.5 at x = 0, then mix of slot colour with tin 0.7:
     but both slots read the same x, so use offsets: slot 0 ofs -0.4 -> tin 0.5 at x = 0.4 */
  int m = new_material("stencil");
  slot_global(m, 0, "lin");
  sv(m, 0, "offset", -0.4f, 0, 0);
  sf(m, 0, "map_color", 0);
  sf(m, 0, "use_stencil", 1);
  slot_global(m, 1, "lin");
  sv(m, 1, "color", 0.2f, 0.9f, 0.5f);
  int len;
  TexChannels ch = eval_at(m, 0.4f, &len);
  check("stencil: slots kept", len, 2, 0);
  check("stencil: col[0]", ch.col[0], 0.35 * 0.2 + 0.65 * 0.6, 2e-6);
  /* chained: slot 1 also stencil (and maps Col), slot 2 alpha mix: factor 0.5 * 0.7 */
  sf(m, 1, "use_stencil", 1);
  slot_global(m, 2, "lin");
  sv(m, 2, "offset", -0.2f, 0, 0); /* tin 0.6 */
  sf(m, 2, "map_color", 0);
  sf(m, 2, "map_alpha", 1);
  ch = eval_at(m, 0.4f, &len);
  check("stencil chain: slots", len, 3, 0);
  check("stencil chain: alpha", ch.alpha, 0.6 * 0.35 * 1.0 + (1 - 0.6 * 0.35) * 0.4, 2e-6);
  /* a trailing stencil slot mapping nothing is dropped */
  slot_global(m, 3, "lin");
  sf(m, 3, "map_color", 0);
  sf(m, 3, "use_stencil", 1);
  eval_at(m, 0.4f, &len);
  check("trailing stencil dropped", len, 3, 0);

  /* Neg: tin 0.7 -> 0.3 */
  m = new_material("neg");
  slot_global(m, 0, "lin");
  sf(m, 0, "invert", 1);
  sv(m, 0, "color", 0.2f, 0.9f, 0.5f);
  ch = eval_at(m, 0.4f, NULL);
  check("neg col[1]", ch.col[1], 0.3 * 0.9 + 0.7 * 0.3, 2e-6);

  /* RGB texture mapped to Col: colour = ramp rgb, factor = ramp alpha */
  double tin = 0.7, rgba[4];
  for (int i = 0; i < 4; i++) rgba[i] = (1 - tin) * C0[i] + tin * C1[i];
  m = new_material("rgb");
  slot_global(m, 0, "ramp");
  sf(m, 0, "color_factor", 0.9);
  sf(m, 0, "map_alpha", 1);
  sf(m, 0, "default_value", 1.0);
  ch = eval_at(m, 0.4f, NULL);
  const double O[3] = {0.6, 0.3, 0.8};
  for (int i = 0; i < 3; i++) {
    const double f = rgba[3] * 0.9;
    check("rgb tex to col", ch.col[i], f * rgba[i] + (1 - f) * O[i], 2e-6);
  }
  check("rgb tex to alpha uses ramp alpha", ch.alpha, rgba[3] * 1.0 + (1 - rgba[3]) * 0.4, 2e-6);
  /* Neg on an RGB texture inverts the colour */
  sf(m, 0, "invert", 1);
  ch = eval_at(m, 0.4f, NULL);
  check("neg rgb col[0]", ch.col[0], rgba[3] * 0.9 * (1 - rgba[0]) + (1 - rgba[3] * 0.9) * O[0], 2e-6);
  sf(m, 0, "invert", 0);
  /* No RGB: intensity 0.35 R + 0.45 G + 0.2 B, slot colour blended */
  sf(m, 0, "use_rgb_to_intensity", 1);
  sv(m, 0, "color", 0.2f, 0.9f, 0.5f);
  ch = eval_at(m, 0.4f, NULL);
  const double ti = 0.35 * rgba[0] + 0.45 * rgba[1] + 0.2 * rgba[2];
  check("no rgb col[2]", ch.col[2], ti * 0.9 * 0.5 + (1 - ti * 0.9) * 0.8, 2e-6);
  check("no rgb alpha", ch.alpha, ti * 1.0 + (1 - ti) * 0.4, 2e-6);
}

static void test_dvar_factors_hard(void)
{
  /* BI_FACTS: material alpha 0 with DVar 1 makes white opaque; alpha 1 with DVar 0 makes
     white transparent.  x = 1 -> tin 1 (white). */
  int m = new_material("dvar");
  slot_global(m, 0, "lin");
  sf(m, 0, "map_color", 0);
  sf(m, 0, "map_alpha", 1);
  ok(RE_scene_validate(sc));
  int failed;
  TexStack *st = tex_stack_compile(sc, mat(m), &failed);
  TexInput in;
  memset(&in, 0, sizeof(in));
  in.glob[0] = 1.0f;
  TexChannels ch = base_channels();
  ch.alpha = 0.0f;
  tex_stack_eval(st, &in, &ch);
  check("alpha 0 DVar 1 white -> opaque", ch.alpha, 1.0, 1e-6);
  tex_stack_free(st);
  sf(m, 0, "default_value", 0.0);
  st = tex_stack_compile(sc, mat(m), &failed);
  ch = base_channels();
  ch.alpha = 1.0f;
  tex_stack_eval(st, &in, &ch);
  check("alpha 1 DVar 0 white -> transparent", ch.alpha, 0.0, 1e-6);
  tex_stack_free(st);
  /* Ref / Spec / Amb / Hard with factors */
  m = new_material("chans");
  slot_global(m, 0, "lin");
  sf(m, 0, "map_color", 0);
  sf(m, 0, "map_ref", 1);
  sf(m, 0, "map_spec", 1);
  sf(m, 0, "map_amb", 1);
  sf(m, 0, "map_hard", 1);
  sf(m, 0, "ref_factor", 0.5);
  sf(m, 0, "spec_factor", 0.25);
  sf(m, 0, "amb_factor", 2.0);
  sf(m, 0, "default_value", 0.8);
  ch = eval_at(m, 0.4f, NULL);
  check("ref", ch.ref, 0.35 * 0.8 + 0.65 * 0.5, 2e-6);
  check("spec", ch.spec, 0.175 * 0.8 + 0.825 * 0.35, 2e-6);
  check("amb (factor 2, clamped)", ch.amb, clamp01(1.4 * 0.8 + (1 - 1.4) * 0.45), 2e-6);
  check("hard (blended /128, truncated)", ch.hard, floor(128 * (0.7 * 0.8 + 0.3 * 50 / 128.0)), 1e-4);
}

static void test_coordinates(void)
{
  /* Object: translate (1, 2, 3) * rotate 30 deg about Z * scale (2, 0.5, 1) */
  int ob = RE_scene_add(sc, RE_DATA_OBJECT, "empty");
  const double a = 30.0 * M_PI / 180.0, S[3] = {2, 0.5, 1};
  float M[16] = {0};
  M[0] = (float)(cos(a) * S[0]); M[1] = (float)(-sin(a) * S[1]); M[3] = 1;
  M[4] = (float)(sin(a) * S[0]); M[5] = (float)(cos(a) * S[1]); M[7] = 2;
  M[10] = 1; M[11] = 3; M[15] = 1;
  ok(RE_scene_set_floatv(sc, RE_DATA_OBJECT, ob, "matrix", M, 16));
  const double local[3] = {0.3, -0.4, 0.2};
  float glob[3];
  for (int r = 0; r < 3; r++)
    glob[r] = (float)(M[4 * r] * local[0] + M[4 * r + 1] * local[1] + M[4 * r + 2] * local[2] + M[4 * r + 3]);
  int m = new_material("object");
  ss(m, 0, "texture", "lin");
  ss(m, 0, "texture_coords", "OBJECT");
  ss(m, 0, "object", "empty");
  ss(m, 0, "mapping_x", "Y");
  sv(m, 0, "scale", 0.5f, 1, 1);
  sv(m, 0, "offset", 0.1f, 0, 0);
  sf(m, 0, "map_color", 0);
  sf(m, 0, "map_alpha", 1);
  ok(RE_scene_validate(sc));
  int failed;
  TexStack *st = tex_stack_compile(sc, mat(m), &failed);
  check("object: flags need glob", (tex_stack_flags(st) & TEX_NEEDS_GLOB) != 0, 1, 0);
  TexInput in;
  memset(&in, 0, sizeof(in));
  memcpy(in.glob, glob, sizeof(glob));
  TexChannels ch = base_channels();
  ch.alpha = 0;
  tex_stack_eval(st, &in, &ch);
  const double x = 0.5 * (local[1] + 0.1);
  check("object coords (rotated, scaled)", ch.alpha, (1 + x) / 2, 2e-6);
  tex_stack_free(st);
  /* Orco with the texture space of a box mesh */
  int me = RE_scene_add(sc, RE_DATA_MESH, "box");
  float co[24];
  int k = 0;
  for (int i = 0; i < 8; i++) {
    co[k++] = (i & 1) ? 3.5f : 0.5f;
    co[k++] = (i & 2) ? -1.0f : -2.0f;
    co[k++] = (i & 4) ? 1.25f : 1.0f;
  }
  const int tris[3] = {0, 1, 2};
  ok(RE_scene_set_mesh(sc, me, 8, co, 1, tris, NULL));
  float loc[3], size[3];
  tex_mesh_texspace(scene_data(sc, RE_DATA_MESH, me), loc, size);
  check("texspace loc x", loc[0], 2.0, 1e-6);
  check("texspace size y", size[1], 0.5, 1e-6);
  check("texspace size z", size[2], 0.125, 1e-6);
  m = new_material("orco");
  ss(m, 0, "texture", "lin");
  ss(m, 0, "mapping_x", "Z");
  sf(m, 0, "map_color", 0);
  sf(m, 0, "map_alpha", 1);
  ok(RE_scene_validate(sc));
  st = tex_stack_compile(sc, mat(m), &failed);
  check("orco: flags", tex_stack_flags(st), TEX_NEEDS_ORCO | TEX_MAPS_ALPHA, 0);
  const float p[3] = {1.0f, -1.2f, 1.2f};
  for (int i = 0; i < 3; i++) in.orco[i] = (p[i] - loc[i]) / size[i];
  ch = base_channels();
  ch.alpha = 0;
  tex_stack_eval(st, &in, &ch);
  check("orco z", ch.alpha, (1 + (1.2 - 1.125) / 0.125) / 2, 2e-6);
  tex_stack_free(st);
  /* singular mapping object: compile fails with a message naming the slot */
  int ob2 = RE_scene_add(sc, RE_DATA_OBJECT, "flat");
  float Z[16] = {1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  ok(RE_scene_set_floatv(sc, RE_DATA_OBJECT, ob2, "matrix", Z, 16));
  m = new_material("singular");
  ss(m, 0, "texture", "lin");
  ss(m, 0, "texture_coords", "OBJECT");
  ss(m, 0, "object", "flat");
  ok(RE_scene_validate(sc));
  st = tex_stack_compile(sc, mat(m), &failed);
  check("singular object fails", failed, 1, 0);
  check("singular message names the object", strstr(RE_scene_error(sc), "'flat'") != NULL, 1, 0);
  tex_stack_free(st);
}

static void test_dropping(void)
{
  int m = new_material("drop");
  slot_global(m, 0, "lin");
  sf(m, 0, "use", 0);                   /* disabled */
  sf(m, 1, "map_color", 1);             /* no texture */
  slot_global(m, 2, "lin");
  sf(m, 2, "color_factor", 0);          /* zero factor on the only mapped channel */
  slot_global(m, 3, "lin");
  sf(m, 3, "map_color", 0);             /* maps nothing */
  sf(m, 3, "map_emit", 1);
  sf(m, 3, "emit_factor", 0);
  ok(RE_scene_validate(sc));
  int failed = 1;
  TexStack *st = tex_stack_compile(sc, mat(m), &failed);
  check("all slots dropped -> NULL", st == NULL, 1, 0);
  check("dropping is not a failure", failed, 0, 0);
  check("NULL stack flags", tex_stack_flags(st), 0, 0);
  TexChannels ch = base_channels();
  TexInput in;
  memset(&in, 0, sizeof(in));
  tex_stack_eval(NULL, &in, &ch);
  check("NULL stack leaves channels", ch.col[0], 0.6f, 0);
  /* the public stack entry point agrees with the internal one */
  slot_global(m, 4, "lin");
  RE_TexPoint pt;
  memset(&pt, 0, sizeof(pt));
  pt.glob[0] = 0.4f;
  RE_TexChannels rc = {{0.6f, 0.3f, 0.8f}, 0.4f, 0.25f, 0.5f, 0.35f, 50.0f, 0.45f};
  ok(RE_texture_stack_evaluate(sc, m, &pt, &rc));
  check("RE_texture_stack_evaluate col[0]", rc.col[0], 0.7 * 1.0 + 0.3 * 0.6, 2e-6);
  check("RE_texture_stack_evaluate col[1]", rc.col[1], 0.3 * 0.3, 2e-6);
}

/* A stack whose slots all multiply Alpha stops where Alpha is 0 (alpha_tail):
 * the same channels as the stack made to evaluate every slot (its last slot
 * also maps Emit, so no tail), wherever Alpha reaches 0 first. */
static void test_alpha_tail(void)
{
  const int m = new_material("tail"), full = new_material("tail_full");
  for (int k = 0; k < 2; k++) {
    const int mm = k ? full : m;
    const char *tex[3] = {"lin", "ramp", "lin"};
    for (int s = 0; s < 3; s++) {
      slot_global(mm, s, tex[s]);
      sf(mm, s, "map_color", 0);
      sf(mm, s, "map_alpha", 1);
      ss(mm, s, "blend_type", "MULTIPLY");
    }
    sv(mm, 2, "offset", 0.5f, 0.0f, 0.0f); /* the last slot reaches 0 at x = -1.5 */
    if (k) sf(mm, 2, "map_emit", 1);
  }
  ok(RE_scene_validate(sc));
  int failed = 0;
  TexStack *st = tex_stack_compile(sc, mat(m), &failed);
  TexStack *sf_ = tex_stack_compile(sc, mat(full), &failed);
  check("every slot multiplies Alpha: the tail is the whole stack", tex_stack_tail_start(st), 0,
        0);
  check("a slot mapping Emit ends the tail", tex_stack_tail_start(sf_), 3, 0);
  int zeros = 0, same = 1;
  for (int i = 0; i <= 40; i++) {
    TexInput in;
    memset(&in, 0, sizeof(in));
    in.glob[0] = -2.0f + 0.1f * (float)i;
    TexChannels a = base_channels(), b = base_channels();
    tex_stack_eval(st, &in, &a);
    tex_stack_eval(sf_, &in, &b);
    zeros += a.alpha == 0.0f;
    /* == : a zero Alpha may differ in sign only */
    same &= a.alpha == b.alpha && a.col[0] == b.col[0] && a.col[1] == b.col[1] &&
            a.col[2] == b.col[2] && a.ref == b.ref && a.spec == b.spec && a.hard == b.hard &&
            a.amb == b.amb;
  }
  check("the stop changes no channel", same, 1, 0);
  check("points where Alpha is 0 (the stop happens)", zeros >= 5, 1, 0);
  /* a material Alpha of 0 multiplied stays 0: nothing is evaluated */
  TexInput in;
  memset(&in, 0, sizeof(in));
  in.glob[0] = 0.5f;
  TexChannels z = base_channels();
  z.alpha = 0.0f;
  tex_stack_eval(st, &in, &z);
  check("Alpha 0 stays 0", z.alpha, 0.0, 0);
  tex_stack_free(st);
  tex_stack_free(sf_);
}

static int texspace_mode(const char *path)
{
  json_error_t err;
  json_t *root = json_load_file(path, 0, &err);
  if (!root) {
    printf("FAIL %s: %s\n", path, err.text);
    return 1;
  }
  const char *name;
  json_t *v;
  json_object_foreach(root, name, v) {
    json_t *verts = json_object_get(v, "verts");
    int n = (int)json_array_size(verts);
    float co[64 * 3];
    for (int i = 0; i < n && i < 64; i++)
      for (int k = 0; k < 3; k++)
        co[3 * i + k] = (float)json_number_value(json_array_get(json_array_get(verts, (size_t)i), (size_t)k));
    Mesh me;
    memset(&me, 0, sizeof(me));
    me.auto_texspace = 1;
    me.totvert = n;
    me.co = co;
    float loc[3], size[3];
    tex_mesh_texspace(&me, loc, size);
    for (int k = 0; k < 3; k++) {
      char what[128];
      const double wl = json_number_value(json_array_get(json_object_get(v, "loc"), (size_t)k));
      const double ws = json_number_value(json_array_get(json_object_get(v, "size"), (size_t)k));
      snprintf(what, sizeof(what), "%s texspace_location[%d]", name, k);
      check(what, loc[k], wl, 1e-6 * fmax(1.0, fabs(wl)));
      snprintf(what, sizeof(what), "%s texspace_size[%d]", name, k);
      check(what, size[k], ws, 1e-6 * fabs(ws));
    }
  }
  json_decref(root);
  printf("%d checks, %d failures\n", checks, failures);
  return failures != 0;
}

int main(int argc, char **argv)
{
  if (argc > 2 && strcmp(argv[1], "--texspace") == 0) return texspace_mode(argv[2]);
  sc = RE_scene_new();
  make_textures();
  test_blend_modes();
  test_stencil_neg_norgb();
  test_dvar_factors_hard();
  test_coordinates();
  test_dropping();
  test_alpha_tail();
  RE_scene_free(sc);
  printf("%d checks, %d failures\n", checks, failures);
  return failures != 0;
}
