/* SPDX-License-Identifier: GPL-2.0-or-later
 * Ray shadows through the shadow query (shadow_lamp) on small scenes built
 * with the public API:
 *  - a soft penumbra converging to its analytic value as samples grow;
 *  - Adaptive QMC casting fewer rays in fully lit / fully shadowed regions
 *    (counted) with exact results there, and a penumbra error like Constant QMC's;
 *  - TraShadow through ZTransp surfaces, non-traceable and non-casting surfaces;
 *  - no self-shadowing acne on a coarse low-poly sphere, near and far from the origin;
 *  - no shadow rays at all when lamps, materials or settings switch shadows off. */
#include <float.h>

#include "lamp.h"
#include "shadow.h"
#include "test_shade_scene.h"
#include "test_shade_units.h"

/* Penumbra scene: ground z = 0, an occluding half-plane x > E at height Hc,
 * a soft point lamp at height Hl above the origin (disc radius R). */
#define Hl 10.0
#define Hc 5.0
#define E 0.2
#define R 1.0

/* Visible fraction of the lamp disc from the origin: the occluder edge
 * projects to the line x = c = E Hl / Hc on the lamp plane and hides the
 * circular segment beyond it. */
static double penumbra_exact(void)
{
  const double c = E * Hl / Hc;
  const double seg = R * R * acos(c / R) - c * sqrt(R * R - c * c);
  return 1.0 - seg / (M_PI * R * R);
}

static RE_Scene *penumbra_scene(int samples, const char *method)
{
  RE_Scene *sc = RE_scene_new();
  ts_material(sc, "Ground");
  ts_material(sc, "Block");
  ts_rect(sc, "Ground", -20, 20, -20, 20, 0, "Ground");
  ts_rect(sc, "Block", (float)E, 40, -40, 40, (float)Hc, "Block");
  int la = ts_lamp(sc, "Lamp", "LOCAL", 0, 0, (float)Hl);
  RE_scene_set_float(sc, RE_DATA_LAMP, la, "use_shadow", 1);
  RE_scene_set_float(sc, RE_DATA_LAMP, la, "shadow_soft_size", 2 * R);
  RE_scene_set_float(sc, RE_DATA_LAMP, la, "shadow_ray_samples", samples);
  RE_scene_set_string(sc, RE_DATA_LAMP, la, "shadow_ray_sample_method", method);
  return sc;
}

static const float UP[3] = {0, 0, 1};

/* Mean light fraction and rays cast over `npix` pixels at point co. */
static double shadow_at(RE_Render *re, const float co[3], int npix, double exact, double *r_rms,
                        uint64_t *r_rays)
{
  ShadeInput shi;
  ts_shi(&shi, re, 0);
  double sum = 0, se = 0;
  for (int p = 0; p < npix; p++) {
    shi.px = p % 8;
    shi.py = p / 8;
    float sh[3];
    shadow_lamp(&shi, &re->lamps[0], &(ShadowReceiver){shi.ma, shi.hit, shi.media}, co, UP, sh);
    sum += sh[0];
    se += (sh[0] - exact) * (sh[0] - exact);
  }
  if (r_rms) *r_rms = sqrt(se / npix);
  if (r_rays) *r_rays = shi.stats.shadow_rays;
  return sum / npix;
}

