/* SPDX-License-Identifier: GPL-2.0-or-later
 * Surface shading.  Placeholder (shadeless colour and alpha) until the BI
 * shading module lands. */
#include "shading.h"

void shade_surface(ShadeInput *shi, float r_col[4])
{
  const Material *ma = shi->ma;
  r_col[0] = ma->color[0];
  r_col[1] = ma->color[1];
  r_col[2] = ma->color[2];
  r_col[3] = ma->ztransp ? ma->alpha : 1.0f;
}
