/* SPDX-License-Identifier: GPL-2.0-or-later
 * The scene file: JSON (jansson), one object per singleton datablock and one
 * list per datablock type, each field written by the property tables.  See
 * docs/scene_format.md.  Reading is strict about types and ranges (errors name
 * the JSON path and the field) and lenient about unknown keys (warnings). */
#include <jansson.h>
#include <math.h>
#include <png.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "RE_scenefile.h"
#include "props.h"
#include "scene.h"
#include "voxel_grid.h"

/* Digits written for a float: 9 significant digits round-trip any float. */
#define FLOAT_DIGITS 9

typedef struct Reader {
  RE_Scene *scene;
  char *err;
  int errlen;
  const char *path; /* the scene file (NULL: read from a string): image paths are relative to it */
} Reader;

static RE_StatusCode fail(Reader *r, RE_StatusCode code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static RE_StatusCode fail(Reader *r, RE_StatusCode code, const char *fmt, ...)
{
  va_list ap;
  va_start(ap, fmt);
  if (r->err && r->errlen > 0) vsnprintf(r->err, (size_t)r->errlen, fmt, ap);
  va_end(ap);
  return code;
}

static const char *kind_word(PropKind k)
{
  switch (k) {
    case PROP_FLOAT: return "a number";
    case PROP_INT: return "an integer";
    case PROP_BOOL: return "true or false";
    case PROP_ENUM: return "a string (enum item)";
    case PROP_VEC3:
    case PROP_COLOR: return "a list of 3 numbers";
    case PROP_MATRIX: return "a list of 4 rows of 4 numbers";
    case PROP_REF: return "a string (a datablock name)";
    case PROP_FLOATS: return "a list of numbers";
    case PROP_STRING: return "a string";
  }
  return "?";
}

/* Read the numbers of a JSON array (nested one level for matrices). */
static int read_numbers(const json_t *v, float *out, int cap, int nested)
{
  if (!json_is_array(v)) return -1;
  int n = 0;
  for (size_t i = 0; i < json_array_size(v); i++) {
    const json_t *e = json_array_get(v, i);
    if (nested) {
      if (!json_is_array(e) || json_array_size(e) != 4) return -1;
      for (size_t j = 0; j < 4; j++) {
        const json_t *x = json_array_get(e, j);
        if (!json_is_number(x) || n >= cap) return -1;
        out[n++] = (float)json_number_value(x);
      }
    }
    else {
      if (!json_is_number(e) || n >= cap) return -1;
      out[n++] = (float)json_number_value(e);
    }
  }
  return n;
}

/* A string field; a VOXEL's relative filepath is taken relative to the scene file's folder. */
static RE_StatusCode read_string_field(Reader *r, RE_DataType type, int id, const PropDef *d,
                                       const char *value)
{
  if (type == RE_DATA_VOXEL && !strcmp(d->name, "filepath") && value[0] && value[0] != '/' &&
      r->path && strchr(r->path, '/')) {
    char full[2 * RE_MAX_PATH];
    const int dir = (int)(strrchr(r->path, '/') - r->path);
    snprintf(full, sizeof(full), "%.*s/%s", dir, r->path, value);
    return RE_scene_set_string(r->scene, type, id, d->name, full);
  }
  return RE_scene_set_string(r->scene, type, id, d->name, value);
}

/* Set one field of datablock (type, id) from JSON value v at `path`. */
static RE_StatusCode read_field(Reader *r, RE_DataType type, int id, const PropDef *d,
                                const json_t *v, const char *path)
{
  RE_Scene *s = r->scene;
  RE_StatusCode st = RE_ERROR_ARGUMENT;
  switch (d->kind) {
    case PROP_FLOAT:
      if (json_is_number(v)) st = RE_scene_set_float(s, type, id, d->name, json_number_value(v));
      else goto wrong_type;
      break;
    case PROP_INT:
      if (json_is_integer(v)) st = RE_scene_set_float(s, type, id, d->name, (double)json_integer_value(v));
      else goto wrong_type;
      break;
    case PROP_BOOL:
      if (json_is_boolean(v)) st = RE_scene_set_float(s, type, id, d->name, json_is_true(v) ? 1 : 0);
      else goto wrong_type;
      break;
    case PROP_ENUM:
    case PROP_REF:
      if (json_is_string(v)) st = RE_scene_set_string(s, type, id, d->name, json_string_value(v));
      else goto wrong_type;
      break;
    case PROP_STRING:
      if (json_is_string(v)) st = read_string_field(r, type, id, d, json_string_value(v));
      else goto wrong_type;
      break;
    case PROP_VEC3:
    case PROP_COLOR:
    case PROP_MATRIX:
    case PROP_FLOATS: {
      const int cap = d->kind == PROP_MATRIX ? 16 : d->kind == PROP_FLOATS ? d->array_len : 3;
      float buf[1024];
      const int n = cap <= 1024 ? read_numbers(v, buf, cap, d->kind == PROP_MATRIX) : -1;
      if (n < 0 || (d->kind != PROP_FLOATS && n != cap)) goto wrong_type;
      st = RE_scene_set_floatv(s, type, id, d->name, buf, n);
      break;
    }
  }
  if (st != RE_OK) return fail(r, st, "%s: %s", path, RE_scene_error(s));
  return RE_OK;
wrong_type:
  return fail(r, RE_ERROR_ARGUMENT, "%s: field '%s' must be %s", path, d->name, kind_word(d->kind));
}

/* Keys handled outside the property tables. */
static int is_special_key(RE_DataType type, const char *key)
{
  if (strcmp(key, "name") == 0) return 1;
  if (type == RE_DATA_MATERIAL && strcmp(key, "mtex") == 0) return 1;
  if (type == RE_DATA_MESH &&
      (!strcmp(key, "vertices") || !strcmp(key, "triangles") || !strcmp(key, "material_index")))
    return 1;
  if (type == RE_DATA_OBJECT && strcmp(key, "materials") == 0) return 1;
  if (type == RE_DATA_VOXEL && (!strcmp(key, "values") || !strcmp(key, "size") ||
                                 !strcmp(key, "channels")))
    return 1;
  if (type == RE_DATA_IMAGE &&
      (!strcmp(key, "width") || !strcmp(key, "height") || !strcmp(key, "channels") ||
       !strcmp(key, "premultiplied") || !strcmp(key, "pixels") || !strcmp(key, "filepath")))
    return 1;
  return 0;
}

static RE_StatusCode read_fields(Reader *r, RE_DataType type, int id, const json_t *obj,
                                 const char *path)
{
  if (!json_is_object(obj)) return fail(r, RE_ERROR_ARGUMENT, "%s: must be a JSON object", path);
  const PropTable *table = prop_table(type);
  const char *key;
  json_t *v;
  json_object_foreach((json_t *)obj, key, v)
  {
    char fpath[512];
    snprintf(fpath, sizeof(fpath), "%s.%s", path, key);
    const PropDef *d = prop_find(table, key);
    if (!d) {
      if (!is_special_key(type, key))
        scene_warning(r->scene, "%s: unknown field '%s' ignored", fpath, key);
      continue;
    }
    RE_StatusCode st = read_field(r, type, id, d, v, fpath);
    if (st != RE_OK) return st;
  }
  return RE_OK;
}

static RE_StatusCode read_int_array(Reader *r, const json_t *v, const char *path, int **r_out,
                                    int *r_n)
{
  if (!json_is_array(v)) return fail(r, RE_ERROR_ARGUMENT, "%s: must be a list of integers", path);
  const size_t n = json_array_size(v);
  int *out = malloc(sizeof(int) * (n ? n : 1));
  if (!out) return fail(r, RE_ERROR_NOMEM, "%s: out of memory", path);
  for (size_t i = 0; i < n; i++) {
    const json_t *e = json_array_get(v, i);
    if (!json_is_integer(e) || json_integer_value(e) < -2147483647LL ||
        json_integer_value(e) > 2147483647LL) {
      free(out);
      return fail(r, RE_ERROR_ARGUMENT, "%s[%zu]: must be an integer", path, i);
    }
    out[i] = (int)json_integer_value(e);
  }
  *r_out = out;
  *r_n = (int)n;
  return RE_OK;
}

static RE_StatusCode read_mesh_geometry(Reader *r, int id, const json_t *obj, const char *path)
{
  const json_t *jv = json_object_get(obj, "vertices"), *jt = json_object_get(obj, "triangles"),
               *jm = json_object_get(obj, "material_index");
  char p[512];
  if (!jv || !jt) {
    return fail(r, RE_ERROR_ARGUMENT, "%s: a mesh needs 'vertices' and 'triangles'", path);
  }
  snprintf(p, sizeof(p), "%s.vertices", path);
  if (!json_is_array(jv) || json_array_size(jv) % 3)
    return fail(r, RE_ERROR_ARGUMENT, "%s: must be a list of 3 numbers per vertex", p);
  const size_t nv = json_array_size(jv);
  float *co = malloc(sizeof(float) * (nv ? nv : 1));
  int *tris = NULL, *mat = NULL, ntri = 0, nmat = 0;
  RE_StatusCode st = RE_OK;
  if (!co) return fail(r, RE_ERROR_NOMEM, "%s: out of memory", p);
  for (size_t i = 0; i < nv && st == RE_OK; i++) {
    const json_t *e = json_array_get(jv, i);
    if (!json_is_number(e)) st = fail(r, RE_ERROR_ARGUMENT, "%s[%zu]: must be a number", p, i);
    else co[i] = (float)json_number_value(e);
  }
  if (st == RE_OK) {
    snprintf(p, sizeof(p), "%s.triangles", path);
    st = read_int_array(r, jt, p, &tris, &ntri);
    if (st == RE_OK && ntri % 3)
      st = fail(r, RE_ERROR_ARGUMENT, "%s: must hold 3 vertex indices per triangle", p);
  }
  if (st == RE_OK && jm) {
    snprintf(p, sizeof(p), "%s.material_index", path);
    st = read_int_array(r, jm, p, &mat, &nmat);
    if (st == RE_OK && nmat != ntri / 3)
      st = fail(r, RE_ERROR_ARGUMENT, "%s: has %d entries for %d triangles", p, nmat, ntri / 3);
  }
  if (st == RE_OK) {
    st = RE_scene_set_mesh(r->scene, id, (int)(nv / 3), co, ntri / 3, tris, mat);
    if (st != RE_OK) st = fail(r, st, "%s: %s", path, RE_scene_error(r->scene));
  }
  free(co);
  free(tris);
  free(mat);
  return st;
}

static RE_StatusCode read_int_key(Reader *r, const json_t *obj, const char *key, int def, int lo,
                                  int hi, const char *path, int *r_v)
{
  const json_t *v = json_object_get(obj, key);
  if (!v) {
    *r_v = def;
    return RE_OK;
  }
  if (json_is_boolean(v)) {
    *r_v = json_is_true(v);
    return RE_OK;
  }
  if (!json_is_integer(v) || json_integer_value(v) < lo || json_integer_value(v) > hi)
    return fail(r, RE_ERROR_ARGUMENT, "%s.%s: must be an integer %d .. %d", path, key, lo, hi);
  *r_v = (int)json_integer_value(v);
  return RE_OK;
}

/* An image's pixels from a PNG file (libpng's simplified API: any PNG as 8-bit
 * straight RGBA), `file` relative to the scene file's folder; colorspace SRGB
 * unless the image says otherwise. */
static RE_StatusCode read_image_file(Reader *r, int id, const json_t *obj, const char *file,
                                     const char *path)
{
  char full[4096];
  const char *slash = r->path ? strrchr(r->path, '/') : NULL;
  if (file[0] != '/' && slash)
    snprintf(full, sizeof(full), "%.*s/%s", (int)(slash - r->path), r->path, file);
  else snprintf(full, sizeof(full), "%s", file);
  png_image img;
  memset(&img, 0, sizeof(img));
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&img, full))
    return fail(r, RE_ERROR_IO, "%s.filepath: cannot read '%s' as PNG (%s)", path, full,
                img.message);
  img.format = PNG_FORMAT_RGBA;
  const size_t w = img.width, h = img.height;
  unsigned char *buf = malloc(PNG_IMAGE_SIZE(img));
  float *px = malloc(sizeof(float) * 4 * (w ? w : 1) * (h ? h : 1));
  RE_StatusCode st = RE_OK;
  if (!buf || !px) st = fail(r, RE_ERROR_NOMEM, "%s.filepath: out of memory", path);
  else if (!png_image_finish_read(&img, NULL, buf, 0, NULL))
    st = fail(r, RE_ERROR_IO, "%s.filepath: cannot read '%s' (%s)", path, full, img.message);
  if (st == RE_OK) {
    for (size_t y = 0; y < h; y++) { /* PNG rows top first, the scene's bottom first */
      const unsigned char *src = buf + 4 * w * (h - 1 - y);
      for (size_t i = 0; i < 4 * w; i++) px[4 * w * y + i] = (float)src[i] * (1.0f / 255.0f);
    }
    if (!json_object_get(obj, "colorspace"))
      RE_scene_set_string(r->scene, RE_DATA_IMAGE, id, "colorspace", "SRGB");
    st = RE_scene_set_image(r->scene, id, (int)w, (int)h, 4, px, 0);
    if (st != RE_OK) st = fail(r, st, "%s: %s", path, RE_scene_error(r->scene));
  }
  else png_image_free(&img);
  free(buf);
  free(px);
  return st;
}

