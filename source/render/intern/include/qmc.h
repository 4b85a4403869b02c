/* SPDX-License-Identifier: GPL-2.0-or-later
 * Quasi-Monte Carlo sample sets for soft shadows (BI_FACTS.md, "Ray
 * shadows"): Hammersley (Constant QMC), Halton bases 2 and 3 (Adaptive QMC),
 * constant jittered grids (area lamps), and deterministic per-pixel
 * Cranley-Patterson offsets so the image never depends on threads or tiles. */
#ifndef QMC_H
#define QMC_H

#include <stdint.h>

/* Radical inverse of i in base `base` (van der Corput): the digits of i
 * mirrored about the radix point.  In [0, 1). */
double qmc_radical_inverse(uint32_t i, uint32_t base);

/* Point i of the n-point Hammersley set: (i / n, radical_inverse_2(i)). */
void qmc_hammersley(uint32_t i, uint32_t n, float r_s[2]);

/* Point i of the Halton sequence in bases 2 and 3, starting at index 1 (so
 * point 0 is (1/2, 1/3), not the corner (0, 0)). */
void qmc_halton(uint32_t i, float r_s[2]);

/* A well-mixed 32-bit hash (integer finaliser of Wang/Jenkins type,
 * "lowbias32" constants).  Deterministic. */
uint32_t qmc_hash(uint32_t x);

/* Per-pixel offset: two numbers in [0,1) from a hash of the pixel (px, py),
 * the OSA sample and a salt (the lamp's seed).  Same input, same offset. */
void qmc_pixel_offset(int px, int py, int sample, uint32_t salt, float r_ofs[2]);

/* Cranley-Patterson rotation: (s + ofs) mod 1 per component, in [0,1). */
void qmc_rotate(const float s[2], const float ofs[2], float r_s[2]);

/* Cell (i mod nx, i / nx) of an nx x ny grid with a jitter fixed by `salt`
 * (the same for every pixel: BI's Constant Jittered). */
void qmc_jittered(uint32_t i, uint32_t nx, uint32_t ny, uint32_t salt, float r_s[2]);

/* Star discrepancy-like measure used by tests: the largest difference, over
 * anchored boxes [0,a)x[0,b) with a, b on a grid of `grid` steps, between
 * the fraction of the n points inside and the box area. */
double qmc_box_discrepancy(const float (*pts)[2], int n, int grid);

#endif
