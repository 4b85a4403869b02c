/* SPDX-License-Identifier: GPL-2.0-or-later
 * World sky.  Placeholder (horizon colour) until the BI shading module lands. */
#include "shading.h"

void shade_sky(const ShadeInput *shi, float r_col[3])
{
  const World *wo = &shi->re->scene->world;
  r_col[0] = wo->horizon[0];
  r_col[1] = wo->horizon[1];
  r_col[2] = wo->horizon[2];
}
