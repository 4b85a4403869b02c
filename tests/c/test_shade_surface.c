/* SPDX-License-Identifier: GPL-2.0-or-later
 * The lamp loop of shade_surface through whole renders, against closed
 * forms: a ground plane seen straight down by the centre pixel, lit by each
 * lamp type (BI_FACTS.md, "Materials" and "Lamps and shadows"); ambient,
 * emit, shadeless, No Diffuse / No Specular, negative lamps, shadows; world
 * sky Blend / Real / Paper and mist. */
#include "shaders.h"
#include "test_shade_scene.h"
#include "test_shade_units.h"
#include "world.h"

#define RES 9 /* odd: the centre pixel's ray is the camera axis */

static RE_Scene *ground_scene(void)
{
  RE_Scene *sc = RE_scene_new();
  RE_scene_set_float(sc, RE_DATA_SETTINGS, 0, "resolution_x", RES);
  RE_scene_set_float(sc, RE_DATA_SETTINGS, 0, "resolution_y", RES);
  float cm[16];
  ts_matrix(cm, 0, 0, 5, 1);
  RE_scene_set_floatv(sc, RE_DATA_CAMERA, 0, "matrix", cm, 16);
  ts_material(sc, "Ground");
  ts_rect(sc, "Ground", -50, 50, -50, 50, 0, "Ground");
  return sc;
}

/* A lamp whose -Z axis points along the downward direction tilted by th about Y. */
static int tilted_lamp(RE_Scene *sc, const char *name, const char *type, double th)
{
  int la = ts_lamp(sc, name, type, 0, 0, 0);
  float m[16] = {(float)cos(th), 0, (float)sin(th), 0, 0, 1, 0, 0, (float)-sin(th), 0,
                 (float)cos(th), 3, 0, 0, 0, 1};
  RE_scene_set_floatv(sc, RE_DATA_LAMP, la, "matrix", m, 16);
  return la;
}

/* Render and return the centre pixel. */
static void centre(RE_Scene *sc, float r[4])
{
  RE_Render *re = ts_render_new(sc);
  RE_Callbacks cb = {0};
  if (RE_render_frame(re, &cb) != RE_OK) printf("render: %s\n", RE_render_error(re));
  int ch;
  const float *px = RE_render_pass(re, "Combined", &ch);
  const int i = (RES / 2) * RES + RES / 2;
  for (int k = 0; k < 4; k++) r[k] = px[4 * i + k];
  RE_render_free(re);
  RE_scene_free(sc);
}

