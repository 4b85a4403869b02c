/* SPDX-License-Identifier: GPL-2.0-or-later
 * The compiled MTex stack's layout, private to the texture code:
 * texture_stack.c compiles and evaluates it, texture_bounds.c bounds it.
 * Everyone else sees only the opaque TexStack of texture.h. */
#ifndef TEXTURE_STACK_H
#define TEXTURE_STACK_H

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
/* The first slot of the Alpha tail: evaluation may stop before it. */
static inline int tex_stack_tail_start(const TexStack *st) { return st->len - st->alpha_tail; }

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
