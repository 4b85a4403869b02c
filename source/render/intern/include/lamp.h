/* SPDX-License-Identifier: GPL-2.0-or-later
 * Lamps prepared for shading (world-space position, direction, falloff).
 * Placeholder until the shading module lands. */
#ifndef LAMP_H
#define LAMP_H

#include "lamp_types.h"

typedef struct LampRen {
  const Lamp *la;
  float co[3];  /* world position */
  float vec[3]; /* world direction the lamp shines (unit) */
} LampRen;

#endif
