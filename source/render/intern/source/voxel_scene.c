/* SPDX-License-Identifier: GPL-2.0-or-later
 * Voxel datablocks in the scene (see voxel_scene.h and RE_scene.h): the
 * grids given or loaded, their boxes, and the box meshes of volume objects. */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "voxel_file.h"
#include "voxel_scene.h"

/* The sparse store's budget of a scene, in bytes. */
static size_t voxel_budget(const RE_Scene *scene)
{
  return (size_t)((double)scene->settings.voxel_max_mb * 1024.0 * 1024.0);
}

RE_StatusCode RE_scene_set_voxels(RE_Scene *scene, int voxels, int nx, int ny, int nz,
                                  int channels, const float *values)
{
  VoxelData *vd = scene_data(scene, RE_DATA_VOXEL, voxels);
  if (!vd) return scene_error(scene, RE_ERROR_ARGUMENT, "voxels: no datablock with id %d", voxels);
  if (nx < 1 || ny < 1 || nz < 1 || nx > VOXEL_MAX_RES || ny > VOXEL_MAX_RES || nz > VOXEL_MAX_RES)
    return scene_error(scene, RE_ERROR_ARGUMENT,
                       "voxels '%s': size %d x %d x %d is outside 1 .. %d per axis", vd->name, nx,
                       ny, nz, VOXEL_MAX_RES);
  if (channels != 1 && channels != 3 && channels != 4)
    return scene_error(scene, RE_ERROR_ARGUMENT, "voxels '%s': channels = %d must be 1, 3 or 4",
                       vd->name, channels);
  if (!values) return scene_error(scene, RE_ERROR_ARGUMENT, "voxels '%s': values is NULL", vd->name);
  const int res[3] = {nx, ny, nz};
  int st;
  size_t at = 0;
  VoxelGrid *g = voxel_grid_from_dense(res, channels, values, voxel_budget(scene), &st, &at);
  if (!g && st == VOXEL_NONFINITE) {
    const size_t v = at;
    return scene_error(scene, RE_ERROR_ARGUMENT,
                       "voxels '%s': voxel x %zu, y %zu, z %zu is not finite", vd->name,
                       v % (size_t)nx, v / (size_t)nx % (size_t)ny, v / ((size_t)nx * ny));
  }
  if (!g)
    return scene_error(scene, RE_ERROR_NOMEM, "voxels '%s': %s", vd->name,
                       st == VOXEL_BUDGET ? "the grid needs more memory than the render "
                                            "settings' voxel_max_mb"
                                          : "out of memory");
  voxel_grid_free(vd->given);
  vd->given = g;
  return RE_OK;
}

/* The grid's box from box_min .. box_max (the formats that have no transform). */
static RE_StatusCode box_from_fields(RE_Scene *scene, const VoxelData *vd, VoxelGrid *g)
{
  for (int k = 0; k < 3; k++) {
    if (!(vd->box_max[k] > vd->box_min[k]))
      return scene_error(scene, RE_ERROR_SCENE,
                         "voxels '%s': field 'box_max'[%d] = %g must be above 'box_min'[%d] = %g",
                         vd->name, k, vd->box_max[k], k, vd->box_min[k]);
    for (int j = 0; j < 4; j++) g->box[k][j] = 0.0f;
    g->box[k][k] = 0.5f * (vd->box_max[k] - vd->box_min[k]);
    g->box[k][3] = 0.5f * (vd->box_max[k] + vd->box_min[k]);
  }
  return RE_OK;
}

