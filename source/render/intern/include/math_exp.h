/* SPDX-License-Identifier: GPL-2.0-or-later
 * exp(-x) for a batch of x (the march's Beer-Lambert factors). */
#ifndef BI_MATH_EXP_H
#define BI_MATH_EXP_H

/* r[i] = exp(-x[i]) for i < n, for x[i] >= 0 (x < 0 is taken as 0, NaN gives
 * NaN, beyond MATH_EXP_NEG_ZERO gives 0).  With AVX2 (tex_simd_mode()) four at
 * a time by a polynomial within 4 ulp of libm's exp (tests/c/test_math_exp.c);
 * otherwise libm's exp itself.  r may alias x. */
void math_exp_neg_n(const double *x, double *r, int n);

/* Past this x, exp(-x) < 3e-308: the batch returns 0 rather than a subnormal
 * (a transmittance that small is no light at all). */
#define MATH_EXP_NEG_ZERO 708.0

#endif
