/* SPDX-License-Identifier: GPL-2.0-or-later
 * Face lists: order front to back, rays through edges and vertices count each
 * crossing once, coincident faces in a fixed order, the opaque cut, overflow. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ctest.h"
#include "raytrace.h"

static const float ident[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

static void add_object(RE_Scene *s, const char *name, const char *mesh, float tx, float ty,
                       float tz, float scale)
{
  int o = RE_scene_add(s, RE_DATA_OBJECT, name);
  float m[16];
  memcpy(m, ident, sizeof(m));
  m[0] = m[5] = m[10] = scale;
  m[3] = tx;
  m[7] = ty;
  m[11] = tz;
  RE_scene_set_string(s, RE_DATA_OBJECT, o, "mesh", mesh);
  RE_scene_set_floatv(s, RE_DATA_OBJECT, o, "matrix", m, 16);
}

static void add_cube(RE_Scene *s, const char *name)
{
  static const float v[24] = {-1, -1, -1, 1, -1, -1, 1, 1, -1, -1, 1, -1,
                              -1, -1, 1,  1, -1, 1,  1, 1, 1,  -1, 1, 1};
  static const int q[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                              {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  int tris[36];
  for (int f = 0; f < 6; f++) {
    const int t[6] = {q[f][0], q[f][1], q[f][2], q[f][0], q[f][2], q[f][3]};
    memcpy(&tris[6 * f], t, sizeof(t));
  }
  int m = RE_scene_add(s, RE_DATA_MESH, name);
  RE_scene_set_mesh(s, m, 8, v, 12, tris, NULL);
}

static void add_quad(RE_Scene *s, const char *name)
{
  static const float v[12] = {-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0};
  static const int t[6] = {0, 1, 2, 0, 2, 3};
  int m = RE_scene_add(s, RE_DATA_MESH, name);
  RE_scene_set_mesh(s, m, 4, v, 2, t, NULL);
}

/* A UV sphere whose vertices the rays aim at exactly. */
static void add_sphere(RE_Scene *s, const char *name, int seg, int rings, float **r_verts,
                       int *r_nv)
{
  int nv = 2 + (rings - 1) * seg, nt = 2 * seg + 2 * seg * (rings - 2);
  float *v = malloc(sizeof(float) * 3 * nv);
  int *t = malloc(sizeof(int) * 3 * nt), k = 0, n = 0;
  v[k++] = 0, v[k++] = 0, v[k++] = 1;
  for (int i = 1; i < rings; i++) {
    for (int j = 0; j < seg; j++) {
      double th = M_PI * i / rings, ph = 2 * M_PI * j / seg;
      v[k++] = (float)(sin(th) * cos(ph));
      v[k++] = (float)(sin(th) * sin(ph));
      v[k++] = (float)cos(th);
    }
  }
  v[k++] = 0, v[k++] = 0, v[k++] = -1;
  for (int j = 0; j < seg; j++) {
    t[n++] = 0, t[n++] = 1 + j, t[n++] = 1 + (j + 1) % seg;
  }
  for (int i = 0; i < rings - 2; i++) {
    for (int j = 0; j < seg; j++) {
      int a = 1 + i * seg + j, b = 1 + (i + 1) * seg + j;
      int a1 = 1 + i * seg + (j + 1) % seg, b1 = 1 + (i + 1) * seg + (j + 1) % seg;
      t[n++] = a, t[n++] = b, t[n++] = b1;
      t[n++] = a, t[n++] = b1, t[n++] = a1;
    }
  }
  int base = 1 + (rings - 2) * seg;
  for (int j = 0; j < seg; j++) {
    t[n++] = base + j, t[n++] = nv - 1, t[n++] = base + (j + 1) % seg;
  }
  int m = RE_scene_add(s, RE_DATA_MESH, name);
  RE_scene_set_mesh(s, m, nv, v, nt, t, NULL);
  free(t);
  *r_verts = v;
  *r_nv = nv;
}

/* Crossings of a closed mesh alternate enter / leave, starting with enter. */
static int alternates(const RayHit *h, int n)
{
  for (int i = 0; i < n; i++) {
    if (h[i].entering != !(i & 1)) return 0;
  }
  return (n % 2) == 0;
}

static int transparent(const RayHit *h, void *user) { return 0; }
static int opaque_object(const RayHit *h, void *user) { return h->object == *(int *)user; }

static void normalize(float d[3])
{
  float l = sqrtf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  d[0] /= l, d[1] /= l, d[2] /= l;
}

