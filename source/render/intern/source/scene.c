/* SPDX-License-Identifier: GPL-2.0-or-later
 * RE_Scene: datablocks, field setters through the property tables, mesh
 * geometry, errors and warnings. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "props.h"
#include "scene.h"
#include "voxel_grid.h"

static const char *const type_names[RE_DATA_TYPES] = {
    "settings", "camera", "world", "textures", "materials", "mtex", "meshes", "objects", "lamps",
    "images", "voxels"};

const char *RE_data_type_name(RE_DataType type)
{
  return (type >= 0 && type < RE_DATA_TYPES) ? type_names[type] : NULL;
}

static int is_list_type(RE_DataType t)
{
  return t == RE_DATA_TEXTURE || t == RE_DATA_MATERIAL || t == RE_DATA_MESH ||
         t == RE_DATA_OBJECT || t == RE_DATA_LAMP || t == RE_DATA_IMAGE ||
         t == RE_DATA_VOXEL;
}

RE_Scene *RE_scene_new(void)
{
  RE_Scene *scene = calloc(1, sizeof(*scene));
  if (!scene) return NULL;
  prop_init_defaults(&prop_table_settings, &scene->settings);
  prop_init_defaults(&prop_table_camera, &scene->camera);
  prop_init_defaults(&prop_table_world, &scene->world);
  return scene;
}

static void mesh_free_data(Mesh *me)
{
  free(me->co);
  free(me->tris);
  free(me->mat_index);
  me->co = NULL;
  me->tris = me->mat_index = NULL;
  me->totvert = me->tottri = 0;
}

void scene_drop_volume_meshes(RE_Scene *scene)
{
  Mesh *meshes = SCENE_MESHES(scene);
  const int n = scene->lists[RE_DATA_MESH].count;
  for (int i = n; i < n + scene->volume_meshes; i++) mesh_free_data(&meshes[i]);
  scene->volume_meshes = 0;
}

void RE_scene_free(RE_Scene *scene)
{
  if (!scene) return;
  Mesh *meshes = SCENE_MESHES(scene);
  for (int i = 0; i < scene->lists[RE_DATA_MESH].count; i++) mesh_free_data(&meshes[i]);
  Image *images = SCENE_IMAGES(scene);
  for (int i = 0; i < scene->lists[RE_DATA_IMAGE].count; i++) free(images[i].pixels);
  scene_drop_volume_meshes(scene);
  VoxelData *voxels = SCENE_VOXELS(scene);
  for (int i = 0; i < scene->lists[RE_DATA_VOXEL].count; i++) {
    voxel_grid_free(voxels[i].given);
    voxel_grid_free(voxels[i].loaded);
  }
  for (int t = 0; t < RE_DATA_TYPES; t++) free(scene->lists[t].items);
  for (int i = 0; i < scene->totwarning; i++) free(scene->warnings[i]);
  free(scene->warnings);
  free(scene);
}

RE_StatusCode scene_error(RE_Scene *scene, RE_StatusCode code, const char *fmt, ...)
{
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(scene->error, sizeof(scene->error), fmt, ap);
  va_end(ap);
  scene->error_status = code;
  return code;
}

void scene_warning(RE_Scene *scene, const char *fmt, ...)
{
  char buf[1024];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(buf, sizeof(buf), fmt, ap);
  va_end(ap);
  for (int i = 0; i < scene->totwarning; i++) {
    if (strcmp(scene->warnings[i], buf) == 0) return;
  }
  char **w = realloc(scene->warnings, sizeof(char *) * (scene->totwarning + 1));
  if (!w) return;
  scene->warnings = w;
  w[scene->totwarning] = strdup(buf);
  if (w[scene->totwarning]) scene->totwarning++;
}

const char *RE_scene_error(const RE_Scene *scene) { return scene ? scene->error : ""; }
RE_StatusCode RE_scene_error_status(const RE_Scene *scene)
{
  return scene ? scene->error_status : RE_ERROR_ARGUMENT;
}
int RE_scene_warning_count(const RE_Scene *scene) { return scene ? scene->totwarning : 0; }
const char *RE_scene_warning(const RE_Scene *scene, int index)
{
  return (scene && index >= 0 && index < scene->totwarning) ? scene->warnings[index] : NULL;
}

void *scene_data(const RE_Scene *scene, RE_DataType type, int id)
{
  switch (type) {
    case RE_DATA_SETTINGS: return id == 0 ? (void *)&scene->settings : NULL;
    case RE_DATA_CAMERA: return id == 0 ? (void *)&scene->camera : NULL;
    case RE_DATA_WORLD: return id == 0 ? (void *)&scene->world : NULL;
    case RE_DATA_MTEX: {
      int m = id / RE_MAX_MTEX;
      if (id < 0 || m >= scene->lists[RE_DATA_MATERIAL].count) return NULL;
      return &SCENE_MATERIALS(scene)[m].mtex[id % RE_MAX_MTEX];
    }
    default:
      if (!is_list_type(type) || id < 0 || id >= scene->lists[type].count) return NULL;
      return (char *)scene->lists[type].items + (size_t)id * prop_table(type)->size;
  }
}

int RE_scene_count(const RE_Scene *scene, RE_DataType type)
{
  if (type == RE_DATA_SETTINGS || type == RE_DATA_CAMERA || type == RE_DATA_WORLD) return 1;
  if (type == RE_DATA_MTEX) return scene->lists[RE_DATA_MATERIAL].count * RE_MAX_MTEX;
  return is_list_type(type) ? scene->lists[type].count : 0;
}

const char *RE_scene_name(const RE_Scene *scene, RE_DataType type, int id)
{
  static const char *const single[] = {"Settings", "Camera", "World"};
  if (!scene_data(scene, type, id)) return NULL;
  if (type <= RE_DATA_WORLD) return single[type];
  if (type == RE_DATA_MTEX) return SCENE_MATERIALS(scene)[id / RE_MAX_MTEX].name;
  /* every list datablock starts with its name */
  return (const char *)scene_data(scene, type, id);
}

