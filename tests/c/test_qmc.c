/* SPDX-License-Identifier: GPL-2.0-or-later
 * QMC sequences against their definitions: radical inverse digits,
 * Hammersley and Halton points, low discrepancy compared with random
 * points, deterministic and well spread per-pixel offsets. */
#include <stdlib.h>

#include "qmc.h"
#include "test_shade_units.h"

static void test_radical_inverse(void)
{
  /* base 2: 1 -> .1b, 2 -> .01b, 3 -> .11b, 6 = 110b -> .011b */
  CHECK_NEAR(qmc_radical_inverse(1, 2), 0.5, 0, "phi2(1)");
  CHECK_NEAR(qmc_radical_inverse(2, 2), 0.25, 0, "phi2(2)");
  CHECK_NEAR(qmc_radical_inverse(3, 2), 0.75, 0, "phi2(3)");
  CHECK_NEAR(qmc_radical_inverse(6, 2), 0.375, 0, "phi2(6)");
  /* base 3: 1 -> 1/3, 2 -> 2/3, 3 = 10t -> 1/9, 5 = 12t -> 2/3 + 1/9 ... digits mirrored:
   * 5 = 1*3 + 2 -> 0.21t = 2/3 + 1/9 */
  CHECK_NEAR(qmc_radical_inverse(1, 3), 1.0 / 3, 1e-15, "phi3(1)");
  CHECK_NEAR(qmc_radical_inverse(3, 3), 1.0 / 9, 1e-15, "phi3(3)");
  CHECK_NEAR(qmc_radical_inverse(5, 3), 2.0 / 3 + 1.0 / 9, 1e-15, "phi3(5)");
  /* definition: sum of digit_k * b^-(k+1) */
  for (uint32_t i = 0; i < 2000; i += 37) {
    for (uint32_t b = 2; b <= 3; b++) {
      double want = 0, f = 1.0 / b;
      for (uint32_t x = i; x; x /= b, f /= b) want += (x % b) * f;
      CHECK_NEAR(qmc_radical_inverse(i, b), want, 1e-14, "radical inverse");
    }
  }
}

static void test_sets(void)
{
  float s[2];
  qmc_hammersley(0, 16, s);
  CHECK(s[0] == 0.0f && s[1] == 0.0f, "hammersley 0");
  qmc_hammersley(5, 16, s);
  CHECK_NEAR(s[0], 5.0 / 16, 1e-7, "hammersley x");
  CHECK_NEAR(s[1], 0.625, 1e-7, "hammersley y = phi2(5) = .101b");
  qmc_halton(0, s);
  CHECK_NEAR(s[0], 0.5, 1e-7, "halton 0 x");
  CHECK_NEAR(s[1], 1.0 / 3, 1e-7, "halton 0 y");
  qmc_halton(4, s); /* index 5 */
  CHECK_NEAR(s[0], 0.625, 1e-7, "halton 4 x");
  CHECK_NEAR(s[1], 2.0 / 3 + 1.0 / 9, 1e-7, "halton 4 y");
}

static double rand01(unsigned *state)
{
  *state = *state * 1664525u + 1013904223u;
  return (*state >> 8) / 16777216.0;
}