/* An image's pixels, inline: "width", "height", "channels" (1, 3, 4; default
 * 4), "premultiplied" (default false) and "pixels", width * height * channels
 * numbers, rows bottom to top (RE_scene_set_image). */
static RE_StatusCode read_image_pixels(Reader *r, int id, const json_t *obj, const char *path)
{
  int w = -1, h = -1, ch = 4, pre = 0;
  RE_StatusCode st = read_int_key(r, obj, "width", -1, 1, 65536, path, &w);
  if (st == RE_OK) st = read_int_key(r, obj, "height", -1, 1, 65536, path, &h);
  if (st == RE_OK) st = read_int_key(r, obj, "channels", 4, 1, 4, path, &ch);
  if (st == RE_OK) st = read_int_key(r, obj, "premultiplied", 0, 0, 1, path, &pre);
  if (st != RE_OK) return st;
  const json_t *jp = json_object_get(obj, "pixels"), *jf = json_object_get(obj, "filepath");
  if (jf) {
    if (jp) return fail(r, RE_ERROR_ARGUMENT, "%s: give 'pixels' or 'filepath', not both", path);
    if (!json_is_string(jf))
      return fail(r, RE_ERROR_ARGUMENT, "%s.filepath: must be a string", path);
    return read_image_file(r, id, obj, json_string_value(jf), path);
  }
  if (!jp) return RE_OK; /* an image without pixels: its textures give 0 (a warning) */
  if (w < 0 || h < 0)
    return fail(r, RE_ERROR_ARGUMENT, "%s: an image with 'pixels' needs 'width' and 'height'",
                path);
  const size_t n = (size_t)w * (size_t)h * (size_t)ch;
  if (!json_is_array(jp) || json_array_size(jp) != n)
    return fail(r, RE_ERROR_ARGUMENT, "%s.pixels: must be a list of %zu numbers (%d x %d x %d)",
                path, n, w, h, ch);
  float *px = malloc(sizeof(float) * n);
  if (!px) return fail(r, RE_ERROR_NOMEM, "%s.pixels: out of memory", path);
  for (size_t i = 0; i < n && st == RE_OK; i++) {
    const json_t *e = json_array_get(jp, i);
    if (!json_is_number(e)) st = fail(r, RE_ERROR_ARGUMENT, "%s.pixels[%zu]: must be a number", path, i);
    else px[i] = (float)json_number_value(e);
  }
  if (st == RE_OK) {
    st = RE_scene_set_image(r->scene, id, w, h, ch, px, pre);
    if (st != RE_OK) st = fail(r, st, "%s: %s", path, RE_scene_error(r->scene));
  }
  free(px);
  return st;
}