/* The datablock's name for messages: "material 'Cloud' texture slot 2". */
static void describe(const RE_Scene *scene, RE_DataType type, int id, char *buf, size_t len)
{
  static const char *const single[] = {"render settings", "camera", "world", "texture",
                                       "material", "texture slot", "mesh", "object", "lamp",
                                       "image", "voxels"};
  if (type == RE_DATA_MTEX) {
    snprintf(buf, len, "material '%s' texture slot %d",
             SCENE_MATERIALS(scene)[id / RE_MAX_MTEX].name, id % RE_MAX_MTEX);
  }
  else if (type <= RE_DATA_WORLD) {
    snprintf(buf, len, "%s", single[type]);
  }
  else {
    snprintf(buf, len, "%s '%s'", single[type], RE_scene_name(scene, type, id));
  }
}

int RE_scene_find(const RE_Scene *scene, RE_DataType type, const char *name)
{
  if (!scene || !name || !is_list_type(type)) return -1;
  for (int i = 0; i < scene->lists[type].count; i++) {
    if (strcmp((const char *)scene_data(scene, type, i), name) == 0) return i;
  }
  return -1;
}

int RE_scene_add(RE_Scene *scene, RE_DataType type, const char *name)
{
  if (!is_list_type(type)) {
    scene_error(scene, RE_ERROR_ARGUMENT, "cannot add a datablock of type %d", (int)type);
    return -1;
  }
  const char *tname = type_names[type];
  if (!name || !name[0] || strlen(name) >= RE_MAX_NAME) {
    scene_error(scene, RE_ERROR_ARGUMENT, "%s: name must be 1 to %d bytes", tname,
                RE_MAX_NAME - 1);
    return -1;
  }
  if (RE_scene_find(scene, type, name) >= 0) {
    scene_error(scene, RE_ERROR_ARGUMENT, "%s: the name '%s' is used twice", tname, name);
    return -1;
  }
  const PropTable *table = prop_table(type);
  DataList *list = &scene->lists[type];
  if (type == RE_DATA_MESH) scene_drop_volume_meshes(scene); /* they live past the count */
  if (list->count == list->capacity) {
    int cap = list->capacity ? list->capacity * 2 : 8;
    void *items = realloc(list->items, (size_t)cap * table->size);
    if (!items) {
      scene_error(scene, RE_ERROR_NOMEM, "out of memory adding %s '%s'", tname, name);
      return -1;
    }
    list->items = items;
    list->capacity = cap;
  }
  void *data = (char *)list->items + (size_t)list->count * table->size;
  prop_init_defaults(table, data);
  strcpy((char *)data, name);
  if (type == RE_DATA_MATERIAL) {
    Material *ma = data;
    for (int s = 0; s < RE_MAX_MTEX; s++) prop_init_defaults(&prop_table_mtex, &ma->mtex[s]);
  }
  return list->count++;
}

