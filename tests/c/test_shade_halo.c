/* SPDX-License-Identifier: GPL-2.0-or-later
 * Halo material: which vertices get halos, which halos a ray sees and in
 * which order, and the sprite's falloff, alpha and Add against halo.h's
 * formula. */
#include "halo.h"
#include "test_shade_scene.h"
#include "test_shade_units.h"

int main(void)
{
  RE_Scene *sc = RE_scene_new();
  int mh = ts_material(sc, "Glow");
  RE_scene_set_string(sc, RE_DATA_MATERIAL, mh, "type", "HALO");
  RE_scene_set_float(sc, RE_DATA_MATERIAL, mh, "halo_size", 0.5);
  RE_scene_set_float(sc, RE_DATA_MATERIAL, mh, "halo_hard", 50);
  RE_scene_set_float(sc, RE_DATA_MATERIAL, mh, "alpha", 0.8);
  const float col[3] = {1.0f, 0.5f, 0.25f};
  RE_scene_set_floatv(sc, RE_DATA_MATERIAL, mh, "color", col, 3);
  ts_material(sc, "Plain");
  /* a triangle strip: triangle 0 (verts 0,1,2) Glow, triangle 1 (verts 3,4,5) Plain,
   * vertex 6 loose (slot 0 = Glow) */
  const float co[21] = {0, 0, 0, 2, 0, 0, 0, 0, -3, 5, 5, 0, 6, 5, 0, 5, 6, 0, 0, 0, -6};
  const int tris[6] = {0, 1, 2, 3, 4, 5};
  const int mat_index[2] = {0, 1};
  int me = RE_scene_add(sc, RE_DATA_MESH, "Points");
  RE_scene_set_mesh(sc, me, 7, co, 2, tris, mat_index);
  int ob = RE_scene_add(sc, RE_DATA_OBJECT, "Points");
  RE_scene_set_string(sc, RE_DATA_OBJECT, ob, "mesh", "Points");
  const char *names[2] = {"Glow", "Plain"};
  RE_scene_set_object_materials(sc, ob, 2, names);
  RE_Render *re = ts_render_new(sc);
  int nomem;
  HaloSet *hs = halo_prepare(re, &nomem);
  CHECK(hs != NULL && hs->tot == 4, "4 halo vertices (got %d)", hs ? hs->tot : -1);

  /* a ray down the -Z axis from z = 10 passes the centres of vertices 0, 2 and 6 */
  const float orig[3] = {0, 0, 10}, dir[3] = {0, 0, -1};
  HaloHit hits[8];
  int n = halo_collect(hs, orig, dir, 1e9f, hits, 8);
  CHECK(n == 3, "three halos on the axis (%d)", n);
  CHECK(n == 3 && hits[0].t == 10 && hits[1].t == 13 && hits[2].t == 16, "sorted by depth");
  /* an opaque surface at t = 14 hides the halos behind it */
  n = halo_collect(hs, orig, dir, 14.0f, hits, 8);
  CHECK(n == 2, "tmax cuts (%d)", n);
  /* capacity keeps the nearest */
  n = halo_collect(hs, orig, dir, 1e9f, hits, 1);
  CHECK(n == 1 && hits[0].t == 10, "cap keeps the nearest");

  ShadeInput shi;
  ts_shi(&shi, re, mh);
  float c[4];
  /* through the centre: full colour * alpha */
  n = halo_collect(hs, orig, dir, 1e9f, hits, 8);
  halo_shade(&shi, hs, &hits[0], c);
  for (int k = 0; k < 3; k++) CHECK_NEAR(c[k], col[k] * 0.8, 1e-6, "centre colour");
  CHECK_NEAR(c[3], 0.8, 1e-6, "centre alpha");
  /* half a radius off: (1 - 1/2)^(50 * 0.04) = 1/4 */
  const float o2[3] = {0.25f, 0, 10};
  n = halo_collect(hs, o2, dir, 1e9f, hits, 8);
  CHECK(n == 3, "off-centre hits");
  halo_shade(&shi, hs, &hits[0], c);
  CHECK_NEAR(hits[0].dist, 0.25, 1e-6, "distance from the centre");
  CHECK_NEAR(c[0], 1.0 * 0.8 * 0.25, 1e-5, "falloff");
  /* beyond the radius nothing */
  const float o3[3] = {0.51f, 0, 10};
  CHECK(halo_collect(hs, o3, dir, 1e9f, hits, 8) == 0, "outside the radius");
  /* Add = 1: light only, no coverage */
  Material *m = &SCENE_MATERIALS(sc)[mh];
  m->halo_add = 1.0f;
  n = halo_collect(hs, orig, dir, 1e9f, hits, 8);
  halo_shade(&shi, hs, &hits[0], c);
  CHECK_NEAR(c[3], 0.0, 1e-7, "Add 1 covers nothing");
  CHECK_NEAR(c[0], 0.8, 1e-6, "Add 1 still adds colour");
  CHECK(shi.stats.halo_shades == 3, "halo shades counted");
  halo_free(hs);
  /* use_halo off: nothing prepared */
  RE_render_free(re);
  RE_scene_set_float(sc, RE_DATA_SETTINGS, 0, "use_halo", 0);
  re = ts_render_new(sc);
  CHECK(halo_prepare(re, &nomem) == NULL && !nomem, "use_halo 0");
  RE_render_free(re);
  RE_scene_free(sc);
  return test_finish("test_shade_halo");
}