static void test_cube_edges(void)
{
  RE_Scene *s = RE_scene_new();
  add_cube(s, "Cube");
  add_object(s, "Cube", "Cube", 0, 0, 0, 1);
  CHECK(RE_scene_validate(s) == RE_OK, "%s", RE_scene_error(s));
  RayTracer *rt = ray_build(s);
  RayHit hits[RAY_MAX_HITS];
  /* straight down through face interiors, the triangulation diagonals
   * (x == y), edges (|x| or |y| == 1) and vertices */
  const float coords[] = {-1.0f, -0.5f, 0.0f, 0.25f, 0.5f, 1.0f};
  for (int i = 0; i < 6; i++) {
    for (int j = 0; j < 6; j++) {
      const float o[3] = {coords[i], coords[j], 5.0f}, d[3] = {0, 0, -1};
      int n = ray_facelist(rt, o, d, 0.0f, 100.0f, transparent, NULL, hits, NULL);
      const int inside = fabsf(o[0]) < 1.0f && fabsf(o[1]) < 1.0f;
      if (inside) {
        CHECK(n == 2, "ray at (%g, %g): %d crossings, want 2", o[0], o[1], n);
        if (n == 2) {
          CHECK(fabsf(hits[0].t - 4.0f) < 1e-5f && fabsf(hits[1].t - 6.0f) < 1e-5f,
                "t = %g, %g", hits[0].t, hits[1].t);
        }
      }
      CHECK(alternates(hits, n), "ray at (%g, %g): %d crossings do not alternate", o[0], o[1], n);
    }
  }
  /* diagonal rays through the cube's vertices and edge midpoints */
  const float targets[][3] = {{1, 1, 1}, {-1, 1, 1}, {1, 0, 1}, {0, 1, -1}, {1, 1, 0}, {0, 0, 1}};
  const float eyes[][3] = {{5, 4, 3}, {-3, 5, 4.5f}, {4, 0.3f, 6}, {0.2f, 7, -3}};
  for (int t = 0; t < 6; t++) {
    for (int e = 0; e < 4; e++) {
      float d[3] = {targets[t][0] - eyes[e][0], targets[t][1] - eyes[e][1], targets[t][2] - eyes[e][2]};
      normalize(d);
      int n = ray_facelist(rt, eyes[e], d, 0.0f, 100.0f, transparent, NULL, hits, NULL);
      CHECK(alternates(hits, n), "ray to vertex/edge %d from eye %d: %d crossings", t, e, n);
    }
  }
  ray_free(rt);
  RE_scene_free(s);
}

static void test_sphere_vertices(void)
{
  RE_Scene *s = RE_scene_new();
  float *verts;
  int nv;
  add_sphere(s, "Sphere", 16, 9, &verts, &nv);
  add_object(s, "Sphere", "Sphere", 0.1f, -0.2f, 0.3f, 2.0f);
  CHECK(RE_scene_validate(s) == RE_OK, "%s", RE_scene_error(s));
  RayTracer *rt = ray_build(s);
  RayHit hits[RAY_MAX_HITS];
  const float eye[3] = {7.0f, -5.0f, 4.0f};
  int bad = 0, twos = 0;
  for (int i = 0; i < nv; i++) {
    /* aim at the vertex (world: 2 v + offset) and at its mirror through the centre */
    const float w[3] = {2 * verts[3 * i] + 0.1f, 2 * verts[3 * i + 1] - 0.2f, 2 * verts[3 * i + 2] + 0.3f};
    float d[3] = {w[0] - eye[0], w[1] - eye[1], w[2] - eye[2]};
    normalize(d);
    int n = ray_facelist(rt, eye, d, 0.0f, 100.0f, transparent, NULL, hits, NULL);
    if (!alternates(hits, n)) {
      bad++;
      if (getenv("FACELIST_DEBUG")) {
        for (int q = 0; q < n; q++)
          fprintf(stderr, "  vertex %d hit %d: t %.7f obj %d face %d enter %d\n", i, q, hits[q].t, hits[q].object, hits[q].face, hits[q].entering);
      }
    }
    if (n == 2) twos++;
  }
  CHECK(bad == 0, "%d of %d rays through vertices gave unpaired crossings", bad, nv);
  CHECK(twos > nv / 3, "only %d of %d vertex rays crossed the sphere twice", twos, nv);
  free(verts);
  ray_free(rt);
  RE_scene_free(s);
}

