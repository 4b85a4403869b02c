/* SPDX-License-Identifier: GPL-2.0-or-later
 * cloud_cell_weight (cloud_cell.h) against the integral it stands for,
 *   int_lo^hi sigma exp(-sigma (u - lo)) exp(kappa (u - t)) du,
 * computed here by quadrature in s = u - lo with log-linear pieces on nodes
 * dense near both ends (so any sigma and kappa are resolved), for optical
 * depths sigma len from 1e-9 to 1e4 and kappa len from -1e3 to 1e3. */
#include <math.h>

#include "cloud_cell.h"
#include "ctest.h"

#define NODES 20000

/* The integrand's log at s: -sigma s + kappa (lo + s - t). */
static double lg(double sigma, double kappa, double lo, double t, double s)
{
  return -sigma * s + kappa * (lo + s - t);
}

static double quadrature(double sigma, double kappa, double lo, double hi, double t)
{
  const double len = hi - lo;
  double sum = 0.0, sp = 0.0, gp = lg(sigma, kappa, lo, t, 0.0);
  for (int i = 1; i <= NODES; i++) {
    /* geometric from each end (len 1e-12 / 2 to the middle): successive
     * nodes 0.3 % apart, so any exponential is resolved */
    const double f = (double)i / NODES;
    const double s = len * (f < 0.5 ? 0.5 * pow(1e-12, 1.0 - 2.0 * f)
                                    : 1.0 - 0.5 * pow(1e-12, 2.0 * f - 1.0));
    const double sc = i == NODES ? len : (s < sp ? sp : s);
    const double g = lg(sigma, kappa, lo, t, sc);
    const double d = g - gp, top = g > gp ? g : gp;
    const double w = fabs(d) < 1e-12 ? 1.0 : -expm1(-fabs(d)) / fabs(d);
    sum += (sc - sp) * exp(top) * w;
    sp = sc;
    gp = g;
  }
  return sigma * sum;
}

int main(void)
{
  static const double xs[] = {1e-9, 1e-4, 0.01, 0.3, 1.0, 7.0, 100.0, 1e4};
  static const double ks[] = {-1e3, -30.0, -1.0, -0.2, 0.0, 0.2, 1.0, 30.0, 1e3};
  const double lo = 2.0, hi = 2.5, len = hi - lo;
  for (int i = 0; i < 8; i++) {
    for (int j = 0; j < 9; j++) {
      const double sigma = xs[i] / len, kappa = ks[j] / len;
      for (int p = 0; p < 3; p++) {
        const double t = lo + len * (p == 0 ? 0.0 : (p == 1 ? 0.5 : 1.0));
        /* skip combinations whose value over- or underflows a double */
        const double e = kappa * (p == 0 ? 0.0 : (p == 1 ? -0.5 : -1.0)) * len;
        if (fabs(e) > 600.0 || fabs(ks[j]) > 600.0) continue;
        const double w = cloud_cell_weight(sigma, kappa, lo, hi, t);
        const double q = quadrature(sigma, kappa, lo, hi, t);
        CHECK(isfinite(w) && fabs(w - q) <= 1e-6 * fabs(q) + 1e-300,
              "x %g kappa len %g t %d: %.12g against %.12g", xs[i], ks[j], p, w, q);
      }
    }
  }
  /* kappa 0 is the thesis's opacity 1 - exp(-sigma len) */
  CHECK(cloud_cell_weight(3.0, 0.0, 0.0, 0.5, 0.25) == -expm1(-1.5), "kappa 0: opacity");
  /* lit from behind with sigma_s = sigma: kappa = sigma, the cell scatters
   * sigma len exp(-sigma (hi - t)) of the light at t ... times L(t) */
  CHECK(fabs(cloud_cell_weight(40.0, 40.0, 0.0, 1.0, 0.5) - 40.0 * exp(-20.0)) < 1e-20,
        "behind: sigma len exp(-sigma (hi - t))");
  /* no medium, or an empty cell, weighs nothing */
  CHECK(cloud_cell_weight(0.0, 5.0, 0.0, 1.0, 0.5) == 0.0, "sigma 0");
  CHECK(cloud_cell_weight(2.0, 5.0, 1.0, 1.0, 1.0) == 0.0, "length 0");
  CHECK(cloud_cell_g(0.0) == 1.0 && fabs(cloud_cell_g(1e-9) - (1.0 - 5e-10)) < 1e-18 &&
            fabs(cloud_cell_g(2.0) - (1.0 - exp(-2.0)) / 2.0) < 1e-16,
        "g");
  return ctest_finish();
}
