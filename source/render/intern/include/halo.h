/* SPDX-License-Identifier: GPL-2.0-or-later
 * BI's Halo material: a glowing sprite at every vertex of a mesh whose
 * material is of type Halo (BI used them for particles).  The mesh's faces
 * are not surfaces (the face list loop and shadow rays skip them).  A halo
 * is a disc of radius halo_size facing the ray; the compositing loop sorts
 * halo hits among ZTransp faces by their depth t. */
#ifndef HALO_H
#define HALO_H

#include "shading.h"

/* Exponent of the radial falloff per unit of halo hardness: hard 50 gives
 * (1 - r/R)^2, a soft glow; hard 1 an almost flat disc; 127 a sharp point.
 * (BI's exact curve is not confirmed; this keeps its look: soft, brighter
 * and smaller as hardness grows.) */
#define HALO_HARD_EXPONENT 0.04f

typedef struct HaloPoint {
  float co[3];          /* world centre */
  float radius;         /* halo_size */
  const Material *ma;
} HaloPoint;

typedef struct HaloSet {
  HaloPoint *points;
  int tot;
} HaloSet;

/* One halo seen by a ray: depth of the closest approach to its centre and
 * the distance of the ray from the centre there. */
typedef struct HaloHit {
  float t;
  float dist;
  int index; /* into HaloSet.points */
} HaloHit;

/* Collect the halo points of the render's scene: every vertex of a visible
 * object whose material (the material of the first face using the vertex;
 * slot 0 for loose vertices) is a Halo.  Returns NULL when there are none or
 * render setting use_halo is off (then nothing costs time), or when out of
 * memory (r_nomem set).  Free with halo_free. */
HaloSet *halo_prepare(const RE_Render *re, int *r_nomem);
void halo_free(HaloSet *hs);

/* Halos whose disc the ray orig + t dir (dir unit) passes through, for
 * 0 < t <= tmax (the depth of the first opaque surface), sorted by t,
 * at most cap of them (the nearest).  Returns the number written. */
int halo_collect(const HaloSet *hs, const float orig[3], const float dir[3], float tmax,
                 HaloHit *hits, int cap);

/* Shade a halo hit: PREMULTIPLIED colour in r_col[0..2] (add it under the
 * transmittance: C += T * rgb) and its coverage in r_col[3] (T *= 1 - a).
 * With d = dist / radius: f = (1 - d)^(hard * HALO_HARD_EXPONENT),
 * rgb = colour * alpha * f, a = alpha * f * (1 - Add): Add 1 only adds light. */
void halo_shade(ShadeInput *shi, const HaloSet *hs, const HaloHit *hit, float r_col[4]);

#endif
