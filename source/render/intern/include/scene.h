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
  DataList lists[RE_DATA_TYPES]; /* TEXTURE, MATERIAL, MESH, OBJECT, LAMP */
  char error[1024];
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

/* Set the scene's error message (printf style); returns `code`. */
RE_StatusCode scene_error(RE_Scene *scene, RE_StatusCode code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
/* Add a warning (printf style); identical warnings are kept once. */
void scene_warning(RE_Scene *scene, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

/* Resolve references and compute derived fields (object inverse matrices,
 * texture spaces).  Called by RE_scene_validate. */
RE_StatusCode scene_resolve(RE_Scene *scene);

/* Small matrix helpers (row-major 4x4, as the scene stores them). */
int mat4_invert(float r[4][4], const float m[4][4]); /* 0 if singular */
void mat4_mul_point(float r[3], const float m[4][4], const float p[3]);
void mat4_mul_dir(float r[3], const float m[4][4], const float d[3]);

#endif
