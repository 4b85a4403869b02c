/* SPDX-License-Identifier: GPL-2.0-or-later
 * The ray tracer on the public API (RE_bench.h): a tracer built from a scene
 * and its face lists, one ray or a packet, for the benchmarks.  A layer over
 * raytrace.c and raytrace_packet.c, which never call it. */
#include <stdlib.h>
#include <string.h>

#include "RE_bench.h"
#include "raytrace_intern.h"

struct RE_Tracer {
  RayTracer *rt;
};

RE_Tracer *RE_tracer_new(RE_Scene *scene)
{
  if (scene_resolve(scene) != RE_OK) return NULL;
  RE_Tracer *tracer = malloc(sizeof(*tracer));
  if (!tracer) {
    scene_error(scene, RE_ERROR_NOMEM, "ray tracer: out of memory");
    return NULL;
  }
  tracer->rt = ray_build(scene);
  if (!tracer->rt) {
    free(tracer);
    return NULL;
  }
  return tracer;
}

void RE_tracer_free(RE_Tracer *tracer)
{
  if (!tracer) return;
  ray_free(tracer->rt);
  free(tracer);
}

long RE_tracer_triangle_count(const RE_Tracer *tracer) { return ray_triangle_count(tracer->rt); }

static int tracer_all_transparent(const RayHit *hit, void *user) { return 0; }

int RE_tracer_facelist(const RE_Tracer *tracer, const float orig[3], const float dir[3],
                       float tmin, float tmax, int transparent)
{
  RayHit hits[RAY_MAX_HITS];
  return ray_facelist(tracer->rt, orig, dir, tmin, tmax,
                      transparent ? tracer_all_transparent : NULL, NULL, hits, NULL);
}

_Static_assert(RE_TRACER_PACKET == RAY_PACKET, "RE_bench.h: the public packet is Embree's");

void RE_tracer_facelist_packet(const RE_Tracer *tracer, int n, const float orig[][3],
                               const float dir[][3], const float tmin[], const float tmax[],
                               int transparent, int r_counts[])
{
  if (n < 1 || n > RAY_PACKET) return;
  RayPacket p; /* 17 KB on the stack: no allocation per packet */
  RayHit hits[RAY_MAX_HITS];
  const RayOpaqueFn opaque = transparent ? tracer_all_transparent : NULL;
  p.n = n;
  memcpy(p.orig, orig, sizeof(float[3]) * (size_t)n);
  memcpy(p.dir, dir, sizeof(float[3]) * (size_t)n);
  memcpy(p.tmin, tmin, sizeof(float) * (size_t)n);
  memcpy(p.tmax, tmax, sizeof(float) * (size_t)n);
  ray_packet_trace(tracer->rt, &p, opaque, NULL);
  for (int i = 0; i < n; i++) {
    r_counts[i] = ray_packet_facelist(tracer->rt, &p, i, opaque, NULL, hits, NULL);
  }
}
