/* SPDX-License-Identifier: GPL-2.0-or-later
 * OSA sample positions and pixel filters.
 *
 * Positions are distributed jitter: one jittered sample per stratum of a
 * grid, then relaxed by mutual repulsion on the unit torus so that samples
 * of this pixel and its neighbours keep apart (BI's patterns were made the
 * same way and stored as tables).  Everything is deterministic. */
#include <math.h>
#include <string.h>

#include "osa.h"
#include "render_types.h"

/* Relaxation: iterations and step (fraction of the mean spacing). */
#define JITTER_ITERATIONS 64
#define JITTER_STEP 0.1f

static unsigned lcg_next(unsigned *state)
{
  *state = *state * 1664525u + 1013904223u; /* Numerical Recipes LCG */
  return *state >> 8;
}

static float wrap01(float v) { return v - floorf(v); }

void osa_jitter(int n, float jit[][2])
{
  if (n <= 1) {
    jit[0][0] = jit[0][1] = 0.5f;
    return;
  }
  unsigned seed = 0x9E3779B9u ^ (unsigned)n;
  /* stratified start: a cols x rows grid covering n cells */
  const int cols = (int)ceilf(sqrtf((float)n)), rows = (n + cols - 1) / cols;
  for (int i = 0; i < n; i++) {
    const float r1 = (lcg_next(&seed) & 0xFFFF) / 65536.0f, r2 = (lcg_next(&seed) & 0xFFFF) / 65536.0f;
    jit[i][0] = ((i % cols) + r1) / cols;
    jit[i][1] = ((i / cols) + r2) / rows;
  }
  const float spacing = 1.0f / sqrtf((float)n);
  float force[16][2];
  for (int it = 0; it < JITTER_ITERATIONS; it++) {
    for (int i = 0; i < n; i++) {
      force[i][0] = force[i][1] = 0.0f;
      for (int j = 0; j < n; j++) {
        if (i == j) continue;
        /* nearest periodic image of j */
        float dx = jit[i][0] - jit[j][0], dy = jit[i][1] - jit[j][1];
        dx -= roundf(dx);
        dy -= roundf(dy);
        const float d2 = dx * dx + dy * dy + 1e-6f;
        /* repulsion ~ 1/d, only from near neighbours */
        if (d2 < 4.0f * spacing * spacing) {
          force[i][0] += dx / d2;
          force[i][1] += dy / d2;
        }
      }
    }
    for (int i = 0; i < n; i++) {
      const float f = sqrtf(force[i][0] * force[i][0] + force[i][1] * force[i][1]);
      if (f > 0.0f) {
        jit[i][0] = wrap01(jit[i][0] + JITTER_STEP * spacing * force[i][0] / f);
        jit[i][1] = wrap01(jit[i][1] + JITTER_STEP * spacing * force[i][1] / f);
      }
    }
  }
}

/* Kernels on a common scale: the support ends at x = 1.5 for filter size 1,
 * so a pixel's samples reach its 8 neighbours at most (BI's 3x3 mask). */
#define FILTER_SUPPORT 1.5f

static float bspline2(float x) /* quadratic B-spline, support 1.5 */
{
  x = fabsf(x);
  if (x < 0.5f) return 0.75f - x * x;
  if (x < 1.5f) return 0.5f * (1.5f - x) * (1.5f - x);
  return 0.0f;
}

/* Mitchell-Netravali family (B, C), support 2. */
static float mitchell_bc(float x, float B, float C)
{
  x = fabsf(x);
  if (x < 1.0f)
    return ((12 - 9 * B - 6 * C) * x * x * x + (-18 + 12 * B + 6 * C) * x * x + (6 - 2 * B)) / 6.0f;
  if (x < 2.0f)
    return ((-B - 6 * C) * x * x * x + (6 * B + 30 * C) * x * x + (-12 * B - 48 * C) * x +
            (8 * B + 24 * C)) / 6.0f;
  return 0.0f;
}

float osa_filter_value(int type, float x)
{
  x = fabsf(x);
  if (x >= FILTER_SUPPORT) return 0.0f;
  const float s2 = 2.0f / FILTER_SUPPORT; /* to the support-2 kernels */
  switch (type) {
    case FILTER_BOX: return 1.0f;
    case FILTER_TENT: return 1.0f - x / FILTER_SUPPORT;
    case FILTER_QUAD: return bspline2(x);
    case FILTER_CUBIC: return mitchell_bc(x * s2, 1.0f, 0.0f);   /* cubic B-spline */
    case FILTER_CATROM: return mitchell_bc(x * s2, 0.0f, 0.5f);  /* Catmull-Rom */
    case FILTER_MITCH: return mitchell_bc(x * s2, 1.0f / 3.0f, 1.0f / 3.0f);
    case FILTER_GAUSS: {
      /* BI: e^-(d g)^2 - e^-(2.25 g^2), zero at the support edge d = 1.5 */
      const float g = 1.25f;
      return expf(-(x * g) * (x * g)) - expf(-2.25f * g * g);
    }
    default: return 0.0f;
  }
}

void osa_filter_table(int type, float size, int n, const float jit[][2], float filt[][3][3])
{
  double total = 0.0;
  for (int s = 0; s < n; s++) {
    for (int dy = -1; dy <= 1; dy++) {
      for (int dx = -1; dx <= 1; dx++) {
        float w;
        if (type == FILTER_BOX) {
          w = (dx == 0 && dy == 0) ? 1.0f : 0.0f;
        }
        else {
          /* sample relative to the centre of the pixel at (dx, dy) */
          const float x = jit[s][0] - 0.5f - dx, y = jit[s][1] - 0.5f - dy;
          w = osa_filter_value(type, sqrtf(x * x + y * y) / size);
        }
        filt[s][dy + 1][dx + 1] = w;
        total += w;
      }
    }
  }
  for (int s = 0; s < n; s++) {
    for (int k = 0; k < 9; k++) filt[s][k / 3][k % 3] = (float)(filt[s][k / 3][k % 3] / total);
  }
}