static void test_penumbra(void)
{
  const double exact = penumbra_exact();
  const float origin[3] = {0, 0, 0};
  double prev = 1e9;
  printf("penumbra exact %.5f\n", exact);
  const int Ns[4] = {2, 4, 8, 16};
  for (int i = 0; i < 4; i++) {
    RE_Scene *sc = penumbra_scene(Ns[i], "CONSTANT_QMC");
    RE_Render *re = ts_render_new(sc);
    double rms;
    uint64_t rays;
    double mean = shadow_at(re, origin, 64, exact, &rms, &rays);
    printf("constant QMC N=%2d (%3d rays): mean %.5f rms error %.5f\n", Ns[i], Ns[i] * Ns[i],
           mean, rms);
    CHECK(rays == (uint64_t)(64 * Ns[i] * Ns[i]), "constant QMC casts N^2 rays");
    CHECK(rms < prev, "penumbra error shrinks with samples (%g after %g)", rms, prev);
    prev = rms;
    /* the per-pixel rotation averages out: the mean over pixels is close even at low N */
    CHECK_NEAR(mean, exact, 0.03, "penumbra mean");
    RE_render_free(re);
    RE_scene_free(sc);
  }
  CHECK(prev < 0.01, "penumbra at 256 rays within 1%% (%g)", prev);
}

static void test_adaptive(void)
{
  const double exact = penumbra_exact();
  const int N = 8;
  const float lit[3] = {-5, 0, 0}, dark[3] = {5, 0, 0}, pen[3] = {0, 0, 0};
  RE_Scene *sc_c = penumbra_scene(N, "CONSTANT_QMC");
  RE_Scene *sc_a = penumbra_scene(N, "ADAPTIVE_QMC");
  RE_Render *rc = ts_render_new(sc_c), *ra = ts_render_new(sc_a);
  const double thr = ra->lamps[0].threshold;
  uint64_t rays_c, rays_a;
  double rms_c, rms_a;
  double v = shadow_at(ra, lit, 64, 1.0, &rms_a, &rays_a);
  shadow_at(rc, lit, 64, 1.0, &rms_c, &rays_c);
  printf("fully lit: adaptive %llu rays, constant %llu rays\n", (unsigned long long)rays_a,
         (unsigned long long)rays_c);
  CHECK_NEAR(v, 1.0, thr, "adaptive fully lit within the threshold");
  CHECK(rays_a * 2 < rays_c, "adaptive saves rays where fully lit");
  /* BI's rule: it stops right after a third of the rays */
  CHECK(rays_a == 64 * (uint64_t)(N * N / 3 + 1), "stops after a third (%llu)",
        (unsigned long long)rays_a);
  v = shadow_at(ra, dark, 64, 0.0, &rms_a, &rays_a);
  shadow_at(rc, dark, 64, 0.0, &rms_c, &rays_c);
  printf("fully shadowed: adaptive %llu rays, constant %llu rays\n", (unsigned long long)rays_a,
         (unsigned long long)rays_c);
  CHECK_NEAR(v, 0.0, thr, "adaptive fully shadowed within the threshold");
  CHECK(rays_a * 2 < rays_c, "adaptive saves rays where fully shadowed");
  double mean_a = shadow_at(ra, pen, 64, exact, &rms_a, &rays_a);
  double mean_c = shadow_at(rc, pen, 64, exact, &rms_c, &rays_c);
  printf("penumbra: adaptive %llu rays mean %.5f rms %.5f; constant %llu rays mean %.5f rms %.5f\n",
         (unsigned long long)rays_a, mean_a, rms_a, (unsigned long long)rays_c, mean_c, rms_c);
  CHECK(rays_a == rays_c, "penumbra: adaptive casts every ray");
  CHECK(rms_a < 0.03 && rms_c < 0.03, "penumbra errors at N=8");
  RE_render_free(rc);
  RE_render_free(ra);
  RE_scene_free(sc_c);
  RE_scene_free(sc_a);
}

