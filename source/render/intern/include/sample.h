/* SPDX-License-Identifier: GPL-2.0-or-later
 * One camera sample: its face list shaded front to back. */
#ifndef SAMPLE_H
#define SAMPLE_H

#include "shading.h"

/* Shade the camera sample at image position (fx, fy) (pixels, (0,0) lower
 * left): trace its face list, shade and composite front to back
 * (C += T a L; T *= 1 - a), apply the alpha mode's sky.  Writes premultiplied
 * RGBA to r_rgba and the view-axis depth of the first surface (1e10: none). */
void sample_shade(ShadeInput *shi, float fx, float fy, float r_rgba[4], float *r_depth);

/* Depth written where a sample sees no surface. */
#define SAMPLE_DEPTH_NONE 1e10f

#endif
