/* SPDX-License-Identifier: GPL-2.0-or-later
 * Camera sample -> face list -> shading, composited front to back as BI's
 * ZTransp did: C += T * a * L, T *= 1 - a. */
#include <string.h>

#include "halo.h"
#include "sample.h"
#include "world.h"

/* BI stopped a ZTransp list once alpha passed 0.999: what lies behind adds
 * less than 1/1000 of a colour step. */
#define TRANSMITTANCE_EPS 1e-3f

static const Material *hit_material(const RE_Render *re, const RayHit *h,
                                    const MaterialRen **r_mr)
{
  const int id = (h->material >= 0 && h->material < re->totmat) ? h->material : re->totmat;
  *r_mr = &re->mats[id];
  return re->mats[id].ma;
}

/* A hit ends the face list when its material is opaque. */
static int camera_opaque(const RayHit *h, void *user)
{
  const RE_Render *re = user;
  const MaterialRen *mr;
  const Material *ma = hit_material(re, h, &mr);
  return ma->type == MA_TYPE_NORMAL && !ma->ztransp;
}

void sample_shade(ShadeInput *shi, float fx, float fy, float r_rgba[4], float *r_depth)
{
  const RE_Render *re = shi->re;
  float tmax;
  camera_ray(&re->cam, fx, fy, shi->orig, shi->view, &tmax);
  shi->stats.camera_samples++;

  RayHit hits[RAY_MAX_HITS];
  const int n = ray_facelist(re->tracer, shi->orig, shi->view, 0.0f, tmax, camera_opaque,
                             (void *)re, hits, NULL);
  shi->stats.facelist_hits += (uint64_t)n;

  /* halos in front of the first opaque surface, merged with the faces by depth */
  HaloHit halos[RAY_MAX_HITS];
  int nhalo = 0;
  if (re->halos) {
    const float tend = (n > 0 && camera_opaque(&hits[n - 1], (void *)re)) ? hits[n - 1].t : tmax;
    nhalo = halo_collect(re->halos, shi->orig, shi->view, tend, halos, RAY_MAX_HITS);
  }

  float C[3] = {0.0f, 0.0f, 0.0f}, T = 1.0f;
  float depth = SAMPLE_DEPTH_NONE;
  int hi = 0;
  for (int i = 0; i <= n && T > TRANSMITTANCE_EPS; i++) {
    /* halos nearer than the next face */
    while (hi < nhalo && (i == n || halos[hi].t < hits[i].t) && T > TRANSMITTANCE_EPS) {
      float col[4];
      halo_shade(shi, re->halos, &halos[hi++], col); /* counts itself */
      for (int k = 0; k < 3; k++) C[k] += T * col[k];
      T *= 1.0f - col[3];
    }
    if (i == n) break;
    const RayHit *h = &hits[i];
    const MaterialRen *mr;
    const Material *ma = hit_material(re, h, &mr);
    if (ma->type != MA_TYPE_NORMAL) continue; /* cloud boundaries, halo meshes */
    shi->hit = h;
    shi->ma = ma;
    shi->mr = mr;
    ray_hit_geometry(re->tracer, h, shi->co, shi->ng, shi->local);
    /* the normal faces the viewer, as BI shades */
    if (shi->ng[0] * shi->view[0] + shi->ng[1] * shi->view[1] + shi->ng[2] * shi->view[2] > 0.0f) {
      for (int k = 0; k < 3; k++) shi->ng[k] = -shi->ng[k];
    }
    float col[4];
    shade_surface(shi, col);
    shi->stats.surface_shades++;
    /* mist fades surfaces into the sky through their alpha (BI) */
    col[3] *= shade_mist_factor(re, shi->co, -1.0f);
    if (depth == SAMPLE_DEPTH_NONE) depth = camera_depth(&re->cam, shi->co);
    const float a = col[3];
    for (int k = 0; k < 3; k++) C[k] += T * a * col[k];
    T *= 1.0f - a;
  }

  if (re->rs->alpha_mode == ALPHA_SKY) {
    float sky[3];
    shade_sky(shi, sky);
    for (int k = 0; k < 3; k++) C[k] += T * sky[k];
    T = 0.0f;
  }
  r_rgba[0] = C[0];
  r_rgba[1] = C[1];
  r_rgba[2] = C[2];
  r_rgba[3] = 1.0f - T;
  *r_depth = depth;
}
