/* SPDX-License-Identifier: GPL-2.0-or-later
 * Quasi-Monte Carlo sample sets (see qmc.h). */
#include <math.h>

#include "qmc.h"

/* 2^-32: maps a 32-bit hash to [0, 1). */
#define QMC_U32_TO_UNIT (1.0 / 4294967296.0)
/* Largest float below 1: keeps rotated samples inside [0, 1). */
#define QMC_ONE_MINUS_EPS 0.99999994f

double qmc_radical_inverse(uint32_t i, uint32_t base)
{
  double inv = 1.0 / base, f = inv, r = 0.0;
  while (i > 0) {
    r += (double)(i % base) * f;
    i /= base;
    f *= inv;
  }
  return r;
}

void qmc_hammersley(uint32_t i, uint32_t n, float r_s[2])
{
  r_s[0] = (float)((double)i / (double)n);
  r_s[1] = (float)qmc_radical_inverse(i, 2);
}

void qmc_halton(uint32_t i, float r_s[2])
{
  r_s[0] = (float)qmc_radical_inverse(i + 1, 2);
  r_s[1] = (float)qmc_radical_inverse(i + 1, 3);
}

uint32_t qmc_hash(uint32_t x)
{
  /* "lowbias32" integer hash (Chris Wellons' hash-prospector constants) */
  x ^= x >> 16;
  x *= 0x7feb352du;
  x ^= x >> 15;
  x *= 0x846ca68bu;
  x ^= x >> 16;
  return x;
}

void qmc_pixel_offset(int px, int py, int sample, uint32_t salt, float r_ofs[2])
{
  uint32_t h = qmc_hash((uint32_t)px ^ qmc_hash((uint32_t)py ^ qmc_hash((uint32_t)sample ^
                                                                         qmc_hash(salt))));
  uint32_t h2 = qmc_hash(h ^ 0x9e3779b9u);
  r_ofs[0] = (float)(h * QMC_U32_TO_UNIT);
  r_ofs[1] = (float)(h2 * QMC_U32_TO_UNIT);
  if (r_ofs[0] > QMC_ONE_MINUS_EPS) r_ofs[0] = QMC_ONE_MINUS_EPS;
  if (r_ofs[1] > QMC_ONE_MINUS_EPS) r_ofs[1] = QMC_ONE_MINUS_EPS;
}

void qmc_rotate(const float s[2], const float ofs[2], float r_s[2])
{
  for (int k = 0; k < 2; k++) {
    float v = s[k] + ofs[k];
    if (v >= 1.0f) v -= 1.0f;
    if (v >= 1.0f || v < 0.0f) v = v - floorf(v);
    if (v > QMC_ONE_MINUS_EPS) v = QMC_ONE_MINUS_EPS;
    r_s[k] = v;
  }
}

void qmc_jittered(uint32_t i, uint32_t nx, uint32_t ny, uint32_t salt, float r_s[2])
{
  uint32_t cx = i % nx, cy = (i / nx) % ny;
  uint32_t h = qmc_hash(i ^ qmc_hash(salt));
  float jx = (float)(qmc_hash(h) * QMC_U32_TO_UNIT);
  float jy = (float)(qmc_hash(h ^ 0x85ebca6bu) * QMC_U32_TO_UNIT);
  r_s[0] = ((float)cx + jx) / (float)nx;
  r_s[1] = ((float)cy + jy) / (float)ny;
  if (r_s[0] > QMC_ONE_MINUS_EPS) r_s[0] = QMC_ONE_MINUS_EPS;
  if (r_s[1] > QMC_ONE_MINUS_EPS) r_s[1] = QMC_ONE_MINUS_EPS;
}

double qmc_box_discrepancy(const float (*pts)[2], int n, int grid)
{
  double worst = 0.0;
  for (int ia = 1; ia <= grid; ia++) {
    for (int ib = 1; ib <= grid; ib++) {
      double a = (double)ia / grid, b = (double)ib / grid;
      int in = 0;
      for (int i = 0; i < n; i++) {
        if (pts[i][0] < a && pts[i][1] < b) in++;
      }
      double d = fabs((double)in / n - a * b);
      if (d > worst) worst = d;
    }
  }
  return worst;
}
