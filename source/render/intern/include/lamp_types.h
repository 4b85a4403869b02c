/* SPDX-License-Identifier: GPL-2.0-or-later
 * Lamps: BI's Lamp (point), Sun, Spot, Hemi and Area. */
#ifndef LAMP_TYPES_H
#define LAMP_TYPES_H

#include "RE_types.h"

enum { LA_LOCAL = 0, LA_SUN, LA_SPOT, LA_HEMI, LA_AREA };
enum { LA_FALLOFF_CONSTANT = 0, LA_FALLOFF_INVLINEAR, LA_FALLOFF_INVSQUARE,
       LA_FALLOFF_LINQUAD };
enum { LA_SAMP_CONSTANT_QMC = 0, LA_SAMP_ADAPTIVE_QMC, LA_SAMP_CONSTANT_JITTERED };
enum { LA_AREA_SQUARE = 0, LA_AREA_RECT };

typedef struct Lamp {
  char name[RE_MAX_NAME];
  int type;
  float matrix[4][4]; /* lamp to world; shines down local -Z */
  float color[3], energy, distance;
  int falloff;
  float linear, quadratic; /* Lin/Quad weighted falloff */
  int sphere, negative, no_diffuse, no_specular;
  float spot_size; /* radians, full cone angle */
  float spot_blend;
  int spot_square;
  int area_shape;
  float area_size, area_size_y;
  int shadow;      /* ray shadow on */
  float soft;      /* soft size (radius of the sampled disc for point lamps) */
  int samples;     /* N: N*N rays */
  int samples_y;   /* area lamps, rectangle */
  int sample_method;
  float threshold; /* Adaptive QMC */
  float shadow_color[3];
} Lamp;

#endif
