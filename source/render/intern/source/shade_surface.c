/* SPDX-License-Identifier: GPL-2.0-or-later
 * BI's Normal material on a surface hit: the lamp loop (BI_FACTS.md,
 * "Materials"):
 *   diffuse  += is * visifac * Ref * shadow * lampcol * matcol   per lamp
 *   specular += shadow * Spec * visifac * specfac * lampcol * speccol
 *   colour    = matcol * Emit + diffuse + specular + Amb * world ambient * matcol
 * with is the diffuse shader's value, visifac the lamp's falloff and spot
 * cone (lamp.c), shadow the ray-traced light fraction (shadow.c). */
#include <math.h>
#include <string.h>

#include "shaders.h"
#include "shadow.h"

/* The material values shading uses, after textures (BI's ShadeInput r, g, b,
 * alpha, emit, refl, spec, har, amb). */
typedef struct SurfaceChannels {
  float col[3], spec_col[3];
  float alpha, emit, ref, spec, amb;
  float hard;
} SurfaceChannels;

static float dot3(const float a[3], const float b[3])
{
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void channels_init(const Material *ma, SurfaceChannels *ch)
{
  for (int k = 0; k < 3; k++) {
    ch->col[k] = ma->color[k];
    ch->spec_col[k] = ma->spec_color[k];
  }
  ch->alpha = ma->alpha;
  ch->emit = ma->emit;
  ch->ref = ma->ref;
  ch->spec = ma->spec;
  ch->amb = ma->amb;
  ch->hard = (float)ma->hard;
}

/* Texture coordinates of the hit (Orco, Global, Normal, Window; no UVs on
 * our meshes) and the stack blended into ch (texture.h, tex_stack_eval). */
static void shade_textures(ShadeInput *shi, SurfaceChannels *ch)
{
  const RE_Render *re = shi->re;
  const TexStack *st = shi->mr->stack;
  const unsigned flags = tex_stack_flags(st);
  TexInput in;
  memset(&in, 0, sizeof(in));
  for (int k = 0; k < 3; k++) {
    in.glob[k] = shi->co[k];
    in.normal[k] = shi->ng[k];
  }
  if ((flags & TEX_NEEDS_ORCO) && shi->hit != NULL) {
    const Object *ob = scene_data(re->scene, RE_DATA_OBJECT, shi->hit->object);
    if (ob != NULL && ob->mesh_id >= 0) {
      if (shi->texspace_mesh1 != ob->mesh_id + 1) {
        tex_mesh_texspace(&SCENE_MESHES(re->scene)[ob->mesh_id], shi->texspace_loc,
                          shi->texspace_size);
        shi->texspace_mesh1 = ob->mesh_id + 1;
      }
      for (int k = 0; k < 3; k++) {
        in.orco[k] = (shi->local[k] - shi->texspace_loc[k]) / shi->texspace_size[k];
      }
    }
  }
  if (flags & TEX_NEEDS_WINDOW) {
    float jx = 0.5f, jy = 0.5f;
    if (re->osa > 1 && shi->sample >= 0 && shi->sample < re->osa) {
      jx = re->jit[shi->sample][0];
      jy = re->jit[shi->sample][1];
    }
    in.window[0] = 2.0f * ((float)shi->px + jx) / (float)re->width - 1.0f;
    in.window[1] = 2.0f * ((float)shi->py + jy) / (float)re->height - 1.0f;
  }
  TexChannels tc;
  for (int k = 0; k < 3; k++) tc.col[k] = ch->col[k];
  tc.alpha = ch->alpha;
  tc.emit = ch->emit;
  tc.ref = ch->ref;
  tc.spec = ch->spec;
  tc.hard = ch->hard;
  tc.amb = ch->amb;
  tex_stack_eval(st, &in, &tc);
  shi->stats.texture_evals++;
  for (int k = 0; k < 3; k++) ch->col[k] = tc.col[k];
  ch->alpha = tc.alpha;
  ch->emit = tc.emit;
  ch->ref = tc.ref;
  ch->spec = tc.spec;
  ch->hard = tc.hard;
  ch->amb = tc.amb;
}

/* Diffuse shader value for one lamp (before visifac, Ref, shadow).
 * `inp` is n.l, or the area lamp's energy for area lamps (BI passes it to
 * the nl-based shaders in place of n.l). */
static float diffuse_shader(const Material *ma, const LampRen *lr, const float n[3],
                            const float l[3], const float v[3], float nl, float inp)
{
  float is;
  switch (ma->diffuse_shader) {
    case MA_DIFF_ORENNAYAR:
      is = shade_diffuse_orennayar(n, l, v, ma->roughness);
      if (lr->type == LA_AREA) is = nl > 0.0f ? is * inp / nl : 0.0f;
      break;
    case MA_DIFF_TOON:
      is = shade_diffuse_toon(n, l, ma->diffuse_toon_size, ma->diffuse_toon_smooth);
      break;
    case MA_DIFF_MINNAERT:
      is = shade_diffuse_minnaert(n, l, v, ma->darkness);
      if (lr->type == LA_AREA) is = nl > 0.0f ? is * inp / nl : 0.0f;
      break;
    case MA_DIFF_FRESNEL:
      is = shade_diffuse_fresnel(n, l, ma->diffuse_fresnel, ma->diffuse_fresnel_factor);
      break;
    default:
      is = shade_diffuse_lambert(inp);
      break;
  }
  return is;
}

static float specular_shader(const Material *ma, const float n[3], const float l[3],
                             const float v[3], float hard)
{
  switch (ma->specular_shader) {
    case MA_SPEC_PHONG: return shade_spec_phong(n, l, v, hard);
    case MA_SPEC_BLINN: return shade_spec_blinn(n, l, v, ma->specular_ior, hard);
    case MA_SPEC_TOON:
      return shade_spec_toon(n, l, v, ma->specular_toon_size, ma->specular_toon_smooth);
    case MA_SPEC_WARDISO: return shade_spec_wardiso(n, l, v, ma->specular_slope);
    default: return shade_spec_cooktorr(n, l, v, hard);
  }
}

/* BI's OnlyShadow: no colour; alpha = Alpha * (mean shadowed fraction over
 * the shadow-casting lamps that light the point). */
static void shade_only_shadow(ShadeInput *shi, const SurfaceChannels *ch, const float vn[3],
                              float r_col[4])
{
  const RE_Render *re = shi->re;
  float lit_sum = 0.0f;
  int count = 0;
  const ShadowReceiver rcv = shadow_receiver_of(shi);
  for (int li = 0; li < re->totlamp; li++) {
    const LampRen *lr = &re->lamps[li];
    if (!shadow_enabled(re, shi->ma, lr)) continue;
    float lv[3], dist;
    float vis = lamp_visibility(lr, shi->co, lv, &dist);
    if (vis <= 0.0f || dot3(vn, lv) <= 0.0f) continue;
    float sh[3];
    shadow_lamp(shi, lr, &rcv, shi->co, shi->ng, sh);
    lit_sum += (sh[0] + sh[1] + sh[2]) / 3.0f;
    count++;
  }
  r_col[0] = r_col[1] = r_col[2] = 0.0f;
  r_col[3] = count > 0 ? ch->alpha * (1.0f - lit_sum / (float)count) : 0.0f;
}

/* Lamp lr's diffuse intensity at the surface (before shadow; 0 with No
 * Diffuse): BI's hemi term 0.5 n.l + 0.5, else the material's diffuse
 * shader of the lamp's incidence inp, times visibility and Ref. */
static float lamp_diffuse(const Material *ma, const SurfaceChannels *ch, const LampRen *lr,
                          const float vn[3], const float lv[3], const float v[3], float nl,
                          float inp, float visifac)
{
  if (lr->la->no_diffuse) return 0.0f;
  float is = lr->type == LA_HEMI ? 0.5f * nl + 0.5f : diffuse_shader(ma, lr, vn, lv, v, nl, inp);
  return is * visifac * ch->ref;
}

/* Lamp lr's specular factor at the surface (before shadow; 0 with No
 * Specular or Spec 0): a hemi lamp's plain power of n.h (BI: no specular
 * shader), else Spec times visibility times the material's specular shader
 * (times the area lamp's energy inp). */
static float lamp_specular(const Material *ma, const SurfaceChannels *ch, const LampRen *lr,
                           const float vn[3], const float lv[3], const float v[3], float inp,
                           float visifac)
{
  if (lr->la->no_specular || ch->spec == 0.0f) return 0.0f;
  if (lr->type == LA_HEMI) {
    float h[3] = {lv[0] + v[0], lv[1] + v[1], lv[2] + v[2]};
    float hl = sqrtf(dot3(h, h));
    float nh = hl > 0.0f ? dot3(vn, h) / hl : 0.0f;
    return nh > 0.0f ? ch->spec * powf(nh, ch->hard) : 0.0f;
  }
  float sf = specular_shader(ma, vn, lv, v, ch->hard);
  if (lr->type == LA_AREA) sf *= inp;
  return ch->spec * visifac * sf;
}

/* Lamp lr's light on the surface added to diff and spec (and to the
 * shading input's lit / full light for the Shadow pass): diffuse i and
 * specular t, the shadow cast only where they contribute; the shadowed part
 * of the diffuse light takes the lamp's shadow colour. */
static void shade_lamp(ShadeInput *shi, const Material *ma, const SurfaceChannels *ch,
                       const LampRen *lr, const ShadowReceiver *rcv, const float v[3],
                       float diff[3], float spec[3])
{
  const Lamp *la = lr->la;
  const float *vn = shi->ng;
  float lv[3], dist;
  float visifac = lamp_visibility(lr, shi->co, lv, &dist);
  if (visifac <= 0.0f) return;
  float nl = dot3(vn, lv);
  float inp = lr->type == LA_AREA ? lamp_area_energy(lr, shi->co, vn) : nl;
  const float i = lamp_diffuse(ma, ch, lr, vn, lv, v, nl, inp, visifac);
  const float t = lamp_specular(ma, ch, lr, vn, lv, v, inp, visifac);
  if (i <= 0.0f && t <= 0.0f) return;

  float sh[3] = {1.0f, 1.0f, 1.0f};
  shadow_lamp(shi, lr, rcv, shi->co, shi->ng, sh);
  if (i > 0.0f) {
    for (int k = 0; k < 3; k++) {
      float lc = sh[k] * lr->col[k] + (1.0f - sh[k]) * la->shadow_color[k];
      diff[k] += i * lc * ch->col[k];
      shi->light_lit[k] += i * sh[k] * fabsf(lr->col[k]);
      shi->light_full[k] += i * fabsf(lr->col[k]);
    }
  }
  if (t > 0.0f) {
    float shm = (sh[0] + sh[1] + sh[2]) / 3.0f;
    for (int k = 0; k < 3; k++) spec[k] += shm * t * lr->col[k] * ch->spec_col[k];
  }
}

void shade_surface(ShadeInput *shi, float r_col[4])
{
  const RE_Render *re = shi->re;
  const Material *ma = shi->ma ? shi->ma : &re->default_material;
  SurfaceChannels ch;
  channels_init(ma, &ch);
  for (int k = 0; k < 3; k++) shi->light_lit[k] = shi->light_full[k] = 0.0f;

  /* textures blend into the channels before any lighting */
  if (shi->mr != NULL && shi->mr->stack != NULL) shade_textures(shi, &ch);

  if (ma->shadeless) {
    for (int k = 0; k < 3; k++) r_col[k] = ch.col[k];
    r_col[3] = ch.alpha;
    return;
  }

  /* flat shading: the shading normal is the geometric one, facing the viewer */
  const float *vn = shi->ng;
  const float v[3] = {-shi->view[0], -shi->view[1], -shi->view[2]};

  if (ma->only_shadow) {
    shade_only_shadow(shi, &ch, vn, r_col);
    return;
  }

  float diff[3], spec[3] = {0.0f, 0.0f, 0.0f};
  for (int k = 0; k < 3; k++) diff[k] = ch.col[k] * ch.emit;
  const ShadowReceiver rcv = shadow_receiver_of(shi);
  for (int li = 0; li < re->totlamp; li++)
    shade_lamp(shi, ma, &ch, &re->lamps[li], &rcv, v, diff, spec);

  /* ambient: Amb * world ambient, lighting the material colour */
  const float *amb = re->scene->world.ambient;
  for (int k = 0; k < 3; k++) {
    diff[k] += ch.amb * amb[k] * ch.col[k];
    r_col[k] = diff[k] + spec[k];
  }
  r_col[3] = ch.alpha;
}
