/* SPDX-License-Identifier: GPL-2.0-or-later
 * One cloud object from its mesh (see clouds_object.h): its bounds,
 * closedness, orientation and texture space. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "clouds_object.h"

typedef struct EdgeRec {
  uint64_t key; /* min vertex << 32 | max vertex */
  int forward;  /* the face runs min -> max */
} EdgeRec;

static int edge_cmp(const void *pa, const void *pb)
{
  const EdgeRec *a = pa, *b = pb;
  if (a->key != b->key) return a->key < b->key ? -1 : 1;
  return a->forward - b->forward;
}

/* Closed: every edge is shared by exactly two faces that run it in opposite
 * directions (a consistently wound 2-manifold).  Faces with a repeated
 * vertex have no area and are left out.  Returns -1 when out of memory. */
static int mesh_closed(const Mesh *me)
{
  EdgeRec *e = malloc(sizeof(EdgeRec) * 3 * (size_t)(me->tottri ? me->tottri : 1));
  if (!e) return -1;
  int n = 0;
  for (int f = 0; f < me->tottri; f++) {
    const int *t = &me->tris[3 * f];
    if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0]) continue;
    for (int c = 0; c < 3; c++) {
      const uint32_t a = (uint32_t)t[c], b = (uint32_t)t[(c + 1) % 3];
      e[n].forward = a < b;
      e[n].key = a < b ? ((uint64_t)a << 32 | b) : ((uint64_t)b << 32 | a);
      n++;
    }
  }
  qsort(e, (size_t)n, sizeof(EdgeRec), edge_cmp);
  int closed = n > 0;
  for (int i = 0; i < n && closed; i += 2) {
    closed = i + 1 < n && e[i].key == e[i + 1].key && e[i].forward == 0 && e[i + 1].forward == 1 &&
             (i + 2 >= n || e[i + 2].key != e[i].key);
  }
  free(e);
  return closed;
}

/* Signed volume of a mesh in object space (divergence theorem:
 * V = sum over faces of v0 . (v1 x v2) / 6): negative when the faces point inward. */
static double mesh_signed_volume(const Mesh *me)
{
  double v = 0.0;
  for (int f = 0; f < me->tottri; f++) {
    const float *a = &me->co[3 * me->tris[3 * f]], *b = &me->co[3 * me->tris[3 * f + 1]],
                *c = &me->co[3 * me->tris[3 * f + 2]];
    v += (double)a[0] * ((double)b[1] * c[2] - (double)b[2] * c[1]) +
         (double)a[1] * ((double)b[2] * c[0] - (double)b[0] * c[2]) +
         (double)a[2] * ((double)b[0] * c[1] - (double)b[1] * c[0]);
  }
  return v / 6.0;
}

static int object_uses_cloud(const RE_Render *re, const Object *ob, const Mesh *me)
{
  for (int f = 0; f < me->tottri; f++) {
    const int slot = me->mat_index[f] < RE_MAX_OBJECT_MATERIALS ? me->mat_index[f] : 0;
    const int id = ob->material_ids[slot];
    const Material *ma = re->mats[(id >= 0 && id < re->totmat) ? id : re->totmat].ma;
    if (ma->type == MA_TYPE_CLOUD) return 1;
  }
  return 0;
}

const MaterialRen *cloud_object_material(const RE_Render *re, int object)
{
  const Object *ob = &SCENE_OBJECTS(re->scene)[object];
  const Mesh *me = &SCENE_MESHES(re->scene)[ob->mesh_id];
  for (int f = 0; f < me->tottri; f++) {
    const int slot = me->mat_index[f] < RE_MAX_OBJECT_MATERIALS ? me->mat_index[f] : 0;
    const int id = ob->material_ids[slot];
    const MaterialRen *mr = render_material(re, object, id);
    if (mr->ma->type == MA_TYPE_CLOUD) return mr;
  }
  return &re->mats[re->totmat];
}

int cloud_object_from_mesh(const RE_Render *re, int object, CloudObject *co)
{
  const RE_Scene *sc = re->scene;
  const Object *ob = &SCENE_OBJECTS(sc)[object];
  if (ob->mesh_id < 0) return 0;
  const Mesh *me = &SCENE_MESHES(sc)[ob->mesh_id];
  memset(co, 0, sizeof(*co));
  if (!object_uses_cloud(re, ob, me) || !ray_object_bounds(re->tracer, object, co->bmin, co->bmax))
    return 0;
  co->object = object;
  const int closed = mesh_closed(me);
  if (closed < 0) return -1;
  co->closed = closed;
  co->flipped = closed && mesh_signed_volume(me) < 0.0;
  if (!closed) {
    scene_warning(re->scene,
                  "object '%s': its Cloud mesh '%s' is not closed (or not consistently "
                  "wound); its medium is bounded by crossing parity and its bounding box",
                  ob->name, me->name);
  }
  tex_mesh_texspace(me, co->texloc, co->texsize);
  for (int i = 0; i < 3; i++) {
    for (int j = 0; j < 4; j++) {
      const double loc = j == 3 ? co->texloc[i] : 0.0;
      co->orco[i][j] = ((double)ob->imat[i][j] - loc) / co->texsize[i];
    }
  }
  return 1;
}
