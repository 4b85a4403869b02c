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

#include <stdint.h>

/* (1 - exp(-y)) / y for y >= 0, 1 at y = 0, accurate to the last digits at
 * any y (no cancellation for small y). */
double cloud_cell_g(double y);

/* W above: the weight of the light at t in [lo, hi] for a cell of extinction
 * sigma >= 0 whose light varies as exp(kappa (u - t)). */
double cloud_cell_weight(double sigma, double kappa, double lo, double hi, double t);

/* ---- the march grid, shared by the camera march (cloud_march.c) and the
 * shadow march (shadow.c) */

struct ShadeInput;
struct Material;

/* The cells of the grid t_k = (k + offset) h that overlap [ta, tb], in
 * order: each with its sample position (the grid point, or the middle of the
 * overlap when the grid point lies outside it) and the overlap length.  The
 * grid is fixed along the ray, so crossings never shift it. */
typedef struct CloudGrid {
  double h, offset, ta, tb;
  double k0, k, k1; /* the first cell, the next, and the end */
} CloudGrid;

/* Start g on [ta, tb] with step h and grid offset (0..1): no cells when
 * the segment or the step is empty. */
void cloud_grid_begin(CloudGrid *g, double h, double offset, double ta, double tb);

/* Offset of the march grid in its cells: 0.5 (the thesis), or per pixel
 * (ma->jitter: qmc_pixel_offset of the sample with salt). */
double cloud_grid_offset(const struct ShadeInput *shi, const struct Material *ma, uint32_t salt);

/* The next cells, at most max: positions into t, starts into lo, lengths
 * into len; returns how many (0: no more). */
static inline int cloud_grid_next(CloudGrid *g, double *t, double *lo, double *len, int max)
{
  const double h = g->h, ta = g->ta, tb = g->tb, off = g->offset;
  double k = g->k;
  int n = 0;
  /* the cells inside [ta, tb] but the first and the last: whole, the grid
   * point inside (0 <= offset <= 1) */
  const double kin0 = g->k0 + 1.0, kin1 = g->k1 - 1.0;
  for (; n < max && k < g->k1; k += 1.0) {
    const double c0 = k * h, c1 = (k + 1.0) * h;
    if (k >= kin0 && k < kin1) {
      if (c1 > c0) {
        t[n] = (k + off) * h;
        lo[n] = c0;
        len[n++] = c1 - c0;
      }
      continue;
    }
    const double a = c0 > ta ? c0 : ta, b = c1 < tb ? c1 : tb;
    if (!(b > a)) continue;
    double tc = (k + off) * h;
    if (tc < a || tc > b) tc = 0.5 * (a + b);
    t[n] = tc;
    lo[n] = a;
    len[n++] = b - a;
  }
  g->k = k;
  return n;
}

#endif
