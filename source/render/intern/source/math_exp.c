/* SPDX-License-Identifier: GPL-2.0-or-later
 * exp(-x) for a batch (math_exp.h): the march calls one exp per volume sample,
 * and a call of libm's per sample is a noticeable share of the renderer's own
 * work (measured in docs/benchmarks.md, "Figures from code comments").
 *
 * exp(-x) = 2^-k exp(-r) with k = round(x / ln 2) and r = x - k ln 2 (ln 2 in
 * two parts, Cody and Waite's reduction, so r is exact to ~1e-19), |r| <= ln2/2;
 * exp(-r) by its Taylor series to degree 12, whose remainder is below
 * (ln2/2)^13 / 13! = 1.8e-16 relative; 2^-k built in the exponent bits. */
#include <math.h>
#include <string.h>

#include "math_exp.h"
#include "texture.h"

#if defined(__GNUC__) && defined(__x86_64__)
#  define MATH_EXP_X86 1
#  include <immintrin.h>
#endif

static double exp_neg_libm(double x)
{
  if (x < 0.0) x = 0.0;
  return x > MATH_EXP_NEG_ZERO ? 0.0 : exp(-x);
}

#ifdef MATH_EXP_X86
/* ln 2 split so that k * LN2_HI is exact for |k| < 2^11 (its low bits are 0). */
#  define LN2_HI 6.93147180369123816490e-01
#  define LN2_LO 1.90821492927058770002e-10
#  define LOG2E 1.44269504088896338700e+00
/* 1.5 * 2^52: adding it rounds to an integer held in the low mantissa bits. */
#  define ROUND_MAGIC 6755399441055744.0

__attribute__((target("avx2"), always_inline)) static inline void exp_neg_avx2_4(const double *x,
                                                                            double *r)
{
  /* Taylor coefficients of exp(-r) in r: (-1)^i / i! */
  static const double c[13] = {1.0,
                               -1.0,
                               1.0 / 2,
                               -1.0 / 6,
                               1.0 / 24,
                               -1.0 / 120,
                               1.0 / 720,
                               -1.0 / 5040,
                               1.0 / 40320,
                               -1.0 / 362880,
                               1.0 / 3628800,
                               -1.0 / 39916800,
                               1.0 / 479001600};
  const __m256d zero = _mm256_setzero_pd(), big = _mm256_set1_pd(MATH_EXP_NEG_ZERO);
  const __m256d magic = _mm256_set1_pd(ROUND_MAGIC);
  {
    __m256d v = _mm256_loadu_pd(x);
    const __m256d nan = _mm256_cmp_pd(v, v, _CMP_UNORD_Q);
    const __m256d over = _mm256_cmp_pd(v, big, _CMP_GT_OQ);
    v = _mm256_max_pd(_mm256_min_pd(v, big), zero);
    const __m256d kt = _mm256_add_pd(_mm256_mul_pd(v, _mm256_set1_pd(LOG2E)), magic);
    const __m256d k = _mm256_sub_pd(kt, magic);
    __m256d rr = _mm256_sub_pd(v, _mm256_mul_pd(k, _mm256_set1_pd(LN2_HI)));
    rr = _mm256_sub_pd(rr, _mm256_mul_pd(k, _mm256_set1_pd(LN2_LO)));
    /* Estrin's scheme: pairs, then pairs of pairs, for a short dependency chain */
    const __m256d r2 = _mm256_mul_pd(rr, rr), r4 = _mm256_mul_pd(r2, r2);
    const __m256d r8 = _mm256_mul_pd(r4, r4);
    __m256d q[6];
    for (int j = 0; j < 6; j++) {
      q[j] = _mm256_add_pd(_mm256_set1_pd(c[2 * j]), _mm256_mul_pd(_mm256_set1_pd(c[2 * j + 1]), rr));
    }
    const __m256d s0 = _mm256_add_pd(q[0], _mm256_mul_pd(q[1], r2));
    const __m256d s1 = _mm256_add_pd(q[2], _mm256_mul_pd(q[3], r2));
    const __m256d s2 = _mm256_add_pd(q[4], _mm256_mul_pd(q[5], r2));
    const __m256d s3 = _mm256_set1_pd(c[12]);
    const __m256d u0 = _mm256_add_pd(s0, _mm256_mul_pd(s1, r4));
    const __m256d u1 = _mm256_add_pd(s2, _mm256_mul_pd(s3, r4));
    const __m256d p = _mm256_add_pd(u0, _mm256_mul_pd(u1, r8));
    /* 2^-k: exponent field 1023 - k (k <= 1022 below MATH_EXP_NEG_ZERO) */
    const __m256i ki = _mm256_sub_epi64(_mm256_castpd_si256(kt), _mm256_castpd_si256(magic));
    const __m256i e = _mm256_slli_epi64(_mm256_sub_epi64(_mm256_set1_epi64x(1023), ki), 52);
    __m256d y = _mm256_mul_pd(p, _mm256_castsi256_pd(e));
    y = _mm256_andnot_pd(over, y);
    y = _mm256_blendv_pd(y, _mm256_set1_pd(NAN), nan);
    _mm256_storeu_pd(r, y);
  }
}

/* Four at a time; the last one to three through a padded vector, so every
 * element gets the same polynomial wherever it stands in the batch. */
__attribute__((target("avx2"))) static void exp_neg_avx2(const double *x, double *r, int n)
{
  int i = 0;
  for (; i + 4 <= n; i += 4) exp_neg_avx2_4(x + i, r + i);
  if (i < n) {
    double a[4] = {0.0, 0.0, 0.0, 0.0}, b[4];
    memcpy(a, x + i, sizeof(double) * (size_t)(n - i));
    exp_neg_avx2_4(a, b);
    memcpy(r + i, b, sizeof(double) * (size_t)(n - i));
  }
}
#endif

void math_exp_neg_n(const double *x, double *r, int n)
{
#ifdef MATH_EXP_X86
  if (tex_simd_mode() == TEX_SIMD_AVX2) {
    exp_neg_avx2(x, r, n);
    return;
  }
#endif
  for (int i = 0; i < n; i++) r[i] = exp_neg_libm(x[i]);
}
