/* SPDX-License-Identifier: GPL-2.0-or-later
 * The scene container behind RE_Scene. */
#ifndef SCENE_H
#define SCENE_H

#include <stdarg.h>

#include "RE_scene.h"
#include "render_types.h"

/* A growable array of datablocks of one type. */
typedef struct DataList {
  void *items; /* count * table->size bytes */
  int count, capacity;
} DataList;

struct RE_Scene {
  RenderSettings settings;
  Camera camera;
  World world;
  DataList lists[RE_DATA_TYPES]; /* TEXTURE, MATERIAL, MESH, OBJECT, LAMP, IMAGE, VOXEL */
  /* the box meshes of volume objects (scene_resolve, voxel_scene.c): kept in the
   * mesh list's spare room past its count, so SCENE_MESHES(s)[ob->mesh_id]
   * reaches them while the API, the scene file and RE_scene_count do not */
  int volume_meshes;
  char error[1024];
  RE_StatusCode error_status; /* of the failure in error (RE_OK: none) */
  char **warnings;
  int totwarning;
};

/* Pointer to datablock `id` of `type` (MTEX: slot of a material), or NULL. */
void *scene_data(const RE_Scene *scene, RE_DataType type, int id);
#define SCENE_TEXTURES(s) ((Tex *)(s)->lists[RE_DATA_TEXTURE].items)
#define SCENE_MATERIALS(s) ((Material *)(s)->lists[RE_DATA_MATERIAL].items)
#define SCENE_MESHES(s) ((Mesh *)(s)->lists[RE_DATA_MESH].items)
#define SCENE_OBJECTS(s) ((Object *)(s)->lists[RE_DATA_OBJECT].items)
#define SCENE_LAMPS(s) ((Lamp *)(s)->lists[RE_DATA_LAMP].items)
#define SCENE_IMAGES(s) ((Image *)(s)->lists[RE_DATA_IMAGE].items)
#define SCENE_VOXELS(s) ((VoxelData *)(s)->lists[RE_DATA_VOXEL].items)

/* Set the scene's error message (printf style); returns `code`. */
RE_StatusCode scene_error(RE_Scene *scene, RE_StatusCode code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
/* Add a warning (printf style); identical warnings are kept once. */
void scene_warning(RE_Scene *scene, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

/* Free the box meshes of volume objects (RE_scene_add of a mesh, RE_scene_free,
 * and each resolve, which makes them again: voxel_scene.c). */
void scene_drop_volume_meshes(RE_Scene *scene);

/* Resolve references and compute derived fields (object inverse matrices,
 * texture spaces).  Called by RE_scene_validate. */
RE_StatusCode scene_resolve(RE_Scene *scene);

/* Small matrix helpers (row-major 4x4, as the scene stores them). */
int mat4_invert(float r[4][4], const float m[4][4]); /* 0 if singular */
/* r = m p (the point: with m's translation) and r = m d (a direction: without);
 * inline, as camera rays and shading call them per sample; r may alias p / d. */
static inline void mat4_mul_point(float r[3], const float m[4][4], const float p[3])
{
  const float t0 = m[0][0] * p[0] + m[0][1] * p[1] + m[0][2] * p[2] + m[0][3];
  const float t1 = m[1][0] * p[0] + m[1][1] * p[1] + m[1][2] * p[2] + m[1][3];
  const float t2 = m[2][0] * p[0] + m[2][1] * p[1] + m[2][2] * p[2] + m[2][3];
  r[0] = t0, r[1] = t1, r[2] = t2;
}
static inline void mat4_mul_dir(float r[3], const float m[4][4], const float d[3])
{
  const float t0 = m[0][0] * d[0] + m[0][1] * d[1] + m[0][2] * d[2];
  const float t1 = m[1][0] * d[0] + m[1][1] * d[1] + m[1][2] * d[2];
  const float t2 = m[2][0] * d[0] + m[2][1] * d[1] + m[2][2] * d[2];
  r[0] = t0, r[1] = t1, r[2] = t2;
}

#endif