static void test_discrepancy(void)
{
  enum { NP = 256 };
  static float ham[NP][2], hal[NP][2], rot[NP][2], rnd[NP][2], jit[NP][2];
  unsigned st = 12345;
  float ofs[2];
  qmc_pixel_offset(17, 4, 2, 99u, ofs);
  for (int i = 0; i < NP; i++) {
    qmc_hammersley(i, NP, ham[i]);
    qmc_halton(i, hal[i]);
    qmc_rotate(ham[i], ofs, rot[i]);
    qmc_jittered(i, 16, 16, 7u, jit[i]);
    rnd[i][0] = (float)rand01(&st);
    rnd[i][1] = (float)rand01(&st);
  }
  double dr = 0;
  /* the mean over several random sets: about 1/sqrt(N) scale */
  for (int rep = 0; rep < 8; rep++) {
    for (int i = 0; i < NP; i++) {
      rnd[i][0] = (float)rand01(&st);
      rnd[i][1] = (float)rand01(&st);
    }
    dr += qmc_box_discrepancy((const float(*)[2])rnd, NP, 32) / 8;
  }
  double dh = qmc_box_discrepancy((const float(*)[2])ham, NP, 32);
  double dl = qmc_box_discrepancy((const float(*)[2])hal, NP, 32);
  double dt = qmc_box_discrepancy((const float(*)[2])rot, NP, 32);
  double dj = qmc_box_discrepancy((const float(*)[2])jit, NP, 32);
  printf("discrepancy N=%d: hammersley %.4f halton %.4f rotated %.4f jittered %.4f random %.4f\n",
         NP, dh, dl, dt, dj, dr);
  /* Hammersley's star discrepancy is O(log N / N): ~0.02 at N = 256 */
  CHECK(dh < 0.02, "hammersley low discrepancy %g", dh);
  CHECK(dl < 0.03, "halton low discrepancy %g", dl);
  /* a Cranley-Patterson rotation keeps it low (at most ~4x on anchored boxes) */
  CHECK(dt < 0.05, "rotated hammersley %g", dt);
  CHECK(dh < dr / 2 && dl < dr / 2, "QMC beats random (%g)", dr);
  CHECK(dj < dr, "jittered beats random");
  /* every point in [0,1) */
  for (int i = 0; i < NP; i++) {
    CHECK(rot[i][0] >= 0 && rot[i][0] < 1 && rot[i][1] >= 0 && rot[i][1] < 1, "rotated in range");
    CHECK(jit[i][0] >= 0 && jit[i][0] < 1 && jit[i][1] >= 0 && jit[i][1] < 1, "jitter in range");
  }
  /* each jittered point lies in its own cell */
  for (int i = 0; i < NP; i++) {
    CHECK((int)(jit[i][0] * 16) == i % 16 && (int)(jit[i][1] * 16) == i / 16, "jitter cell");
  }
}

static void test_pixel_offsets(void)
{
  float a[2], b[2];
  qmc_pixel_offset(10, 20, 3, 5u, a);
  qmc_pixel_offset(10, 20, 3, 5u, b);
  CHECK(a[0] == b[0] && a[1] == b[1], "offsets deterministic");
  /* neighbours, other samples and other lamps differ */
  const int var[4][4] = {{11, 20, 3, 5}, {10, 21, 3, 5}, {10, 20, 4, 5}, {10, 20, 3, 6}};
  for (int k = 0; k < 4; k++) {
    qmc_pixel_offset(var[k][0], var[k][1], var[k][2], (uint32_t)var[k][3], b);
    CHECK(a[0] != b[0] && a[1] != b[1], "offsets differ (%d)", k);
  }
  /* over an image the offsets are uniform: mean 1/2, variance 1/12, and the
   * 8x8 histogram is flat within a few sigma */
  enum { W = 128 };
  int hist[8][8] = {{0}};
  double m0 = 0, m1 = 0, v0 = 0;
  for (int y = 0; y < W; y++) {
    for (int x = 0; x < W; x++) {
      qmc_pixel_offset(x, y, 0, 1u, a);
      m0 += a[0];
      m1 += a[1];
      v0 += (a[0] - 0.5) * (a[0] - 0.5);
      hist[(int)(a[0] * 8)][(int)(a[1] * 8)]++;
    }
  }
  const double n = W * W;
  CHECK_NEAR(m0 / n, 0.5, 0.01, "offset mean x");
  CHECK_NEAR(m1 / n, 0.5, 0.01, "offset mean y");
  CHECK_NEAR(v0 / n, 1.0 / 12, 0.005, "offset variance");
  const double e = n / 64, sd = sqrt(e);
  for (int i = 0; i < 8; i++)
    for (int j = 0; j < 8; j++) CHECK(fabs(hist[i][j] - e) < 5 * sd, "offset histogram");
}

int main(void)
{
  test_radical_inverse();
  test_sets();
  test_discrepancy();
  test_pixel_offsets();
  return test_finish("test_qmc");
}
