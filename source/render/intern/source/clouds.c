/* SPDX-License-Identifier: GPL-2.0-or-later
 * The Cloud material's preparation (see clouds.h; thesis chapter 6,
 * appendix 3; DESIGN pipeline step 4): which objects are clouds and the
 * steps their materials march at, the stages below run for each cloud.
 * The stages have a file each: one cloud object from its mesh
 * (clouds_object.c: bounds, closedness, texture space), its empty-space
 * grid (clouds_empty_grid.c), the camera's view of the clouds
 * (clouds_estimate.c); the cloud memory slots of a camera ray are
 * clouds_slots.c and the march itself cloud_march.c. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "clouds.h"
#include "clouds_empty_grid.h"
#include "clouds_estimate.h"
#include "clouds_object.h"

/* Widen a step so a segment across a cloud of extent `diag` takes at most
 * CLOUD_MAX_SEGMENT_SAMPLES samples. */
static float capped_step(RE_Scene *sc, const Material *ma, const char *field, float step,
                         float diag)
{
  const float min_step = diag / (float)CLOUD_MAX_SEGMENT_SAMPLES;
  if (step >= min_step) return step;
  scene_warning(sc,
                "material '%s': %s %g is below 1/%d of the cloud's extent (%g); using %g",
                ma->name, field, (double)step, CLOUD_MAX_SEGMENT_SAMPLES, (double)diag,
                (double)min_step);
  return min_step;
}

/* Collect the render's cloud objects into cs (object_cloud, objects) and,
 * per material of re->mats, the largest extent of a cloud it bounds into
 * diag[] (totmat + 1 + totvolume entries, zeroed).  Returns 0 when out of memory. */
static int collect_clouds(RE_Render *re, CloudSet *cs, float *diag)
{
  RE_Scene *sc = re->scene;
  const int totob = sc->lists[RE_DATA_OBJECT].count;
  const Object *obs = SCENE_OBJECTS(sc);
  for (int o = 0; o < totob; o++) {
    const Object *ob = &obs[o];
    cs->object_cloud[o] = -1;
    CloudObject co;
    const int is_cloud = cloud_object_from_mesh(re, o, &co);
    if (is_cloud < 0) return 0;
    if (!is_cloud) continue;
    const Mesh *me = &SCENE_MESHES(sc)[ob->mesh_id];
    float d2 = 0.0f;
    for (int k = 0; k < 3; k++) d2 += (co.bmax[k] - co.bmin[k]) * (co.bmax[k] - co.bmin[k]);
    for (int f = 0; f < me->tottri; f++) {
      const int slot = me->mat_index[f] < RE_MAX_OBJECT_MATERIALS ? me->mat_index[f] : 0;
      const int id = ob->material_ids[slot];
      const int m = render_material_index(re, o, id);
      if (sqrtf(d2) > diag[m]) diag[m] = sqrtf(d2);
    }
    cs->object_cloud[o] = cs->totcloud;
    cs->objects[cs->totcloud++] = co;
  }
  return 1;
}

/* Each Cloud material's effective steps in re->mats, widened for the
 * largest cloud it bounds (diag, from collect_clouds). */
static void cap_steps(RE_Render *re, const float *diag)
{
  for (int m = 0; m <= re->totmat + re->totvolume; m++) {
    const Material *ma = re->mats[m].ma;
    if (ma->type != MA_TYPE_CLOUD || diag[m] <= 0.0f) continue;
    re->mats[m].samp_step = capped_step(re->scene, ma, "samp_step", ma->samp_step, diag[m]);
    re->mats[m].shad_step = capped_step(re->scene, ma, "shad_step", ma->shad_step, diag[m]);
  }
}

/* The stages after collecting: grids, the camera test, the estimate and the
 * slots' warning.  Returns 0 when out of memory. */
static int prepare_set(RE_Render *re, CloudSet *cs)
{
  if (re->rs->use_empty_skip) {
    for (int c = 0; c < cs->totcloud; c++) {
      if (!cloud_empty_grid_build(re, &cs->objects[c])) return 0;
    }
  }
  cs->camera_outside = cloud_camera_starts_outside(re, cs);
  for (int c = 0; c < cs->totcloud; c++) {
    const CloudObject *co = &cs->objects[c];
    cs->samples_estimated += cloud_estimate(re, co, cloud_object_material(re, co->object));
  }
  if (cs->totcloud > CLOUD_MAX_SLOTS) {
    scene_warning(re->scene, "%d cloud objects: where more than %d overlap on a ray, the further "
                  "ones are not marched", cs->totcloud, CLOUD_MAX_SLOTS);
  }
  return 1;
}

CloudSet *cloud_prepare(RE_Render *re, int *r_failed)
{
  RE_Scene *sc = re->scene;
  *r_failed = 0;
  for (int m = 0; m <= re->totmat + re->totvolume; m++) {
    re->mats[m].samp_step = re->mats[m].ma->samp_step;
    re->mats[m].shad_step = re->mats[m].ma->shad_step;
  }
  if (!re->rs->use_clouds || re->tracer == NULL) return NULL;
  const int totob = sc->lists[RE_DATA_OBJECT].count;
  CloudSet *cs = calloc(1, sizeof(*cs));
  if (cs) cs->object_cloud = malloc(sizeof(int) * (size_t)(totob ? totob : 1));
  if (cs) cs->objects = calloc((size_t)(totob ? totob : 1), sizeof(CloudObject));
  if (!cs || !cs->object_cloud || !cs->objects) goto nomem;

  /* the largest extent of a cloud each material bounds, for the step cap */
  float *diag = calloc((size_t)(re->totmat + 1 + re->totvolume), sizeof(float));
  if (!diag) goto nomem;
  if (!collect_clouds(re, cs, diag)) {
    free(diag);
    goto nomem;
  }
  cap_steps(re, diag);
  free(diag);
  if (cs->totcloud == 0) {
    cloud_free(cs);
    return NULL;
  }
  if (!prepare_set(re, cs)) goto nomem;
  return cs;

nomem:
  cloud_free(cs);
  scene_error(sc, RE_ERROR_NOMEM, "out of memory preparing clouds");
  *r_failed = 1;
  return NULL;
}

void cloud_free(CloudSet *cs)
{
  if (!cs) return;
  if (cs->objects) {
    for (int c = 0; c < cs->totcloud; c++) free(cs->objects[c].empty);
  }
  free(cs->objects);
  free(cs->object_cloud);
  free(cs);
}

const MaterialRen *cloud_material(const RE_Render *re, int cloud)
{
  return cloud_object_material(re, re->clouds->objects[cloud].object);
}
