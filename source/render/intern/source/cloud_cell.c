/* SPDX-License-Identifier: GPL-2.0-or-later
 * The exact single-scattering weight of one march cell, and the march grid
 * (cloud_cell.h). */
#include <math.h>

#include "cloud_cell.h"
#include "qmc.h"
#include "shading.h"

/* Below this y, (1 - exp(-y)) / y = 1 - y/2 + y^2/6 to within y^3/24 < 1e-25:
 * the series, since expm1(-y) / y loses nothing either but costs a call. */
#define CELL_G_SERIES 1e-8

double cloud_cell_g(double y)
{
  if (y < CELL_G_SERIES) return 1.0 - 0.5 * y;
  return -expm1(-y) / y;
}

double cloud_cell_weight(double sigma, double kappa, double lo, double hi, double t)
{
  const double len = hi - lo;
  if (!(len > 0.0) || !(sigma > 0.0)) return 0.0;
  const double x = sigma * len;
  if (kappa == 0.0) return -expm1(-x); /* 1 - exp(-sigma len) */
  const double y = (sigma - kappa) * len;
  if (y >= 0.0) return exp(kappa * (lo - t)) * x * cloud_cell_g(y);
  return exp(kappa * (hi - t) - x) * x * cloud_cell_g(-y);
}

void cloud_grid_begin(CloudGrid *g, double h, double offset, double ta, double tb)
{
  g->h = h;
  g->offset = offset;
  g->ta = ta;
  g->tb = tb;
  g->k0 = g->k = g->k1 = 0.0;
  if (!(tb > ta) || !(h > 0.0)) return;
  g->k0 = g->k = floor(ta / h);
  g->k1 = ceil(tb / h);
}

/* Offset of the march grid in its cells: 0.5 (the thesis), or per pixel. */
double cloud_grid_offset(const ShadeInput *shi, const Material *ma, uint32_t salt)
{
  if (!ma->jitter) return 0.5;
  float ofs[2];
  qmc_pixel_offset(shi->px, shi->py, shi->sample, salt, ofs);
  return ofs[0];
}