/* TraShadow: receiver Ground, occluders at heights 2 and 3 under a sun. */
static void test_transparent(void)
{
  RE_Scene *sc = RE_scene_new();
  int g = ts_material(sc, "Ground");
  int gt = ts_material(sc, "GroundTra");
  int gl = ts_material(sc, "Glass");
  int gl2 = ts_material(sc, "Glass2");
  int ghost = ts_material(sc, "Ghost");
  int nocast = ts_material(sc, "NoCast");
  (void)g;
  RE_scene_set_float(sc, RE_DATA_MATERIAL, gt, "transparent_shadow", 1);
  const float c1[3] = {1.0f, 0.5f, 0.2f}, c2[3] = {0.5f, 1.0f, 1.0f};
  RE_scene_set_float(sc, RE_DATA_MATERIAL, gl, "ztransp", 1);
  RE_scene_set_float(sc, RE_DATA_MATERIAL, gl, "alpha", 0.3);
  RE_scene_set_floatv(sc, RE_DATA_MATERIAL, gl, "color", c1, 3);
  RE_scene_set_float(sc, RE_DATA_MATERIAL, gl2, "ztransp", 1);
  RE_scene_set_float(sc, RE_DATA_MATERIAL, gl2, "alpha", 0.5);
  RE_scene_set_floatv(sc, RE_DATA_MATERIAL, gl2, "color", c2, 3);
  RE_scene_set_float(sc, RE_DATA_MATERIAL, ghost, "traceable", 0);
  RE_scene_set_float(sc, RE_DATA_MATERIAL, nocast, "cast_shadow", 0);
  /* strips along y: x in [0,1] one glass, [2,3] two glasses, [4,5] ghost, [6,7] nocast */
  ts_rect(sc, "A", -1, 1, -1, 1, 2, "Glass");
  ts_rect(sc, "B1", 1.5f, 3, -1, 1, 2, "Glass");
  ts_rect(sc, "B2", 1.5f, 3, -1, 1, 3, "Glass2");
  ts_rect(sc, "C", 3.5f, 5, -1, 1, 2, "Ghost");
  ts_rect(sc, "D", 5.5f, 7, -1, 1, 2, "NoCast");
  int la = ts_lamp(sc, "Sun", "SUN", 0, 0, 10);
  RE_scene_set_float(sc, RE_DATA_LAMP, la, "use_shadow", 1);
  RE_Render *re = ts_render_new(sc);
  ShadeInput shi;
  float sh[3];
  const float pa[3] = {0.5f, 0, 0}, pb[3] = {2.2f, 0, 0}, pc[3] = {4.2f, 0, 0},
              pd[3] = {6.2f, 0, 0}, pe[3] = {9, 0, 0};
  /* without TraShadow, ZTransp surfaces block */
  ts_shi(&shi, re, g);
  shadow_lamp(&shi, &re->lamps[0], &(ShadowReceiver){shi.ma, shi.hit, shi.media}, pa, UP, sh);
  CHECK(sh[0] == 0 && sh[1] == 0 && sh[2] == 0, "ztransp blocks without TraShadow");
  shadow_lamp(&shi, &re->lamps[0], &(ShadowReceiver){shi.ma, shi.hit, shi.media}, pc, UP, sh);
  CHECK(sh[0] == 1 && sh[1] == 1, "traceable 0 skipped");
  shadow_lamp(&shi, &re->lamps[0], &(ShadowReceiver){shi.ma, shi.hit, shi.media}, pd, UP, sh);
  CHECK(sh[0] == 1 && sh[1] == 1, "cast_shadow 0 skipped");
  shadow_lamp(&shi, &re->lamps[0], &(ShadowReceiver){shi.ma, shi.hit, shi.media}, pe, UP, sh);
  CHECK(sh[0] == 1 && sh[1] == 1 && sh[2] == 1, "open sky lit");
  /* with TraShadow: (1 - alpha) * colour per surface */
  ts_shi(&shi, re, gt);
  shadow_lamp(&shi, &re->lamps[0], &(ShadowReceiver){shi.ma, shi.hit, shi.media}, pa, UP, sh);
  for (int k = 0; k < 3; k++) CHECK_NEAR(sh[k], 0.7 * c1[k], 1e-6, "trashadow one glass");
  shadow_lamp(&shi, &re->lamps[0], &(ShadowReceiver){shi.ma, shi.hit, shi.media}, pb, UP, sh);
  for (int k = 0; k < 3; k++)
    CHECK_NEAR(sh[k], 0.7 * c1[k] * 0.5 * c2[k], 1e-6, "trashadow two glasses");
  CHECK(shi.stats.shadow_rays == 2, "one ray per hard shadow query");
  RE_render_free(re);
  RE_scene_free(sc);
}

