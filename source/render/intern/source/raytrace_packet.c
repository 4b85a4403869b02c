/* SPDX-License-Identifier: GPL-2.0-or-later
 * Packets of camera rays: up to RAY_PACKET rays of neighbouring samples go
 * through Embree's tree together (rtcIntersect16), each lane recording its
 * raw reports through the same filter as a single ray (raytrace.c), then each
 * lane's face list is merged as ray_facelist merges it.  Neighbouring camera
 * rays visit the same nodes, so the packet tests each node once for all its
 * lanes instead of once per ray. */
#include <string.h>

#include "raytrace_intern.h"

/* Embree's packet structures want 64-byte alignment (rtcIntersect16). */
#define PACKET_ALIGN 64

void ray_packet_trace(const RayTracer *rt, RayPacket *p, RayOpaqueFn opaque, void *user)
{
  FilterContext ctx;
  rtcInitIntersectContext(&ctx.base);
  ctx.base.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  ctx.rt = rt;
  ctx.opaque = opaque;
  ctx.user = user;
  ctx.lanes = RAY_PACKET;
  ctx.cap = RAY_PACKET_HITS;
  ctx.hits = &p->raw[0][0];
  /* directions and counters per lane, relative to the tracer's origin */
  float dir[RAY_PACKET][3];
  ctx.dir = (const float(*)[3])dir;
  ctx.tothit = p->tothit;
  ctx.overflow = p->spill;
  ctx.keep_nearest = 0; /* a lane that fills is traced again alone */
  ctx.refined = 1;      /* ray_packet_facelist refines every report it keeps */

  _Alignas(PACKET_ALIGN) struct RTCRayHit16 rh;
  _Alignas(PACKET_ALIGN) int valid[RAY_PACKET];
  for (int i = 0; i < RAY_PACKET; i++) {
    p->tothit[i] = 0;
    p->spill[i] = 0;
    const int on = i < p->n;
    valid[i] = on ? -1 : 0;
    const int l = on ? i : 0; /* idle lanes: a copy of lane 0, masked off */
    for (int k = 0; k < 3; k++) dir[i][k] = p->dir[l][k];
    rh.ray.org_x[i] = p->orig[l][0] - rt->origin[0];
    rh.ray.org_y[i] = p->orig[l][1] - rt->origin[1];
    rh.ray.org_z[i] = p->orig[l][2] - rt->origin[2];
    rh.ray.dir_x[i] = p->dir[l][0];
    rh.ray.dir_y[i] = p->dir[l][1];
    rh.ray.dir_z[i] = p->dir[l][2];
    rh.ray.tnear[i] = p->tmin[l];
    rh.ray.tfar[i] = p->tmax[l];
    rh.ray.time[i] = 0.0f;
    rh.ray.mask[i] = 0xFFFFFFFFu;
    rh.ray.id[i] = (unsigned)i; /* the filter's lane */
    rh.ray.flags[i] = 0;
    rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
  }
  if (rt->tottri > 0 && p->n > 0) rtcIntersect16(valid, rt->scene, &ctx.base, &rh);
  for (int i = 0; i < p->n; i++) p->tend[i] = rh.ray.tfar[i];
}

int ray_packet_facelist(const RayTracer *rt, RayPacket *p, int lane, RayOpaqueFn opaque,
                        void *user, RayHit *hits, int *r_overflow)
{
  if (p->spill[lane]) {
    /* more reports than a lane holds: the single ray, with its own room */
    return ray_facelist_camera(rt, p->orig[lane], p->dir[lane], p->tmin[lane], p->tmax[lane],
                               opaque, user, hits, r_overflow);
  }
  RayHit *raw = p->raw[lane];
  const float tend = p->tend[lane]; /* nearest accepted (opaque) hit, or tmax */
  int n = 0;
  for (int i = 0; i < p->tothit[lane]; i++) {
    if (raw[i].t <= tend) raw[n++] = raw[i];
  }
  const float rel[3] = {p->orig[lane][0] - rt->origin[0], p->orig[lane][1] - rt->origin[1],
                        p->orig[lane][2] - rt->origin[2]};
  ray_refine_hits(rt, rel, p->dir[lane], raw, n);
  ray_sort_hits(raw, n);
  return ray_merge_hits(rt, p->orig[lane], p->dir[lane], raw, n, 0, opaque, user, hits,
                        r_overflow);
}