/* A voxel grid's inline values (file_format NONE, IMAGE_SEQUENCE): "size" [nx, ny, nz],
 * "channels" (1, 3, 4; default 1) and "values", nx*ny*nz*channels numbers,
 * x fastest (RE_scene_set_voxels). */
static RE_StatusCode read_voxel_values(Reader *r, int id, const json_t *obj, const char *path)
{
  const json_t *jv = json_object_get(obj, "values"), *js = json_object_get(obj, "size");
  if (!jv) return RE_OK;
  const json_t *jc = json_object_get(obj, "channels");
  const int ch = jc ? (int)json_integer_value(jc) : 1;
  long long n[3] = {0, 0, 0};
  for (int k = 0; js && json_is_array(js) && json_array_size(js) == 3 && k < 3; k++)
    n[k] = json_integer_value(json_array_get(js, (size_t)k));
  if (n[0] < 1 || n[1] < 1 || n[2] < 1 || n[0] > 4096 || n[1] > 4096 || n[2] > 4096 ||
      (jc && !json_is_integer(jc)))
    return fail(r, RE_ERROR_ARGUMENT, "%s: 'values' needs 'size' (3 integers 1..4096) and an "
                "integer 'channels'", path);
  const size_t want = (size_t)(n[0] * n[1] * n[2]) * (size_t)(ch > 0 ? ch : 1);
  if (!json_is_array(jv) || json_array_size(jv) != want)
    return fail(r, RE_ERROR_ARGUMENT, "%s.values: must be a list of %zu numbers", path, want);
  float *vals = malloc(sizeof(float) * want);
  if (!vals) return fail(r, RE_ERROR_NOMEM, "%s.values: out of memory", path);
  for (size_t i = 0; i < want; i++) {
    const json_t *e = json_array_get(jv, i);
    if (!json_is_number(e)) {
      free(vals);
      return fail(r, RE_ERROR_ARGUMENT, "%s.values[%zu]: must be a number", path, i);
    }
    vals[i] = (float)json_number_value(e);
  }
  const RE_StatusCode st = RE_scene_set_voxels(r->scene, id, (int)n[0], (int)n[1], (int)n[2], ch, vals);
  free(vals);
  return st == RE_OK ? RE_OK : fail(r, st, "%s: %s", path, RE_scene_error(r->scene));
}

