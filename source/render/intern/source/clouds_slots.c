/* SPDX-License-Identifier: GPL-2.0-or-later
 * The cloud memory (see clouds.h; thesis chapter 6): the slots a camera ray
 * opens and closes at the faces of the clouds it crosses, one per medium it
 * is inside. */
#include <math.h>

#include "clouds_object.h"

static const Material *hit_material(const RE_Render *re, const RayHit *h,
                                    const MaterialRen **r_mr)
{
  *r_mr = render_material(re, h->object, h->material);
  return (*r_mr)->ma;
}

int cloud_is_boundary(const RE_Render *re, const RayHit *h)
{
  if (re->clouds == NULL || h->object < 0) return 0;
  const MaterialRen *mr;
  return hit_material(re, h, &mr)->type == MA_TYPE_CLOUD &&
         re->clouds->object_cloud[h->object] >= 0;
}

double cloud_box_exit(const float bmin[3], const float bmax[3], const float orig[3],
                      const float dir[3])
{
  double t = INFINITY;
  for (int k = 0; k < 3; k++) {
    if (dir[k] == 0.0f) continue;
    const double far = ((dir[k] > 0.0f ? bmax[k] : bmin[k]) - (double)orig[k]) / dir[k];
    if (far < t) t = far;
  }
  return t > 0.0 ? t : 0.0;
}

static int slot_find(const CloudSlots *sl, int cloud)
{
  for (int i = 0; i < sl->n; i++) {
    if (sl->s[i].cloud == cloud) return i;
  }
  return -1;
}

static void slot_open(const RE_Render *re, CloudSlots *sl, int cloud, const MaterialRen *mr,
                      double t0, const float orig[3], const float dir[3])
{
  if (sl->n == CLOUD_MAX_SLOTS) return;
  const CloudObject *co = &re->clouds->objects[cloud];
  CloudSlot *s = &sl->s[sl->n++];
  s->cloud = cloud;
  s->mr = mr;
  s->t0 = t0;
  s->tlimit = cloud_box_exit(co->bmin, co->bmax, orig, dir);
}

static void slot_close(CloudSlots *sl, int i)
{
  for (int j = i + 1; j < sl->n; j++) sl->s[j - 1] = sl->s[j];
  sl->n--;
}

void cloud_slots_close_at(CloudSlots *sl, double t)
{
  for (int i = sl->n - 1; i >= 0; i--) {
    if (sl->s[i].tlimit <= t) slot_close(sl, i);
  }
}

static int inside_box(const CloudObject *co, const float p[3])
{
  for (int k = 0; k < 3; k++) {
    if (p[k] < co->bmin[k] || p[k] > co->bmax[k]) return 0;
  }
  return 1;
}

void cloud_slots_begin(ShadeInput *shi, CloudSlots *sl, float tmin)
{
  const RE_Render *re = shi->re;
  const CloudSet *cs = re->clouds;
  sl->n = 0;
  if (cs->camera_outside) return; /* no ray of this camera starts in a cloud's bounds */
  float p[3];
  for (int k = 0; k < 3; k++) p[k] = shi->orig[k] + tmin * shi->view[k];
  for (int c = 0; c < cs->totcloud; c++) {
    const CloudObject *co = &cs->objects[c];
    /* the bounds test first: the inside test traces a ray */
    if (!co->closed || !inside_box(co, p)) continue;
    if (ray_point_inside(re->tracer, p, co->object)) {
      slot_open(re, sl, c, cloud_object_material(re, co->object), tmin, shi->orig, shi->view);
    }
  }
}

void cloud_slots_cross(ShadeInput *shi, CloudSlots *sl, const RayHit *h)
{
  const RE_Render *re = shi->re;
  const int cloud = re->clouds->object_cloud[h->object];
  const CloudObject *co = &re->clouds->objects[cloud];
  const int i = slot_find(sl, cloud);
  if (!co->closed) {
    /* parity: each crossing of an open mesh toggles its medium */
    if (i >= 0) slot_close(sl, i);
    else {
      const MaterialRen *mr;
      hit_material(re, h, &mr);
      slot_open(re, sl, cloud, mr, h->t, shi->orig, shi->view);
    }
    return;
  }
  const int entering = h->entering != co->flipped;
  if (entering && i < 0) {
    const MaterialRen *mr;
    hit_material(re, h, &mr);
    slot_open(re, sl, cloud, mr, h->t, shi->orig, shi->view);
  }
  else if (!entering && i >= 0) {
    slot_close(sl, i);
  }
  /* entering an open slot or leaving a closed one cannot happen on a closed
   * mesh but by rounding at a grazing crossing: the crossing is ignored */
}
