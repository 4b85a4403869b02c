/* SPDX-License-Identifier: GPL-2.0-or-later
 * Scene builders for the shading C tests (through the public RE_ API). */
#ifndef TEST_SHADE_SCENE_H
#define TEST_SHADE_SCENE_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "RE_render.h"
#include "RE_scene.h"
#include "render.h"
#include "shading.h"

static inline void ts_matrix(float m[16], float x, float y, float z, float s)
{
  memset(m, 0, 16 * sizeof(float));
  m[0] = m[5] = m[10] = s;
  m[15] = 1.0f;
  m[3] = x;
  m[7] = y;
  m[11] = z;
}

/* An axis-aligned rectangle [x0,x1] x [y0,y1] at height z, normal +Z. */
static inline int ts_rect(RE_Scene *sc, const char *name, float x0, float x1, float y0,
                          float y1, float z, const char *material)
{
  const float co[12] = {x0, y0, z, x1, y0, z, x1, y1, z, x0, y1, z};
  const int tris[6] = {0, 1, 2, 0, 2, 3};
  int me = RE_scene_add(sc, RE_DATA_MESH, name);
  RE_scene_set_mesh(sc, me, 4, co, 2, tris, NULL);
  int ob = RE_scene_add(sc, RE_DATA_OBJECT, name);
  RE_scene_set_string(sc, RE_DATA_OBJECT, ob, "mesh", name);
  if (material) RE_scene_set_object_materials(sc, ob, 1, &material);
  return ob;
}

static inline int ts_material(RE_Scene *sc, const char *name)
{
  return RE_scene_add(sc, RE_DATA_MATERIAL, name);
}

static inline int ts_lamp(RE_Scene *sc, const char *name, const char *type, float x, float y,
                          float z)
{
  int la = RE_scene_add(sc, RE_DATA_LAMP, name);
  RE_scene_set_string(sc, RE_DATA_LAMP, la, "type", type);
  float m[16];
  ts_matrix(m, x, y, z, 1.0f);
  RE_scene_set_floatv(sc, RE_DATA_LAMP, la, "matrix", m, 16);
  return la;
}

/* RE_render_new, and the lamps prepared if the render did not do it yet. */
static inline RE_Render *ts_render_new(RE_Scene *sc)
{
  RE_Render *re = RE_render_new(sc, NULL);
  if (!re) {
    printf("RE_render_new: %s\n", RE_scene_error(sc));
    exit(2);
  }
  int nl = RE_scene_count(sc, RE_DATA_LAMP);
  if (re->totlamp == 0 && nl > 0) {
    re->lamps = calloc((size_t)nl, sizeof(LampRen));
    for (int i = 0; i < nl; i++) lamp_prepare(re, &SCENE_LAMPS(sc)[i], &re->lamps[i]);
    re->totlamp = nl;
  }
  return re;
}

/* A shading input for point queries with material `mat` (scene id). */
static inline void ts_shi(ShadeInput *shi, RE_Render *re, int mat)
{
  memset(shi, 0, sizeof(*shi));
  shi->re = re;
  shi->ma = re->mats[mat < 0 ? re->totmat : mat].ma;
  shi->mr = &re->mats[mat < 0 ? re->totmat : mat];
}

#endif
