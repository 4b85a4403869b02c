/* SPDX-License-Identifier: GPL-2.0-or-later
 * Cloud phase functions: each is normalised so that its mean over the sphere
 * is 1 (isotropic = 1), for asymmetries up to |g| = 0.95, and leans the way
 * g says.  Mean over the sphere of p(cos theta) = 1/2 int_{-1}^{1} p(mu) dmu,
 * integrated here in double with the midpoint rule on a mu grid fine enough
 * for the Henyey-Greenstein peak at g = 0.95 (width ~ (1-g)^2). */
#include <math.h>

#include "clouds.h"
#include "medium.h"
#include "ctest.h"

/* midpoint intervals on [-1, 1]: the HG peak at g = 0.95 spans ~0.0025 in mu */
#define PHASE_STEPS 400000

static double phase_mean(const Material *ma)
{
  double sum = 0.0;
  for (int i = 0; i < PHASE_STEPS; i++) {
    const double mu = -1.0 + (i + 0.5) * (2.0 / PHASE_STEPS);
    sum += medium_phase(ma, (float)mu);
  }
  return 0.5 * sum * (2.0 / PHASE_STEPS);
}

int main(void)
{
  static const int phases[] = {MA_PHASE_ISOTROPIC, MA_PHASE_RAYLEIGH, MA_PHASE_HG,
                               MA_PHASE_SCHLICK};
  static const float gs[] = {-0.95f, -0.5f, 0.0f, 0.3f, 0.95f};
  Material ma = {0};
  for (int p = 0; p < 4; p++) {
    for (int j = 0; j < 5; j++) {
      ma.phase = phases[p];
      ma.asymmetry = gs[j];
      const double m = phase_mean(&ma);
      CHECK(fabs(m - 1.0) < 2e-3, "phase %d g %g: mean %.6f", phases[p], gs[j], m);
      const float fwd = medium_phase(&ma, 1.0f), back = medium_phase(&ma, -1.0f);
      CHECK(isfinite(fwd) && isfinite(back) && fwd >= 0.0f && back >= 0.0f,
            "phase %d g %g: finite and positive", phases[p], gs[j]);
      if (phases[p] == MA_PHASE_HG || phases[p] == MA_PHASE_SCHLICK) {
        if (gs[j] > 0.0f) CHECK(fwd > back, "g %g scatters forward", gs[j]);
        if (gs[j] < 0.0f) CHECK(fwd < back, "g %g scatters backward", gs[j]);
      }
    }
  }
  /* closed forms at a few angles */
  ma.phase = MA_PHASE_RAYLEIGH;
  CHECK(fabsf(medium_phase(&ma, 0.0f) - 0.75f) < 1e-6f, "Rayleigh at 90 degrees is 3/4");
  CHECK(fabsf(medium_phase(&ma, 1.0f) - 1.5f) < 1e-6f, "Rayleigh forward is 3/2");
  ma.phase = MA_PHASE_HG;
  ma.asymmetry = 0.5f;
  CHECK(fabsf(medium_phase(&ma, 1.0f) - 0.75f / 0.125f) < 1e-4f, "HG g=0.5 forward (1-g^2)/(1-g)^3");
  ma.asymmetry = 0.0f;
  CHECK(fabsf(medium_phase(&ma, 0.3f) - 1.0f) < 1e-6f, "HG g=0 is isotropic");
  /* cos outside [-1, 1] by rounding stays finite */
  ma.asymmetry = 0.95f;
  CHECK(isfinite(medium_phase(&ma, 1.0000001f)), "rounding past 1 is clamped");
  return ctest_finish();
}
