/* SPDX-License-Identifier: GPL-2.0-or-later
 * Camera sample -> face list -> shading, composited front to back as BI's
 * ZTransp did: C += T * a * L, T *= 1 - a.  Cloud boundaries in the list
 * open and close cloud memory slots (clouds.h); the segment before each
 * event (a face crossing, a halo, the end of the ray) is marched through the
 * open slots first, so surfaces and halos inside clouds are composited in
 * order and opaque surfaces end the medium where they stand. */
#include <string.h>

#include "clouds.h"
#include "halo.h"
#include "sample.h"
#include "world.h"

static const Material *hit_material(const RE_Render *re, const RayHit *h,
                                    const MaterialRen **r_mr)
{
  *r_mr = render_material(re, h->object, h->material);
  return (*r_mr)->ma;
}

/* A hit ends the face list when its material is opaque. */
static int camera_opaque(const RayHit *h, void *user)
{
  const RE_Render *re = user;
  const MaterialRen *mr;
  const Material *ma = hit_material(re, h, &mr);
  return ma->type == MA_TYPE_NORMAL && !ma->ztransp;
}

/* Shade surface hit h and composite it; the first surface sets the depth
 * and the Shadow pass. */
static void composite_surface(ShadeInput *shi, const RayHit *h, const CloudSlots *media,
                              CloudAccum *acc, float *r_out)
{
  const RE_Render *re = shi->re;
  shi->media = media;
  const MaterialRen *mr;
  shi->ma = hit_material(re, h, &mr);
  shi->mr = mr;
  shi->hit = h;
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
  if (r_out[SAMPLE_DEPTH] == SAMPLE_DEPTH_NONE) {
    r_out[SAMPLE_DEPTH] = camera_depth(&re->cam, shi->co);
    for (int k = 0; k < 3; k++) {
      r_out[SAMPLE_SHADOW + k] =
          shi->light_full[k] > 0.0f ? shi->light_lit[k] / shi->light_full[k] : 1.0f;
    }
  }
  const float a = col[3];
  for (int k = 0; k < 3; k++) acc->C[k] += (float)(acc->T * a * col[k]);
  acc->T *= 1.0f - a;
}

/* The camera sample along shi->orig + t shi->view, tmin < t <= tmax, whose
 * face list is hits[0..n-1]: marched, shaded and composited into r_out. */
