/* SPDX-License-Identifier: GPL-2.0-or-later
 * Ray casting with Embree 3.  Objects are flattened into world space (one
 * Embree triangle geometry per object, geometry id = object id), built in
 * robust (watertight) mode so rays through edges and vertices never slip
 * between triangles.  Face lists are gathered by an intersection filter that
 * records every crossing and rejects the transparent ones, so traversal goes
 * on behind them; opaque crossings are accepted and shrink the ray. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "raytrace_intern.h"

static void tri_normal(const RayObject *ro, int f, float r_n[3])
{
  const int *t = &ro->tris[3 * f];
  const float *a = &ro->co[3 * t[0]], *b = &ro->co[3 * t[1]], *c = &ro->co[3 * t[2]];
  const float e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const float e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  r_n[0] = e1[1] * e2[2] - e1[2] * e2[1];
  r_n[1] = e1[2] * e2[0] - e1[0] * e2[2];
  r_n[2] = e1[0] * e2[1] - e1[1] * e2[0];
  if (ro->flip) {
    r_n[0] = -r_n[0];
    r_n[1] = -r_n[1];
    r_n[2] = -r_n[2];
  }
}

/* Whether direction d enters the mesh through face f (faces it from outside). */
static int ray_enters(const RayObject *ro, int f, const float d[3])
{
  float n[3];
  tri_normal(ro, f, n);
  return (n[0] * d[0] + n[1] * d[1] + n[2] * d[2]) < 0.0f;
}

/* The SoA layout of Embree's RTCRayN / RTCHitN (rtcore_ray.h; its accessors
 * are C++ only): field f of lane i of an N-wide packet is word f * N + i. */
enum { RAYN_TFAR = 8, RAYN_ID = 10, HITN_U = 3, HITN_V = 4, HITN_PRIM = 5, HITN_GEOM = 6 };
static inline float soa_float(const void *p, unsigned f, unsigned N, unsigned i)
{
  return ((const float *)p)[f * N + i];
}
static inline unsigned soa_uint(const void *p, unsigned f, unsigned N, unsigned i)
{
  return ((const unsigned *)p)[f * N + i];
}

void ray_filter(const struct RTCFilterFunctionNArguments *args)
{
  FilterContext *ctx = (FilterContext *)args->context;
  const RayTracer *rt = ctx->rt;
  const unsigned N = args->N;
  for (unsigned i = 0; i < N; i++) {
    if (args->valid[i] == 0) continue;
    /* Embree has written the candidate's distance in tfar */
    const int lane = ctx->lanes > 1 ? (int)soa_uint(args->ray, RAYN_ID, N, i) : 0;
    RayHit h;
    h.object = (int)soa_uint(args->hit, HITN_GEOM, N, i);
    h.face = (int)soa_uint(args->hit, HITN_PRIM, N, i);
    h.u = soa_float(args->hit, HITN_U, N, i);
    h.v = soa_float(args->hit, HITN_V, N, i);
    h.t = soa_float(args->ray, RAYN_TFAR, N, i);
    const RayObject *ro = &rt->objects[h.object];
    const int slot = ro->mat_index[h.face];
    h.material = ro->ob->material_ids[slot < RE_MAX_OBJECT_MATERIALS ? slot : 0];
    if (ctx->refined) {
      h.entering = 0; /* ray_refine_hits sets it */
    }
    else {
      h.entering = ray_enters(ro, h.face, ctx->dir[lane]);
    }
    const int opaque = ctx->opaque ? ctx->opaque(&h, ctx->user) : 1;

    /* Store the hit; when full keep the nearest ones (replace the farthest). */
    RayHit *hits = ctx->hits + (size_t)lane * (size_t)ctx->cap;
    int *tot = &ctx->tothit[lane];
    if (*tot < ctx->cap) {
      hits[(*tot)++] = h;
    }
    else {
      ctx->overflow[lane]++;
      if (ctx->keep_nearest) {
        int far = 0;
        for (int j = 1; j < *tot; j++) {
          if (hits[j].t > hits[far].t) far = j;
        }
        if (h.t < hits[far].t) hits[far] = h;
      }
    }
    if (!opaque) args->valid[i] = 0; /* reject: traversal goes on behind it */
  }
}