/* A coarse flat-shaded sphere lit by a sun: every point on a face turned to
 * the sun must be fully lit (no self-shadowing acne), at the origin and far
 * from it; points on faces turned away are shadowed by the sphere itself. */
static void test_acne(float ox, float scale)
{
  enum { SEG = 8, RINGS = 4 };
  float co[3 * (2 + SEG * (RINGS - 1))];
  int tris[3 * (2 * SEG * (RINGS - 1))], nv = 0, nt = 0;
  co[nv++] = 0, co[nv++] = 0, co[nv++] = 1;
  for (int i = 1; i < RINGS; i++) {
    for (int j = 0; j < SEG; j++) {
      double th = M_PI * i / RINGS, ph = 2 * M_PI * j / SEG;
      co[nv++] = (float)(sin(th) * cos(ph));
      co[nv++] = (float)(sin(th) * sin(ph));
      co[nv++] = (float)cos(th);
    }
  }
  co[nv++] = 0, co[nv++] = 0, co[nv++] = -1;
  const int last = nv / 3 - 1;
  for (int j = 0; j < SEG; j++) {
    tris[nt++] = 0, tris[nt++] = 1 + j, tris[nt++] = 1 + (j + 1) % SEG;
  }
  for (int i = 0; i < RINGS - 2; i++) {
    for (int j = 0; j < SEG; j++) {
      int a = 1 + i * SEG + j, b = 1 + (i + 1) * SEG + j;
      int a1 = 1 + i * SEG + (j + 1) % SEG, b1 = 1 + (i + 1) * SEG + (j + 1) % SEG;
      tris[nt++] = a, tris[nt++] = b, tris[nt++] = b1;
      tris[nt++] = a, tris[nt++] = b1, tris[nt++] = a1;
    }
  }
  for (int j = 0; j < SEG; j++) {
    int base = 1 + (RINGS - 2) * SEG;
    tris[nt++] = base + j, tris[nt++] = last, tris[nt++] = base + (j + 1) % SEG;
  }
  RE_Scene *sc = RE_scene_new();
  ts_material(sc, "M");
  int me = RE_scene_add(sc, RE_DATA_MESH, "Ball");
  RE_scene_set_mesh(sc, me, nv / 3, co, nt / 3, tris, NULL);
  int ob = RE_scene_add(sc, RE_DATA_OBJECT, "Ball");
  RE_scene_set_string(sc, RE_DATA_OBJECT, ob, "mesh", "Ball");
  const char *mname = "M";
  RE_scene_set_object_materials(sc, ob, 1, &mname);
  float m[16];
  ts_matrix(m, ox, ox, 0.5f * ox, scale);
  RE_scene_set_floatv(sc, RE_DATA_OBJECT, ob, "matrix", m, 16);
  int la = ts_lamp(sc, "Sun", "SUN", 0, 0, 0);
  /* sun from an oblique direction: lamp -Z rotated */
  float lm[16] = {0.8f, 0, 0.6f, 0, 0, 1, 0, 0, -0.6f, 0, 0.8f, 0, 0, 0, 0, 1};
  RE_scene_set_floatv(sc, RE_DATA_LAMP, la, "matrix", lm, 16);
  RE_scene_set_float(sc, RE_DATA_LAMP, la, "use_shadow", 1);
  RE_Render *re = ts_render_new(sc);
  const LampRen *lr = &re->lamps[0];
  ShadeInput shi;
  ts_shi(&shi, re, 0);
  unsigned st = 7;
  int acne = 0, lit = 0, unlit = 0, dark_ok = 0;
  for (int f = 0; f < nt / 3; f++) {
    float w[3][3];
    for (int c = 0; c < 3; c++) mat4_mul_point(w[c], SCENE_OBJECTS(sc)[0].matrix, &co[3 * tris[3 * f + c]]);
    float e1[3], e2[3], n[3];
    for (int k = 0; k < 3; k++) e1[k] = w[1][k] - w[0][k], e2[k] = w[2][k] - w[0][k];
    n[0] = e1[1] * e2[2] - e1[2] * e2[1];
    n[1] = e1[2] * e2[0] - e1[0] * e2[2];
    n[2] = e1[0] * e2[1] - e1[1] * e2[0];
    double nl = -(n[0] * lr->vec[0] + n[1] * lr->vec[1] + n[2] * lr->vec[2]);
    double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (len == 0) continue;
    for (int k = 0; k < 3; k++) n[k] /= (float)len;
    for (int s = 0; s < 200; s++) {
      /* random barycentrics, including points right at edges and corners */
      st = st * 1664525u + 1013904223u;
      float u = (st >> 8) / 16777216.0f;
      st = st * 1664525u + 1013904223u;
      float v = (st >> 8) / 16777216.0f;
      if (u + v > 1) u = 1 - u, v = 1 - v;
      if (s < 3) u = (s == 1), v = (s == 2);
      RayHit hit = {0};
      hit.object = 0;
      hit.face = f;
      hit.u = u;
      hit.v = v;
      hit.t = 5.0f;
      shi.hit = &hit;
      float p[3], sh[3];
      for (int k = 0; k < 3; k++) p[k] = (1 - u - v) * w[0][k] + u * w[1][k] + v * w[2][k];
      shadow_lamp(&shi, lr, &(ShadowReceiver){shi.ma, shi.hit, shi.media}, p, n, sh);
      if (nl / len > 0.05) {
        lit++;
        if (sh[0] < 1.0f) acne++;
      }
      else if (nl / len < -0.05) {
        unlit++;
        if (sh[0] == 0.0f) dark_ok++;
      }
    }
  }
  printf("acne test at offset %g scale %g: %d lit points, %d acne; %d back points, %d shadowed\n",
         ox, scale, lit, acne, unlit, dark_ok);
  CHECK(acne == 0 && lit > 1000, "no acne on the lit side (%d of %d)", acne, lit);
  CHECK(dark_ok > unlit * 9 / 10, "back faces self-shadowed (%d of %d)", dark_ok, unlit);
  RE_render_free(re);
  RE_scene_free(sc);
}

