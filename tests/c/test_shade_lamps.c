/* SPDX-License-Identifier: GPL-2.0-or-later
 * Lamp falloffs, spot cone and blend, square spot, area lamp form factor and
 * shadow sample positions against their formulas (BI_FACTS.md, "Lamps and
 * shadows"). */
#include <float.h>
#include <stdlib.h>
#include <string.h>

#include "lamp.h"
#include "props.h"
#include "render_types.h"
#include "test_shade_units.h"

/* A lamp at `pos` looking down -Z (identity rotation). */
static void make_lamp(Lamp *la, int type, float x, float y, float z)
{
  prop_init_defaults(&prop_table_lamp, la);
  strcpy(la->name, "L");
  la->type = type;
  la->matrix[0][3] = x;
  la->matrix[1][3] = y;
  la->matrix[2][3] = z;
}

static void test_defaults(void)
{
  Lamp la;
  make_lamp(&la, LA_LOCAL, 0, 0, 0);
  CHECK_NEAR(la.distance, 20, 0, "default distance");
  CHECK(la.falloff == LA_FALLOFF_INVLINEAR, "default falloff Inverse Linear");
  CHECK_NEAR(la.soft, 3, 0, "default soft");
  CHECK(la.samples == 1, "default samples");
  CHECK_NEAR(la.threshold, 0.001, 1e-9, "default threshold");
  CHECK_NEAR(la.energy, 1, 0, "default energy");
}

static void test_falloff(void)
{
  Lamp la;
  LampRen lr;
  make_lamp(&la, LA_LOCAL, 0, 0, 10);
  la.distance = 5.0f;
  la.linear = 0.3f;
  la.quadratic = 0.7f;
  const double D = 5.0;
  for (double d = 0.5; d < 12; d += 1.7) {
    la.sphere = 0;
    la.falloff = LA_FALLOFF_CONSTANT;
    lamp_prepare(NULL, &la, &lr);
    CHECK_NEAR(lamp_falloff(&lr, (float)d), 1.0, 1e-6, "constant");
    la.falloff = LA_FALLOFF_INVLINEAR;
    lamp_prepare(NULL, &la, &lr);
    CHECK_NEAR(lamp_falloff(&lr, (float)d), D / (D + d), 1e-6, "inverse linear");
    la.falloff = LA_FALLOFF_INVSQUARE;
    lamp_prepare(NULL, &la, &lr);
    CHECK_NEAR(lamp_falloff(&lr, (float)d), D / (D + d * d), 1e-6, "inverse square");
    la.falloff = LA_FALLOFF_LINQUAD;
    lamp_prepare(NULL, &la, &lr);
    const double lq = D / (D + 0.3 * d) * D * D / (D * D + 0.7 * d * d);
    CHECK_NEAR(lamp_falloff(&lr, (float)d), lq, 1e-6, "lin/quad");
    la.sphere = 1;
    lamp_prepare(NULL, &la, &lr);
    CHECK_NEAR(lamp_falloff(&lr, (float)d), d < D ? lq * (D - d) / D : 0.0, 1e-6, "sphere");
  }
  /* lamp_visibility of a point lamp = falloff at the true distance, lv toward the lamp */
  la.sphere = 0;
  la.falloff = LA_FALLOFF_INVLINEAR;
  lamp_prepare(NULL, &la, &lr);
  float co[3] = {3, 4, 10}, lv[3], dist;
  float vis = lamp_visibility(&lr, co, lv, &dist);
  CHECK_NEAR(dist, 5.0, 1e-5, "distance");
  CHECK_NEAR(vis, D / (D + 5.0), 1e-6, "visibility");
  CHECK_NEAR(lv[0], -0.6, 1e-6, "lv x");
  CHECK_NEAR(lv[1], -0.8, 1e-6, "lv y");
  /* negative lamp, energy and colour */
  la.negative = 1;
  la.energy = 2.0f;
  la.color[1] = 0.5f;
  lamp_prepare(NULL, &la, &lr);
  CHECK_NEAR(lr.col[0], -2.0, 1e-6, "negative lamp colour");
  CHECK_NEAR(lr.col[1], -1.0, 1e-6, "negative lamp colour g");
  /* sun: no falloff, fixed direction */
  make_lamp(&la, LA_SUN, 100, 100, 100);
  lamp_prepare(NULL, &la, &lr);
  vis = lamp_visibility(&lr, co, lv, &dist);
  CHECK_NEAR(vis, 1.0, 0, "sun visibility");
  CHECK_NEAR(lv[2], 1.0, 1e-6, "sun direction");
  CHECK(dist == FLT_MAX, "sun distance");
}