/* Distance and barycentrics of the ray rel + t dir (relative to the tracer's
 * origin) through hit h's triangle, in double (Moller-Trumbore: t = e2 . q /
 * det, u = s . p / det, v = dir . q / det with p = dir x e2, q = s x e1,
 * s = rel - v0), rounded once to float.  Embree's single-ray and packet
 * kernels round their own differently in the last bits, and a packet lane may
 * take either; these depend on the ray and the triangle alone, so neither the
 * tiles nor the packets change an image.  The facing comes from the same
 * det = e1 . (dir x e2) = -dir . (e1 x e2): the ray enters where det > 0
 * (det < 0 on a flipped mesh), which saves the filter a normal per report.
 * A ray in the triangle's plane (det 0) keeps Embree's values and takes its
 * facing from the float normal, as unrefined reports do. */
static void refine_hit(const RayTracer *rt, const float rel[3], const float dir[3], RayHit *h)
{
  const RayObject *ro = &rt->objects[h->object];
  const int *tri = &ro->tris[3 * h->face];
  const float *a = &ro->co[3 * tri[0]], *b = &ro->co[3 * tri[1]], *c = &ro->co[3 * tri[2]];
  double e1[3], e2[3], s[3], d[3];
  for (int k = 0; k < 3; k++) {
    e1[k] = (double)b[k] - a[k];
    e2[k] = (double)c[k] - a[k];
    s[k] = (double)rel[k] - a[k];
    d[k] = dir[k];
  }
  const double p[3] = {d[1] * e2[2] - d[2] * e2[1], d[2] * e2[0] - d[0] * e2[2],
                       d[0] * e2[1] - d[1] * e2[0]};
  const double det = e1[0] * p[0] + e1[1] * p[1] + e1[2] * p[2];
  if (det == 0.0) {
    h->entering = ray_enters(ro, h->face, dir);
    return;
  }
  h->entering = (det > 0.0) != (ro->flip != 0);
  const double q[3] = {s[1] * e1[2] - s[2] * e1[1], s[2] * e1[0] - s[0] * e1[2],
                       s[0] * e1[1] - s[1] * e1[0]};
  const double inv = 1.0 / det;
  h->t = (float)((e2[0] * q[0] + e2[1] * q[1] + e2[2] * q[2]) * inv);
  h->u = (float)((s[0] * p[0] + s[1] * p[1] + s[2] * p[2]) * inv);
  h->v = (float)((d[0] * q[0] + d[1] * q[1] + d[2] * q[2]) * inv);
}

void ray_refine_hits(const RayTracer *rt, const float rel[3], const float dir[3], RayHit *h,
                     int n)
{
  for (int i = 0; i < n; i++) refine_hit(rt, rel, dir, &h[i]);
}

static int hit_cmp(const void *pa, const void *pb)
{
  const RayHit *a = pa, *b = pb;
  if (a->t != b->t) return a->t < b->t ? -1 : 1;
  if (a->object != b->object) return a->object - b->object;
  return a->face - b->face;
}

/* Face lists shorter than this are sorted by insertion: most rays cross a
 * handful of faces, and qsort's call overhead costs more than the sort. */
#define SMALL_SORT 16

/* hit_cmp's order is strict, so the result does not depend on the algorithm. */
void ray_sort_hits(RayHit *h, int n)
{
  if (n >= SMALL_SORT) {
    qsort(h, (size_t)n, sizeof(RayHit), hit_cmp);
    return;
  }
  for (int i = 1; i < n; i++) {
    const RayHit x = h[i];
    int j = i;
    while (j > 0 && hit_cmp(&x, &h[j - 1]) < 0) {
      h[j] = h[j - 1];
      j--;
    }
    h[j] = x;
  }
}

