/* SPDX-License-Identifier: GPL-2.0-or-later
 * The MTex stack: a material's texture slots compiled into one flat block and
 * blended into the material channels (BI's do_material_tex; BI_FACTS "MTex stack").
 *
 * Per slot s, with running stencil S (1 at the start):
 *   co      = Orco | Glob | Object (imat * Glob) | UV | Normal | Window
 *   texvec  = size * (co[proj] + ofs)                (BI_FACTS "Conventions")
 *   tex     = tex_eval(texvec): tin, rgb, ta
 *   No RGB  : tin = 0.35 R + 0.45 G + 0.2 B, the texture becomes an intensity one
 *   Neg     : tin = 1 - tin (and rgb = 1 - rgb)
 *   Stencil : S *= tin (RGB textures: ta) after this slot's own blending factor is taken
 *   Col     : rgb texture: factor ta, colour rgb; intensity: factor tin, slot colour
 *             blended with f = factor * colfac * S (blend modes below)
 *   scalars : t = tin (RGB: ramp alpha, else luminance), f = t * fac * S,
 *             Map To -1 swaps f and 1 - f; value = blend(DVar, old, f)
 *             Hard blends hard/128 and is clamped to 1..511 (truncated, as BI's int).
 * Image slots (BI 2.79 texco_mapping): texvec = co[proj] into the image's own 2D
 * map, then size (f - 0.5) + ofs + 0.5 (texture_image.c); a used image alpha is
 * the scalar value (talpha); an sRGB image's colour is made linear for Col only. */
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "voxel_scene.h"
#include "RE_texture.h"
#include "texture.h"
#include "texture_stack.h"
#include "texture_table.h"

/* Slot s maps Alpha only, blending by Multiply: an Alpha of 0 stays 0. */
static int slot_multiplies_alpha_only(const TexSlot *s)
{
  return s->blend == MTEX_BLEND_MUL && s->alphafac != 0.0f && s->colfac == 0.0f &&
         s->emitfac == 0.0f && s->reffac == 0.0f && s->specfac == 0.0f && s->hardfac == 0.0f &&
         s->ambfac == 0.0f;
}

void tex_stack_finish(TexStack *st)
{
  const int n = st->len;
  st->flags = 0;
  for (int i = 0; i < n; i++) {
    const TexSlot *s = &st->slots[i];
    static const unsigned need[] = {TEX_NEEDS_ORCO, TEX_NEEDS_GLOB,   TEX_NEEDS_GLOB,
                                    TEX_NEEDS_UV,   TEX_NEEDS_NORMAL, TEX_NEEDS_WINDOW};
    if (s->texco >= 0 && s->texco <= TEXCO_WINDOW) st->flags |= need[s->texco];
    if (s->colfac != 0.0f) st->flags |= TEX_MAPS_COL;
    if (s->alphafac != 0.0f) st->flags |= TEX_MAPS_ALPHA;
    if (s->emitfac != 0.0f) st->flags |= TEX_MAPS_EMIT;
    if (s->reffac != 0.0f) st->flags |= TEX_MAPS_REF;
    if (s->specfac != 0.0f) st->flags |= TEX_MAPS_SPEC;
    if (s->hardfac != 0.0f) st->flags |= TEX_MAPS_HARD;
    if (s->ambfac != 0.0f) st->flags |= TEX_MAPS_AMB;
  }
  for (int i = 0; i < n; i++) {
    TexSlot *s = &st->slots[i];
    s->alpha_only = s->alphafac != 0.0f && !s->stencil && s->colfac == 0.0f &&
                    s->emitfac == 0.0f && s->reffac == 0.0f && s->specfac == 0.0f &&
                    s->hardfac == 0.0f && s->ambfac == 0.0f;
    s->co_byte = s->texco == TEXCO_GLOBAL   ? (int)offsetof(TexInput, glob)
                 : s->texco == TEXCO_ORCO   ? (int)offsetof(TexInput, orco)
                 : s->texco == TEXCO_NORMAL ? (int)offsetof(TexInput, normal)
                                            : -1;
  }
  st->alpha_tail = 0;
  while (st->alpha_tail < n && slot_multiplies_alpha_only(&st->slots[n - 1 - st->alpha_tail]))
    st->alpha_tail++;
}