/* Whole renders: no shadow ray unless lamp, material and settings ask for it. */
static uint64_t render_shadow_rays(int use_shadows, int use_raytrace, int lamp_shadow,
                                   int receive)
{
  RE_Scene *sc = RE_scene_new();
  RE_scene_set_float(sc, RE_DATA_SETTINGS, 0, "resolution_x", 16);
  RE_scene_set_float(sc, RE_DATA_SETTINGS, 0, "resolution_y", 12);
  RE_scene_set_float(sc, RE_DATA_SETTINGS, 0, "use_shadows", use_shadows);
  RE_scene_set_float(sc, RE_DATA_SETTINGS, 0, "use_raytrace", use_raytrace);
  float cm[16];
  ts_matrix(cm, 0, 0, 8, 1);
  RE_scene_set_floatv(sc, RE_DATA_CAMERA, 0, "matrix", cm, 16);
  int g = ts_material(sc, "Ground");
  RE_scene_set_float(sc, RE_DATA_MATERIAL, g, "receive_shadow", receive);
  ts_rect(sc, "Ground", -20, 20, -20, 20, 0, "Ground");
  ts_rect(sc, "Block", -0.5f, 0.5f, -0.5f, 0.5f, 1, "Ground");
  const char *types[4] = {"LOCAL", "SPOT", "SUN", "AREA"};
  for (int i = 0; i < 4; i++) {
    char name[16];
    snprintf(name, sizeof(name), "L%d", i);
    int la = ts_lamp(sc, name, types[i], 0.3f * i, 0, 5);
    RE_scene_set_float(sc, RE_DATA_LAMP, la, "use_shadow", lamp_shadow);
    RE_scene_set_float(sc, RE_DATA_LAMP, la, "shadow_ray_samples", 2);
  }
  RE_Render *re = ts_render_new(sc);
  RE_Callbacks cb = {0};
  RE_render_frame(re, &cb);
  RE_Stats st;
  RE_render_stats(re, &st);
  RE_render_free(re);
  RE_scene_free(sc);
  return st.shadow_rays;
}