/* Two triangles of one mesh share a vertex. */
static int share_vertex(const RayObject *ro, int f1, int f2)
{
  const int *a = &ro->tris[3 * f1], *b = &ro->tris[3 * f2];
  for (int i = 0; i < 3; i++) {
    for (int j = 0; j < 3; j++) {
      if (a[i] == b[j]) return 1;
    }
  }
  return 0;
}

/* Crossings of one mesh closer than this (relative to the distance) through
 * triangles that share a vertex are one crossing through an edge or vertex.
 * Embree's watertight test reports such a crossing on each triangle around
 * the edge; their t differ only by rounding (a few ulps). */
#define EDGE_MERGE_REL_EPS 1e-5f

/* The Embree query: every report in (tmin, tend], sorted; returns the count.
 * `opaque` NULL accepts (stops at) nothing when `all` is set. */
static int facelist_raw_rel(const RayTracer *rt, const float rel[3], const float dir[3],
                            float tmin, float tmax, RayOpaqueFn opaque, void *user, int refine,
                            RayHit *raw, int *r_overflow)
{
  FilterContext ctx;
  rtcInitIntersectContext(&ctx.base);
  int tothit = 0, overflow = 0;
  ctx.rt = rt;
  ctx.opaque = opaque;
  ctx.user = user;
  ctx.lanes = 1;
  ctx.cap = RAY_RAW_HITS;
  ctx.dir = (const float(*)[3])dir;
  ctx.hits = raw;
  ctx.tothit = &tothit;
  ctx.overflow = &overflow;
  ctx.keep_nearest = 1;
  ctx.refined = refine;

  struct RTCRayHit rh;
  rh.ray.org_x = rel[0];
  rh.ray.org_y = rel[1];
  rh.ray.org_z = rel[2];
  rh.ray.dir_x = dir[0];
  rh.ray.dir_y = dir[1];
  rh.ray.dir_z = dir[2];
  rh.ray.tnear = tmin;
  rh.ray.tfar = tmax;
  rh.ray.time = 0.0f;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  if (rt->tottri > 0) rtcIntersect1(rt->scene, &ctx.base, &rh);

  const float tend = rh.ray.tfar; /* nearest accepted (opaque) hit, or tmax */
  int n = 0;
  for (int i = 0; i < tothit; i++) {
    if (raw[i].t <= tend) raw[n++] = raw[i];
  }
  if (refine) ray_refine_hits(rt, rel, dir, raw, n);
  ray_sort_hits(raw, n);
  *r_overflow = overflow;
  return n;
}

/* The same from a world-space origin. */
static int facelist_raw(const RayTracer *rt, const float orig[3], const float dir[3], float tmin,
                        float tmax, RayOpaqueFn opaque, void *user, int refine, RayHit *raw,
                        int *r_overflow)
{
  const float rel[3] = {orig[0] - rt->origin[0], orig[1] - rt->origin[1],
                        orig[2] - rt->origin[2]};
  return facelist_raw_rel(rt, rel, dir, tmin, tmax, opaque, user, refine, raw, r_overflow);
}

static int pass_all(const RayHit *h, void *user) { return 0; }

static float same_t_eps(float t)
{
  const float a = fabsf(t);
  return EDGE_MERGE_REL_EPS * (a > 1.0f ? a : 1.0f); /* t is never NaN here */
}

/* A ray through a vertex or edge where Embree reports some of the triangles
 * around it, or triangles facing both ways: it grazes the mesh or crosses
 * it.  Settle it by asking whether the points just before and just after
 * the crossing are inside the mesh, each by counting crossings along a ray in
 * a fixed generic direction (no mesh edge lines up with it but by chance).
 * Returns +1 (enters), -1 (leaves) or 0 (graze). */
