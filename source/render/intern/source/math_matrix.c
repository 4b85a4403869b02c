/* SPDX-License-Identifier: GPL-2.0-or-later
 * 4x4 row-major matrix helpers. */
#include <math.h>
#include <string.h>

#include "scene.h"

/* Gauss-Jordan elimination with partial pivoting, in double.  A matrix is
 * taken as singular when a pivot is below SINGULAR_EPS times the largest
 * element: such objects have (nearly) zero scale on some axis. */
#define SINGULAR_EPS 1e-12
int mat4_invert(float r[4][4], const float m[4][4])
{
  double a[4][8], big = 0.0;
  for (int i = 0; i < 4; i++) {
    for (int j = 0; j < 4; j++) {
      a[i][j] = m[i][j];
      a[i][j + 4] = (i == j);
      if (fabs(a[i][j]) > big) big = fabs(a[i][j]);
    }
  }
  if (!(big > 0.0) || !isfinite(big)) return 0;
  for (int c = 0; c < 4; c++) {
    int p = c;
    for (int i = c + 1; i < 4; i++) {
      if (fabs(a[i][c]) > fabs(a[p][c])) p = i;
    }
    if (fabs(a[p][c]) < SINGULAR_EPS * big) return 0;
    if (p != c) {
      for (int j = 0; j < 8; j++) {
        double t = a[c][j];
        a[c][j] = a[p][j];
        a[p][j] = t;
      }
    }
    double inv = 1.0 / a[c][c];
    for (int j = 0; j < 8; j++) a[c][j] *= inv;
    for (int i = 0; i < 4; i++) {
      if (i == c) continue;
      double f = a[i][c];
      for (int j = 0; j < 8; j++) a[i][j] -= f * a[c][j];
    }
  }
  for (int i = 0; i < 4; i++) {
    for (int j = 0; j < 4; j++) r[i][j] = (float)a[i][j + 4];
  }
  return 1;
}