/* Smallest automatic half size of a non-flat axis (Blender 3.4 measured: a
 * 1e-7 thick mesh gets 1e-5), so Orco stays finite on nearly flat meshes. */
#define TEXSPACE_MIN_SIZE 1e-5f

void tex_mesh_texspace(const Mesh *me, float r_loc[3], float r_size[3])
{
  if (!me->auto_texspace) {
    for (int k = 0; k < 3; k++) {
      r_loc[k] = me->texspace_location[k];
      r_size[k] = me->texspace_size[k];
    }
    return;
  }
  float mn[3] = {0, 0, 0}, mx[3] = {0, 0, 0};
  for (int v = 0; v < me->totvert; v++) {
    for (int k = 0; k < 3; k++) {
      const float c = me->co[3 * v + k];
      if (v == 0 || c < mn[k]) mn[k] = c;
      if (v == 0 || c > mx[k]) mx[k] = c;
    }
  }
  for (int k = 0; k < 3; k++) {
    r_loc[k] = 0.5f * (mn[k] + mx[k]);
    r_size[k] = 0.5f * (mx[k] - mn[k]);
    if (r_size[k] == 0.0f) r_size[k] = 1.0f; /* flat axis: Blender uses 1 */
    else if (r_size[k] < TEXSPACE_MIN_SIZE) r_size[k] = TEXSPACE_MIN_SIZE;
  }
}

static float slot_fac(int map, float fac) { return map == 0 ? 0.0f : (map < 0 ? -fac : fac); }

static int slot_maps_anything(const TexSlot *s)
{
  return s->colfac != 0.0f || s->alphafac != 0.0f || s->emitfac != 0.0f ||
         s->reffac != 0.0f || s->specfac != 0.0f || s->hardfac != 0.0f || s->ambfac != 0.0f;
}

void tex_sort_ramp(Tex *t)
{
  int n = t->ramp_count;
  if (t->ramp_color_count / 4 < n) n = t->ramp_color_count / 4;
  t->ramp_count = n;
  for (int i = 1; i < n; i++) {
    float p = t->ramp_pos[i], c[4];
    memcpy(c, &t->ramp_col[4 * i], sizeof(c));
    int j = i;
    while (j > 0 && t->ramp_pos[j - 1] > p) {
      t->ramp_pos[j] = t->ramp_pos[j - 1];
      memcpy(&t->ramp_col[4 * j], &t->ramp_col[4 * (j - 1)], sizeof(c));
      j--;
    }
    t->ramp_pos[j] = p;
    memcpy(&t->ramp_col[4 * j], c, sizeof(c));
  }
}

/* Slot `i` of `ma` samples an image: its texture copy gets the image and the
 * slot's size and offset, which an image applies after its 2D map (BI 2.79
 * texco_mapping), so the slot's own mapping passes the projected coordinate
 * through (size 1, offset 0: size * (co + ofs) = co exactly). */
static void image_slot(RE_Scene *scene, const Material *ma, int i, TexSlot *s)
{
  static const char *const filters[] = {"BOX", "EWA", "FELINE", "AREA"};
  Tex *t = &s->tex;
  t->ima = tex_image_find(scene, t);
  if (!t->ima)
    scene_warning(scene, "material '%s' texture slot %d: texture '%s' (IMAGE): field 'image' %s: "
                  "the slot gives 0", ma->name, i, t->name,
                  t->image[0] ? "names an image without pixels" : "is empty");
  if (t->filter_type != TEX_FILTER_BOX && t->filter_type >= 0 && t->filter_type < 4)
    scene_warning(scene, "texture '%s': field 'filter_type' = %s is not evaluated (no pixel "
                  "footprints): sampled as BOX", t->name, filters[t->filter_type]);
  /* BI's imagewrap sets talpha when the image's alpha is used: scalar channels
   * then take the alpha (ta), not the colour's luminance */
  if (t->ima && t->use_alpha && t->ima->use_alpha && !t->use_calc_alpha) s->talpha = 1;
  t->ima_slot = 1;
  for (int k = 0; k < 3; k++) {
    t->ima_size[k] = s->size[k];
    t->ima_ofs[k] = s->ofs[k];
    s->size[k] = 1.0f;
    s->ofs[k] = 0.0f;
  }
}