static int inside_object(const RayTracer *rt, const float rel[3], int object)
{
  static const float generic[3] = {0.52186f, 0.31750f, 0.79174f};
  RayHit raw[RAY_RAW_HITS];
  int ovf;
  const int n = facelist_raw_rel(rt, rel, generic, 0.0f, 1e30f, pass_all, NULL, 0, raw, &ovf);
  int net = 0;
  for (int i = 0; i < n; i++) {
    if (raw[i].object == object) net += raw[i].entering ? -1 : 1;
  }
  /* outward faces: +1 inside; inward (flipped) faces: -1 inside */
  return net != 0;
}

static int probe_crossing(const RayTracer *rt, const float orig[3], const float dir[3], float t0,
                          float t1, int object)
{
  /* just outside the cluster's span [t0, t1], relative to the tracer's
   * origin so the two points stay apart far from the world origin */
  const float eps = 0.5f * same_t_eps(t1);
  float before[3], after[3];
  for (int k = 0; k < 3; k++) {
    const float rel = orig[k] - rt->origin[k];
    before[k] = rel + dir[k] * (t0 - eps);
    after[k] = rel + dir[k] * (t1 + eps);
  }
  return inside_object(rt, after, object) - inside_object(rt, before, object);
}

/* Barycentrics this close to 0 put a hit on an edge or vertex of its
 * triangle, where Embree may report some of the triangles around it and not
 * others: such crossings are settled by probe_crossing.  Generic rays land
 * there with probability ~1e-3; rays aimed at vertices (rounding ~3e-5) always. */
#define BARY_EDGE_EPS 1e-4f

static int on_boundary(const RayHit *h)
{
  return h->u < BARY_EDGE_EPS || h->v < BARY_EDGE_EPS || 1.0f - h->u - h->v < BARY_EDGE_EPS;
}

/* Whether raw report j belongs to the crossing cluster members[0..k-1]. */
static int joins_cluster(const RayTracer *rt, const RayHit *raw, const int *members, int k, int j)
{
  const RayHit *h = &raw[j];
  for (int i = 0; i < k; i++) {
    const RayHit *p = &raw[members[i]];
    if (p->object == h->object &&
        (p->face == h->face || share_vertex(&rt->objects[h->object], p->face, h->face)))
      return 1;
  }
  return 0;
}

/* Raw reports already taken into a crossing, one bit each: words, not
 * bytes, so clearing them is a few stores a byte-wise test does not stall on
 * (a memset then byte loads cost the camera rays' merge a third of its time). */
typedef uint64_t UsedBits[(RAY_RAW_HITS + 63) / 64];

static inline int used_get(const UsedBits used, int i) { return (int)(used[i >> 6] >> (i & 63)) & 1; }
static inline void used_set(UsedBits used, int i) { used[i >> 6] |= (uint64_t)1 << (i & 63); }

/* Whether the sorted reports raw[0..n-1] are n separate crossings, none on
 * an edge or vertex: nothing to merge or probe.  Most rays (none, one or two
 * reports, the cloud's faces and the ground) take this way. */
static int all_separate(const RayHit *raw, int n)
{
  for (int i = 0; i < n; i++) {
    if (on_boundary(&raw[i])) return 0;
    if (i + 1 < n && raw[i + 1].t - raw[i].t <= same_t_eps(raw[i].t)) return 0;
  }
  return 1;
}

