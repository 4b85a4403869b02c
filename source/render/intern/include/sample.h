/* SPDX-License-Identifier: GPL-2.0-or-later
 * One camera sample: its face list shaded front to back, with the clouds it
 * passes through marched between the crossings. */
#ifndef SAMPLE_H
#define SAMPLE_H

#include "raytrace.h"
#include "shading.h"

/* Depth written where a sample sees no surface. */
#define SAMPLE_DEPTH_NONE 1e10f

/* What one camera sample yields, as floats in this order: the combined
 * premultiplied RGBA, the clouds' own RGBA (Cloud pass), the light fraction
 * reaching the first surface (Shadow pass, 1 where no lamp or no surface),
 * and the depth.  Everything but the depth is filtered by OSA. */
enum {
  SAMPLE_COMBINED = 0,
  SAMPLE_CLOUD = 4,
  SAMPLE_SHADOW = 8,
  SAMPLE_DEPTH = 11,
  SAMPLE_FLOATS = 12
};

/* Shade the camera sample at image position (fx, fy) (pixels, (0,0) lower
 * left): trace its face list, march the clouds between its crossings, shade
 * and composite front to back (C += T a L; T *= 1 - a), apply the alpha
 * mode's sky.  Writes the SAMPLE_* floats to r_out; the depth is the
 * view-axis depth of the first surface (SAMPLE_DEPTH_NONE: none). */
void sample_shade(ShadeInput *shi, float fx, float fy, float r_out[SAMPLE_FLOATS]);

/* Camera samples shaded together: their rays traced as one packet, then
 * each shaded as sample_shade shades it (the same face list, so the same
 * result).  The caller adds samples i < RAY_PACKET: image position (fx, fy),
 * pixel (px, py) and OSA sample index for the QMC offsets, where its floats go. */
typedef struct SampleBatch {
  int n;
  float fx[RAY_PACKET], fy[RAY_PACKET];
  int px[RAY_PACKET], py[RAY_PACKET], sample[RAY_PACKET];
  float *out[RAY_PACKET];
  RayPacket packet;
} SampleBatch;

/* Shade the batch's n samples (shi->px, py, sample are set for each), and
 * empty it. */
void sample_shade_batch(ShadeInput *shi, SampleBatch *b);

#endif
