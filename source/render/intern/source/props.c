/* SPDX-License-Identifier: GPL-2.0-or-later
 * Field tables: lookup and defaults (see props.h). */
#include <string.h>

#include "RE_scene.h"
#include "props.h"

const PropTable *prop_table(RE_DataType type)
{
  switch (type) {
    case RE_DATA_SETTINGS: return &prop_table_settings;
    case RE_DATA_CAMERA: return &prop_table_camera;
    case RE_DATA_WORLD: return &prop_table_world;
    case RE_DATA_TEXTURE: return &prop_table_texture;
    case RE_DATA_MATERIAL: return &prop_table_material;
    case RE_DATA_MTEX: return &prop_table_mtex;
    case RE_DATA_MESH: return &prop_table_mesh;
    case RE_DATA_OBJECT: return &prop_table_object;
    case RE_DATA_LAMP: return &prop_table_lamp;
    case RE_DATA_IMAGE: return &prop_table_image;
    case RE_DATA_VOXEL: return &prop_table_voxel;
    default: return NULL;
  }
}

const PropDef *prop_find(const PropTable *table, const char *name)
{
  for (int i = 0; i < table->count; i++) {
    if (strcmp(table->defs[i].name, name) == 0) {
      return &table->defs[i];
    }
  }
  return NULL;
}

void prop_init_defaults(const PropTable *table, void *data)
{
  memset(data, 0, table->size);
  for (int i = 0; i < table->count; i++) {
    const PropDef *d = &table->defs[i];
    char *p = (char *)data + d->offset;
    switch (d->kind) {
      case PROP_FLOAT: *(float *)p = (float)d->def[0]; break;
      case PROP_INT:
      case PROP_BOOL:
      case PROP_ENUM: *(int *)p = (int)d->def[0]; break;
      case PROP_VEC3:
      case PROP_COLOR:
        for (int k = 0; k < 3; k++) ((float *)p)[k] = (float)d->def[k];
        break;
      case PROP_MATRIX:
        for (int k = 0; k < 16; k++) ((float *)p)[k] = (k % 5 == 0) ? 1.0f : 0.0f;
        break;
      case PROP_REF: ((char *)p)[0] = '\0'; break;
      case PROP_STRING: ((char *)p)[0] = '\0'; break;
      case PROP_FLOATS: *(int *)((char *)data + d->count_offset) = 0; break;
    }
  }
}

/* ---------------------------------------------------- introspection (RE_scene.h) */

static const PropDef *field_def(RE_DataType type, int index)
{
  const PropTable *t = prop_table(type);
  return (t && index >= 0 && index < t->count) ? &t->defs[index] : NULL;
}

int RE_scene_field_index(RE_DataType type, const char *name)
{
  const PropTable *t = prop_table(type);
  const PropDef *d = (t && name) ? prop_find(t, name) : NULL;
  return d ? (int)(d - t->defs) : -1;
}

int RE_scene_field_item_count(RE_DataType type, int index)
{
  const PropDef *d = field_def(type, index);
  int n = 0;
  if (d && d->kind == PROP_ENUM && d->items) {
    while (d->items[n]) n++;
  }
  return n;
}

const char *RE_scene_field_item(RE_DataType type, int index, int item)
{
  const int n = RE_scene_field_item_count(type, index);
  return (item >= 0 && item < n) ? field_def(type, index)->items[item] : NULL;
}

RE_StatusCode RE_scene_field_range(RE_DataType type, int index, double r_def[3], double *r_min,
                                   double *r_max)
{
  const PropDef *d = field_def(type, index);
  if (!d) return RE_ERROR_ARGUMENT;
  double lo = d->min, hi = d->max;
  if (d->kind == PROP_ENUM) lo = 0.0, hi = RE_scene_field_item_count(type, index) - 1;
  else if (d->kind == PROP_REF || d->kind == PROP_MATRIX || d->kind == PROP_STRING) lo = hi = 0.0;
  if (r_def) {
    const int vec = d->kind == PROP_VEC3 || d->kind == PROP_COLOR;
    const int scalar = vec || d->kind == PROP_FLOAT || d->kind == PROP_INT ||
                       d->kind == PROP_BOOL || d->kind == PROP_ENUM;
    for (int k = 0; k < 3; k++) r_def[k] = (scalar && (k == 0 || vec)) ? d->def[k] : 0.0;
  }
  if (r_min) *r_min = lo;
  if (r_max) *r_max = hi;
  return RE_OK;
}