/* ray_merge_hits for reports that need merging or probing: the clusters. */
static __attribute__((noinline)) int merge_clusters(const RayTracer *rt, const float orig[3],
                                                    const float dir[3], const RayHit *raw, int n,
                                                    int overflow, RayOpaqueFn opaque, void *user,
                                                    RayHit *hits, int *r_overflow)
{
  UsedBits used;
  for (int w = 0; w < (n + 63) / 64; w++) used[w] = 0;

  /* Merge the reports of one crossing: the same triangle twice, or an edge
   * or vertex crossing reported on each triangle around it.  When those
   * triangles face both ways the ray grazes or crosses: probe_crossing
   * decides.  Then cut after the first opaque hit. */
  int m = 0;
  int members[RAY_RAW_HITS];
  for (int i = 0; i < n; i++) {
    if (used_get(used, i)) continue;
    int k = 0, enter = 0, leave = 0;
    members[k++] = i;
    used_set(used, i);
    for (int j = i + 1; j < n && raw[j].t - raw[i].t <= same_t_eps(raw[i].t); j++) {
      if (!used_get(used, j) && joins_cluster(rt, raw, members, k, j)) {
        members[k++] = j;
        used_set(used, j);
      }
    }
    int boundary = 0;
    for (int c = 0; c < k; c++) {
      if (raw[members[c]].entering) enter = 1;
      else leave = 1;
      boundary |= on_boundary(&raw[members[c]]);
    }
    int chosen = i, entering = raw[i].entering;
    if ((enter && leave) || boundary) {
      const int net = probe_crossing(rt, orig, dir, raw[i].t, raw[members[k - 1]].t, raw[i].object);
      if (net == 0) continue;
      /* the facing a crossing has on this mesh: as the geometry says, but
       * inverted on meshes whose faces point inward */
      entering = (net > 0) != rt->objects[raw[i].object].inward;
      for (int c = 0; c < k; c++) {
        if (raw[members[c]].entering == entering) {
          chosen = members[c];
          break;
        }
      }
    }
    if (m == RAY_MAX_HITS) {
      overflow++;
      continue;
    }
    RayHit *h = &hits[m++];
    *h = raw[chosen];
    h->entering = entering;
    if (!opaque || opaque(h, user)) break;
  }
  if (r_overflow) *r_overflow = overflow;
  return m;
}

int ray_merge_hits(const RayTracer *rt, const float orig[3], const float dir[3],
                   const RayHit *raw, int n, int overflow, RayOpaqueFn opaque, void *user,
                   RayHit *hits, int *r_overflow)
{
  if (!(n <= RAY_MAX_HITS && all_separate(raw, n)))
    return merge_clusters(rt, orig, dir, raw, n, overflow, opaque, user, hits, r_overflow);
  /* each report a crossing as it stands: what the clusters give for
   * clusters of one, without their bookkeeping (or their stack frame) */
  int m = 0;
  while (m < n) {
    hits[m] = raw[m];
    m++;
    if (!opaque || opaque(&hits[m - 1], user)) break;
  }
  if (r_overflow) *r_overflow = overflow;
  return m;
}

static int facelist(const RayTracer *rt, const float orig[3], const float dir[3], float tmin,
                    float tmax, RayOpaqueFn opaque, void *user, int refine, RayHit *hits,
                    int *r_overflow)
{
  RayHit raw[RAY_RAW_HITS];
  int overflow;
  const int n = facelist_raw(rt, orig, dir, tmin, tmax, opaque, user, refine, raw, &overflow);
  return ray_merge_hits(rt, orig, dir, raw, n, overflow, opaque, user, hits, r_overflow);
}

int ray_facelist(const RayTracer *rt, const float orig[3], const float dir[3], float tmin,
                 float tmax, RayOpaqueFn opaque, void *user, RayHit *hits, int *r_overflow)
{
  return facelist(rt, orig, dir, tmin, tmax, opaque, user, 0, hits, r_overflow);
}

int ray_facelist_camera(const RayTracer *rt, const float orig[3], const float dir[3], float tmin,
                        float tmax, RayOpaqueFn opaque, void *user, RayHit *hits,
                        int *r_overflow)
{
  return facelist(rt, orig, dir, tmin, tmax, opaque, user, 1, hits, r_overflow);
}