static RE_StatusCode read_object_materials(Reader *r, int id, const json_t *v, const char *path)
{
  if (!v) return RE_OK;
  if (!json_is_array(v) || json_array_size(v) > RE_MAX_OBJECT_MATERIALS)
    return fail(r, RE_ERROR_ARGUMENT, "%s.materials: must be a list of at most %d names", path,
                RE_MAX_OBJECT_MATERIALS);
  const char *names[RE_MAX_OBJECT_MATERIALS];
  const int n = (int)json_array_size(v);
  for (int i = 0; i < n; i++) {
    const json_t *e = json_array_get(v, (size_t)i);
    if (json_is_null(e)) names[i] = "";
    else if (json_is_string(e)) names[i] = json_string_value(e);
    else return fail(r, RE_ERROR_ARGUMENT, "%s.materials[%d]: must be a name or null", path, i);
  }
  RE_StatusCode st = RE_scene_set_object_materials(r->scene, id, n, names);
  if (st != RE_OK) return fail(r, st, "%s: %s", path, RE_scene_error(r->scene));
  return RE_OK;
}

static RE_StatusCode read_list(Reader *r, RE_DataType type, const json_t *root)
{
  const PropTable *table = prop_table(type);
  const json_t *list = json_object_get(root, table->name);
  if (!list) return RE_OK;
  if (!json_is_array(list))
    return fail(r, RE_ERROR_ARGUMENT, "%s: must be a list", table->name);
  for (size_t i = 0; i < json_array_size(list); i++) {
    const json_t *obj = json_array_get(list, i);
    char path[256];
    snprintf(path, sizeof(path), "%s[%zu]", table->name, i);
    if (!json_is_object(obj)) return fail(r, RE_ERROR_ARGUMENT, "%s: must be a JSON object", path);
    const json_t *jname = json_object_get(obj, "name");
    if (!json_is_string(jname))
      return fail(r, RE_ERROR_ARGUMENT, "%s.name: must be a string", path);
    const int id = RE_scene_add(r->scene, type, json_string_value(jname));
    if (id < 0) return fail(r, RE_ERROR_ARGUMENT, "%s.name: %s", path, RE_scene_error(r->scene));
    RE_StatusCode st = read_fields(r, type, id, obj, path);
    if (st != RE_OK) return st;
    if (type == RE_DATA_MESH) st = read_mesh_geometry(r, id, obj, path);
    if (type == RE_DATA_IMAGE) st = read_image_pixels(r, id, obj, path);
    if (type == RE_DATA_VOXEL && st == RE_OK) st = read_voxel_values(r, id, obj, path);
    if (type == RE_DATA_OBJECT) st = read_object_materials(r, id, json_object_get(obj, "materials"), path);
    if (type == RE_DATA_MATERIAL) {
      const json_t *mtex = json_object_get(obj, "mtex");
      if (mtex && (!json_is_array(mtex) || json_array_size(mtex) > RE_MAX_MTEX))
        return fail(r, RE_ERROR_ARGUMENT, "%s.mtex: must be a list of at most %d slots", path,
                    RE_MAX_MTEX);
      for (size_t s = 0; mtex && s < json_array_size(mtex) && st == RE_OK; s++) {
        const json_t *slot = json_array_get(mtex, s);
        if (json_is_null(slot)) continue;
        char spath[300];
        snprintf(spath, sizeof(spath), "%s.mtex[%zu]", path, s);
        st = read_fields(r, RE_DATA_MTEX, id * RE_MAX_MTEX + (int)s, slot, spath);
      }
    }
    if (st != RE_OK) return st;
  }
  return RE_OK;
}

