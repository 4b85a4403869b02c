/* SPDX-License-Identifier: GPL-2.0-or-later
 * BI's world: sky (horizon / zenith with Blend, Real, Paper) and mist
 * (BI_FACTS.md, "Image"). */
#include <math.h>

#include "world.h"

float shade_sky_blend(const ShadeInput *shi)
{
  const RE_Render *re = shi->re;
  const World *wo = &re->scene->world;
  if (wo->sky_paper) {
    float jy = 0.5f;
    if (shi->sample >= 0 && shi->sample < re->osa && re->osa > 1) jy = re->jit[shi->sample][1];
    float sy = re->height > 0 ? 2.0f * ((float)shi->py + jy) / (float)re->height - 1.0f : 0.0f;
    return 0.5f + 0.5f * sy;
  }
  if (wo->sky_real) {
    return fabsf(shi->view[2]); /* world up is +Z */
  }
  float v[3];
  mat4_mul_dir(v, re->cam.imat, shi->view);
  float l = sqrtf(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  float vy = l > 0.0f ? v[1] / l : 0.0f;
  return fabsf(0.5f + vy);
}

void shade_sky(const ShadeInput *shi, float r_col[3])
{
  const World *wo = &shi->re->scene->world;
  if (!wo->sky_blend) {
    for (int k = 0; k < 3; k++) r_col[k] = wo->horizon[k];
    return;
  }
  /* BI mixes (1 - blend) horizon + blend zenith; BI's Blend factor reaches
   * 1.5 at the top of the view: clamped so colours never extrapolate. */
  float b = shade_sky_blend(shi);
  if (b > 1.0f) b = 1.0f;
  if (b < 0.0f) b = 0.0f;
  for (int k = 0; k < 3; k++) r_col[k] = (1.0f - b) * wo->horizon[k] + b * wo->zenith[k];
}

float shade_mist_factor(const RE_Render *re, const float co[3], float depth)
{
  const World *wo = &re->scene->world;
  if (!wo->use_mist) return 1.0f;
  if (depth < 0.0f) {
    if (re->cam.ortho) {
      depth = camera_depth(&re->cam, co);
    }
    else {
      float d[3];
      for (int k = 0; k < 3; k++) d[k] = co[k] - re->cam.matrix[k][3];
      depth = sqrtf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    }
  }
  float fac = depth - wo->mist_start;
  if (fac <= 0.0f) {
    fac = 0.0f;
  }
  else if (fac < wo->mist_depth) {
    fac /= wo->mist_depth;
    if (wo->mist_falloff == 0) fac *= fac;            /* quadratic */
    else if (wo->mist_falloff == 2) fac = sqrtf(fac); /* inverse quadratic */
  }
  else {
    fac = 1.0f;
  }
  if (wo->mist_height > 0.0f && fac > 0.0f) {
    float hi = co[2];
    if (hi > wo->mist_height) {
      fac = 0.0f;
    }
    else if (hi > 0.0f) {
      float h = (wo->mist_height - hi) / wo->mist_height;
      fac *= h * h;
    }
  }
  return (1.0f - fac) * (1.0f - wo->mist_intensity);
}
