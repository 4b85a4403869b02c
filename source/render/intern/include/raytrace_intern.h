/* SPDX-License-Identifier: GPL-2.0-or-later
 * What raytrace.c (single rays) and raytrace_packet.c (packets of camera
 * rays) share: the flattened objects, the intersection filter that records
 * every crossing, and the merge of those raw reports into a face list. */
#ifndef RAYTRACE_INTERN_H
#define RAYTRACE_INTERN_H

#include <embree3/rtcore.h>

#include "raytrace.h"

typedef struct RayObject {
  int object, mesh;
  int flip;       /* negative-determinant matrix: the winding is mirrored */
  int inward;     /* the faces point inward (negative signed volume in world space) */
  float *co;      /* world-space vertices, 3 per vertex (+1 float of padding for Embree) */
  const int *tris;
  const int *mat_index;
  int tottri;
  const Object *ob;
} RayObject;

struct RayTracer {
  /* Vertices are stored relative to this world point (the camera position):
   * float keeps ~1e-7 of the distance from it, so scenes far from the world
   * origin (1e6) trace as precisely as near it.  Callers see world space. */
  float origin[3];
  RTCDevice device;
  RTCScene scene;
  RayObject *objects; /* indexed by object id; tottri 0 when not traced */
  int totobject;
  long tottri;
};

/* Raw reports before merging: an edge or vertex crossing is reported once per
 * triangle around it, so keep room for about two reports per crossing. */
#define RAY_RAW_HITS (2 * RAY_MAX_HITS)

/* The intersection context the filter sees: Embree's context first.  One
 * ray (lanes 1) or a packet, whose lane is the ray's id; each lane has `cap`
 * raw reports from hits + lane * cap. */
typedef struct FilterContext {
  struct RTCIntersectContext base;
  const RayTracer *rt;
  RayOpaqueFn opaque;
  void *user;
  int lanes;
  int cap;
  const float (*dir)[3]; /* per lane */
  RayHit *hits;
  int *tothit;   /* per lane */
  int *overflow; /* per lane: reports that found the lane full */
  int keep_nearest; /* a full lane keeps its nearest reports (else it only counts) */
  int refined;      /* the reports go through ray_refine_hits, which sets their facing */
} FilterContext;

/* The Embree filter of every traced geometry: records each report in its
 * lane and rejects the transparent ones, so traversal goes on behind them. */
void ray_filter(const struct RTCFilterFunctionNArguments *args);

/* The t, u, v and facing of n raw reports of the ray rel + t dir (rel:
 * relative to the tracer's origin), computed again from the ray and each
 * triangle alone (the reports within tend kept first, by Embree's t). */
void ray_refine_hits(const RayTracer *rt, const float rel[3], const float dir[3], RayHit *h,
                     int n);

/* Sort raw reports by (t, object, face): a strict order. */
void ray_sort_hits(RayHit *h, int n);

/* The face list from n sorted raw reports of the ray orig + t dir (world
 * space), `overflow` of them already dropped: the crossings of edges and
 * vertices merged, grazes dropped, cut after the first opaque hit.  As
 * ray_facelist returns it. */
int ray_merge_hits(const RayTracer *rt, const float orig[3], const float dir[3],
                   const RayHit *raw, int n, int overflow, RayOpaqueFn opaque, void *user,
                   RayHit *hits, int *r_overflow);

#endif