void ray_hit_geometry(const RayTracer *rt, const RayHit *hit, float r_co[3], float r_ng[3],
                      float r_local[3])
{
  const RayObject *ro = &rt->objects[hit->object];
  const int *t = &ro->tris[3 * hit->face];
  const float *a = &ro->co[3 * t[0]], *b = &ro->co[3 * t[1]], *c = &ro->co[3 * t[2]];
  const float w = 1.0f - hit->u - hit->v;
  float co[3];
  for (int k = 0; k < 3; k++) co[k] = w * a[k] + hit->u * b[k] + hit->v * c[k] + rt->origin[k];
  if (r_co) memcpy(r_co, co, sizeof(co));
  if (r_ng) {
    tri_normal(ro, hit->face, r_ng);
    const float l = sqrtf(r_ng[0] * r_ng[0] + r_ng[1] * r_ng[1] + r_ng[2] * r_ng[2]);
    if (l > 0.0f) {
      for (int k = 0; k < 3; k++) r_ng[k] /= l;
    }
  }
  if (r_local) mat4_mul_point(r_local, ro->ob->imat, co);
}

int ray_point_inside(const RayTracer *rt, const float p[3], int object)
{
  static const float generic[3] = {0.31750f, 0.79174f, 0.52186f};
  if (object < 0 || object >= rt->totobject || rt->objects[object].tottri == 0) return 0;
  RayHit hits[RAY_MAX_HITS];
  const int n = ray_facelist(rt, p, generic, 0.0f, 1e30f, pass_all, NULL, hits, NULL);
  int count = 0;
  for (int i = 0; i < n; i++) count += hits[i].object == object;
  return count & 1;
}

int ray_object_bounds(const RayTracer *rt, int object, float r_min[3], float r_max[3])
{
  if (object < 0 || object >= rt->totobject || rt->objects[object].tottri == 0) return 0;
  const RayObject *ro = &rt->objects[object];
  for (int k = 0; k < 3; k++) {
    r_min[k] = INFINITY;
    r_max[k] = -INFINITY;
  }
  for (int f = 0; f < 3 * ro->tottri; f++) {
    const float *v = &ro->co[3 * ro->tris[f]];
    for (int k = 0; k < 3; k++) {
      if (v[k] < r_min[k]) r_min[k] = v[k];
      if (v[k] > r_max[k]) r_max[k] = v[k];
    }
  }
  /* back to world space, rounded outward so the bounds still contain every face */
  for (int k = 0; k < 3; k++) {
    r_min[k] = nextafterf(r_min[k] + rt->origin[k], -INFINITY);
    r_max[k] = nextafterf(r_max[k] + rt->origin[k], INFINITY);
  }
  return 1;
}

long ray_triangle_count(const RayTracer *rt) { return rt->tottri; }