/* Slot `i` of `ma` samples a voxel grid: its texture copy gets the grid
 * (loaded by scene_resolve), or none (the slot gives 0, with a warning). */
static void voxel_slot(RE_Scene *scene, const Material *ma, int i, TexSlot *s)
{
  Tex *t = &s->tex;
  const int id = t->voxels[0] ? RE_scene_find(scene, RE_DATA_VOXEL, t->voxels) : -1;
  t->vox = id >= 0 ? voxel_scene_grid(scene, id) : NULL;
  if (!t->vox)
    scene_warning(scene, "material '%s' texture slot %d: texture '%s' (VOXEL_DATA): field "
                  "'voxels' %s: the slot gives 0", ma->name, i, t->name,
                  t->voxels[0] ? "names a grid that does not load" : "is empty");
}

/* Slot s's Object coordinates: the inverse of the object mt names, or
 * Global when it names none.  0 (an error on the scene) when its matrix is
 * singular. */
static int slot_object(RE_Scene *scene, const Material *ma, int i, const MTex *mt, TexSlot *s)
{
  const Object *ob = mt->object_id >= 0 ? scene_data(scene, RE_DATA_OBJECT, mt->object_id) : NULL;
  if (!ob) {
    s->texco = TEXCO_GLOBAL; /* no object named: treated as Global */
    return 1;
  }
  if (mat4_invert(s->imat, ob->matrix)) return 1;
  scene_error(scene, RE_ERROR_SCENE,
              "material '%s' texture slot %d: field 'object' names '%s', whose matrix "
              "is singular (zero scale?), so Object coordinates are undefined",
              ma->name, i, ob->name);
  return 0;
}

/* Slot mt (number `i` of ma in messages, seed `seed`) on texture tex
 * compiled into s: 1 when it is kept, 0 when it adds nothing (unused, no
 * texture, a type that evaluates to nothing (NONE) or is out of range,
 * mapping nothing and no stencil), -1 on an error (set on the scene). */
static int slot_compile(RE_Scene *scene, const Material *ma, int i, const MTex *mt,
                        const Tex *tex, unsigned seed, TexSlot *s)
{
  if (!mt->use || !tex || !tex_type_def(tex->type) || !tex_type_def(tex->type)->eval) return 0;
  memset(s, 0, sizeof(*s));
  s->colfac = slot_fac(mt->map_col, mt->colfac);
  s->alphafac = slot_fac(mt->map_alpha, mt->alphafac);
  s->emitfac = slot_fac(mt->map_emit, mt->emitfac);
  s->reffac = slot_fac(mt->map_ref, mt->reffac);
  s->specfac = slot_fac(mt->map_spec, mt->specfac);
  s->hardfac = slot_fac(mt->map_hard, mt->hardfac);
  s->ambfac = slot_fac(mt->map_amb, mt->ambfac);
  s->stencil = mt->stencil;
  if (!slot_maps_anything(s) && !s->stencil) return 0;
  s->tex = *tex;
  tex_sort_ramp(&s->tex);
  s->talpha = tex->use_ramp;
  s->texco = mt->texco;
  if (s->texco == TEXCO_OBJECT && !slot_object(scene, ma, i, mt, s)) return -1;
  for (int k = 0; k < 3; k++) {
    s->ofs[k] = mt->ofs[k];
    s->size[k] = mt->size[k];
    s->proj[k] = mt->proj[k];
    s->color[k] = mt->color[k];
  }
  if (tex->type == TEX_IMAGE) image_slot(scene, ma, i, s);
  if (tex->type == TEX_VOXEL) voxel_slot(scene, ma, i, s);
  s->blend = mt->blend_type;
  s->neg = mt->neg;
  s->no_rgb = mt->no_rgb;
  s->def_var = mt->def_var;
  s->seed = seed;
  return 1;
}

/* The stack of ma's slots behind the optional first slot `first` on
 * first_tex (tex_stack_compile, tex_stack_compile_first). */
