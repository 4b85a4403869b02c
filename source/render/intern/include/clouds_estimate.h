/* SPDX-License-Identifier: GPL-2.0-or-later
 * What the camera makes of the clouds, decided at prepare
 * (clouds_estimate.c; part of cloud_prepare, clouds.h): whether any camera
 * ray can start inside a cloud, and how many samples a frame marches. */
#ifndef CLOUDS_ESTIMATE_H
#define CLOUDS_ESTIMATE_H

#include "clouds.h"

/* Whether no camera ray can start inside a cloud's bounds (a perspective
 * camera away from every cloud of cs); 0 when it cannot be decided
 * (orthographic rays start all over the view plane). */
int cloud_camera_starts_outside(const RE_Render *re, const CloudSet *cs);

/* An estimate of the volume and shadow march samples a frame takes in cloud
 * co (material mr); warns, naming the material and the object, above
 * CLOUD_WARN_SAMPLES. */
double cloud_estimate(RE_Render *re, const CloudObject *co, const MaterialRen *mr);

#endif
