/* SPDX-License-Identifier: GPL-2.0-or-later
 * math_exp_neg_n (math_exp.h) against libm's exp: within 4 ulp over the
 * march's range (x from 1e-12 to MATH_EXP_NEG_ZERO, random and at batch
 * lengths 1..17), 0 beyond it, exp(-0) = 1, negative x as 0, NaN kept; with
 * the kernels of this CPU and with the forced fallback (then equal to libm).
 *   test_math_exp [points] */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "ctest.h"
#include "math_exp.h"
#include "texture.h"

/* ulp distance of two positive finite doubles */
static double ulps(double a, double b)
{
  if (a == b) return 0.0;
  int64_t ia, ib;
  memcpy(&ia, &a, 8);
  memcpy(&ib, &b, 8);
  return fabs((double)(ia - ib));
}

static uint64_t rng = 88172645463325252ull;
static double uniform(void)
{
  rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17; /* xorshift64 */
  return (double)(rng >> 11) / 9007199254740992.0;
}

/* worst ulp error over n random x: half log-uniform in [1e-12, 1], half uniform in [0, limit] */
static double worst(int n, double limit)
{
  double x[17], r[17], w = 0.0;
  for (int i = 0; i < n;) {
    const int m = 1 + i % 17; /* every batch length, tails included */
    for (int j = 0; j < m; j++) {
      x[j] = (i + j) % 2 ? pow(10.0, -12.0 * uniform()) : limit * uniform();
    }
    math_exp_neg_n(x, r, m);
    for (int j = 0; j < m; j++) {
      const double u = ulps(r[j], exp(-x[j]));
      if (!(u <= w)) w = u;
    }
    i += m;
  }
  return w;
}

static void specials(const char *mode)
{
  const double x[7] = {0.0, -1.0, NAN, MATH_EXP_NEG_ZERO + 1.0, INFINITY, 1e300, 708.0};
  double r[7];
  math_exp_neg_n(x, r, 7);
  CHECK(r[0] == 1.0, "%s: exp(-0) = %.17g", mode, r[0]);
  CHECK(r[1] == 1.0, "%s: negative x taken as 0: %.17g", mode, r[1]);
  CHECK(isnan(r[2]), "%s: NaN kept: %.17g", mode, r[2]);
  CHECK(r[3] == 0.0 && r[4] == 0.0 && r[5] == 0.0, "%s: beyond the limit: %g %g %g", mode, r[3],
        r[4], r[5]);
  CHECK(r[6] > 0.0 && ulps(r[6], exp(-708.0)) <= 4.0, "%s: exp(-708) %.17g", mode, r[6]);
}

int main(int argc, char **argv)
{
  const int n = argc > 1 ? atoi(argv[1]) : 200000;
  const char *kernels = tex_simd_mode() == TEX_SIMD_AVX2 ? "avx2" : "scalar";
  const double w = worst(n, MATH_EXP_NEG_ZERO);
  printf("kernels: %s | %d points: worst error %.0f ulp against libm exp\n", kernels, n, w);
  CHECK(w <= 4.0, "worst %.0f ulp", w);
  specials(kernels);
  tex_simd_set_mode(TEX_SIMD_SCALAR);
  const double ws = worst(n / 4, MATH_EXP_NEG_ZERO);
  printf("kernels: forced fallback | %d points: worst error %.0f ulp against libm exp\n", n / 4, ws);
  CHECK(ws == 0.0, "the fallback is libm: %.0f ulp", ws);
  specials("fallback");
  return ctest_finish();
}