/* Find the field, or set the error. */
static const PropDef *lookup(RE_Scene *scene, RE_DataType type, int id, const char *field,
                             void **r_data)
{
  const PropTable *table = prop_table(type);
  if (!table) {
    scene_error(scene, RE_ERROR_ARGUMENT, "unknown datablock type %d", (int)type);
    return NULL;
  }
  *r_data = scene_data(scene, type, id);
  if (!*r_data) {
    scene_error(scene, RE_ERROR_ARGUMENT, "%s: no datablock with id %d", table->name, id);
    return NULL;
  }
  const PropDef *def = field ? prop_find(table, field) : NULL;
  if (!def) {
    char who[160];
    describe(scene, type, id, who, sizeof(who));
    scene_error(scene, RE_ERROR_ARGUMENT, "%s: unknown field '%s'", who, field ? field : "");
  }
  return def;
}

static RE_StatusCode bad_value(RE_Scene *scene, RE_DataType type, int id, const PropDef *d,
                               const char *fmt, double v)
{
  char who[160], what[256];
  describe(scene, type, id, who, sizeof(who));
  snprintf(what, sizeof(what), fmt, v, d->min, d->max);
  return scene_error(scene, RE_ERROR_ARGUMENT, "%s: field '%s' %s", who, d->name, what);
}

RE_StatusCode RE_scene_set_float(RE_Scene *scene, RE_DataType type, int id, const char *field,
                                 double value)
{
  void *data;
  const PropDef *d = lookup(scene, type, id, field, &data);
  if (!d) return RE_ERROR_ARGUMENT;
  char *p = (char *)data + d->offset;
  if (!isfinite(value)) return bad_value(scene, type, id, d, "is not a finite number (%g)", value);
  switch (d->kind) {
    case PROP_FLOAT: {
      /* fields are floats: compared as the float stored, so a client that
       * keeps float32 (Blender) may pass a bound as it rounds */
      const float f = (float)value;
      if (!isfinite(f)) return bad_value(scene, type, id, d, "= %g is too large for a float", value);
      if (f < (float)d->min || f > (float)d->max)
        return bad_value(scene, type, id, d, "= %g is outside %g .. %g", value);
      *(float *)p = f;
      return RE_OK;
    }
    case PROP_INT:
    case PROP_BOOL:
    case PROP_ENUM: {
      double lo = d->min, hi = d->max;
      if (d->kind == PROP_ENUM) {
        int n = 0;
        while (d->items[n]) n++;
        lo = 0;
        hi = n - 1;
      }
      if (value != floor(value))
        return bad_value(scene, type, id, d, "= %g is not a whole number", value);
      if (value < lo || value > hi) {
        char who[160];
        describe(scene, type, id, who, sizeof(who));
        return scene_error(scene, RE_ERROR_ARGUMENT, "%s: field '%s' = %g is outside %g .. %g",
                           who, d->name, value, lo, hi);
      }
      *(int *)p = (int)value;
      return RE_OK;
    }
    default: {
      char who[160];
      describe(scene, type, id, who, sizeof(who));
      return scene_error(scene, RE_ERROR_ARGUMENT, "%s: field '%s' is not a number", who,
                         d->name);
    }
  }
}

RE_StatusCode RE_scene_set_string(RE_Scene *scene, RE_DataType type, int id, const char *field,
                                  const char *value)
{
  void *data;
  const PropDef *d = lookup(scene, type, id, field, &data);
  if (!d) return RE_ERROR_ARGUMENT;
  char who[160];
  describe(scene, type, id, who, sizeof(who));
  char *p = (char *)data + d->offset;
  if (!value) value = "";
  if (d->kind == PROP_ENUM) {
    for (int i = 0; d->items[i]; i++) {
      if (strcmp(d->items[i], value) == 0) {
        *(int *)p = i;
        return RE_OK;
      }
    }
    char list[512] = "";
    for (int i = 0; d->items[i]; i++) {
      strncat(list, i ? ", " : "", sizeof(list) - strlen(list) - 1);
      strncat(list, d->items[i], sizeof(list) - strlen(list) - 1);
    }
    return scene_error(scene, RE_ERROR_ARGUMENT, "%s: field '%s' = '%s' is not one of %s", who,
                       d->name, value, list);
  }
  if (d->kind == PROP_STRING) {
    if (strlen(value) >= (size_t)d->array_len)
      return scene_error(scene, RE_ERROR_ARGUMENT, "%s: field '%s': longer than %d bytes",
                         who, d->name, d->array_len - 1);
    strcpy(p, value);
    return RE_OK;
  }
  if (d->kind == PROP_REF) {
    if (strlen(value) >= RE_MAX_NAME)
      return scene_error(scene, RE_ERROR_ARGUMENT, "%s: field '%s': name longer than %d bytes",
                         who, d->name, RE_MAX_NAME - 1);
    strcpy(p, value);
    return RE_OK;
  }
  return scene_error(scene, RE_ERROR_ARGUMENT, "%s: field '%s' does not take a string", who,
                     d->name);
}