/* Read vd's file into a new grid; NULL with the scene error set. */
static VoxelGrid *load_file(RE_Scene *scene, const VoxelData *vd)
{
  const VoxelSource *s = &vd->src;
  const char *grid = s->grid[0] ? s->grid : "density";
  char err[1200] = "";
  int st = VOXEL_FILE_IO, clamped = 0;
  VoxelGrid *g = NULL;
  if (!s->filepath[0]) {
    scene_error(scene, RE_ERROR_SCENE, "voxels '%s': field 'filepath' is empty", vd->name);
    return NULL;
  }
  if (s->file_format == VOX_FMT_BVOX) {
    g = voxel_read_bvox(s->filepath, s->frame, voxel_budget(scene), &clamped, &st, err, sizeof(err));
    if (clamped)
      scene_warning(scene, "voxels '%s': file '%s' has fewer frames than field 'frame' = %d: "
                    "its last frame is read", vd->name, s->filepath, s->frame);
  }
  else if (s->file_format == VOX_FMT_RAW8) {
    int res[3];
    for (int k = 0; k < 3; k++) res[k] = (int)s->resolution[k];
    if (res[0] != s->resolution[0] || res[1] != s->resolution[1] || res[2] != s->resolution[2]) {
      scene_error(scene, RE_ERROR_SCENE, "voxels '%s': field 'resolution' must be whole numbers",
                  vd->name);
      return NULL;
    }
    g = voxel_read_raw8(s->filepath, res, voxel_budget(scene), &st, err, sizeof(err));
  }
  else g = voxel_read_vdb(s->filepath, grid, voxel_budget(scene), &st, err, sizeof(err));
  if (!g) {
    scene_error(scene, (RE_StatusCode)st, "voxels '%s' (grid '%s'): %s", vd->name,
                s->file_format == VOX_FMT_OPENVDB ? grid : "-", err);
    return NULL;
  }
  if (s->file_format != VOX_FMT_OPENVDB && box_from_fields(scene, vd, g) != RE_OK) {
    voxel_grid_free(g);
    return NULL;
  }
  return g;
}

const VoxelGrid *voxel_scene_grid(RE_Scene *scene, int id)
{
  VoxelData *vd = scene_data(scene, RE_DATA_VOXEL, id);
  if (!vd) {
    scene_error(scene, RE_ERROR_ARGUMENT, "voxels: no datablock with id %d", id);
    return NULL;
  }
  if (vox_fmt_given(vd->src.file_format)) {
    if (!vd->given) {
      scene_error(scene, RE_ERROR_SCENE,
                  "voxels '%s': file_format %s and no grid given (RE_scene_set_voxels)", vd->name,
                  vd->src.file_format == VOX_FMT_NONE ? "NONE" : "IMAGE_SEQUENCE");
      return NULL;
    }
    return box_from_fields(scene, vd, vd->given) == RE_OK ? vd->given : NULL;
  }
  if (vd->loaded && memcmp(&vd->loaded_src, &vd->src, sizeof(VoxelSource)) == 0) {
    if (vd->src.file_format == VOX_FMT_OPENVDB || box_from_fields(scene, vd, vd->loaded) == RE_OK)
      return vd->loaded;
    return NULL;
  }
  voxel_grid_free(vd->loaded);
  vd->loaded = load_file(scene, vd);
  if (vd->loaded) vd->loaded_src = vd->src;
  return vd->loaded;
}

RE_StatusCode RE_scene_voxel_box(RE_Scene *scene, int voxels, float r_matrix[16])
{
  const VoxelGrid *g = voxel_scene_grid(scene, voxels);
  if (!g) return scene->error_status != RE_OK ? scene->error_status : RE_ERROR_SCENE;
  memcpy(r_matrix, g->box, sizeof(float) * 16);
  return RE_OK;
}

RE_StatusCode RE_scene_voxel_info(RE_Scene *scene, int voxels, int r_res[3], int *r_channels,
                                  double *r_bytes)
{
  const VoxelGrid *g = voxel_scene_grid(scene, voxels);
  if (!g) return scene->error_status != RE_OK ? scene->error_status : RE_ERROR_SCENE;
  if (r_res) memcpy(r_res, g->res, sizeof(g->res));
  if (r_channels) *r_channels = g->channels;
  if (r_bytes) *r_bytes = (double)g->bytes;
  return RE_OK;
}

