/* SPDX-License-Identifier: GPL-2.0-or-later
 * Field tables: the name, kind, place, default and range of every field of
 * every datablock type.  RE_scene_set_* / get_*, the scene file reader and
 * writer, and the field introspection all walk these tables, so a field is
 * declared once, here, and nowhere else. */
#ifndef PROPS_H
#define PROPS_H

#include <stddef.h>

#include "RE_types.h"

typedef enum PropKind {
  PROP_FLOAT,  /* float */
  PROP_INT,    /* int */
  PROP_BOOL,   /* int 0/1 */
  PROP_ENUM,   /* int index into `items` */
  PROP_VEC3,   /* float[3] */
  PROP_COLOR,  /* float[3], >= 0 */
  PROP_MATRIX, /* float[4][4] row-major */
  PROP_REF,    /* char[RE_MAX_NAME]: name of a datablock of `ref_type` */
  PROP_FLOATS, /* float[array_len], with the number in use in the int at count_offset */
  PROP_STRING, /* char[array_len]: a text such as a file path */
} PropKind;

typedef struct PropDef {
  const char *name;
  PropKind kind;
  size_t offset;      /* offset of the value in the datablock struct */
  double def[3];      /* default (all three used by VEC3/COLOR) */
  double min, max;    /* valid range of scalars and vector components */
  const char *const *items; /* PROP_ENUM: NULL-terminated item names */
  RE_DataType ref_type;     /* PROP_REF */
  const char *doc;    /* one line, with the unit */
  int array_len;       /* PROP_FLOATS: capacity in floats; PROP_STRING: in bytes, with the NUL */
  size_t count_offset; /* PROP_FLOATS: offset of the int holding the count in use */
} PropDef;

typedef struct PropTable {
  RE_DataType type;
  const char *name; /* JSON key of the list or object */
  size_t size;      /* sizeof the datablock struct */
  const PropDef *defs;
  int count;
} PropTable;

/* The table of `type` (never NULL for a valid type). */
const PropTable *prop_table(RE_DataType type);
/* The field `name` of `table`, or NULL. */
const PropDef *prop_find(const PropTable *table, const char *name);
/* Write every field's default into `data` (a struct of table->size bytes). */
void prop_init_defaults(const PropTable *table, void *data);

/* Tables defined per module (props_*.c). */
extern const PropTable prop_table_settings, prop_table_camera, prop_table_world,
    prop_table_texture, prop_table_material, prop_table_mtex, prop_table_mesh,
    prop_table_object, prop_table_lamp, prop_table_image, prop_table_voxel;

#define PROP_INF 1e30
#define PROP_COUNT(a) ((int)(sizeof(a) / sizeof((a)[0])))

#endif