static RE_StatusCode read_root(Reader *r, const json_t *root)
{
  if (!json_is_object(root)) return fail(r, RE_ERROR_ARGUMENT, "the file must hold a JSON object");
  const json_t *ver = json_object_get(root, "biclouds");
  if (!json_is_integer(ver))
    return fail(r, RE_ERROR_ARGUMENT, "biclouds: the version key 'biclouds' (an integer) is missing");
  if (json_integer_value(ver) < 1 || json_integer_value(ver) > RE_SCENEFILE_VERSION)
    return fail(r, RE_ERROR_ARGUMENT, "biclouds: file version %lld is not supported (this is %d)",
                (long long)json_integer_value(ver), RE_SCENEFILE_VERSION);
  const char *key;
  json_t *v;
  json_object_foreach((json_t *)root, key, v)
  {
    int known = !strcmp(key, "biclouds");
    for (int t = 0; t < RE_DATA_TYPES && !known; t++) {
      if (t != RE_DATA_MTEX && !strcmp(key, prop_table((RE_DataType)t)->name)) known = 1;
    }
    if (!known) scene_warning(r->scene, "%s: unknown key ignored", key);
  }
  static const RE_DataType singles[] = {RE_DATA_SETTINGS, RE_DATA_CAMERA, RE_DATA_WORLD};
  for (int i = 0; i < 3; i++) {
    const char *name = prop_table(singles[i])->name;
    const json_t *obj = json_object_get(root, name);
    if (obj) {
      RE_StatusCode st = read_fields(r, singles[i], 0, obj, name);
      if (st != RE_OK) return st;
    }
  }
  static const RE_DataType lists[] = {RE_DATA_IMAGE, RE_DATA_VOXEL, RE_DATA_TEXTURE,
                                      RE_DATA_MATERIAL, RE_DATA_MESH, RE_DATA_OBJECT, RE_DATA_LAMP};
  for (int i = 0; i < 7; i++) {
    RE_StatusCode st = read_list(r, lists[i], root);
    if (st != RE_OK) return st;
  }
  return RE_OK;
}