RE_StatusCode RE_scene_set_floatv(RE_Scene *scene, RE_DataType type, int id, const char *field,
                                  const float *values, int count)
{
  void *data;
  const PropDef *d = lookup(scene, type, id, field, &data);
  if (!d) return RE_ERROR_ARGUMENT;
  char who[160];
  describe(scene, type, id, who, sizeof(who));
  int want = d->kind == PROP_MATRIX ? 16 : (d->kind == PROP_VEC3 || d->kind == PROP_COLOR) ? 3 : -1;
  if (d->kind == PROP_FLOATS) want = (count >= 0 && count <= d->array_len) ? count : d->array_len;
  if (want < 0)
    return scene_error(scene, RE_ERROR_ARGUMENT, "%s: field '%s' is not a vector", who, d->name);
  if (count != want || (!values && count))
    return scene_error(scene, RE_ERROR_ARGUMENT, "%s: field '%s' needs %d numbers, got %d", who,
                       d->name, want, count);
  for (int i = 0; i < count; i++) {
    if (!isfinite(values[i]))
      return scene_error(scene, RE_ERROR_ARGUMENT, "%s: field '%s'[%d] is not finite", who,
                         d->name, i);
    if (values[i] < d->min || values[i] > d->max)
      return scene_error(scene, RE_ERROR_ARGUMENT, "%s: field '%s'[%d] = %g is outside %g .. %g",
                         who, d->name, i, values[i], d->min, d->max);
  }
  if (count) memcpy((char *)data + d->offset, values, sizeof(float) * count);
  if (d->kind == PROP_FLOATS) *(int *)((char *)data + d->count_offset) = count;
  return RE_OK;
}

RE_StatusCode RE_scene_get_float(const RE_Scene *scene, RE_DataType type, int id,
                                 const char *field, double *r_value)
{
  void *data;
  const PropDef *d = lookup((RE_Scene *)scene, type, id, field, &data);
  if (!d) return RE_ERROR_ARGUMENT;
  const char *p = (const char *)data + d->offset;
  switch (d->kind) {
    case PROP_FLOAT: *r_value = *(const float *)p; return RE_OK;
    case PROP_INT:
    case PROP_BOOL:
    case PROP_ENUM: *r_value = *(const int *)p; return RE_OK;
    default: return RE_ERROR_ARGUMENT;
  }
}

const char *RE_scene_get_string(const RE_Scene *scene, RE_DataType type, int id,
                                const char *field)
{
  void *data;
  const PropDef *d = lookup((RE_Scene *)scene, type, id, field, &data);
  if (!d) return NULL;
  const char *p = (const char *)data + d->offset;
  if (d->kind == PROP_ENUM) return d->items[*(const int *)p];
  if (d->kind == PROP_REF || d->kind == PROP_STRING) return p;
  return NULL;
}

RE_StatusCode RE_scene_get_floatv(const RE_Scene *scene, RE_DataType type, int id,
                                  const char *field, float *r_values, int count)
{
  void *data;
  const PropDef *d = lookup((RE_Scene *)scene, type, id, field, &data);
  if (!d) return RE_ERROR_ARGUMENT;
  int want = d->kind == PROP_MATRIX ? 16 : (d->kind == PROP_VEC3 || d->kind == PROP_COLOR) ? 3 : -1;
  if (d->kind == PROP_FLOATS) want = *(const int *)((const char *)data + d->count_offset);
  if (want != count) return RE_ERROR_ARGUMENT;
  memcpy(r_values, (const char *)data + d->offset, sizeof(float) * count);
  return RE_OK;
}

