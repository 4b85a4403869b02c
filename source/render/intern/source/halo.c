/* SPDX-License-Identifier: GPL-2.0-or-later
 * BI's Halo material (see halo.h). */
#include <math.h>
#include <stdlib.h>

#include "halo.h"

static const Material *slot_material(const RE_Render *re, const Object *ob, int slot)
{
  if (slot < 0 || slot >= RE_MAX_OBJECT_MATERIALS) slot = 0;
  int id = ob->material_ids[slot];
  if (id < 0 || id >= re->totmat) return re->mats[re->totmat].ma;
  return re->mats[id].ma;
}

HaloSet *halo_prepare(const RE_Render *re, int *r_nomem)
{
  *r_nomem = 0;
  const RE_Scene *sc = re->scene;
  if (!re->rs->use_halo) return NULL;
  const Object *obs = SCENE_OBJECTS(sc);
  const Mesh *meshes = SCENE_MESHES(sc);
  int totob = sc->lists[RE_DATA_OBJECT].count;
  /* first pass: count, second pass: fill */
  HaloSet *hs = NULL;
  for (int pass = 0; pass < 2; pass++) {
    int tot = 0;
    for (int o = 0; o < totob; o++) {
      const Object *ob = &obs[o];
      if (ob->mesh_id < 0 || !ob->visible) continue;
      const Mesh *me = &meshes[ob->mesh_id];
      int any = 0;
      for (int s = 0; s < RE_MAX_OBJECT_MATERIALS && s < (ob->totmat > 0 ? ob->totmat : 1); s++) {
        if (slot_material(re, ob, s)->type == MA_TYPE_HALO) any = 1;
      }
      if (!any || me->totvert == 0) continue;
      /* material slot of each vertex: the first face using it */
      int *vslot = malloc(sizeof(int) * (size_t)me->totvert);
      if (!vslot) {
        *r_nomem = 1;
        halo_free(hs);
        return NULL;
      }
      for (int v = 0; v < me->totvert; v++) vslot[v] = -1;
      for (int f = me->tottri - 1; f >= 0; f--) {
        for (int c = 0; c < 3; c++) vslot[me->tris[3 * f + c]] = me->mat_index ? me->mat_index[f] : 0;
      }
      for (int v = 0; v < me->totvert; v++) {
        const Material *ma = slot_material(re, ob, vslot[v] < 0 ? 0 : vslot[v]);
        if (ma->type != MA_TYPE_HALO || ma->halo_size <= 0.0f) continue;
        if (pass == 1) {
          HaloPoint *hp = &hs->points[tot];
          mat4_mul_point(hp->co, ob->matrix, &me->co[3 * v]);
          hp->radius = ma->halo_size;
          hp->ma = ma;
        }
        tot++;
      }
      free(vslot);
    }
    if (pass == 0) {
      if (tot == 0) return NULL;
      hs = calloc(1, sizeof(*hs));
      if (hs) hs->points = malloc(sizeof(HaloPoint) * (size_t)tot);
      if (!hs || !hs->points) {
        *r_nomem = 1;
        halo_free(hs);
        return NULL;
      }
      hs->tot = tot;
    }
  }
  return hs;
}

void halo_free(HaloSet *hs)
{
  if (!hs) return;
  free(hs->points);
  free(hs);
}

int halo_collect(const HaloSet *hs, const float orig[3], const float dir[3], float tmax,
                 HaloHit *hits, int cap)
{
  if (!hs || cap <= 0) return 0;
  int n = 0;
  for (int i = 0; i < hs->tot; i++) {
    const HaloPoint *hp = &hs->points[i];
    float d[3] = {hp->co[0] - orig[0], hp->co[1] - orig[1], hp->co[2] - orig[2]};
    float t = d[0] * dir[0] + d[1] * dir[1] + d[2] * dir[2];
    if (t <= 0.0f || t > tmax) continue;
    float q2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2] - t * t;
    if (q2 >= hp->radius * hp->radius) continue;
    HaloHit h = {t, sqrtf(q2 > 0.0f ? q2 : 0.0f), i};
    /* insertion into the sorted list, keeping the nearest `cap` */
    int at = n < cap ? n : cap;
    if (at == cap && hits[cap - 1].t <= t) continue;
    if (n < cap) n++;
    at = n - 1;
    while (at > 0 && (hits[at - 1].t > t || (hits[at - 1].t == t && hits[at - 1].index > i))) {
      hits[at] = hits[at - 1];
      at--;
    }
    hits[at] = h;
  }
  return n;
}

void halo_shade(ShadeInput *shi, const HaloSet *hs, const HaloHit *hit, float r_col[4])
{
  const HaloPoint *hp = &hs->points[hit->index];
  const Material *ma = hp->ma;
  shi->stats.halo_shades++;
  float d = hit->dist / hp->radius;
  float f = d < 1.0f ? powf(1.0f - d, (float)ma->halo_hard * HALO_HARD_EXPONENT) : 0.0f;
  float a = ma->alpha * f;
  for (int k = 0; k < 3; k++) r_col[k] = ma->color[k] * a;
  r_col[3] = a * (1.0f - ma->halo_add);
}
