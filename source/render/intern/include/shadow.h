/* SPDX-License-Identifier: GPL-2.0-or-later
 * THE shadow query: the fraction of a lamp's light that reaches a point,
 * per colour channel.  Every light path that needs shadowing goes through
 * shadow_lamp (surfaces, and cloud samples later), so everything that
 * attenuates light along a shadow ray is handled in one place.
 *
 * Along each shadow ray (ray_facelist from the point toward a sample on the
 * lamp) the face crossings are walked front to back and every crossing
 * multiplies a per-ray RGB transmittance (shadow_hit_transmittance):
 *  - opaque surfaces (any traceable Normal material that casts shadows,
 *    except ZTransp ones seen by a TraShadow receiver) block: 0;
 *  - ZTransp surfaces, when the receiver has TraShadow: (1 - alpha) * colour;
 *  - traceable = 0 or cast_shadow = 0 materials and Halo faces: 1;
 *  - Cloud boundaries open and close the cloud's medium on the ray, which
 *    attenuates by exp(-sum ShadDensity * A(x) * ShadStep) (clouds.h,
 *    the shadow march of shadow.c), whichever object the cloud belongs to.
 * Soft lamps are sampled with QMC (qmc.h): Constant QMC (Hammersley + a
 * per-pixel rotation), Adaptive QMC (rotated Halton, early exit), Constant
 * Jittered (area lamps). */
#ifndef SHADOW_H
#define SHADOW_H

#include "shading.h"

/* Relative self-hit bias: shadow rays start this fraction of the coordinate
 * magnitude (of the point, its triangle's vertices and the camera distance)
 * off the surface along the geometric normal.  Float positions carry about
 * 1.2e-7 relative error; 1e-5 is ~80 ulps: no acne, and invisible in contact
 * shadows (1 mm at 100 units). */
#define SHADOW_BIAS_REL 1e-5f
/* Adaptive QMC only starts testing for early exit when a point casts more
 * than this many rays (BI: fewer give no useful estimate of the variance). */
#define SHADOW_ADAPT_MIN_TOTAL 4
/* Sun rays run to this distance (the sun is infinitely far). */
#define SHADOW_SUN_TMAX 1e30f

/* Whether points of receiver material ma (NULL: none) cast any shadow ray
 * toward lr: render settings use_shadows and use_raytrace on, a ray tracer
 * present, the lamp casts shadows, the material receives them
 * (receive_shadow).  Pure. */
int shadow_enabled(const RE_Render *re, const Material *ma, const LampRen *lr);

/* What receives a lamp's light at a point: its material (receive_shadow,
 * TraShadow), the surface hit there (it sizes the self-hit bias; NULL inside
 * media) and the clouds' media the point lies in (shadow rays start inside
 * them; NULL: none). */
typedef struct ShadowReceiver {
  const Material *ma;
  const RayHit *hit;
  const struct CloudSlots *media;
} ShadowReceiver;

/* The receiver of the surface shi shades: shi->ma, shi->hit, shi->media. */
static inline ShadowReceiver shadow_receiver_of(const ShadeInput *shi)
{
  return (ShadowReceiver){shi->ma, shi->hit, shi->media};
}

/* Light fraction of lamp lr reaching co on receiver rcv, per channel, in
 * r_shadow (1 = fully lit, 0 = fully shadowed).  ng: the geometric normal of
 * the surface at co (any orientation; the ray origin is pushed to the side
 * facing the lamp sample) or NULL for points inside media (no offset);
 * rcv->hit, when set, must be the hit at co.  Casts lamp_shadow_samples(lr)
 * rays or fewer (Adaptive QMC), each counted in shi->stats.shadow_rays;
 * casts none and returns 1 when the render, the lamp or rcv->ma disable
 * shadows (shadow_enabled's test for rcv->ma).  Reads no shading field of
 * shi but re, px, py, sample and shadow_skip_clouds.  Deterministic for
 * given px, py, sample. */
void shadow_lamp(ShadeInput *shi, const LampRen *lr, const ShadowReceiver *rcv, const float co[3],
                 const float ng[3], float r_shadow[3]);

/* Transmittance of a single shadow ray of receiver rcv from `orig` along
 * unit `dir` up to tmax, multiplied into r_trans (RGB); returns 0 as soon as
 * it is 0.  One ray is counted.  Exposed for tests and for callers that aim
 * rays themselves (the light cache's surface paths). */
int shadow_ray_transmittance(ShadeInput *shi, const ShadowReceiver *rcv, const float orig[3],
                             const float dir[3], float tmax, float r_trans[3]);

#endif