static RE_StatusCode read_json(json_t *root, const json_error_t *jerr, RE_Scene **r_scene,
                               char *errbuf, int errlen, const char *path)
{
  Reader r = {NULL, errbuf, errlen, path};
  *r_scene = NULL;
  if (errbuf && errlen > 0) errbuf[0] = '\0';
  if (!root) {
    return fail(&r, RE_ERROR_IO, "%s:%d:%d: %s", jerr->source, jerr->line, jerr->column,
                jerr->text);
  }
  r.scene = RE_scene_new();
  if (!r.scene) {
    json_decref(root);
    return fail(&r, RE_ERROR_NOMEM, "out of memory");
  }
  RE_StatusCode st = read_root(&r, root);
  json_decref(root);
  if (st != RE_OK) {
    RE_scene_free(r.scene);
    return st;
  }
  *r_scene = r.scene;
  return RE_OK;
}

RE_StatusCode RE_scenefile_read(const char *path, RE_Scene **r_scene, char *errbuf, int errlen)
{
  json_error_t jerr;
  json_t *root = json_load_file(path, JSON_REJECT_DUPLICATES, &jerr);
  return read_json(root, &jerr, r_scene, errbuf, errlen, path);
}

RE_StatusCode RE_scenefile_read_string(const char *text, RE_Scene **r_scene, char *errbuf,
                                       int errlen)
{
  json_error_t jerr;
  json_t *root = json_loads(text, JSON_REJECT_DUPLICATES, &jerr);
  return read_json(root, &jerr, r_scene, errbuf, errlen, NULL);
}

