/* SPDX-License-Identifier: GPL-2.0-or-later
 * Each BI diffuse and specular shader against its closed form (BI_FACTS.md,
 * "Materials") at chosen angles.  The geometry is set up so the closed form
 * is written in terms of the angles alone, not with the shader code's dot
 * products. */
#include "shaders.h"
#include "test_shade_units.h"

#define TOL 2e-5

static const float N[3] = {0.0f, 0.0f, 1.0f};

static void test_lambert(void)
{
  for (double th = 0.0; th < 3.1; th += 0.3) {
    CHECK_NEAR(shade_diffuse_lambert((float)cos(th)), th < M_PI / 2 ? cos(th) : 0.0, TOL,
               "lambert");
  }
}

static void test_orennayar(void)
{
  const double s = 0.5, s2 = s * s;
  const double A = 1 - 0.5 * s2 / (s2 + 0.33), B = 0.45 * s2 / (s2 + 0.09);
  float l[3], v[3];
  /* viewer along the normal: the B term vanishes (tan 0) */
  test_dir(0.7f, 0.0f, l);
  test_dir(0.0f, 0.0f, v);
  CHECK_NEAR(shade_diffuse_orennayar(N, l, v, (float)s), cos(0.7) * A, TOL, "oren-nayar nv=1");
  /* light and view in the same azimuth: cos dphi = 1, a = max, b = min */
  test_dir(1.0f, 0.3f, l);
  test_dir(0.4f, 0.3f, v);
  CHECK_NEAR(shade_diffuse_orennayar(N, l, v, (float)s),
             cos(1.0) * (A + B * 1.0 * sin(1.0) * tan(0.95 * 0.4)), TOL, "oren-nayar same side");
  /* 60 degrees of azimuth apart: cos dphi = 0.5 */
  test_dir(0.5f, 0.0f, l);
  test_dir(0.9f, (float)(M_PI / 3), v);
  CHECK_NEAR(shade_diffuse_orennayar(N, l, v, (float)s),
             cos(0.5) * (A + B * 0.5 * sin(0.9) * tan(0.95 * 0.5)), TOL, "oren-nayar dphi 60");
  /* opposite azimuths: cos dphi < 0 gives the A term only */
  test_dir(0.5f, 0.0f, l);
  test_dir(0.6f, (float)M_PI, v);
  CHECK_NEAR(shade_diffuse_orennayar(N, l, v, (float)s), cos(0.5) * A, TOL, "oren-nayar opposite");
  /* roughness 0 is Lambert */
  CHECK_NEAR(shade_diffuse_orennayar(N, l, v, 0.0f), cos(0.5), TOL, "oren-nayar s=0");
  test_dir(2.0f, 0.0f, l);
  CHECK_NEAR(shade_diffuse_orennayar(N, l, v, (float)s), 0.0, TOL, "oren-nayar back");
}

static void test_toon(void)
{
  float l[3];
  const float size = 0.5f, smooth = 0.1f;
  test_dir(0.3f, 1.0f, l);
  CHECK_NEAR(shade_diffuse_toon(N, l, size, smooth), 1.0, TOL, "toon inside");
  test_dir(0.54f, 1.0f, l);
  CHECK_NEAR(shade_diffuse_toon(N, l, size, smooth), 1.0 - 0.04 / 0.1, 1e-3, "toon band");
  test_dir(0.7f, 1.0f, l);
  CHECK_NEAR(shade_diffuse_toon(N, l, size, smooth), 0.0, TOL, "toon outside");
  /* specular toon on the half angle: l at 2a, v = n gives half angle a */
  float v[3];
  test_dir(0.0f, 0.0f, v);
  test_dir(0.6f, 0.0f, l); /* half angle 0.3 */
  CHECK_NEAR(shade_spec_toon(N, l, v, size, smooth), 1.0, TOL, "spec toon inside");
  test_dir(1.1f, 0.0f, l); /* half angle 0.55 */
  CHECK_NEAR(shade_spec_toon(N, l, v, size, smooth), 0.5, 1e-3, "spec toon band");
  test_dir(1.4f, 0.0f, l); /* half angle 0.7 */
  CHECK_NEAR(shade_spec_toon(N, l, v, size, smooth), 0.0, TOL, "spec toon outside");
}