static void test_lamps(void)
{
  const double th = 0.6, cd = 0.8 * 0.8; /* Col * Ref */
  const double ct = 1.0 / 1.1;           /* CookTorr with h = n and n.v = 1 */
  float c[4];
  RE_Scene *sc;
  /* sun: Lambert + CookTorr */
  sc = ground_scene();
  tilted_lamp(sc, "Sun", "SUN", th);
  centre(sc, c);
  double want = cd * cos(th) + 0.5 * pow(cos(th / 2), 50) / 1.1;
  CHECK_NEAR(c[0], want, 1e-5, "sun");
  CHECK_NEAR(c[3], 1.0, 0, "opaque alpha");
  /* sun, No Specular, energy 2, colour */
  sc = ground_scene();
  int la = tilted_lamp(sc, "Sun", "SUN", th);
  RE_scene_set_float(sc, RE_DATA_LAMP, la, "no_specular", 1);
  RE_scene_set_float(sc, RE_DATA_LAMP, la, "energy", 2);
  const float lc[3] = {1.0f, 0.5f, 0.0f};
  RE_scene_set_floatv(sc, RE_DATA_LAMP, la, "color", lc, 3);
  centre(sc, c);
  for (int k = 0; k < 3; k++) CHECK_NEAR(c[k], 2 * lc[k] * cd * cos(th), 1e-5, "no specular");
  /* No Diffuse */
  sc = ground_scene();
  la = tilted_lamp(sc, "Sun", "SUN", th);
  RE_scene_set_float(sc, RE_DATA_LAMP, la, "no_diffuse", 1);
  centre(sc, c);
  CHECK_NEAR(c[0], 0.5 * pow(cos(th / 2), 50) / 1.1, 1e-5, "no diffuse");
  /* hemi: 0.5 nl + 0.5 diffuse, plain power specular */
  sc = ground_scene();
  tilted_lamp(sc, "Hemi", "HEMI", th);
  centre(sc, c);
  CHECK_NEAR(c[0], cd * (0.5 * cos(th) + 0.5) + 0.5 * pow(cos(th / 2), 50), 1e-5, "hemi");
  /* point lamp 3 above, inverse square falloff, D 20 */
  sc = ground_scene();
  la = ts_lamp(sc, "Point", "LOCAL", 0, 0, 3);
  RE_scene_set_string(sc, RE_DATA_LAMP, la, "falloff_type", "INVERSE_SQUARE");
  centre(sc, c);
  double vis = 20.0 / (20.0 + 9.0);
  CHECK_NEAR(c[0], vis * (cd + 0.5 * ct), 1e-5, "point inverse square");
  /* spot 3 above pointing down: falloff (inverse linear) times the cosine 1 */
  sc = ground_scene();
  ts_lamp(sc, "Spot", "SPOT", 0, 0, 3);
  centre(sc, c);
  vis = 20.0 / 23.0;
  CHECK_NEAR(c[0], vis * (cd + 0.5 * ct), 1e-5, "spot");
  /* negative point lamp: removes light (ambient present so the sum stays readable) */
  sc = ground_scene();
  la = ts_lamp(sc, "Neg", "LOCAL", 0, 0, 3);
  RE_scene_set_float(sc, RE_DATA_LAMP, la, "use_negative", 1);
  centre(sc, c);
  CHECK_NEAR(c[0], -20.0 / 23.0 * (cd + 0.5 * ct), 1e-5, "negative lamp");
  /* area lamp: square of side a at height h over the point: exact form factor
   * F = (2/pi) [X/sqrt(1+X^2) atan(Y/sqrt(1+X^2)) + Y/sqrt(1+Y^2) atan(X/sqrt(1+Y^2))],
   * X = Y = a / 2h; intensity pi F D^2 / a^2 */
  sc = ground_scene();
  la = ts_lamp(sc, "Area", "AREA", 0, 0, 2);
  RE_scene_set_float(sc, RE_DATA_LAMP, la, "size", 1.5);
  RE_scene_set_float(sc, RE_DATA_LAMP, la, "distance", 2);
  centre(sc, c);
  double X = 1.5 / 4.0, s = sqrt(1 + X * X);
  double F = 2 / M_PI * 2 * (X / s * atan(X / s));
  double Ea = M_PI * F * 4.0 / (1.5 * 1.5);
  CHECK_NEAR(c[0], Ea * cd + 0.5 * ct * Ea, 1e-4, "area lamp");
}