static TexStack *stack_compile(RE_Scene *scene, const Material *ma, const MTex *first,
                               const Tex *first_tex, int *r_failed)
{
  *r_failed = 0;
  TexSlot tmp[RE_MAX_MTEX + 1];
  int n = 0;
  const int shift = first != NULL; /* the material's slot i has seed i + shift */
  for (int i = -shift; i < RE_MAX_MTEX; i++) {
    const MTex *mt = i < 0 ? first : &ma->mtex[i];
    const Tex *tex = i < 0 ? first_tex
                     : mt->texture_id >= 0 ? scene_data(scene, RE_DATA_TEXTURE, mt->texture_id)
                                           : NULL;
    const int kept = slot_compile(scene, ma, i, mt, tex, (unsigned)(i + shift), &tmp[n]);
    if (kept < 0) {
      *r_failed = 1;
      return NULL;
    }
    n += kept;
  }
  /* a stencil slot that maps nothing matters only if a slot follows it */
  int keep = 0;
  for (int i = n - 1; i >= 0; i--) {
    if (slot_maps_anything(&tmp[i])) keep = 1;
    else if (!keep) {
      memmove(&tmp[i], &tmp[i + 1], sizeof(TexSlot) * (size_t)(n - i - 1));
      n--;
    }
  }
  if (n == 0) return NULL;
  TexStack *st = malloc(sizeof(TexStack) + sizeof(TexSlot) * (size_t)n);
  if (!st) {
    scene_error(scene, RE_ERROR_NOMEM, "material '%s': out of memory compiling textures",
                ma->name);
    *r_failed = 1;
    return NULL;
  }
  st->len = n;
  memcpy(st->slots, tmp, sizeof(TexSlot) * (size_t)n);
  tex_stack_finish(st);
  return st;
}

TexStack *tex_stack_compile(RE_Scene *scene, const Material *ma, int *r_failed)
{
  return stack_compile(scene, ma, NULL, NULL, r_failed);
}

TexStack *tex_stack_compile_first(RE_Scene *scene, const Material *ma, const MTex *first,
                                  const Tex *first_tex, int *r_failed)
{
  return stack_compile(scene, ma, first, first_tex, r_failed);
}

void tex_stack_free(TexStack *st) { free(st); }
int tex_stack_len(const TexStack *st) { return st ? st->len : 0; }
unsigned tex_stack_flags(const TexStack *st) { return st ? st->flags : 0u; }

/* ---------------------------------------------------------------- blending */

#define HSV_EPS 1e-20f

static void rgb2hsv(const float c[3], float hsv[3])
{
  float r = c[0], g = c[1], b = c[2], k = 0.0f, t;
  if (g < b) { t = g; g = b; b = t; k = -1.0f; }
  float min_gb = b;
  if (r < g) { t = r; r = g; g = t; k = -2.0f / 6.0f - k; min_gb = fminf(g, b); }
  const float chroma = r - min_gb;
  hsv[0] = fabsf(k + (g - b) / (6.0f * chroma + HSV_EPS));
  hsv[1] = chroma / (r + HSV_EPS);
  hsv[2] = r;
}


static void hsv2rgb(float h, float s, float v, float rgb[3])
{
  const float nr = tex_clamp01(fabsf(h * 6.0f - 3.0f) - 1.0f);
  const float ng = tex_clamp01(2.0f - fabsf(h * 6.0f - 2.0f));
  const float nb = tex_clamp01(2.0f - fabsf(h * 6.0f - 4.0f));
  rgb[0] = ((nr - 1.0f) * s + 1.0f) * v;
  rgb[1] = ((ng - 1.0f) * s + 1.0f) * v;
  rgb[2] = ((nb - 1.0f) * s + 1.0f) * v;
}

/* The HSV blends (Hue, Saturation, Value, Color) of texture colour t into
 * o at factor f (fact * facg).  BI_FACTS "MTex stack". */
