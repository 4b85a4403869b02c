/* SPDX-License-Identifier: GPL-2.0-or-later
 * Shading input: what one camera sample (or one shading point) carries through
 * the pipeline.  One per worker thread, reused sample after sample; it also
 * holds the thread's counters, summed into RE_Stats at the end. */
#ifndef SHADING_H
#define SHADING_H

#include <stdatomic.h>

#include "render.h"

typedef struct ShadeInput {
  const RE_Render *re;
  RE_Stats stats;       /* this thread's counters */
  /* the sample */
  int px, py;           /* pixel */
  int sample;           /* OSA sample index */
  float orig[3], view[3]; /* camera ray origin and unit direction (world) */
  /* the surface hit being shaded */
  const RayHit *hit;
  float co[3];          /* world position */
  float ng[3];          /* geometric normal, unit, facing the viewer */
  float local[3];       /* object-space position */
  const Material *ma;
  const MaterialRen *mr;
  /* the clouds whose media contain the point being shaded (clouds.h
   * CloudSlots; NULL or empty: none): shadow rays start inside them */
  const struct CloudSlots *media;
  int shadow_skip_clouds; /* shadow rays see surfaces only (the light cache has the clouds) */
  /* shade_surface's diffuse lamp light at the hit, with and without shadows
   * (the Shadow pass is their ratio) */
  float light_lit[3], light_full[3];
  /* shade_surface scratch: the Orco texture space of the last mesh shaded,
   * cached per thread (mesh id + 1; 0 = none yet, as calloc leaves it) */
  int texspace_mesh1;
  float texspace_loc[3], texspace_size[3];
  /* the render's stop request (render.c's tile queue; NULL: never asked),
   * read by shade_cancelled every SHADE_CANCEL_POLL_SAMPLES samples */
  const volatile int *cancel;
  int cancel_countdown; /* samples left before the request is read again */
  /* the render's count of marched samples, by SHADE_CANCEL_POLL_SAMPLES
   * (its progress against the prepare's estimate; NULL: not counted) */
  _Atomic uint64_t *work_done;
  int stopped;          /* the request was seen: every march returns at once */
} ShadeInput;

/* Samples marched between two reads of the stop request: 4096 samples are
 * 0.4-4 ms of marching on one thread (0.1-1 us each, texture stacks
 * included), so a cancel stops the slowest cloud well within the 0.5 s the
 * user waits (issue 22), and one decrement per batch of samples costs
 * nothing measurable. */
#define SHADE_CANCEL_POLL_SAMPLES 4096

/* Whether the render was asked to stop, given the n samples marched since
 * the last call.  Once seen, the stop holds for the rest of the render: a
 * march asking this returns early, its sample unfinished (the cancelled
 * band is discarded, never stored as finished). */
static inline int shade_cancelled(ShadeInput *shi, int n)
{
  if (shi->stopped) return 1;
  if ((shi->cancel_countdown -= n) > 0) return 0;
  shi->cancel_countdown = SHADE_CANCEL_POLL_SAMPLES;
  if (shi->work_done)
    atomic_fetch_add_explicit(shi->work_done, SHADE_CANCEL_POLL_SAMPLES, memory_order_relaxed);
  return shi->stopped = shi->cancel != NULL && *shi->cancel != 0;
}

/* Shade the surface hit in shi: straight colour in r_col[0..2], alpha in
 * r_col[3].  (shade_surface.c) */
void shade_surface(ShadeInput *shi, float r_col[4]);

/* Sky colour seen along the camera ray in shi (world.c). */
void shade_sky(const ShadeInput *shi, float r_col[3]);

#endif
