/* SPDX-License-Identifier: GPL-2.0-or-later
 * Lamps prepared for shading, in world space: BI's Lamp (point), Sun, Spot,
 * Hemi and Area.  Falloff, spot cone, area form factor and the positions
 * shadow rays sample on the lamp (BI_FACTS.md, "Lamps and shadows"). */
#ifndef LAMP_H
#define LAMP_H

#include <stdint.h>

#include "lamp_types.h"

typedef struct LampRen {
  const Lamp *la;
  int type;           /* LA_* */
  float co[3];        /* world position */
  float vec[3];       /* world direction the lamp shines (unit, local -Z) */
  float xaxis[3], yaxis[3]; /* unit lamp axes (area rectangle, square spot) */
  float col[3];       /* colour * energy, negated for negative lamps */
  float dist;         /* falloff distance D */
  float spotsi;       /* cos(spot_size / 2) */
  float spotbl;       /* (1 - spotsi) * spot_blend */
  /* area lamps */
  float area_sx, area_sy; /* world size of the rectangle along xaxis / yaxis */
  float area_corner[4][3];
  float areasize;         /* D^2 / (button size x * y): energy normalisation */
  /* shadows */
  int shadow;         /* casts ray shadows */
  int soft;           /* soft: shadow rays sample the lamp (samples > 1 and size > 0) */
  float soft_radius;  /* point/spot: disc radius; sun: disc radius at unit distance */
  int samp_x, samp_y; /* shadow rays per shading point = samp_x * samp_y */
  int method;         /* LA_SAMP_*, resolved per lamp type */
  float threshold;    /* Adaptive QMC */
  uint32_t seed;      /* hash of the lamp name: decorrelates the lamps' sample offsets */
} LampRen;

/* Prepare lamp `la` for shading into r_lr (the lamp must outlive it).
 * Returns 1 when the lamp can light anything, 0 when it gives no light at all
 * (energy or colour zero): the render may then drop it.  Sample method:
 * Constant Jittered falls back to Constant QMC on non-area lamps (BI offers
 * it for area lamps only). */
int lamp_prepare(RE_Render *re, const Lamp *la, LampRen *r_lr);

/* Distance falloff factor of a Lamp or Spot at distance `d` (BI_FACTS:
 * Constant 1; Inverse Linear D/(D+d); Inverse Square D/(D+d^2); Lin/Quad
 * D/(D+L d) * D^2/(D^2+Q d^2); Sphere option times (D-d)/D, 0 beyond D). */
float lamp_falloff(const LampRen *lr, float d);

/* Spot cone factor for the unit direction `dir` from the lamp to the point:
 * 0 outside the cone, the cosine inpr inside, times smoothstep((inpr -
 * spotsi) / spotbl) in the blend band.  Square spots use the square cone
 * 1/sqrt(1 + max(|x/z|, |y/z|)^2) as inpr. */
float lamp_spot_factor(const LampRen *lr, const float dir[3]);

/* Light arriving at co: r_lv the unit vector from co toward the lamp, r_dist
 * the distance to it (FLT_MAX for Sun and Hemi).  Returns BI's visibility
 * factor: falloff * spot cone for Lamp and Spot, 1 for Sun and Hemi, for Area
 * 1 in front of the lamp plane and 0 behind (its form factor comes from
 * lamp_area_energy). */
float lamp_visibility(const LampRen *lr, const float co[3], float r_lv[3], float *r_dist);

/* Area lamp intensity at co with normal n: pi * F * areasize, F the exact
 * form factor of the lamp rectangle, (1/2pi) sum_i theta_i (n . g_i) over its
 * edges; so a small lamp facing the point at distance d gives D^2/d^2.
 * 0 behind the lamp or when the rectangle is below the point's horizon. */
float lamp_area_energy(const LampRen *lr, const float co[3], const float n[3]);

/* Number of shadow rays one shading point casts toward this lamp. */
int lamp_shadow_samples(const LampRen *lr);

/* Shadow ray target for sample position s (two numbers in [0,1)) seen from
 * co: writes the unit direction from co and returns the distance to the
 * sampled point on the lamp (FLT_MAX for Sun).  Point/Spot: a disc of
 * radius soft/2 centred on the lamp, facing co; Area: the rectangle; Sun: a
 * disc of radius soft/2 at unit distance along the sun direction (a cone of
 * half-angle atan(soft/2)).  When the lamp is not soft, s is ignored and the
 * ray aims at the lamp centre. */
float lamp_shadow_target(const LampRen *lr, const float co[3], const float s[2],
                         float r_dir[3]);

#endif