/* ---- writing ---- */

static json_t *num(double v) { return json_real(v); }

static json_t *write_fields(const RE_Scene *scene, RE_DataType type, int id)
{
  const PropTable *table = prop_table(type);
  const char *data = scene_data(scene, type, id);
  json_t *obj = json_object();
  if (type != RE_DATA_SETTINGS && type != RE_DATA_CAMERA && type != RE_DATA_WORLD &&
      type != RE_DATA_MTEX)
    json_object_set_new(obj, "name", json_string(data));
  for (int i = 0; i < table->count; i++) {
    const PropDef *d = &table->defs[i];
    const char *p = data + d->offset;
    json_t *v = NULL;
    switch (d->kind) {
      case PROP_FLOAT: v = num(*(const float *)p); break;
      case PROP_INT: v = json_integer(*(const int *)p); break;
      case PROP_BOOL: v = json_boolean(*(const int *)p); break;
      case PROP_ENUM: v = json_string(d->items[*(const int *)p]); break;
      case PROP_REF:
      case PROP_STRING: v = json_string(p); break;
      case PROP_VEC3:
      case PROP_COLOR:
        v = json_array();
        for (int k = 0; k < 3; k++) json_array_append_new(v, num(((const float *)p)[k]));
        break;
      case PROP_MATRIX:
        v = json_array();
        for (int row = 0; row < 4; row++) {
          json_t *jr = json_array();
          for (int c = 0; c < 4; c++) json_array_append_new(jr, num(((const float *)p)[4 * row + c]));
          json_array_append_new(v, jr);
        }
        break;
      case PROP_FLOATS: {
        const int n = *(const int *)(data + d->count_offset);
        v = json_array();
        for (int k = 0; k < n; k++) json_array_append_new(v, num(((const float *)p)[k]));
        break;
      }
    }
    json_object_set_new(obj, d->name, v);
  }
  return obj;
}

/* A grid given through RE_scene_set_voxels, written inline (dense). */
static void write_voxel_values(const VoxelData *vd, json_t *obj)
{
  const VoxelGrid *g = vd->given;
  if (!g) return;
  json_t *js = json_array(), *jv = json_array();
  for (int k = 0; k < 3; k++) json_array_append_new(js, json_integer(g->res[k]));
  for (int z = 0; z < g->res[2]; z++)
    for (int y = 0; y < g->res[1]; y++)
      for (int x = 0; x < g->res[0]; x++) {
        /* voxel centres: sampled nearest, the stored value itself */
        const float co[3] = {-1.0f + (2.0f * x + 1.0f) / g->res[0],
                             -1.0f + (2.0f * y + 1.0f) / g->res[1],
                             -1.0f + (2.0f * z + 1.0f) / g->res[2]};
        float v[4];
        voxel_grid_sample(g, co, VOX_INTERP_NEAREST, VOX_EXT_EXTEND, v);
        for (int c = 0; c < g->channels; c++) json_array_append_new(jv, num(v[c]));
      }
  json_object_set_new(obj, "size", js);
  json_object_set_new(obj, "channels", json_integer(g->channels));
  json_object_set_new(obj, "values", jv);
}