uint64_t voxel_scene_digest(const RE_Scene *scene)
{
  uint64_t h = VOXEL_DIGEST_OFFSET;
  for (int i = 0; i < scene->lists[RE_DATA_VOXEL].count; i++) {
    const VoxelData *vd = &SCENE_VOXELS(scene)[i];
    /* the grid in use (voxel_scene_grid): given, or loaded from these fields */
    const VoxelGrid *g = vox_fmt_given(vd->src.file_format) ? vd->given
                         : memcmp(&vd->loaded_src, &vd->src, sizeof(VoxelSource)) == 0 ? vd->loaded
                                                                                       : NULL;
    const uint64_t d = g ? voxel_grid_digest(g) : 0;
    /* a grid not loaded hashes its name and fields alone (nothing samples it) */
    h = voxel_digest(h, vd, offsetof(VoxelData, given));
    h = voxel_digest(h, &d, sizeof(d));
  }
  return h;
}

/* Whether voxel datablock i is named by a Voxel Data texture or a volume object. */
static int voxel_used(const RE_Scene *scene, int i)
{
  const char *name = SCENE_VOXELS(scene)[i].name;
  for (int t = 0; t < scene->lists[RE_DATA_TEXTURE].count; t++) {
    const Tex *tex = &SCENE_TEXTURES(scene)[t];
    if (tex->type == TEX_VOXEL && strcmp(tex->voxels, name) == 0) return 1;
  }
  for (int o = 0; o < scene->lists[RE_DATA_OBJECT].count; o++) {
    if (SCENE_OBJECTS(scene)[o].volume_id == i) return 1;
  }
  return 0;
}

void voxel_scene_usage(const RE_Scene *scene, uint64_t *r_grids, uint64_t *r_bytes)
{
  *r_grids = *r_bytes = 0;
  for (int i = 0; i < scene->lists[RE_DATA_VOXEL].count; i++) {
    const VoxelData *vd = &SCENE_VOXELS(scene)[i];
    const VoxelGrid *g = vox_fmt_given(vd->src.file_format) ? vd->given : vd->loaded;
    if (!g || !voxel_used(scene, i)) continue;
    (*r_grids)++;
    *r_bytes += g->bytes;
  }
}

/* ------------------------------------------------- box meshes, resolving */

/* The box [-1, 1]^3 through g's box matrix as a closed mesh (outward
 * counter-clockwise triangles, material slot 0, texture space its bounds = the box). */
