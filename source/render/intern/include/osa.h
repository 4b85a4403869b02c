/* SPDX-License-Identifier: GPL-2.0-or-later
 * OSA: distributed-jitter sample positions and BI's pixel filters. */
#ifndef OSA_H
#define OSA_H

/* Fill jit[0..n-1] with n sample positions in [0,1)^2 (n = 1, 5, 8, 11 or 16).
 * n = 1 is the pixel centre.  The pattern is fixed for each n. */
void osa_jitter(int n, float jit[][2]);

/* Filter kernel value at distance `x` (in pixels, already divided by the
 * filter size) for FILTER_* `type`; zero beyond the kernel's support. */
float osa_filter_value(int type, float x);

/* Weights filt[s][dy+1][dx+1] of sample s of a pixel for the pixel at offset
 * (dx, dy) from it, normalised so all weights reaching one pixel sum to 1.
 * Box gives each pixel its own samples with equal weight. */
void osa_filter_table(int type, float size, int n, const float jit[][2], float filt[][3][3]);

#endif