static float mat3_det(const float m[4][4])
{
  return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
         m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
         m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

/* Signed volume of a traced mesh, sum over faces of v0 . (v1 x v2) / 6
 * (divergence theorem), with the facing tri_normal gives. */
static double signed_volume(const RayObject *ro)
{
  double v = 0.0;
  for (int f = 0; f < ro->tottri; f++) {
    const int *t = &ro->tris[3 * f];
    const float *a = &ro->co[3 * t[0]], *b = &ro->co[3 * t[1]], *c = &ro->co[3 * t[2]];
    v += (double)a[0] * ((double)b[1] * c[2] - (double)b[2] * c[1]) +
         (double)a[1] * ((double)b[2] * c[0] - (double)b[0] * c[2]) +
         (double)a[2] * ((double)b[0] * c[1] - (double)b[1] * c[0]);
  }
  return ro->flip ? -v : v;
}

static void ray_error(void *user, enum RTCError code, const char *str)
{
  (void)user;
  (void)code;
  (void)str;
}

/* Object o's traced mesh into ro and rt's Embree scene: its vertices in
 * world space (in double, then relative to rt's origin), its facing (flip
 * for a mirroring matrix, inward from its signed volume).  Nothing for an
 * object without a visible mesh with faces.  0 when out of memory (an
 * error on the scene). */
static int ray_add_object(RayTracer *rt, RE_Scene *scene, int o)
{
  const Object *ob = &SCENE_OBJECTS(scene)[o];
  RayObject *ro = &rt->objects[o];
  ro->object = o;
  ro->ob = ob;
  ro->mesh = ob->mesh_id;
  if (ob->mesh_id < 0 || !ob->visible) return 1;
  const Mesh *me = &SCENE_MESHES(scene)[ob->mesh_id];
  if (me->tottri == 0) return 1;
  ro->co = malloc(sizeof(float) * (3 * (size_t)me->totvert + 1));
  if (!ro->co) {
    scene_error(scene, RE_ERROR_NOMEM, "object '%s': out of memory for ray tracing", ob->name);
    return 0;
  }
  for (int v = 0; v < me->totvert; v++) {
    const float *p = &me->co[3 * v];
    for (int i = 0; i < 3; i++) {
      const double w = (double)ob->matrix[i][0] * p[0] + (double)ob->matrix[i][1] * p[1] +
                       (double)ob->matrix[i][2] * p[2] + (double)ob->matrix[i][3];
      ro->co[3 * v + i] = (float)(w - rt->origin[i]);
    }
  }
  ro->co[3 * me->totvert] = 0.0f;
  ro->tris = me->tris;
  ro->mat_index = me->mat_index;
  ro->tottri = me->tottri;
  ro->flip = mat3_det(ob->matrix) < 0.0f;
  ro->inward = signed_volume(ro) < 0.0;

  RTCGeometry geom = rtcNewGeometry(rt->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, ro->co, 0,
                             3 * sizeof(float), (size_t)me->totvert);
  rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, me->tris, 0,
                             3 * sizeof(int), (size_t)me->tottri);
  rtcSetGeometryIntersectFilterFunction(geom, ray_filter);
  rtcCommitGeometry(geom);
  rtcAttachGeometryByID(rt->scene, geom, (unsigned)o);
  rtcReleaseGeometry(geom);
  rt->tottri += me->tottri;
  return 1;
}

RayTracer *ray_build(RE_Scene *scene)
{
  RayTracer *rt = calloc(1, sizeof(*rt));
  if (!rt) return NULL;
  rt->totobject = scene->lists[RE_DATA_OBJECT].count;
  for (int k = 0; k < 3; k++) {
    const float c = scene->camera.matrix[k][3];
    rt->origin[k] = isfinite(c) ? c : 0.0f;
  }
  rt->objects = calloc((size_t)(rt->totobject ? rt->totobject : 1), sizeof(RayObject));
  rt->device = rtcNewDevice(NULL);
  if (!rt->objects || !rt->device) {
    scene_error(scene, RE_ERROR_INTERNAL, "ray tracer: could not start Embree");
    ray_free(rt);
    return NULL;
  }
  rtcSetDeviceErrorFunction(rt->device, ray_error, NULL);
  rt->scene = rtcNewScene(rt->device);
  rtcSetSceneFlags(rt->scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(rt->scene, RTC_BUILD_QUALITY_MEDIUM);
  for (int o = 0; o < rt->totobject; o++) {
    if (!ray_add_object(rt, scene, o)) {
      ray_free(rt);
      return NULL;
    }
  }
  rtcCommitScene(rt->scene);
  if (rtcGetDeviceError(rt->device) != RTC_ERROR_NONE) {
    scene_error(scene, RE_ERROR_INTERNAL, "ray tracer: Embree failed to build the scene");
    ray_free(rt);
    return NULL;
  }
  return rt;
}

void ray_free(RayTracer *rt)
{
  if (!rt) return;
  if (rt->scene) rtcReleaseScene(rt->scene);
  if (rt->device) rtcReleaseDevice(rt->device);
  if (rt->objects) {
    for (int o = 0; o < rt->totobject; o++) free(rt->objects[o].co);
  }
  free(rt->objects);
  free(rt);
}