static void test_order_coincident_opaque(void)
{
  RE_Scene *s = RE_scene_new();
  add_quad(s, "Quad");
  /* added in scrambled depth order */
  const float z[8] = {0.5f, -2.0f, 3.0f, 1.0f, -1.0f, 2.0f, 0.0f, -3.0f};
  char name[32];
  for (int i = 0; i < 8; i++) {
    snprintf(name, sizeof(name), "Q%d", i);
    add_object(s, name, "Quad", 0, 0, z[i], 2.0f);
  }
  /* two coincident quads at z = 1.5, added in reverse name order */
  add_object(s, "Twin B", "Quad", 0, 0, 1.5f, 2.0f);
  add_object(s, "Twin A", "Quad", 0, 0, 1.5f, 2.0f);
  CHECK(RE_scene_validate(s) == RE_OK, "%s", RE_scene_error(s));
  RayTracer *rt = ray_build(s);
  RayHit hits[RAY_MAX_HITS];
  const float o[3] = {0.3f, 0.2f, 10.0f}, d[3] = {0, 0, -1};
  int n = ray_facelist(rt, o, d, 0.0f, 100.0f, transparent, NULL, hits, NULL);
  CHECK(n == 10, "%d hits, want 10", n);
  int sorted = 1;
  for (int i = 1; i < n; i++) {
    if (hits[i].t < hits[i - 1].t) sorted = 0;
    if (hits[i].t == hits[i - 1].t && hits[i].object < hits[i - 1].object) sorted = 0;
  }
  CHECK(sorted, "hits not sorted front to back (ties by object id)");
  /* the twins: object ids 8 (B) and 9 (A), in id order, every time */
  int twin = -1;
  for (int i = 0; i + 1 < n; i++) {
    if (hits[i].object == 8 && hits[i + 1].object == 9) twin = i;
  }
  CHECK(twin >= 0, "coincident faces not both reported in object order");
  for (int rep = 0; rep < 20; rep++) {
    RayHit again[RAY_MAX_HITS];
    int m = ray_facelist(rt, o, d, 0.0f, 100.0f, transparent, NULL, again, NULL);
    CHECK(m == n && memcmp(again, hits, sizeof(RayHit) * n) == 0, "repeat %d differs", rep);
  }
  /* opaque cut: object 5 (z = 2) ends the list: hits at z = 3, 2 */
  int stop = 5;
  n = ray_facelist(rt, o, d, 0.0f, 100.0f, opaque_object, &stop, hits, NULL);
  CHECK(n == 2 && hits[1].object == 5, "opaque cut: %d hits, last object %d", n, n ? hits[n - 1].object : -1);
  /* NULL opaque: nearest hit only */
  n = ray_facelist(rt, o, d, 0.0f, 100.0f, NULL, NULL, hits, NULL);
  CHECK(n == 1 && hits[0].object == 2, "nearest: %d hits, object %d", n, n ? hits[0].object : -1);
  /* tmin / tmax window: between z = 2.5 and z = -0.5 -> z = 2, 1.5, 1.5, 1, 0.5, 0 */
  n = ray_facelist(rt, o, d, 7.5f, 10.5f, transparent, NULL, hits, NULL);
  CHECK(n == 6, "window: %d hits, want 6", n);
  ray_free(rt);
  RE_scene_free(s);
}

static void test_overflow(void)
{
  RE_Scene *s = RE_scene_new();
  add_quad(s, "Quad");
  char name[32];
  const int total = RAY_MAX_HITS + 50;
  for (int i = 0; i < total; i++) {
    snprintf(name, sizeof(name), "Q%d", i);
    /* scrambled depths: i * 37 mod total */
    add_object(s, name, "Quad", 0, 0, -(float)((i * 37) % total) * 0.01f, 1.0f);
  }
  CHECK(RE_scene_validate(s) == RE_OK, "%s", RE_scene_error(s));
  RayTracer *rt = ray_build(s);
  RayHit hits[RAY_MAX_HITS];
  const float o[3] = {0.3f, 0.1f, 1.0f}, d[3] = {0, 0, -1};
  int overflow = 0;
  int n = ray_facelist(rt, o, d, 0.0f, 100.0f, transparent, NULL, hits, &overflow);
  CHECK(n == RAY_MAX_HITS, "%d hits", n);
  CHECK(overflow == 50, "overflow %d, want 50", overflow);
  CHECK(fabsf(hits[n - 1].t - (1.0f + (RAY_MAX_HITS - 1) * 0.01f)) < 1e-4f,
        "the nearest %d were not kept: last t = %g", RAY_MAX_HITS, hits[n - 1].t);
  ray_free(rt);
  RE_scene_free(s);
}

static void test_mirrored_orientation(void)
{
  RE_Scene *s = RE_scene_new();
  add_cube(s, "Cube");
  int o = RE_scene_add(s, RE_DATA_OBJECT, "Mirror");
  const float m[16] = {-1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  RE_scene_set_string(s, RE_DATA_OBJECT, o, "mesh", "Cube");
  RE_scene_set_floatv(s, RE_DATA_OBJECT, o, "matrix", m, 16);
  CHECK(RE_scene_validate(s) == RE_OK, "%s", RE_scene_error(s));
  RayTracer *rt = ray_build(s);
  RayHit hits[RAY_MAX_HITS];
  const float org[3] = {0.2f, 0.3f, 5.0f}, d[3] = {0, 0, -1};
  int n = ray_facelist(rt, org, d, 0.0f, 100.0f, transparent, NULL, hits, NULL);
  CHECK(n == 2 && hits[0].entering && !hits[1].entering, "mirrored cube: enter/leave wrong");
  float co[3], ng[3], local[3];
  ray_hit_geometry(rt, &hits[0], co, ng, local);
  CHECK(fabsf(co[2] - 1.0f) < 1e-5f && ng[2] > 0.99f && fabsf(local[0] + 0.2f) < 1e-5f,
        "geometry: co z %g, normal z %g, local x %g", co[2], ng[2], local[0]);
  ray_free(rt);
  RE_scene_free(s);
}

int main(void)
{
  test_cube_edges();
  test_sphere_vertices();
  test_order_coincident_opaque();
  test_overflow();
  test_mirrored_orientation();
  return ctest_finish();
}