static void test_spot(void)
{
  Lamp la;
  LampRen lr;
  make_lamp(&la, LA_SPOT, 0, 0, 0);
  la.falloff = LA_FALLOFF_CONSTANT;
  const double size = 60.0 * M_PI / 180.0, blend = 0.4;
  la.spot_size = (float)size;
  la.spot_blend = (float)blend;
  lamp_prepare(NULL, &la, &lr);
  const double spotsi = cos(size / 2), spotbl = (1 - spotsi) * blend;
  for (double ang = 0.0; ang < 0.7; ang += 0.021) {
    /* a point 3 units away at angle `ang` from the spot axis (-Z) */
    float co[3] = {(float)(3 * sin(ang)), 0.0f, (float)(-3 * cos(ang))}, lv[3], dist;
    double inpr = cos(ang), want;
    if (inpr <= spotsi) {
      want = 0;
    }
    else {
      double t = inpr - spotsi;
      want = inpr;
      if (t < spotbl) {
        double i = t / spotbl;
        want *= 3 * i * i - 2 * i * i * i;
      }
    }
    CHECK_NEAR(lamp_visibility(&lr, co, lv, &dist), want, 2e-5, "spot cone");
  }
  /* square spot: the cone is the pyramid max(|x|,|y|)/|z| < tan(size/2) */
  la.spot_square = 1;
  la.spot_blend = 0.0f;
  lamp_prepare(NULL, &la, &lr);
  const double tn = tan(size / 2);
  float inside[3] = {(float)(0.95 * tn), (float)(0.95 * tn), -1.0f};
  float outside[3] = {(float)(1.05 * tn), 0.0f, -1.0f};
  float lv[3], dist;
  const double m = 0.95 * tn;
  CHECK_NEAR(lamp_visibility(&lr, inside, lv, &dist), 1.0 / sqrt(1 + m * m), 1e-5,
             "square spot corner inside");
  CHECK_NEAR(lamp_visibility(&lr, outside, lv, &dist), 0.0, 0, "square spot outside");
  /* a round spot of the same size cuts the corner off */
  la.spot_square = 0;
  lamp_prepare(NULL, &la, &lr);
  CHECK_NEAR(lamp_visibility(&lr, inside, lv, &dist), 0.0, 0, "round spot corner");
  /* behind the spot */
  float behind[3] = {0, 0, 1};
  CHECK_NEAR(lamp_visibility(&lr, behind, lv, &dist), 0.0, 0, "behind spot");
}

/* Form factor of a rectangle by brute-force integration of
 * cos_p cos_l / (pi r^2) dA (independent of the edge formula). */
static double form_factor_numeric(const LampRen *lr, const float co[3], const float n[3])
{
  const int M = 400;
  double sum = 0, dA = (double)lr->area_sx * lr->area_sy / (M * M);
  for (int i = 0; i < M; i++) {
    for (int j = 0; j < M; j++) {
      double fx = ((i + 0.5) / M - 0.5) * lr->area_sx, fy = ((j + 0.5) / M - 0.5) * lr->area_sy;
      double p[3], d[3], r2 = 0;
      for (int k = 0; k < 3; k++) {
        p[k] = lr->co[k] + fx * lr->xaxis[k] + fy * lr->yaxis[k];
        d[k] = p[k] - co[k];
        r2 += d[k] * d[k];
      }
      double r = sqrt(r2);
      double cp = (d[0] * n[0] + d[1] * n[1] + d[2] * n[2]) / r;
      double cl = -(d[0] * lr->vec[0] + d[1] * lr->vec[1] + d[2] * lr->vec[2]) / r;
      if (cp > 0 && cl > 0) sum += cp * cl / (M_PI * r2) * dA;
    }
  }
  return sum;
}

