/* SPDX-License-Identifier: GPL-2.0-or-later
 * Tiny check helpers shared by the shading C tests. */
#ifndef TEST_SHADE_UNITS_H
#define TEST_SHADE_UNITS_H

#include <math.h>
#include <stdio.h>

static int test_failures = 0;

#define CHECK(cond, ...)                                    \
  do {                                                      \
    if (!(cond)) {                                          \
      test_failures++;                                      \
      printf("FAIL %s:%d: ", __FILE__, __LINE__);           \
      printf(__VA_ARGS__);                                  \
      printf("\n");                                         \
    }                                                       \
  } while (0)

#define CHECK_NEAR(got, want, tol, what)                                              \
  do {                                                                                \
    double g_ = (got), w_ = (want);                                                   \
    if (!(fabs(g_ - w_) <= (tol))) {                                                  \
      test_failures++;                                                                \
      printf("FAIL %s:%d: %s: got %.9g want %.9g (tol %g)\n", __FILE__, __LINE__,    \
             (what), g_, w_, (double)(tol));                                          \
    }                                                                                 \
  } while (0)

static inline int test_finish(const char *name)
{
  if (test_failures) {
    printf("%s: %d failure(s)\n", name, test_failures);
    return 1;
  }
  printf("%s: OK\n", name);
  return 0;
}

/* Unit vector at polar angle th from +Z, azimuth ph. */
static inline void test_dir(float th, float ph, float r[3])
{
  r[0] = sinf(th) * cosf(ph);
  r[1] = sinf(th) * sinf(ph);
  r[2] = cosf(th);
}

#endif