static void test_material(void)
{
  float c[4];
  RE_Scene *sc = ground_scene();
  const float amb[3] = {0.2f, 0.4f, 0.6f};
  RE_scene_set_floatv(sc, RE_DATA_WORLD, 0, "ambient", amb, 3);
  RE_scene_set_float(sc, RE_DATA_MATERIAL, 0, "emit", 0.3);
  centre(sc, c);
  for (int k = 0; k < 3; k++) CHECK_NEAR(c[k], 0.8 * 0.3 + 0.5 * amb[k] * 0.8, 1e-6, "amb + emit");
  sc = ground_scene();
  RE_scene_set_float(sc, RE_DATA_MATERIAL, 0, "shadeless", 1);
  const float col[3] = {0.1f, 0.7f, 0.3f};
  RE_scene_set_floatv(sc, RE_DATA_MATERIAL, 0, "color", col, 3);
  tilted_lamp(sc, "Sun", "SUN", 0.3);
  centre(sc, c);
  for (int k = 0; k < 3; k++) CHECK_NEAR(c[k], col[k], 1e-6, "shadeless");
  /* Phong, other Ref and Spec */
  sc = ground_scene();
  RE_scene_set_string(sc, RE_DATA_MATERIAL, 0, "specular_shader", "PHONG");
  RE_scene_set_float(sc, RE_DATA_MATERIAL, 0, "ref", 0.5);
  RE_scene_set_float(sc, RE_DATA_MATERIAL, 0, "spec", 1.5);
  RE_scene_set_float(sc, RE_DATA_MATERIAL, 0, "hard", 20);
  tilted_lamp(sc, "Sun", "SUN", 0.4);
  centre(sc, c);
  CHECK_NEAR(c[0], 0.8 * 0.5 * cos(0.4) + 1.5 * pow(cos(0.2), 20), 1e-5, "phong material");
  /* a blocker between the sun and the point: only ambient (0) remains */
  sc = ground_scene();
  int la = tilted_lamp(sc, "Sun", "SUN", 0.0);
  RE_scene_set_float(sc, RE_DATA_LAMP, la, "use_shadow", 1);
  ts_material(sc, "Hidden");
  RE_scene_set_float(sc, RE_DATA_MATERIAL, 1, "traceable", 1);
  ts_rect(sc, "Block", -1, 1, -1, 1, 1, "Hidden");
  /* the camera must see the ground: put the blocker out of view of the camera
   * by making the camera ray start below it (clip_start) */
  RE_scene_set_float(sc, RE_DATA_CAMERA, 0, "clip_start", 4.5);
  centre(sc, c);
  CHECK_NEAR(c[0], 0.0, 1e-6, "shadowed");
  /* OnlyShadow: black, alpha = shadowed fraction * alpha (Premul, no sky) */
  sc = ground_scene();
  RE_scene_set_string(sc, RE_DATA_SETTINGS, 0, "alpha_mode", "PREMUL");
  la = tilted_lamp(sc, "Sun", "SUN", 0.0);
  RE_scene_set_float(sc, RE_DATA_LAMP, la, "use_shadow", 1);
  RE_scene_set_float(sc, RE_DATA_MATERIAL, 0, "only_shadow", 1);
  ts_material(sc, "Hidden");
  ts_rect(sc, "Block", -1, 1, -1, 1, 1, "Hidden");
  RE_scene_set_float(sc, RE_DATA_CAMERA, 0, "clip_start", 4.5);
  centre(sc, c);
  CHECK_NEAR(c[0], 0.0, 1e-6, "only shadow colour");
  CHECK_NEAR(c[3], 1.0, 1e-6, "only shadow alpha in shadow");
}

