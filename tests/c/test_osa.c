/* SPDX-License-Identifier: GPL-2.0-or-later
 * OSA sample positions and pixel filters: positions inside the pixel and well
 * spread, fixed per level, filter tables normalised, kernels against their
 * closed forms. */
#include <math.h>
#include <string.h>

#include "ctest.h"
#include "osa.h"
#include "render_types.h"

static void test_positions(void)
{
  static const int levels[] = {5, 8, 11, 16};
  for (int l = 0; l < 4; l++) {
    const int n = levels[l];
    float jit[16][2], again[16][2];
    osa_jitter(n, jit);
    osa_jitter(n, again);
    CHECK(memcmp(jit, again, sizeof(float) * 2 * n) == 0, "OSA %d pattern not fixed", n);
    float mean[2] = {0, 0}, dmin = 1e9f;
    for (int i = 0; i < n; i++) {
      CHECK(jit[i][0] >= 0 && jit[i][0] < 1 && jit[i][1] >= 0 && jit[i][1] < 1,
            "OSA %d sample %d outside the pixel", n, i);
      mean[0] += jit[i][0] / n;
      mean[1] += jit[i][1] / n;
      for (int j = 0; j < n; j++) {
        if (i == j) continue;
        /* distance on the torus: samples of neighbouring pixels count too */
        float dx = fabsf(jit[i][0] - jit[j][0]), dy = fabsf(jit[i][1] - jit[j][1]);
        dx = fminf(dx, 1 - dx);
        dy = fminf(dy, 1 - dy);
        dmin = fminf(dmin, sqrtf(dx * dx + dy * dy));
      }
    }
    /* Poisson-disc quality: a hexagonal packing of n points on the unit torus
     * has spacing sqrt(2 / (sqrt(3) n)); distributed jitter reaches > 60% of it. */
    const float hex = sqrtf(2.0f / (sqrtf(3.0f) * n));
    CHECK(dmin > 0.6f * hex, "OSA %d: closest samples %g apart, want > %g", n, dmin, 0.6f * hex);
    /* star discrepancy proxy: every quadrant of the pixel holds n/4 +- 1.5 */
    for (int q = 0; q < 4; q++) {
      int c = 0;
      for (int i = 0; i < n; i++) {
        c += ((jit[i][0] >= 0.5f) == (q & 1)) && ((jit[i][1] >= 0.5f) == (q >> 1));
      }
      CHECK(fabsf(c - n / 4.0f) <= 1.5f, "OSA %d: quadrant %d holds %d samples", n, q, c);
    }
  }
  float one[1][2];
  osa_jitter(1, one);
  CHECK(one[0][0] == 0.5f && one[0][1] == 0.5f, "OSA off: the sample is not the pixel centre");
}

static void test_kernels(void)
{
  /* closed forms at chosen points (x in pixels, filter size 1) */
  CHECK(fabsf(osa_filter_value(FILTER_TENT, 0.75f) - 0.5f) < 1e-6f, "tent");
  CHECK(fabsf(osa_filter_value(FILTER_QUAD, 0.0f) - 0.75f) < 1e-6f, "quad at 0");
  CHECK(fabsf(osa_filter_value(FILTER_QUAD, 1.0f) - 0.125f) < 1e-6f, "quad at 1");
  /* cubic B-spline at u = 0: 4/6; Catmull-Rom at u = 0: 1, at u = 1: 0;
   * Mitchell (1/3, 1/3) at u = 0: 16/18 (x = u * 1.5 / 2) */
  CHECK(fabsf(osa_filter_value(FILTER_CUBIC, 0.0f) - 4.0f / 6.0f) < 1e-6f, "cubic");
  CHECK(fabsf(osa_filter_value(FILTER_CATROM, 0.0f) - 1.0f) < 1e-6f, "catrom at 0");
  CHECK(fabsf(osa_filter_value(FILTER_CATROM, 0.75f)) < 1e-6f, "catrom at its zero");
  CHECK(fabsf(osa_filter_value(FILTER_MITCH, 0.0f) - 16.0f / 18.0f) < 1e-6f, "mitchell");
  CHECK(osa_filter_value(FILTER_CATROM, 1.0f) < 0.0f, "catrom has a negative lobe");
  const float g = 1.25f;
  CHECK(fabsf(osa_filter_value(FILTER_GAUSS, 0.5f) - (expf(-0.25f * g * g) - expf(-2.25f * g * g))) < 1e-6f,
        "gauss");
  static const int all[] = {FILTER_TENT, FILTER_QUAD, FILTER_CUBIC, FILTER_GAUSS, FILTER_CATROM,
                            FILTER_MITCH};
  for (int f = 0; f < 6; f++) {
    CHECK(fabsf(osa_filter_value(all[f], 1.5f)) < 1e-6f && osa_filter_value(all[f], 2.0f) == 0.0f,
          "filter %d does not end at its support", all[f]);
  }
}

static void test_tables(void)
{
  static const int levels[] = {5, 8, 11, 16};
  static const float sizes[] = {0.5f, 1.0f, 1.5f};
  for (int l = 0; l < 4; l++) {
    float jit[16][2], filt[16][3][3];
    osa_jitter(levels[l], jit);
    for (int f = FILTER_BOX; f <= FILTER_MITCH; f++) {
      for (int z = 0; z < 3; z++) {
        osa_filter_table(f, sizes[z], levels[l], jit, filt);
        double sum = 0, own = 0;
        for (int s = 0; s < levels[l]; s++) {
          for (int k = 0; k < 9; k++) sum += filt[s][k / 3][k % 3];
          own += filt[s][1][1];
        }
        CHECK(fabs(sum - 1.0) < 1e-5, "filter %d size %g osa %d: weights sum to %g", f, sizes[z],
              levels[l], sum);
        CHECK(own > 0.15, "filter %d size %g: own pixel gets only %g", f, sizes[z], own);
        if (f == FILTER_BOX) {
          CHECK(fabs(own - 1.0) < 1e-6, "box must keep samples in their own pixel");
          CHECK(fabsf(filt[0][1][1] - 1.0f / levels[l]) < 1e-6f, "box weights not equal");
        }
      }
    }
  }
}

int main(void)
{
  test_positions();
  test_kernels();
  test_tables();
  return ctest_finish();
}