static int box_mesh(Mesh *me, const char *name, const VoxelGrid *g)
{
  static const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                  {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  memset(me, 0, sizeof(*me));
  snprintf(me->name, sizeof(me->name), "%s", name);
  me->auto_texspace = 1;
  me->co = malloc(sizeof(float) * 24);
  me->tris = malloc(sizeof(int) * 36);
  me->mat_index = calloc(12, sizeof(int));
  if (!me->co || !me->tris || !me->mat_index) return 0;
  me->totvert = 8, me->tottri = 12;
  for (int v = 0; v < 8; v++) {
    const float p[3] = {(v & 1) ? 1.0f : -1.0f, (v & 2) ? 1.0f : -1.0f, (v & 4) ? 1.0f : -1.0f};
    for (int k = 0; k < 3; k++)
      me->co[3 * v + k] = g->box[k][0] * p[0] + g->box[k][1] * p[1] + g->box[k][2] * p[2] + g->box[k][3];
  }
  for (int q = 0; q < 6; q++) {
    const int *c = quads[q], t[6] = {c[0], c[1], c[2], c[0], c[2], c[3]};
    memcpy(&me->tris[6 * q], t, sizeof(t));
  }
  return 1;
}

/* Object o's volume: its first material a Cloud (the render gives it the
 * grid as its first Alpha slot: render_volume.c), its grid loaded and its
 * box mesh added past the scene's meshes. */
static RE_StatusCode volume_object(RE_Scene *scene, Object *ob)
{
  const int m = ob->material_ids[0];
  if (m < 0 || SCENE_MATERIALS(scene)[m].type != MA_TYPE_CLOUD)
    return scene_error(scene, RE_ERROR_SCENE,
                       "object '%s': field 'volume' needs a Cloud material in its first "
                       "material slot (%s%s%s is not one): the grid is that Cloud's Alpha",
                       ob->name, m < 0 ? "the default material" : "material '",
                       m < 0 ? "" : SCENE_MATERIALS(scene)[m].name, m < 0 ? "" : "'");
  float imat[4][4]; /* scene_resolve accepts a singular matrix on objects without a mesh */
  if (!mat4_invert(imat, ob->matrix))
    return scene_error(scene, RE_ERROR_SCENE,
                       "object '%s': field 'matrix' is singular (zero scale on an axis?)",
                       ob->name);
  const VoxelGrid *g = voxel_scene_grid(scene, ob->volume_id);
  if (!g) {
    char why[sizeof(scene->error)];
    memcpy(why, scene->error, sizeof(why));
    return scene_error(scene, scene->error_status, "object '%s': field 'volume': %s", ob->name,
                       why);
  }
  DataList *list = &scene->lists[RE_DATA_MESH];
  const int at = list->count + scene->volume_meshes;
  if (at >= list->capacity) {
    const int cap = list->capacity ? 2 * list->capacity : 8;
    void *items = realloc(list->items, (size_t)cap * sizeof(Mesh));
    if (!items) return scene_error(scene, RE_ERROR_NOMEM, "out of memory: object '%s'", ob->name);
    list->items = items;
    list->capacity = cap;
  }
  Mesh *me = &SCENE_MESHES(scene)[at];
  scene->volume_meshes++;
  if (!box_mesh(me, SCENE_VOXELS(scene)[ob->volume_id].name, g))
    return scene_error(scene, RE_ERROR_NOMEM, "out of memory: object '%s'", ob->name);
  if (ob->mesh_id >= 0)
    scene_warning(scene, "object '%s': field 'volume' is set, so its mesh '%s' is not used",
                  ob->name, ob->mesh);
  ob->mesh_id = at;
  return RE_OK;
}

RE_StatusCode voxel_scene_resolve(RE_Scene *scene)
{
  scene_drop_volume_meshes(scene);
  for (int t = 0; t < scene->lists[RE_DATA_TEXTURE].count; t++) {
    const Tex *tex = &SCENE_TEXTURES(scene)[t];
    if (!tex->voxels[0]) continue;
    const int id = RE_scene_find(scene, RE_DATA_VOXEL, tex->voxels);
    if (id < 0)
      return scene_error(scene, RE_ERROR_SCENE,
                         "texture '%s': field 'voxels' names '%s', which is not a voxels "
                         "datablock of the scene", tex->name, tex->voxels);
    if (tex->type == TEX_VOXEL && !voxel_scene_grid(scene, id)) {
      char why[sizeof(scene->error)];
      memcpy(why, scene->error, sizeof(why));
      return scene_error(scene, scene->error_status, "texture '%s': field 'voxels': %s",
                         tex->name, why);
    }
  }
  for (int o = 0; o < scene->lists[RE_DATA_OBJECT].count; o++) {
    Object *ob = &SCENE_OBJECTS(scene)[o];
    ob->volume_id = ob->volume[0] ? RE_scene_find(scene, RE_DATA_VOXEL, ob->volume) : -1;
    if (ob->volume[0] && ob->volume_id < 0)
      return scene_error(scene, RE_ERROR_SCENE,
                         "object '%s': field 'volume' names '%s', which is not a voxels "
                         "datablock of the scene", ob->name, ob->volume);
    if (ob->volume_id >= 0) {
      const RE_StatusCode st = volume_object(scene, ob);
      if (st != RE_OK) return st;
    }
  }
  return RE_OK;
}