static void test_minnaert(void)
{
  float l[3], v[3];
  test_dir(0.6f, 0.0f, l);
  test_dir(0.9f, 2.0f, v);
  const double nl = cos(0.6), nv = cos(0.9);
  for (double d = 0.25; d <= 2.0; d += 0.25) {
    double want = d <= 1.0 ? nl * pow(fmax(nv * nl, 0.1), d - 1.0) : nl * pow(1.001 - nv, d - 1.0);
    CHECK_NEAR(shade_diffuse_minnaert(N, l, v, (float)d), want, 1e-4, "minnaert");
  }
  /* darkness 1 is Lambert */
  CHECK_NEAR(shade_diffuse_minnaert(N, l, v, 1.0f), nl, TOL, "minnaert d=1");
  /* the 0.1 floor: grazing view */
  test_dir(1.5f, 0.0f, v);
  CHECK_NEAR(shade_diffuse_minnaert(N, l, v, 0.5f), nl * pow(0.1, -0.5), 1e-4, "minnaert floor");
}

static void test_fresnel(void)
{
  float l[3];
  for (double th = 0.0; th < 1.5; th += 0.35) {
    test_dir((float)th, 0.5f, l);
    double power = 2.0, fac = 0.3;
    double want = fac + (1 - fac) * pow(1 - cos(th), power);
    want = want < 0 ? 0 : (want > 1 ? 1 : want);
    CHECK_NEAR(shade_diffuse_fresnel(N, l, (float)power, (float)fac), want, 1e-4, "fresnel");
  }
  CHECK_NEAR(shade_diffuse_fresnel(N, l, 0.0f, 0.3f), 1.0, TOL, "fresnel power 0");
}

static void test_specular(void)
{
  /* viewer on the normal, light at 2a: the half vector is at angle a */
  float l[3], v[3];
  test_dir(0.0f, 0.0f, v);
  for (double a = 0.05; a < 0.75; a += 0.1) {
    test_dir((float)(2 * a), 0.7f, l);
    const double nh = cos(a);
    CHECK_NEAR(shade_spec_phong(N, l, v, 50.0f), pow(nh, 50), 1e-5, "phong");
    CHECK_NEAR(shade_spec_cooktorr(N, l, v, 50.0f), pow(nh, 50) / (0.1 + 1.0), 1e-5, "cooktorr");
    CHECK_NEAR(shade_spec_cooktorr(N, l, v, 7.0f), pow(nh, 7) / 1.1, 1e-5, "cooktorr 7");
    /* Ward isotropic: nl exp(-tan^2 a / m^2) / (4 pi m^2 sqrt(nv nl)) */
    const double m = 0.1, nl = cos(2 * a);
    CHECK_NEAR(shade_spec_wardiso(N, l, v, (float)m),
               nl * exp(-tan(a) * tan(a) / (m * m)) / (4 * M_PI * m * m * sqrt(nl)),
               1e-3 * (1 + nl / (4 * M_PI * m * m)), "wardiso");
    /* Blinn: v.h = n.h = cos a, n.l = cos 2a, n.v = 1 */
    for (int hi = 0; hi < 2; hi++) {
      const double hard = hi ? 150 : 50, ior = 4;
      const double s = hard < 100 ? sqrt(1 / hard) : 10 / hard;
      const double vh = cos(a);
      const double g = fmin(1.0, fmin(2 * nh * 1.0 / vh, 2 * nh * nl / vh));
      const double p = sqrt(ior * ior + vh * vh - 1);
      const double F = (p - vh) * (p - vh) / ((p + vh) * (p + vh)) *
                       (1 + pow(vh * (p + vh) - 1, 2) / pow(vh * (p - vh) + 1, 2));
      CHECK_NEAR(shade_spec_blinn(N, l, v, (float)ior, (float)hard),
                 F * g * exp(-a * a / (2 * s * s)), 1e-4, "blinn");
    }
  }
  /* mirror configuration: h = n gives the peak */
  test_dir(0.8f, 0.0f, l);
  test_dir(0.8f, (float)M_PI, v);
  CHECK_NEAR(shade_spec_phong(N, l, v, 30.0f), 1.0, 1e-5, "phong peak");
  CHECK_NEAR(shade_spec_cooktorr(N, l, v, 30.0f), 1.0 / (0.1 + cos(0.8)), 1e-4, "cooktorr peak");
  /* half vector below the surface: no highlight */
  test_dir(2.6f, 0.0f, l);
  test_dir(2.6f, (float)M_PI, v);
  CHECK_NEAR(shade_spec_phong(N, l, v, 30.0f), 0.0, TOL, "phong below");
  CHECK_NEAR(shade_spec_blinn(N, l, v, 4.0f, 30.0f), 0.0, TOL, "blinn below");
  CHECK_NEAR(shade_spec_blinn(N, l, v, 0.5f, 30.0f), 0.0, TOL, "blinn ior < 1");
}

int main(void)
{
  test_lambert();
  test_orennayar();
  test_toon();
  test_minnaert();
  test_fresnel();
  test_specular();
  return test_finish("test_shade_shaders");
}