static void test_no_shadow_rays(void)
{
  uint64_t on = render_shadow_rays(1, 1, 1, 1);
  printf("shadow rays with shadows on: %llu\n", (unsigned long long)on);
  CHECK(on > 0, "shadows on cast rays");
  CHECK(render_shadow_rays(0, 1, 1, 1) == 0, "use_shadows 0: no shadow rays");
  CHECK(render_shadow_rays(1, 0, 1, 1) == 0, "use_raytrace 0: no shadow rays");
  CHECK(render_shadow_rays(1, 1, 0, 1) == 0, "lamps without shadow: no shadow rays");
  CHECK(render_shadow_rays(1, 1, 1, 0) == 0, "receive_shadow 0: no shadow rays");
}

/* ---- benchmark (not run by the tests): test_shade_shadow --bench [threads] ----
 * Sphere (32 x 16 faces) on a plane under a soft point lamp, 320 x 240, OSA off,
 * shadow samples 8 (64 rays): Constant QMC against Adaptive QMC. */
static RE_Scene *bench_scene(const char *method, int threads)
{
  RE_Scene *sc = RE_scene_new();
  RE_scene_set_float(sc, RE_DATA_SETTINGS, 0, "resolution_x", 320);
  RE_scene_set_float(sc, RE_DATA_SETTINGS, 0, "resolution_y", 240);
  RE_scene_set_float(sc, RE_DATA_SETTINGS, 0, "threads", threads);
  /* camera at (0, -7, 3.5) looking at (0, 0, 0.6) */
  const double ey = -7, ez = 3.5, ty = 0, tz = 0.6;
  double fy = ty - ey, fz = tz - ez, fl = sqrt(fy * fy + fz * fz);
  fy /= fl, fz /= fl;
  float cm[16] = {1, 0, 0, 0, 0, (float)-fz, (float)-fy, (float)ey, 0, (float)fy, (float)-fz, (float)ez, 0, 0, 0, 1};
  RE_scene_set_floatv(sc, RE_DATA_CAMERA, 0, "matrix", cm, 16);
  ts_material(sc, "M");
  ts_rect(sc, "Ground", -6, 6, -6, 6, 0, "M");
  enum { SEG = 32, RINGS = 16 };
  static float co[3 * (2 + SEG * (RINGS - 1))];
  static int tris[3 * 2 * SEG * (RINGS - 1)];
  int nv = 0, nt = 0;
  co[nv++] = 0, co[nv++] = 0, co[nv++] = 2;
  for (int i = 1; i < RINGS; i++)
    for (int j = 0; j < SEG; j++) {
      double th = M_PI * i / RINGS, ph = 2 * M_PI * j / SEG;
      co[nv++] = (float)(sin(th) * cos(ph)), co[nv++] = (float)(sin(th) * sin(ph));
      co[nv++] = (float)(1 + cos(th));
    }
  co[nv++] = 0, co[nv++] = 0, co[nv++] = 0;
  const int last = nv / 3 - 1, base = 1 + (RINGS - 2) * SEG;
  for (int j = 0; j < SEG; j++) tris[nt++] = 0, tris[nt++] = 1 + j, tris[nt++] = 1 + (j + 1) % SEG;
  for (int i = 0; i < RINGS - 2; i++)
    for (int j = 0; j < SEG; j++) {
      int a = 1 + i * SEG + j, b = a + SEG, a1 = 1 + i * SEG + (j + 1) % SEG, b1 = a1 + SEG;
      tris[nt++] = a, tris[nt++] = b, tris[nt++] = b1, tris[nt++] = a, tris[nt++] = b1, tris[nt++] = a1;
    }
  for (int j = 0; j < SEG; j++) tris[nt++] = base + j, tris[nt++] = last, tris[nt++] = base + (j + 1) % SEG;
  int me = RE_scene_add(sc, RE_DATA_MESH, "Ball");
  RE_scene_set_mesh(sc, me, nv / 3, co, nt / 3, tris, NULL);
  int ob = RE_scene_add(sc, RE_DATA_OBJECT, "Ball");
  RE_scene_set_string(sc, RE_DATA_OBJECT, ob, "mesh", "Ball");
  const char *mn = "M";
  RE_scene_set_object_materials(sc, ob, 1, &mn);
  int la = ts_lamp(sc, "Lamp", "LOCAL", 3, -2, 5);
  RE_scene_set_float(sc, RE_DATA_LAMP, la, "use_shadow", 1);
  RE_scene_set_float(sc, RE_DATA_LAMP, la, "shadow_soft_size", 1.0);
  RE_scene_set_float(sc, RE_DATA_LAMP, la, "shadow_ray_samples", 8);
  RE_scene_set_string(sc, RE_DATA_LAMP, la, "shadow_ray_sample_method", method);
  return sc;
}

