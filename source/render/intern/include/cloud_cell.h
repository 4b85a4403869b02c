/* SPDX-License-Identifier: GPL-2.0-or-later
 * The single-scattering integral over one march cell, exact when the
 * extinction is constant across the cell and the light varies exponentially
 * along it (issue 16: optically thick cells).
 *
 * Along the camera ray, over a cell [lo, hi] of constant extinction sigma,
 * the light scattered toward the viewer is (thesis eq. 10, single scattering,
 * with the camera's Beer-Lambert attenuation of eqs. 2-3 inside the cell)
 *   int_lo^hi sigma exp(-sigma (u - lo)) L(u) du          (times T at lo).
 * With L(u) = L(t) exp(kappa (u - t)), the light of a sun through a
 * homogeneous medium (its optical depth is linear along the ray: kappa is
 * minus its derivative), the integral is L(t) times
 *   W = exp(kappa (lo - t)) sigma len (1 - exp(-y)) / y,   y = (sigma - kappa) len,
 * or, for y < 0 (light growing faster than the camera's attenuation: a
 * medium lit from behind), the same integral written from hi,
 *   W = exp(kappa (hi - t) - sigma len) sigma len (1 - exp(y)) / -y,
 * so no term overflows.  kappa = 0 gives 1 - exp(-sigma len), the cell's
 * opacity: the thesis's midpoint rule. */
#ifndef CLOUD_CELL_H
#define CLOUD_CELL_H

/* (1 - exp(-y)) / y for y >= 0, 1 at y = 0, accurate to the last digits at
 * any y (no cancellation for small y). */
double cloud_cell_g(double y);

/* W above: the weight of the light at t in [lo, hi] for a cell of extinction
 * sigma >= 0 whose light varies as exp(kappa (u - t)). */
double cloud_cell_weight(double sigma, double kappa, double lo, double hi, double t);

#endif