static json_t *write_list(const RE_Scene *scene, RE_DataType type)
{
  json_t *list = json_array();
  for (int id = 0; id < RE_scene_count(scene, type); id++) {
    json_t *obj = write_fields(scene, type, id);
    if (type == RE_DATA_MATERIAL) {
      json_t *mtex = json_array();
      int last = -1;
      const Material *ma = scene_data(scene, RE_DATA_MATERIAL, id);
      for (int s = 0; s < RE_MAX_MTEX; s++) {
        if (ma->mtex[s].texture[0]) last = s;
      }
      for (int s = 0; s <= last; s++) {
        json_array_append_new(mtex, ma->mtex[s].texture[0]
                                        ? write_fields(scene, RE_DATA_MTEX, id * RE_MAX_MTEX + s)
                                        : json_null());
      }
      json_object_set_new(obj, "mtex", mtex);
    }
    if (type == RE_DATA_MESH) {
      const Mesh *me = scene_data(scene, RE_DATA_MESH, id);
      json_t *jv = json_array(), *jt = json_array(), *jm = json_array();
      for (int i = 0; i < 3 * me->totvert; i++) json_array_append_new(jv, num(me->co[i]));
      for (int i = 0; i < 3 * me->tottri; i++) json_array_append_new(jt, json_integer(me->tris[i]));
      for (int i = 0; i < me->tottri; i++) json_array_append_new(jm, json_integer(me->mat_index[i]));
      json_object_set_new(obj, "vertices", jv);
      json_object_set_new(obj, "triangles", jt);
      json_object_set_new(obj, "material_index", jm);
    }
    if (type == RE_DATA_IMAGE) {
      const Image *im = scene_data(scene, RE_DATA_IMAGE, id);
      if (im->pixels) { /* stored premultiplied RGBA */
        json_object_set_new(obj, "width", json_integer(im->width));
        json_object_set_new(obj, "height", json_integer(im->height));
        json_object_set_new(obj, "channels", json_integer(4));
        json_object_set_new(obj, "premultiplied", json_true());
        json_t *jp = json_array();
        const size_t n = 4 * (size_t)im->width * (size_t)im->height;
        for (size_t i = 0; i < n; i++) json_array_append_new(jp, num(im->pixels[i]));
        json_object_set_new(obj, "pixels", jp);
      }
    }
    if (type == RE_DATA_VOXEL) write_voxel_values(scene_data(scene, RE_DATA_VOXEL, id), obj);
    if (type == RE_DATA_OBJECT) {
      const Object *ob = scene_data(scene, RE_DATA_OBJECT, id);
      json_t *jm = json_array();
      for (int s = 0; s < ob->totmat; s++) json_array_append_new(jm, json_string(ob->materials[s]));
      json_object_set_new(obj, "materials", jm);
    }
    json_array_append_new(list, obj);
  }
  return list;
}

RE_StatusCode RE_scenefile_write(const RE_Scene *scene, const char *path, char *errbuf,
                                 int errlen)
{
  Reader r = {NULL, errbuf, errlen};
  json_t *root = json_object();
  json_object_set_new(root, "biclouds", json_integer(RE_SCENEFILE_VERSION));
  static const RE_DataType singles[] = {RE_DATA_SETTINGS, RE_DATA_CAMERA, RE_DATA_WORLD};
  for (int i = 0; i < 3; i++)
    json_object_set_new(root, prop_table(singles[i])->name, write_fields(scene, singles[i], 0));
  static const RE_DataType lists[] = {RE_DATA_IMAGE, RE_DATA_TEXTURE, RE_DATA_MATERIAL,
                                      RE_DATA_MESH, RE_DATA_OBJECT, RE_DATA_LAMP};
  for (int i = 0; i < 6; i++)
    json_object_set_new(root, prop_table(lists[i])->name, write_list(scene, lists[i]));
  if (RE_scene_count(scene, RE_DATA_VOXEL) > 0) /* only then: files without voxels stay as they were */
    json_object_set_new(root, "voxels", write_list(scene, RE_DATA_VOXEL));

  char tmp[4096];
  snprintf(tmp, sizeof(tmp), "%s.tmp%ld", path, (long)getpid());
  const int rc = json_dump_file(root, tmp, JSON_INDENT(1) | JSON_REAL_PRECISION(FLOAT_DIGITS));
  json_decref(root);
  if (rc != 0 || rename(tmp, path) != 0) {
    unlink(tmp);
    return fail(&r, RE_ERROR_IO, "could not write the scene file '%s'", path);
  }
  return RE_OK;
}