static int bench(int threads)
{
  const char *methods[2] = {"CONSTANT_QMC", "ADAPTIVE_QMC"};
  float *img[2];
  uint64_t rays[2];
  for (int m = 0; m < 2; m++) {
    RE_Scene *sc = bench_scene(methods[m], threads);
    RE_Render *re = ts_render_new(sc);
    RE_Callbacks cb = {0};
    RE_render_frame(re, &cb);
    RE_Stats st;
    RE_render_stats(re, &st);
    int ch;
    const float *px = RE_render_pass(re, "Combined", &ch);
    img[m] = malloc(sizeof(float) * 4 * 320 * 240);
    memcpy(img[m], px, sizeof(float) * 4 * 320 * 240);
    rays[m] = st.shadow_rays;
    printf("%-13s threads %d: %9llu shadow rays in %.3f s render = %.2f M rays/s (whole render time)\n",
           methods[m], st.threads, (unsigned long long)st.shadow_rays, st.time_render,
           st.shadow_rays / st.time_render * 1e-6);
    RE_render_free(re);
    RE_scene_free(sc);
  }
  double sum = 0, mx = 0;
  for (int i = 0; i < 320 * 240; i++) {
    double d = fabs(img[0][4 * i] - img[1][4 * i]);
    sum += d;
    if (d > mx) mx = d;
  }
  printf("Adaptive QMC casts %.1f%% of Constant QMC's rays (saves %.1f%%); image difference: mean %.5f max %.4f\n",
         100.0 * rays[1] / rays[0], 100.0 - 100.0 * rays[1] / rays[0], sum / (320 * 240), mx);
  free(img[0]);
  free(img[1]);
  return 0;
}

int main(int argc, char **argv)
{
  if (argc > 1 && strcmp(argv[1], "--bench") == 0) return bench(argc > 2 ? atoi(argv[2]) : 0);
  test_penumbra();
  test_adaptive();
  test_transparent();
  test_acne(0.0f, 1.0f);
  test_acne(1000.0f, 3.0f);
  test_acne(0.001f, 0.002f);
  test_no_shadow_rays();
  return test_finish("test_shade_shadow");
}