static void test_area(void)
{
  Lamp la;
  LampRen lr;
  make_lamp(&la, LA_AREA, 0, 0, 4);
  la.area_shape = LA_AREA_RECT;
  la.area_size = 2.0f;
  la.area_size_y = 1.0f;
  la.distance = 3.0f;
  lamp_prepare(NULL, &la, &lr);
  const double areasize = 9.0 / 2.0;
  CHECK_NEAR(lr.areasize, areasize, 1e-5, "areasize D^2/(x y)");
  const float n_up[3] = {0, 0, 1};
  const float tilt[3] = {0.6f, 0.0f, 0.8f};
  const float pts[3][3] = {{0, 0, 0}, {1.5f, -0.7f, 1.0f}, {3.0f, 2.0f, 3.5f}};
  for (int p = 0; p < 3; p++) {
    for (int t = 0; t < 2; t++) {
      const float *n = t ? tilt : n_up;
      double ff = form_factor_numeric(&lr, pts[p], n);
      CHECK_NEAR(lamp_area_energy(&lr, pts[p], n), M_PI * ff * areasize,
                 2e-3 * (1 + M_PI * ff * areasize), "area form factor");
    }
  }
  /* far away and facing: D^2 / d^2 */
  la.area_shape = LA_AREA_SQUARE;
  la.area_size = 0.1f;
  lamp_prepare(NULL, &la, &lr);
  float far[3] = {0, 0, -16};
  CHECK_NEAR(lamp_area_energy(&lr, far, n_up), 9.0 / 400.0, 1e-4, "small area lamp far");
  /* behind the lamp: nothing */
  float above[3] = {0, 0, 5};
  CHECK_NEAR(lamp_area_energy(&lr, above, n_up), 0.0, 0, "behind area lamp");
  float lv[3], dist;
  CHECK_NEAR(lamp_visibility(&lr, above, lv, &dist), 0.0, 0, "area single sided");
  CHECK_NEAR(lamp_visibility(&lr, far, lv, &dist), 1.0, 0, "area in front");
}

static void test_shadow_targets(void)
{
  Lamp la;
  LampRen lr;
  make_lamp(&la, LA_LOCAL, 0, 0, 10);
  la.shadow = 1;
  la.soft = 4.0f;
  la.samples = 3;
  lamp_prepare(NULL, &la, &lr);
  CHECK(lamp_shadow_samples(&lr) == 9, "samples squared");
  CHECK(lr.soft, "soft");
  float co[3] = {0, 0, 0}, dir[3];
  /* the sampled points lie on a disc of radius soft/2 around the lamp, facing co */
  double maxr = 0;
  for (int i = 0; i < 64; i++) {
    float s[2] = {(i % 8 + 0.5f) / 8, (i / 8 + 0.5f) / 8};
    float d = lamp_shadow_target(&lr, co, s, dir);
    float p[3] = {co[0] + d * dir[0], co[1] + d * dir[1], co[2] + d * dir[2]};
    CHECK_NEAR(p[2], 10.0, 1e-4, "disc faces the point");
    double r = sqrt(p[0] * p[0] + p[1] * p[1]);
    if (r > maxr) maxr = r;
  }
  CHECK(maxr <= 2.0 + 1e-4 && maxr > 1.7, "disc radius soft/2 (max %g)", maxr);
  /* one sample: hard shadow toward the centre */
  la.samples = 1;
  lamp_prepare(NULL, &la, &lr);
  CHECK(lamp_shadow_samples(&lr) == 1 && !lr.soft, "hard");
  float s[2] = {0.9f, 0.1f};
  float d = lamp_shadow_target(&lr, co, s, dir);
  CHECK_NEAR(d, 10.0, 1e-5, "hard target distance");
  /* hemi never casts shadows; constant jittered only for area lamps */
  make_lamp(&la, LA_HEMI, 0, 0, 10);
  la.shadow = 1;
  lamp_prepare(NULL, &la, &lr);
  CHECK(!lr.shadow, "hemi without shadow");
  make_lamp(&la, LA_LOCAL, 0, 0, 10);
  la.sample_method = LA_SAMP_CONSTANT_JITTERED;
  lamp_prepare(NULL, &la, &lr);
  CHECK(lr.method == LA_SAMP_CONSTANT_QMC, "jittered falls back on point lamps");
  /* area rectangle samples x * y on the rectangle */
  make_lamp(&la, LA_AREA, 1, 2, 10);
  la.area_shape = LA_AREA_RECT;
  la.area_size = 2.0f;
  la.area_size_y = 0.5f;
  la.samples = 4;
  la.samples_y = 2;
  lamp_prepare(NULL, &la, &lr);
  CHECK(lamp_shadow_samples(&lr) == 8, "rect samples");
  float s2[2] = {1.0f, 0.0f};
  d = lamp_shadow_target(&lr, co, s2, dir);
  CHECK_NEAR(co[0] + d * dir[0], 2.0, 1e-4, "rect corner x");
  CHECK_NEAR(co[1] + d * dir[1], 1.75, 1e-4, "rect corner y");
}

int main(void)
{
  test_defaults();
  test_falloff();
  test_spot();
  test_area();
  test_shadow_targets();
  return test_finish("test_shade_lamps");
}
