/* SPDX-License-Identifier: GPL-2.0-or-later
 * The compiled MTex stack's layout, private to the texture code:
 * texture_stack.c compiles and evaluates it, texture_bounds.c bounds it.
 * Everyone else sees only the opaque TexStack of texture.h. */
#ifndef TEXTURE_STACK_H
#define TEXTURE_STACK_H

#include <math.h>

#include "material_types.h"
#include "texture.h"

typedef struct TexSlot {
  Tex tex;            /* copy, ramp sorted */
  float imat[4][4];   /* TEXCO_OBJECT */
  float ofs[3], size[3];
  int proj[3];        /* PROJ_* */
  int texco, blend, neg, no_rgb, stencil, talpha;
  float color[3], def_var;
  /* per channel factor (0 = not mapped), negative = Map To -1 (flip) */
  float colfac, alphafac, emitfac, reffac, specfac, hardfac, ambfac;
  unsigned seed;
  /* set by tex_stack_finish, for the batched evaluation (texture_simd.c): */
  int alpha_only; /* maps Alpha and nothing else, and is no stencil */
  int co_byte;    /* Global, Orco, Normal: byte offset of co in TexInput; else -1 */
} TexSlot;

struct TexStack {
  int len;
  unsigned flags;
  /* how many of the last slots map Alpha only, with Multiply (0: none;
   * tex_stack_finish): from the first of them on an Alpha of 0 stays 0
   * (0 times a finite factor), so the evaluation stops there (only the sign
   * of a zero Alpha may differ from evaluating the rest) */
  int alpha_tail;
  TexSlot slots[];
};

/* Set st's flags and alpha_tail from its len slots (tex_stack_compile does;
 * a stack built by hand calls it after filling the slots). */
void tex_stack_finish(TexStack *st);

/* Sort a texture's colour ramp keys by position, as Blender keeps them (the
 * stack's copy of a texture, and RE_texture_evaluate's). */
void tex_sort_ramp(Tex *t);
/* The first slot of the Alpha tail: evaluation may stop before it. */
static inline int tex_stack_tail_start(const TexStack *st) { return st->len - st->alpha_tail; }

/* Scalar blend of DVar `tex` into `out`: fact = texture value, facg = factor
 * (negative: Map To -1, swapping f and 1 - f).  Hue, Saturation and Color
 * have no meaning for a scalar and leave it; Value mixes. */
static inline float tex_blend_value(int mode, float tex, float out, float fact, float facg)
{
  const int flip = facg < 0.0f;
  facg = fabsf(facg);
  float f = fact * facg, fm = 1.0f - f, c;
  if (flip) {
    c = f;
    f = fm;
    fm = c;
  }
  const float gm = 1.0f - facg;
  switch (mode) {
    case MTEX_BLEND_MUL: return (gm + f * tex) * out;
    case MTEX_BLEND_SCREEN: return 1.0f - (gm + f * (1.0f - tex)) * (1.0f - out);
    case MTEX_BLEND_OVERLAY:
      return out < 0.5f ? out * (gm + 2.0f * f * tex)
                        : 1.0f - (gm + 2.0f * f * (1.0f - tex)) * (1.0f - out);
    case MTEX_BLEND_SUB: return out - f * tex;
    case MTEX_BLEND_ADD: return out + f * tex;
    case MTEX_BLEND_DIV: return tex != 0.0f ? fm * out + f * out / tex : out;
    case MTEX_BLEND_DIFF: return fm * out + f * fabsf(tex - out);
    case MTEX_BLEND_DARK: c = f * tex; return c < out ? c : out;
    case MTEX_BLEND_LIGHT: c = f * tex; return c > out ? c : out;
    case MTEX_BLEND_HUE:
    case MTEX_BLEND_SAT:
    case MTEX_BLEND_COLOR: return out;
    case MTEX_BLEND_VAL:
    case MTEX_BLEND_MIX:
    default: return f * tex + fm * out;
  }
}

static inline float tex_clamp01(float v) { return v < 0.0f ? 0.0f : (v > 1.0f ? 1.0f : v); }

/* Texture coordinates of slot s at point in (the slot's mapping: coordinates,
 * projection, ofs, size): texvec = size * (co[proj] + ofs). */
void tex_slot_coords(const TexSlot *s, const TexInput *in, float r_tv[3]);
/* Blend slot s's texture result r (rgb: r's colour is meaningful) into ch,
 * with the running stencil (No RGB, Neg, Stencil, the Map To channels and
 * their blend modes, texture_stack.c's header).  tex_stack_eval is
 * tex_slot_coords, tex_eval and this, slot after slot. */
void tex_slot_blend(const TexSlot *s, TexResult r, int rgb, float *stencil, TexChannels *ch);

/* Slot i (0 <= i < tex_stack_len(st)) of a compiled stack. */
static inline const TexSlot *tex_stack_slot(const TexStack *st, int i) { return &st->slots[i]; }

#endif
