/* SPDX-License-Identifier: GPL-2.0-or-later
 * Scene validation: references, matrices, sizes.  Every message names the
 * datablock and the field, as the scene file's paths do. */
#include <math.h>
#include <string.h>

#include "scene.h"
#include "voxel_scene.h"

/* Largest image accepted, in pixels: the buffers (Combined, Depth and the
 * extra passes, ~12 floats a pixel) must stay allocatable on a 24 GiB machine. */
#define MAX_PIXELS (1 << 28)

static int resolve_ref(RE_Scene *scene, RE_DataType type, const char *name, int *r_id)
{
  if (!name[0]) {
    *r_id = -1;
    return 1;
  }
  *r_id = RE_scene_find(scene, type, name);
  return *r_id >= 0;
}

static int matrix_finite(const float m[4][4])
{
  for (int i = 0; i < 16; i++) {
    if (!isfinite(m[i / 4][i % 4])) return 0;
  }
  return 1;
}

static RE_StatusCode check_mesh(RE_Scene *scene, Mesh *me)
{
  int degenerate = 0;
  for (int t = 0; t < me->tottri; t++) {
    const float *a = &me->co[3 * me->tris[3 * t]], *b = &me->co[3 * me->tris[3 * t + 1]],
                *c = &me->co[3 * me->tris[3 * t + 2]];
    float e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    float e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    float n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                  e1[0] * e2[1] - e1[1] * e2[0]};
    if (n[0] == 0.0f && n[1] == 0.0f && n[2] == 0.0f) degenerate++;
  }
  if (degenerate)
    scene_warning(scene, "mesh '%s': %d of %d triangles have zero area and are ignored",
                  me->name, degenerate, me->tottri);
  if (!me->auto_texspace) {
    for (int k = 0; k < 3; k++) {
      if (me->texspace_size[k] == 0.0f)
        return scene_error(scene, RE_ERROR_SCENE,
                           "mesh '%s': field 'texspace_size'[%d] is 0 (Orco would divide by 0)",
                           me->name, k);
    }
  }
  return RE_OK;
}

RE_StatusCode scene_resolve(RE_Scene *scene)
{
  Material *mats = SCENE_MATERIALS(scene);
  Object *obs = SCENE_OBJECTS(scene);
  int totmat = scene->lists[RE_DATA_MATERIAL].count;
  for (int m = 0; m < totmat; m++) {
    for (int s = 0; s < RE_MAX_MTEX; s++) {
      MTex *mt = &mats[m].mtex[s];
      if (!resolve_ref(scene, RE_DATA_TEXTURE, mt->texture, &mt->texture_id))
        return scene_error(scene, RE_ERROR_SCENE,
                           "material '%s' texture slot %d: field 'texture' names '%s', which is "
                           "not a texture of the scene",
                           mats[m].name, s, mt->texture);
      if (!resolve_ref(scene, RE_DATA_OBJECT, mt->object, &mt->object_id))
        return scene_error(scene, RE_ERROR_SCENE,
                           "material '%s' texture slot %d: field 'object' names '%s', which is "
                           "not an object of the scene",
                           mats[m].name, s, mt->object);
    }
  }
  for (int t = 0; t < scene->lists[RE_DATA_TEXTURE].count; t++) {
    const Tex *tex = &SCENE_TEXTURES(scene)[t];
    int image_id;
    if (!resolve_ref(scene, RE_DATA_IMAGE, tex->image, &image_id))
      return scene_error(scene, RE_ERROR_SCENE,
                         "texture '%s': field 'image' names '%s', which is not an image of "
                         "the scene",
                         tex->name, tex->image);
  }
  for (int o = 0; o < scene->lists[RE_DATA_OBJECT].count; o++) {
    Object *ob = &obs[o];
    if (!resolve_ref(scene, RE_DATA_MESH, ob->mesh, &ob->mesh_id))
      return scene_error(scene, RE_ERROR_SCENE,
                         "object '%s': field 'mesh' names '%s', which is not a mesh of the scene",
                         ob->name, ob->mesh);
    for (int s = 0; s < ob->totmat; s++) {
      if (!resolve_ref(scene, RE_DATA_MATERIAL, ob->materials[s], &ob->material_ids[s]))
        return scene_error(scene, RE_ERROR_SCENE,
                           "object '%s': field 'materials'[%d] names '%s', which is not a "
                           "material of the scene",
                           ob->name, s, ob->materials[s]);
    }
    for (int s = ob->totmat; s < RE_MAX_OBJECT_MATERIALS; s++) ob->material_ids[s] = -1;
    if (!matrix_finite(ob->matrix))
      return scene_error(scene, RE_ERROR_SCENE, "object '%s': field 'matrix' is not finite",
                         ob->name);
    if (!mat4_invert(ob->imat, ob->matrix)) {
      if (ob->mesh_id >= 0)
        return scene_error(scene, RE_ERROR_SCENE,
                           "object '%s': field 'matrix' is singular (zero scale on an axis?)",
                           ob->name);
      /* An Empty of zero scale only matters to Object mapping, checked there. */
      memset(ob->imat, 0, sizeof(ob->imat));
    }
  }
  return voxel_scene_resolve(scene);
}

RE_StatusCode RE_scene_validate(RE_Scene *scene)
{
  const RenderSettings *rs = &scene->settings;
  scene->error[0] = '\0';
  scene->error_status = RE_OK;
  long w = (long)rs->resolution_x * rs->percentage / 100;
  long h = (long)rs->resolution_y * rs->percentage / 100;
  if (w < 1 || h < 1)
    return scene_error(scene, RE_ERROR_SCENE,
                       "render settings: fields 'resolution_x', 'resolution_y', 'percentage' "
                       "give an image of %ld x %ld pixels",
                       w, h);
  if ((double)w * (double)h > MAX_PIXELS)
    return scene_error(scene, RE_ERROR_SCENE,
                       "render settings: fields 'resolution_x', 'resolution_y', 'percentage' "
                       "give %ld x %ld pixels, more than %d",
                       w, h, MAX_PIXELS);
  if (rs->osa != 0 && rs->osa != 5 && rs->osa != 8 && rs->osa != 11 && rs->osa != 16)
    return scene_error(scene, RE_ERROR_SCENE,
                       "render settings: field 'osa' = %d must be 0, 5, 8, 11 or 16", rs->osa);
  const Camera *cam = &scene->camera;
  float icam[4][4];
  if (!matrix_finite(cam->matrix) || !mat4_invert(icam, cam->matrix))
    return scene_error(scene, RE_ERROR_SCENE, "camera: field 'matrix' is singular or not finite");
  if (!(cam->clip_start < cam->clip_end))
    return scene_error(scene, RE_ERROR_SCENE,
                       "camera: field 'clip_start' = %g must be less than 'clip_end' = %g",
                       cam->clip_start, cam->clip_end);
  for (int l = 0; l < scene->lists[RE_DATA_LAMP].count; l++) {
    Lamp *la = &SCENE_LAMPS(scene)[l];
    float il[4][4];
    if (!matrix_finite(la->matrix) || !mat4_invert(il, la->matrix))
      return scene_error(scene, RE_ERROR_SCENE,
                         "lamp '%s': field 'matrix' is singular or not finite", la->name);
  }
  for (int m = 0; m < scene->lists[RE_DATA_MESH].count; m++) {
    RE_StatusCode st = check_mesh(scene, &SCENE_MESHES(scene)[m]);
    if (st != RE_OK) return st;
  }
  return scene_resolve(scene);
}