static void test_world(void)
{
  /* empty scene, camera looking horizontally along +Y (local +Y = world +Z) */
  RE_Scene *sc = RE_scene_new();
  RE_scene_set_float(sc, RE_DATA_SETTINGS, 0, "resolution_x", RES);
  RE_scene_set_float(sc, RE_DATA_SETTINGS, 0, "resolution_y", RES);
  float cm[16] = {1, 0, 0, 0, 0, 0, -1, 0, 0, 1, 0, 1, 0, 0, 0, 1};
  RE_scene_set_floatv(sc, RE_DATA_CAMERA, 0, "matrix", cm, 16);
  const float hor[3] = {0.2f, 0.4f, 0.6f}, zen[3] = {1.0f, 0.0f, 0.0f};
  RE_scene_set_floatv(sc, RE_DATA_WORLD, 0, "horizon", hor, 3);
  RE_scene_set_floatv(sc, RE_DATA_WORLD, 0, "zenith", zen, 3);
  RE_Render *re = ts_render_new(sc);
  ShadeInput shi;
  ts_shi(&shi, re, -1);
  float sky[3];
  for (int py = 0; py < RES; py += 4) {
    float o[3];
    RE_render_camera_ray(re, RES / 2 + 0.5f, py + 0.5f, o, shi.view);
    shi.px = RES / 2;
    shi.py = py;
    /* no Blend: horizon everywhere */
    re->scene->world.sky_blend = 0;
    shade_sky(&shi, sky);
    CHECK_NEAR(sky[0], hor[0], 1e-7, "plain horizon");
    re->scene->world.sky_blend = 1;
    /* Blend: |0.5 + view_y| in camera space; the camera's up is world Z */
    re->scene->world.sky_real = 0;
    re->scene->world.sky_paper = 0;
    double b = fabs(0.5 + shi.view[2]);
    CHECK_NEAR(shade_sky_blend(&shi), b, 1e-6, "blend factor");
    shade_sky(&shi, sky);
    CHECK_NEAR(sky[1], (1 - b) * hor[1] + b * zen[1], 1e-6, "blend colour");
    /* Real: |view . up| */
    re->scene->world.sky_real = 1;
    CHECK_NEAR(shade_sky_blend(&shi), fabs(shi.view[2]), 1e-6, "real factor");
    /* Paper: 0.5 + 0.5 screen y */
    re->scene->world.sky_paper = 1;
    CHECK_NEAR(shade_sky_blend(&shi), 0.5 + 0.5 * (2.0 * (py + 0.5) / RES - 1), 1e-6, "paper");
  }
  /* the centre of a level camera is on the horizon: Real gives the horizon colour */
  re->scene->world.sky_paper = 0;
  RE_render_camera_ray(re, RES / 2 + 0.5f, RES / 2 + 0.5f, (float[3]){0}, shi.view);
  shade_sky(&shi, sky);
  CHECK_NEAR(sky[2], hor[2], 1e-6, "real horizon at eye level");

  /* mist: start 5, depth 10 */
  World *wo = &re->scene->world;
  wo->use_mist = 1;
  wo->mist_start = 5;
  wo->mist_depth = 10;
  wo->mist_height = 0;
  wo->mist_intensity = 0;
  const float p[3] = {0, 0, 0};
  const double ds[5] = {2, 5, 8, 12, 20};
  for (int i = 0; i < 5; i++) {
    double f = (ds[i] - 5) / 10;
    f = f < 0 ? 0 : (f > 1 ? 1 : f);
    wo->mist_falloff = 1;
    CHECK_NEAR(shade_mist_factor(re, p, (float)ds[i]), 1 - f, 1e-6, "mist linear");
    wo->mist_falloff = 0;
    CHECK_NEAR(shade_mist_factor(re, p, (float)ds[i]), 1 - f * f, 1e-6, "mist quadratic");
    wo->mist_falloff = 2;
    CHECK_NEAR(shade_mist_factor(re, p, (float)ds[i]), 1 - sqrt(f), 1e-6, "mist sqrt");
  }
  /* height: none above h, ((h - z) / h)^2 scaled below */
  wo->mist_falloff = 1;
  wo->mist_height = 4;
  const float hi[3] = {0, 0, 5}, mid[3] = {0, 0, 1};
  CHECK_NEAR(shade_mist_factor(re, hi, 12), 1.0, 1e-6, "mist above its height");
  CHECK_NEAR(shade_mist_factor(re, mid, 12), 1 - 0.7 * (3.0 / 4) * (3.0 / 4), 1e-6, "mist height");
  /* minimum intensity, distance computed from the camera (at (0,0,1)) */
  wo->mist_height = 0;
  wo->mist_intensity = 0.25f;
  const float far[3] = {0, 12, 1};
  CHECK_NEAR(shade_mist_factor(re, far, -1), (1 - 0.7) * 0.75, 1e-5, "mist intensity, auto depth");
  wo->use_mist = 0;
  CHECK_NEAR(shade_mist_factor(re, far, -1), 1.0, 0, "mist off");
  RE_render_free(re);
  RE_scene_free(sc);
}

int main(void)
{
  test_lamps();
  test_material();
  test_world();
  return test_finish("test_shade_surface");
}