RE_StatusCode RE_scene_set_mesh(RE_Scene *scene, int mesh, int totvert, const float *co,
                                int tottri, const int *tris, const int *mat_index)
{
  Mesh *me = scene_data(scene, RE_DATA_MESH, mesh);
  if (!me) return scene_error(scene, RE_ERROR_ARGUMENT, "meshes: no mesh with id %d", mesh);
  if (totvert < 0 || tottri < 0 || (totvert && !co) || (tottri && !tris))
    return scene_error(scene, RE_ERROR_ARGUMENT, "mesh '%s': bad vertex or triangle arrays",
                       me->name);
  for (int i = 0; i < totvert * 3; i++) {
    if (!isfinite(co[i]))
      return scene_error(scene, RE_ERROR_ARGUMENT,
                         "mesh '%s': field 'vertices'[%d] (vertex %d) is not finite", me->name, i,
                         i / 3);
  }
  for (int i = 0; i < tottri * 3; i++) {
    if (tris[i] < 0 || tris[i] >= totvert)
      return scene_error(scene, RE_ERROR_ARGUMENT,
                         "mesh '%s': field 'triangles'[%d] (triangle %d) = %d is not a vertex "
                         "index 0 .. %d",
                         me->name, i, i / 3, tris[i], totvert - 1);
  }
  if (mat_index) {
    for (int i = 0; i < tottri; i++) {
      if (mat_index[i] < 0 || mat_index[i] >= RE_MAX_OBJECT_MATERIALS)
        return scene_error(scene, RE_ERROR_ARGUMENT,
                           "mesh '%s': field 'material_index'[%d] = %d is outside 0 .. %d",
                           me->name, i, mat_index[i], RE_MAX_OBJECT_MATERIALS - 1);
    }
  }
  float *nco = malloc(sizeof(float) * 3 * (size_t)(totvert ? totvert : 1));
  int *ntris = malloc(sizeof(int) * 3 * (size_t)(tottri ? tottri : 1));
  int *nmat = malloc(sizeof(int) * (size_t)(tottri ? tottri : 1));
  if (!nco || !ntris || !nmat) {
    free(nco);
    free(ntris);
    free(nmat);
    return scene_error(scene, RE_ERROR_NOMEM, "mesh '%s': out of memory", me->name);
  }
  memcpy(nco, co, sizeof(float) * 3 * (size_t)totvert);
  memcpy(ntris, tris, sizeof(int) * 3 * (size_t)tottri);
  if (mat_index) memcpy(nmat, mat_index, sizeof(int) * (size_t)tottri);
  else memset(nmat, 0, sizeof(int) * (size_t)tottri);
  mesh_free_data(me);
  me->co = nco;
  me->tris = ntris;
  me->mat_index = nmat;
  me->totvert = totvert;
  me->tottri = tottri;
  return RE_OK;
}

/* Largest image side accepted, in pixels (Blender's own limit is 65536). */
#define IMAGE_MAX_SIDE 65536

RE_StatusCode RE_scene_set_image(RE_Scene *scene, int image, int width, int height,
                                 int channels, const float *pixels, int premultiplied)
{
  Image *ima = scene_data(scene, RE_DATA_IMAGE, image);
  if (!ima) return scene_error(scene, RE_ERROR_ARGUMENT, "images: no image with id %d", image);
  if (width < 1 || height < 1 || width > IMAGE_MAX_SIDE || height > IMAGE_MAX_SIDE)
    return scene_error(scene, RE_ERROR_ARGUMENT,
                       "image '%s': size %d x %d is outside 1 .. %d pixels a side", ima->name,
                       width, height, IMAGE_MAX_SIDE);
  if (channels != 1 && channels != 3 && channels != 4)
    return scene_error(scene, RE_ERROR_ARGUMENT,
                       "image '%s': %d channels (1, 3 or 4 are taken)", ima->name, channels);
  if (!pixels) return scene_error(scene, RE_ERROR_ARGUMENT, "image '%s': no pixels", ima->name);
  const size_t n = (size_t)width * (size_t)height;
  for (size_t i = 0; i < n * (size_t)channels; i++) {
    if (!isfinite(pixels[i]))
      return scene_error(scene, RE_ERROR_ARGUMENT,
                         "image '%s': field 'pixels'[%zu] (pixel %zu, channel %zu) is not "
                         "finite",
                         ima->name, i, i / (size_t)channels, i % (size_t)channels);
  }
  float *px = malloc(sizeof(float) * 4 * n);
  if (!px) return scene_error(scene, RE_ERROR_NOMEM, "image '%s': out of memory", ima->name);
  for (size_t i = 0; i < n; i++) {
    const float *src = pixels + i * (size_t)channels;
    float *d = px + 4 * i;
    if (channels == 1) d[0] = d[1] = d[2] = d[3] = src[0]; /* as Blender's 1-channel buffers */
    else {
      d[0] = src[0], d[1] = src[1], d[2] = src[2];
      d[3] = channels == 4 ? src[3] : 1.0f;
    }
    /* straight pixels premultiplied as Blender's byte buffers are when sampled */
    if (!premultiplied && channels != 1) d[0] *= d[3], d[1] *= d[3], d[2] *= d[3];
  }
  free(ima->pixels);
  ima->pixels = px;
  ima->width = width;
  ima->height = height;
  return RE_OK;
}