static void shade_facelist(ShadeInput *shi, float tmin, float tmax, const RayHit *hits, int n,
                           float r_out[SAMPLE_FLOATS])
{
  const RE_Render *re = shi->re;
  shi->stats.camera_samples++;
  memset(r_out, 0, sizeof(float) * SAMPLE_FLOATS);
  r_out[SAMPLE_DEPTH] = SAMPLE_DEPTH_NONE;
  for (int k = 0; k < 3; k++) r_out[SAMPLE_SHADOW + k] = 1.0f;
  shi->stats.facelist_hits += (uint64_t)n;
  const int ends_opaque = n > 0 && camera_opaque(&hits[n - 1], (void *)re);
  const float tend = ends_opaque ? hits[n - 1].t : tmax;

  /* halos in front of the first opaque surface, merged with the faces by depth */
  HaloHit halos[RAY_MAX_HITS];
  int nhalo = 0;
  if (re->halos) nhalo = halo_collect(re->halos, shi->orig, shi->view, tend, halos, RAY_MAX_HITS);

  CloudAccum acc;
  memset(&acc, 0, sizeof(acc));
  acc.T = 1.0f;
  CloudSlots slots;
  slots.n = 0;
  /* a camera whose rays start in no cloud's bounds opens nothing here */
  if (re->clouds && !re->clouds->camera_outside) cloud_slots_begin(shi, &slots, tmin);
  double t_prev = tmin;
  int hi = 0, i = 0;
  int going = 1;
  /* the list is walked to its end (BI stopped at alpha 0.999, which loses
   * what a bright medium or surface behind adds): only T = 0, after which
   * nothing can add light, or a material's depth cutoff (cloud_march) ends it */
  while (going && acc.T > 0.0) {
    while (hi < nhalo && halos[hi].t < tmin) hi++; /* before the near clip plane */
    /* the next event: a halo, a face crossing, or the end of the ray */
    const int halo_next = hi < nhalo && (i == n || halos[hi].t < hits[i].t);
    const int face_next = !halo_next && i < n;
    const double t = halo_next ? halos[hi].t : (face_next ? hits[i].t : tend);
    if (slots.n > 0 && !cloud_march(shi, &slots, t_prev, t, 0.0f, &acc)) break;
    if (t > t_prev) t_prev = t;
    if (halo_next) {
      float col[4];
      halo_shade(shi, re->halos, &halos[hi++], col); /* counts itself */
      for (int k = 0; k < 3; k++) acc.C[k] += (float)(acc.T * col[k]);
      acc.T *= 1.0f - col[3];
    }
    else if (face_next) {
      const RayHit *h = &hits[i++];
      const MaterialRen *mr;
      const Material *ma = hit_material(re, h, &mr);
      if (ma->type == MA_TYPE_NORMAL) composite_surface(shi, h, &slots, &acc, r_out);
      else if (cloud_is_boundary(re, h)) cloud_slots_cross(shi, &slots, h);
      /* Halo-material faces draw nothing; halos come from halo_collect */
    }
    else {
      going = 0;
    }
  }

  /* behind an opaque surface the sky adds T * sky = 0: not shaded (to C,
   * which starts at +0 and only sums, adding +0 changes no bit) */
  if (re->rs->alpha_mode == ALPHA_SKY && acc.T != 0.0f) {
    float sky[3];
    shade_sky(shi, sky);
    for (int k = 0; k < 3; k++) acc.C[k] += (float)(acc.T * sky[k]);
    acc.T = 0.0f;
  }
  for (int k = 0; k < 3; k++) r_out[SAMPLE_COMBINED + k] = acc.C[k];
  r_out[SAMPLE_COMBINED + 3] = (float)(1.0 - acc.T);
  for (int k = 0; k < 4; k++) r_out[SAMPLE_CLOUD + k] = acc.cloud[k];
}

void sample_shade(ShadeInput *shi, float fx, float fy, float r_out[SAMPLE_FLOATS])
{
  const RE_Render *re = shi->re;
  float tmin, tmax;
  camera_ray(&re->cam, fx, fy, shi->orig, shi->view, &tmin, &tmax);
  RayHit hits[RAY_MAX_HITS];
  const int n = ray_facelist_camera(re->tracer, shi->orig, shi->view, tmin, tmax, camera_opaque,
                             (void *)re, hits, NULL);
  shade_facelist(shi, tmin, tmax, hits, n, r_out);
}

void sample_shade_batch(ShadeInput *shi, SampleBatch *b)
{
  const RE_Render *re = shi->re;
  RayPacket *p = &b->packet;
  p->n = b->n;
  for (int i = 0; i < b->n; i++)
    camera_ray(&re->cam, b->fx[i], b->fy[i], p->orig[i], p->dir[i], &p->tmin[i], &p->tmax[i]);
  ray_packet_trace(re->tracer, p, camera_opaque, (void *)re);
  shi->stats.camera_packets++;
  for (int i = 0; i < b->n; i++) {
    shi->px = b->px[i];
    shi->py = b->py[i];
    shi->sample = b->sample[i];
    memcpy(shi->orig, p->orig[i], sizeof(shi->orig));
    memcpy(shi->view, p->dir[i], sizeof(shi->view));
    RayHit hits[RAY_MAX_HITS];
    shi->stats.packet_lanes_alone += p->spill[i] != 0;
    const int n = ray_packet_facelist(re->tracer, p, i, camera_opaque, (void *)re, hits, NULL);
    shade_facelist(shi, p->tmin[i], p->tmax[i], hits, n, b->out[i]);
  }
  b->n = 0;
}
