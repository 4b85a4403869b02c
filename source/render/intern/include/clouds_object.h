/* SPDX-License-Identifier: GPL-2.0-or-later
 * One cloud object from its mesh (clouds_object.c; part of cloud_prepare,
 * clouds.h): whether an object bounds a medium, the Cloud material its
 * medium takes, its bounds, whether its mesh is closed and which way it is
 * wound, and its Orco texture space. */
#ifndef CLOUDS_OBJECT_H
#define CLOUDS_OBJECT_H

#include "clouds.h"

/* Fill *co for object `object` when it is a cloud (a face uses a Cloud
 * material and the tracer has its bounds): its world bounds, closedness
 * (every edge shared by two faces running it in opposite directions; a
 * warning naming the object when not), orientation (closed with a negative
 * signed volume: flipped) and the world -> Orco map of its texture space.
 * Returns 1 for a cloud, 0 for an object that is none (co undefined), -1
 * when out of memory. */
int cloud_object_from_mesh(const RE_Render *re, int object, CloudObject *co);

/* The Cloud material an object's medium takes when the ray starts inside
 * it: the material of its first Cloud face (the default material when it has
 * none).  Needs no CloudSet: usable while the clouds are prepared. */
const MaterialRen *cloud_object_material(const RE_Render *re, int object);

#endif