static void blend_hsv(int mode, float o[3], const float t[3], float f)
{
  const float fm = 1.0f - f;
  float h[3], oh[3], tmp[3];
  switch (mode) {
    case MTEX_BLEND_HUE: /* texture hue, own saturation and value */
      rgb2hsv(t, h);
      if (h[1] != 0.0f) {
        rgb2hsv(o, oh);
        hsv2rgb(h[0], oh[1], oh[2], tmp);
        for (int i = 0; i < 3; i++) o[i] = fm * o[i] + f * tmp[i];
      }
      break;
    case MTEX_BLEND_SAT: /* saturation mixed towards the texture's */
      rgb2hsv(o, oh);
      if (oh[1] != 0.0f) {
        rgb2hsv(t, h);
        hsv2rgb(oh[0], fm * oh[1] + f * h[1], oh[2], o);
      }
      break;
    case MTEX_BLEND_VAL: /* value mixed towards the texture's */
      rgb2hsv(o, oh);
      rgb2hsv(t, h);
      hsv2rgb(oh[0], oh[1], fm * oh[2] + f * h[2], o);
      break;
    case MTEX_BLEND_COLOR: /* texture hue and saturation, own value */
      rgb2hsv(t, h);
      if (h[1] != 0.0f) {
        rgb2hsv(o, oh);
        hsv2rgb(h[0], h[1], oh[2], tmp);
        for (int i = 0; i < 3; i++) o[i] = fm * o[i] + f * tmp[i];
      }
      break;
  }
}

/* Colour blend of texture colour t into o: fact = texture factor (tin or ta),
 * facg = the slot's factor (times stencil).  BI_FACTS "MTex stack". */
static void blend_rgb(int mode, float o[3], const float t[3], float fact, float facg)
{
  const float f = fact * facg;
  const float fm = 1.0f - f, gm = 1.0f - facg;
  switch (mode) {
    case MTEX_BLEND_MUL:
      for (int i = 0; i < 3; i++) o[i] = (gm + f * t[i]) * o[i];
      break;
    case MTEX_BLEND_SCREEN:
      for (int i = 0; i < 3; i++) o[i] = 1.0f - (gm + f * (1.0f - t[i])) * (1.0f - o[i]);
      break;
    case MTEX_BLEND_OVERLAY:
      for (int i = 0; i < 3; i++)
        o[i] = o[i] < 0.5f ? o[i] * (gm + 2.0f * f * t[i])
                           : 1.0f - (gm + 2.0f * f * (1.0f - t[i])) * (1.0f - o[i]);
      break;
    case MTEX_BLEND_SUB:
      for (int i = 0; i < 3; i++) o[i] -= f * t[i];
      break;
    case MTEX_BLEND_ADD:
      for (int i = 0; i < 3; i++) o[i] += f * t[i];
      break;
    case MTEX_BLEND_DIV:
      for (int i = 0; i < 3; i++)
        if (t[i] != 0.0f) o[i] = fm * o[i] + f * o[i] / t[i];
      break;
    case MTEX_BLEND_DIFF:
      for (int i = 0; i < 3; i++) o[i] = fm * o[i] + f * fabsf(t[i] - o[i]);
      break;
    case MTEX_BLEND_DARK:
      for (int i = 0; i < 3; i++) {
        const float c = f * t[i];
        if (c < o[i]) o[i] = c;
      }
      break;
    case MTEX_BLEND_LIGHT:
      for (int i = 0; i < 3; i++) {
        const float c = f * t[i];
        if (c > o[i]) o[i] = c;
      }
      break;
    case MTEX_BLEND_HUE:
    case MTEX_BLEND_SAT:
    case MTEX_BLEND_VAL:
    case MTEX_BLEND_COLOR: blend_hsv(mode, o, t, f); break;
    case MTEX_BLEND_MIX:
    default:
      for (int i = 0; i < 3; i++) o[i] = f * t[i] + fm * o[i];
      break;
  }
}

/* Hardness is blended as hard / 128 (BI maps it to 0..1 around its usual range). */
#define HARD_SCALE 128.0f
#define HARD_MIN 1.0f
#define HARD_MAX 511.0f

void tex_slot_coords(const TexSlot *s, const TexInput *in, float r_tv[3])
{
  float co[3];
  switch (s->texco) {
    case TEXCO_GLOBAL: co[0] = in->glob[0], co[1] = in->glob[1], co[2] = in->glob[2]; break;
    case TEXCO_OBJECT: mat4_mul_point(co, s->imat, in->glob); break;
    case TEXCO_UV:
      co[0] = 2.0f * in->uv[0] - 1.0f, co[1] = 2.0f * in->uv[1] - 1.0f, co[2] = 0.0f;
      break;
    case TEXCO_NORMAL:
      co[0] = in->normal[0], co[1] = in->normal[1], co[2] = in->normal[2];
      break;
    case TEXCO_WINDOW: co[0] = in->window[0], co[1] = in->window[1], co[2] = 0.0f; break;
    case TEXCO_ORCO:
    default: co[0] = in->orco[0], co[1] = in->orco[1], co[2] = in->orco[2]; break;
  }
  for (int k = 0; k < 3; k++)
    r_tv[k] = s->size[k] * ((s->proj[k] ? co[s->proj[k] - 1] : 0.0f) + s->ofs[k]);
}

