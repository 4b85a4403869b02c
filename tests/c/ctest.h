/* SPDX-License-Identifier: GPL-2.0-or-later
 * A tiny test harness for the C test programs: CHECK counts, main prints
 * "N passed, M failed" (read by pytest) and exits nonzero on failure. */
#ifndef CTEST_H
#define CTEST_H

#include <stdio.h>

static int ctest_pass, ctest_fail;

#define CHECK(cond, ...)                                              \
  do {                                                                \
    if (cond) {                                                       \
      ctest_pass++;                                                   \
    }                                                                 \
    else {                                                            \
      ctest_fail++;                                                   \
      fprintf(stderr, "FAIL %s:%d: %s: ", __FILE__, __LINE__, #cond); \
      fprintf(stderr, __VA_ARGS__);                                   \
      fprintf(stderr, "\n");                                          \
    }                                                                 \
  } while (0)

static inline int ctest_finish(void)
{
  printf("%d passed, %d failed\n", ctest_pass, ctest_fail);
  return ctest_fail ? 1 : 0;
}

#endif
