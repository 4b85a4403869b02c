/* SPDX-License-Identifier: GPL-2.0-or-later
 * The texture stack on the public API (RE_texture.h): one texture or a
 * material's stack evaluated at points, and a compiled stack evaluated in
 * batches (the benchmarks).  A layer over texture_stack.c and
 * texture_simd.c, which never call it. */
#include <stdlib.h>
#include <string.h>

#include "RE_texture.h"
#include "texture.h"
#include "texture_stack.h"
#include "texture_table.h"
#include "voxel_scene.h"

RE_StatusCode RE_texture_evaluate(RE_Scene *scene, int texture_id, const float co[3],
                                  float r_rgba[4])
{
  const Tex *tex = scene_data(scene, RE_DATA_TEXTURE, texture_id);
  if (!tex)
    return scene_error(scene, RE_ERROR_ARGUMENT, "textures: no texture with id %d", texture_id);
  Tex t = *tex;
  tex_sort_ramp(&t);
  if (t.type == TEX_IMAGE) t.ima = tex_image_find(scene, &t);
  if (t.type == TEX_VOXEL && t.voxels[0]) {
    const int v = RE_scene_find(scene, RE_DATA_VOXEL, t.voxels);
    if (v < 0)
      return scene_error(scene, RE_ERROR_SCENE, "texture '%s': field 'voxels' names '%s', "
                         "which is not a voxels datablock of the scene", t.name, t.voxels);
    t.vox = voxel_scene_grid(scene, v);
    if (!t.vox) return scene->error_status != RE_OK ? scene->error_status : RE_ERROR_SCENE;
  }
  TexResult r;
  const int rgb = tex_eval(&t, co, 0u, &r);
  r_rgba[0] = rgb ? r.tr : 0.0f;
  r_rgba[1] = rgb ? r.tg : 0.0f;
  r_rgba[2] = rgb ? r.tb : 0.0f;
  r_rgba[3] = r.tin;
  return RE_OK;
}

RE_StatusCode RE_texture_stack_evaluate(RE_Scene *scene, int material_id,
                                        const RE_TexPoint *pt, RE_TexChannels *ch)
{
  const Material *ma = scene_data(scene, RE_DATA_MATERIAL, material_id);
  if (!ma)
    return scene_error(scene, RE_ERROR_ARGUMENT, "materials: no material with id %d",
                       material_id);
  RE_StatusCode stc = scene_resolve(scene);
  if (stc != RE_OK) return stc;
  int failed;
  TexStack *st = tex_stack_compile(scene, ma, &failed);
  if (failed) return RE_ERROR_SCENE;
  TexInput in;
  memcpy(in.glob, pt->glob, sizeof(in.glob));
  memcpy(in.orco, pt->orco, sizeof(in.orco));
  memcpy(in.normal, pt->normal, sizeof(in.normal));
  memcpy(in.uv, pt->uv, sizeof(in.uv));
  memcpy(in.window, pt->window, sizeof(in.window));
  TexChannels c = {{ch->col[0], ch->col[1], ch->col[2]}, ch->alpha, ch->emit, ch->ref,
                   ch->spec, ch->hard, ch->amb};
  tex_stack_eval(st, &in, &c);
  tex_stack_free(st);
  memcpy(ch->col, c.col, sizeof(c.col));
  ch->alpha = c.alpha, ch->emit = c.emit, ch->ref = c.ref, ch->spec = c.spec;
  ch->hard = c.hard, ch->amb = c.amb;
  return RE_OK;
}

/* ------------------------------------------- public API: a compiled stack */

struct RE_TexStack {
  TexStack *st;        /* NULL: no slot in use */
  RE_TexChannels base; /* the material's own channel values */
};

RE_TexStack *RE_texture_stack_new(RE_Scene *scene, int material_id, RE_StatusCode *r_status)
{
  RE_StatusCode unused;
  RE_StatusCode *status = r_status ? r_status : &unused;
  const Material *ma = scene_data(scene, RE_DATA_MATERIAL, material_id);
  if (!ma) {
    *status = scene_error(scene, RE_ERROR_ARGUMENT, "materials: no material with id %d",
                          material_id);
    return NULL;
  }
  *status = scene_resolve(scene);
  if (*status != RE_OK) return NULL;
  RE_TexStack *stack = calloc(1, sizeof(*stack));
  if (!stack) {
    *status = scene_error(scene, RE_ERROR_NOMEM, "out of memory compiling a texture stack");
    return NULL;
  }
  int failed;
  stack->st = tex_stack_compile(scene, ma, &failed);
  if (failed) {
    free(stack);
    *status = RE_scene_error_status(scene); /* what tex_stack_compile reported */
    return NULL;
  }
  /* as the renderer starts a cloud sample's channels (cloud_march.c) */
  stack->base = (RE_TexChannels){{ma->color[0], ma->color[1], ma->color[2]}, ma->alpha,
                                 ma->emit, ma->ref, ma->spec, (float)ma->hard, ma->amb};
  return stack;
}

void RE_texture_stack_free(RE_TexStack *stack)
{
  if (!stack) return;
  tex_stack_free(stack->st);
  free(stack);
}

void RE_texture_stack_channels(const RE_TexStack *stack, RE_TexChannels *r_ch)
{
  *r_ch = stack->base;
}

void RE_texture_stack_eval_n(const RE_TexStack *stack, const RE_TexPoint *pts,
                             RE_TexChannels *ch, int n)
{
  if (stack) tex_stack_eval_n(stack->st, pts, ch, n);
}