void tex_slot_blend(const TexSlot *s, TexResult r, int rgb, float *stencil, TexChannels *ch)
{
  if (rgb && s->no_rgb) {
    r.tin = 0.35f * r.tr + 0.45f * r.tg + 0.2f * r.tb;
    rgb = 0;
  }
  if (s->neg) {
    if (rgb) {
      r.tr = 1.0f - r.tr;
      r.tg = 1.0f - r.tg;
      r.tb = 1.0f - r.tb;
    }
    r.tin = 1.0f - r.tin;
  }
  const float S = *stencil;
  if (s->stencil) *stencil *= rgb ? r.ta : r.tin;
  if (s->colfac != 0.0f) {
    float tcol[3] = {r.tr, r.tg, r.tb};
    if (!rgb) tcol[0] = s->color[0], tcol[1] = s->color[1], tcol[2] = s->color[2];
    /* BI 2.79 do_material_tex: the colour an Image slot blends into Col (after
     * Neg, the slot's own colour too) is made linear there, and only there */
    if (s->tex.type == TEX_IMAGE) tex_image_rgb_to_linear(&s->tex, tcol);
    blend_rgb(s->blend, ch->col, tcol, rgb ? r.ta : r.tin, fabsf(s->colfac) * S);
  }
  float t = r.tin;
  if (rgb) t = s->talpha ? r.ta : 0.35f * r.tr + 0.45f * r.tg + 0.2f * r.tb;
  if (s->alphafac != 0.0f)
    ch->alpha = tex_clamp01(tex_blend_value(s->blend, s->def_var, ch->alpha, t, s->alphafac * S));
  if (s->emitfac != 0.0f) {
    ch->emit = tex_blend_value(s->blend, s->def_var, ch->emit, t, s->emitfac * S);
    if (ch->emit < 0.0f) ch->emit = 0.0f;
  }
  if (s->reffac != 0.0f) {
    ch->ref = tex_blend_value(s->blend, s->def_var, ch->ref, t, s->reffac * S);
    if (ch->ref < 0.0f) ch->ref = 0.0f;
  }
  if (s->specfac != 0.0f) {
    ch->spec = tex_blend_value(s->blend, s->def_var, ch->spec, t, s->specfac * S);
    if (ch->spec < 0.0f) ch->spec = 0.0f;
  }
  if (s->ambfac != 0.0f)
    ch->amb = tex_clamp01(tex_blend_value(s->blend, s->def_var, ch->amb, t, s->ambfac * S));
  if (s->hardfac != 0.0f) {
    float h = HARD_SCALE * tex_blend_value(s->blend, s->def_var, ch->hard / HARD_SCALE, t,
                                       s->hardfac * S);
    /* BI: har < 1 -> 1, > 511 -> 511, else (int)har; NaN passes both tests and
     * truncates to INT_MIN on x86-64 (tex_trunc_int), as in BI */
    ch->hard = h < HARD_MIN ? HARD_MIN : (h > HARD_MAX ? HARD_MAX : (float)tex_trunc_int(h));
  }
}

void tex_stack_eval(const TexStack *st, const TexInput *in, TexChannels *ch)
{
  if (!st) return;
  float stencil = 1.0f;
  const int tail = tex_stack_tail_start(st);
  for (int si = 0; si < st->len; si++) {
    if (si >= tail && ch->alpha == 0.0f) break; /* it stays 0 */
    const TexSlot *s = &st->slots[si];
    float tv[3];
    tex_slot_coords(s, in, tv);
    TexResult r;
    const int rgb = tex_eval(&s->tex, tv, s->seed, &r);
    tex_slot_blend(s, r, rgb, &stencil, ch);
  }
}
