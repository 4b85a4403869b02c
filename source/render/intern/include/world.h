/* SPDX-License-Identifier: GPL-2.0-or-later
 * BI's world: sky colour (shade_sky, declared in shading.h) and mist. */
#ifndef WORLD_H
#define WORLD_H

#include "shading.h"

/* BI's mist factor for a surface point co, to multiply the surface's alpha
 * with before compositing (then the sky, composited under in Sky alpha mode,
 * shows through).  `depth` is BI's zcor: the distance from the eye for a
 * perspective camera, the view-axis depth for an orthographic one; pass a
 * negative value to have it computed from co and the camera.
 * fac = (depth - start) / depth_range clamped to 0..1, shaped Quadratic
 * (fac^2), Linear, or Inverse Quadratic (sqrt fac); with a mist height h > 0,
 * points above world z = h get no mist and below it fac *= ((h - z) / h)^2
 * (for z > 0).  Returns (1 - fac) * (1 - mist_intensity); 1 when mist is off. */
float shade_mist_factor(const RE_Render *re, const float co[3], float depth);

/* Sky blend factor (0 horizon .. 1 zenith) of the camera ray in shi, before
 * clamping: Blend |0.5 + view_y| (camera space), Real |view . up| (world Z),
 * Paper 0.5 + 0.5 screen_y (screen_y -1 at the bottom of the image, 1 at the
 * top).  Exposed for tests. */
float shade_sky_blend(const ShadeInput *shi);

#endif