RE_StatusCode RE_scene_get_image(const RE_Scene *scene, int image, int *r_width, int *r_height,
                                 const float **r_pixels)
{
  const Image *ima = scene_data(scene, RE_DATA_IMAGE, image);
  if (!ima) return RE_ERROR_ARGUMENT;
  *r_width = ima->width;
  *r_height = ima->height;
  *r_pixels = ima->pixels;
  return RE_OK;
}

RE_StatusCode RE_scene_get_mesh(const RE_Scene *scene, int mesh, int *r_totvert,
                                const float **r_co, int *r_tottri, const int **r_tris,
                                const int **r_mat_index)
{
  const Mesh *me = scene_data(scene, RE_DATA_MESH, mesh);
  if (!me) return RE_ERROR_ARGUMENT;
  *r_totvert = me->totvert;
  *r_co = me->co;
  *r_tottri = me->tottri;
  *r_tris = me->tris;
  if (r_mat_index) *r_mat_index = me->mat_index;
  return RE_OK;
}

RE_StatusCode RE_scene_set_object_materials(RE_Scene *scene, int object, int count,
                                            const char *const *names)
{
  Object *ob = scene_data(scene, RE_DATA_OBJECT, object);
  if (!ob) return scene_error(scene, RE_ERROR_ARGUMENT, "objects: no object with id %d", object);
  if (count < 0 || count > RE_MAX_OBJECT_MATERIALS)
    return scene_error(scene, RE_ERROR_ARGUMENT, "object '%s': field 'materials' has %d slots, "
                       "at most %d", ob->name, count, RE_MAX_OBJECT_MATERIALS);
  for (int i = 0; i < count; i++) {
    if (names[i] && strlen(names[i]) >= RE_MAX_NAME)
      return scene_error(scene, RE_ERROR_ARGUMENT, "object '%s': field 'materials'[%d]: name "
                         "too long", ob->name, i);
  }
  for (int i = 0; i < count; i++) strcpy(ob->materials[i], names[i] ? names[i] : "");
  ob->totmat = count;
  return RE_OK;
}

int RE_scene_get_object_material_count(const RE_Scene *scene, int object)
{
  const Object *ob = scene_data(scene, RE_DATA_OBJECT, object);
  return ob ? ob->totmat : 0;
}

const char *RE_scene_get_object_material(const RE_Scene *scene, int object, int slot)
{
  const Object *ob = scene_data(scene, RE_DATA_OBJECT, object);
  return (ob && slot >= 0 && slot < ob->totmat) ? ob->materials[slot] : NULL;
}

int RE_scene_field_count(RE_DataType type)
{
  const PropTable *t = prop_table(type);
  return t ? t->count : 0;
}

static const PropDef *field_at(RE_DataType type, int index)
{
  const PropTable *t = prop_table(type);
  return (t && index >= 0 && index < t->count) ? &t->defs[index] : NULL;
}

const char *RE_scene_field_name(RE_DataType type, int index)
{
  const PropDef *d = field_at(type, index);
  return d ? d->name : NULL;
}

const char *RE_scene_field_kind(RE_DataType type, int index)
{
  static const char *const kinds[] = {"float", "int", "bool", "enum", "vec3", "color", "matrix", "ref",
                                       "floats", "string"};
  const PropDef *d = field_at(type, index);
  return d ? kinds[d->kind] : NULL;
}

const char *RE_scene_field_doc(RE_DataType type, int index)
{
  const PropDef *d = field_at(type, index);
  return d ? d->doc : NULL;
}
