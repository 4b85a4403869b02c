/* SPDX-License-Identifier: GPL-2.0-or-later
 * Ray casting (Embree 3): the list of every face a ray crosses, front to back,
 * up to the first opaque one (BI's ZTransp face list).  Used by camera rays
 * and by shadow rays alike. */
#ifndef RAYTRACE_H
#define RAYTRACE_H

#include "scene.h"

typedef struct RayHit {
  float t;        /* distance along the (normalised) ray direction */
  float u, v;     /* barycentrics: P = (1-u-v) v0 + u v1 + v v2 */
  int object;     /* object id */
  int face;       /* triangle index in the object's mesh */
  int material;   /* material id, -1 = default material */
  int entering;   /* 1: the ray enters the closed mesh here (faces it from outside) */
} RayHit;

/* Decides whether a hit ends the list (an opaque surface).  `user` as given. */
typedef int (*RayOpaqueFn)(const RayHit *hit, void *user);

typedef struct RayTracer RayTracer;

/* Build the acceleration structure of every visible object with a mesh
 * (objects are flattened into world space).  NULL on failure with the message
 * in the scene's error. */
RayTracer *ray_build(RE_Scene *scene);
void ray_free(RayTracer *rt);

/* Maximum number of hits one face list holds.  Deeper lists are cut at the
 * nearest RAY_MAX_HITS crossings (and counted in *r_overflow). */
#define RAY_MAX_HITS 256

/* Collect the faces crossed by orig + t * dir (dir normalised) for
 * tmin < t <= tmax, sorted by t (ties: object, then face, so coincident faces
 * come in a fixed order), ending with the first hit for which `opaque` returns
 * true (included; NULL: every hit is opaque, the list is the nearest hit).
 * A ray through a shared edge or vertex reports the crossing once.  Returns
 * the number of hits written to `hits` (capacity RAY_MAX_HITS).  Thread-safe. */
int ray_facelist(const RayTracer *rt, const float orig[3], const float dir[3], float tmin,
                 float tmax, RayOpaqueFn opaque, void *user, RayHit *hits, int *r_overflow);

/* ray_facelist for camera rays: each hit's t, u, v computed again from the
 * ray and its triangle alone, in double, so a face list is the same bits
 * whether the ray was traced alone or in a packet (ray_packet_facelist), and
 * so in whatever tiles.  Shadow rays, traced alone, keep Embree's. */
int ray_facelist_camera(const RayTracer *rt, const float orig[3], const float dir[3], float tmin,
                        float tmax, RayOpaqueFn opaque, void *user, RayHit *hits,
                        int *r_overflow);

/* Rays traced as one packet (Embree's widest), and the raw reports a lane
 * holds before it is traced again alone: camera rays cross a few faces, so
 * 32 is rarely reached and keeps a packet at 17 KB. */
#define RAY_PACKET 16
#define RAY_PACKET_HITS 32

/* Up to RAY_PACKET rays (lanes 0..n-1): the caller fills n and the rays as
 * ray_facelist takes them; ray_packet_trace fills the rest. */
typedef struct RayPacket {
  int n;
  float orig[RAY_PACKET][3], dir[RAY_PACKET][3], tmin[RAY_PACKET], tmax[RAY_PACKET];
  float tend[RAY_PACKET];
  int tothit[RAY_PACKET], spill[RAY_PACKET];
  RayHit raw[RAY_PACKET][RAY_PACKET_HITS];
} RayPacket;

/* Trace the packet's rays together, `opaque` and `user` as ray_facelist
 * takes them.  Thread-safe (the packet is the caller's). */
void ray_packet_trace(const RayTracer *rt, RayPacket *p, RayOpaqueFn opaque, void *user);

/* The face list of lane `lane` of a traced packet, with the same opaque and
 * user: what ray_facelist_camera returns for that ray (a lane whose reports
 * did not fit is traced again by it).  Call once per lane. */
int ray_packet_facelist(const RayTracer *rt, RayPacket *p, int lane, RayOpaqueFn opaque,
                        void *user, RayHit *hits, int *r_overflow);

/* World-space position, geometric normal (unit, outward: (v1-v0)x(v2-v0))
 * and object-space position of a hit. */
void ray_hit_geometry(const RayTracer *rt, const RayHit *hit, float r_co[3], float r_ng[3],
                      float r_local[3]);

/* Whether p lies inside the mesh of `object`: the parity of that object's
 * crossings along a fixed generic direction from p (orientation does not
 * matter; meaningful for closed meshes).  0 for objects not traced. */
int ray_point_inside(const RayTracer *rt, const float p[3], int object);

/* World-space bounds of the traced triangles of `object` (as flattened, so
 * exactly what rays hit).  Returns 0 when the object is not traced. */
int ray_object_bounds(const RayTracer *rt, int object, float r_min[3], float r_max[3]);

/* Number of triangles in the structure. */
long ray_triangle_count(const RayTracer *rt);

#endif
