/* SPDX-License-Identifier: GPL-2.0-or-later
 * The light cache's sweep for sun lamps.
 *
 * The grid's slices along the light's largest axis a are crossed one after
 * another, away from the sun, by rays parallel to the light: a lattice of
 * them, LC_SUN_RAY_SPACING cells apart across the slices, shifted by
 * D = -cell_a l_bc / |l_a| from one slice to the next.  Each ray carries its
 * own optical depth and surface transmittance across the slices:
 *   tau(x_k) = tau(x_k-1) + h (sigma(x_k) + sigma(x_k-1)) / 2,
 *   S(x_k) = S(x_k-1) S(x_k, x_k-1),  T = S exp(-tau),
 * h = cell_a / |l_a| (the trapezoid rule, as the thesis's marches), sigma
 * bilinear on the slice, S(x, y) the surfaces on the segment (traced only
 * near a caster).  A node of the slice takes the bilinear mix of the four
 * rays around it (their optical depths and surfaces mixed apart, as the
 * sweep for lamps at a point, light_cache_local.c).
 *
 * The rays are never resampled, so no error accumulates along them and no
 * numerical diffusion rounds off the kink of T where light enters a cloud
 * through a face the sweep runs along (the resampling sweep this replaced:
 * docs/design.md; tests/test_light_cache_bias.py holds the bias).
 *
 * Cost: about 1 / LC_SUN_RAY_SPACING^2 steps a node.  The records are kept in rings (ray i at i mod
 * ring), only for the rays in the zone around the grid on the current slice: a ray
 * moves at most one cell sideways per slice (|l_b|, |l_c| <= |l_a|), so it
 * cannot jump the zone, and one entering the zone starts with a full shadow
 * ray toward the sun (by convexity it met nothing of the zone before). */
#include <math.h>
#include <stdlib.h>

#include "light_cache_intern.h"
#include "shadow.h"

/* Spacing of the rays across the slices, in cells: a node mixes the rays
 * less than this from it.  Closer rays are a little more accurate for twice
 * the steps; one cell was the better trade (error and cost measured in
 * docs/benchmarks.md, "Figures from code comments"). */
#define LC_SUN_RAY_SPACING 1.0f
/* Rays kept at most (20 bytes each): 80 MiB; a larger slice spaces its rays
 * wider when they are closer than a cell (LC_SUN_RAY_SPACING < 1). */
#define LC_SUN_MAX_RAYS (1 << 22)

/* A ray's record: the surfaces' transmittance (RGB), the clouds' optical
 * depth from the sun, sigma at its point on the slice. */
enum { SUN_S = 0, SUN_TAU = 3, SUN_SIGMA = 4, SUN_FLOATS = 5 };

static inline int ring_slot(int i, int ring)
{
  const int m = i % ring;
  return m < 0 ? m + ring : m;
}

/* Bilinear sigma on slice `slice` of axis a at grid units (ub, uc); 0 off
 * the slice (the margin nodes are outside every cloud). */
static float sun_sigma(const LightCache *lc, int a, int slice, float ub, float uc)
{
  const int b = (a + 1) % 3, c = (a + 2) % 3;
  if (!(ub >= 0.0f && uc >= 0.0f && ub <= (float)(lc->n[b] - 1) && uc <= (float)(lc->n[c] - 1)))
    return 0.0f;
  int ib = (int)ub, ic = (int)uc;
  if (ib > lc->n[b] - 2) ib = lc->n[b] - 2;
  if (ic > lc->n[c] - 2) ic = lc->n[c] - 2;
  const float wb = ub - (float)ib, wc = uc - (float)ic;
  /* by index steps, not an index array written through run-time axes (a
   * store read back by a wider load: missed store forwarding) */
  size_t st[3];
  lc_strides(lc, st);
  const float *v = &lc->sigma[(size_t)slice * st[a] + (size_t)ib * st[b] + (size_t)ic * st[c]];
  const float s0 = v[0] + wb * (v[st[b]] - v[0]);
  const float s1 = v[st[c]] + wb * (v[st[c] + st[b]] - v[st[c]]);
  return s0 + wc * (s1 - s0);
}

/* From x to the sun: a march through the sigma grid and one surface ray.
 * r holds SUN_S and SUN_TAU. */
static void sun_full_path(ShadeInput *shi, const Job *job, const float x[3], float *r)
{
  const float *l = job->dir;
  r[SUN_TAU] = lc_sigma_march(job->lc, x, l, lc_grid_exit(job->lc, x, l),
                              &shi->stats.light_cache_steps);
  lc_surface_trans(shi, job, x, l, SHADOW_SUN_TMAX, &r[SUN_S]);
}

/* The rays' window on the current slice: those within the zone (the grid
 * grown by LC_RAY_ZONE_CELLS) along b and c.  0 when none. */
static int sun_window(const LightCache *lc, SunFace *f)
{
  const int a = f->axis, ax[2] = {(a + 1) % 3, (a + 2) % 3};
  int r0[2], r1[2];
  for (int q = 0; q < 2; q++) {
    const float cell = lc->cell[ax[q]];
    const float lo = -LC_RAY_ZONE_CELLS * cell;
    const float hi = ((float)(lc->n[ax[q]] - 1) + LC_RAY_ZONE_CELLS) * cell;
    const float shift = (float)f->rank * f->D[q];
    r0[q] = (int)ceilf((lo - shift) / f->dX[q]);
    r1[q] = (int)floorf((hi - shift) / f->dX[q]);
    /* the window never outgrows the ring (float rounding at its ends) */
    if (r1[q] - r0[q] + 1 > f->ring[q]) r1[q] = r0[q] + f->ring[q] - 1;
    if (r0[q] > r1[q]) return 0;
  }
  f->i0 = r0[0];
  f->i1 = r1[0];
  f->j0 = r0[1];
  f->j1 = r1[1];
  return 1;
}

/* Row j0 + row of the rays at the current slice: their records, in place in
 * job->cur, from their records on the previous slice. */
static void sun_ray_row(Job *job, ShadeInput *shi, int row)
{
  const LightCache *lc = job->lc;
  const SunFace *f = &job->sun;
  const float *l = job->dir;
  const int a = f->axis, b = (a + 1) % 3, c = (a + 2) % 3;
  const int j = f->j0 + row;
  /* offsets from the grid's first node (small numbers, precise far from
   * the origin) */
  const float oc = (float)j * f->dX[1] + (float)f->rank * f->D[1];
  const float uc = oc * lc->inv_cell[c];
  const int row_followed = f->rank > 0 && j >= f->pj0 && j <= f->pj1;
  float *ring_row = &job->cur[SUN_FLOATS * (size_t)ring_slot(j, f->ring[1]) * (size_t)f->ring[0]];
  float x[3];
  x[a] = lc->bmin[a] + lc->cell[a] * (float)f->slice;
  x[c] = lc->bmin[c] + oc;
  for (int i = f->i0; i <= f->i1; i++) {
    const float ob = (float)i * f->dX[0] + (float)f->rank * f->D[0];
    x[b] = lc->bmin[b] + ob;
    float *r = ring_row + SUN_FLOATS * (size_t)ring_slot(i, f->ring[0]);
    const float sig = sun_sigma(lc, a, f->slice, ob * lc->inv_cell[b], uc);
    shi->stats.light_cache_steps++;
    if (row_followed && i >= f->pi0 && i <= f->pi1) {
      r[SUN_TAU] += 0.5f * f->h * (sig + r[SUN_SIGMA]);
      if (lc->casters_inside && lc_segment_near_caster(lc, x, l, f->h, NULL, lc->ncaster_box)) {
        float st[3];
        lc_surface_trans(shi, job, x, l, f->h, st);
        for (int k = 0; k < 3; k++) r[SUN_S + k] *= st[k];
      }
    }
    else {
      sun_full_path(shi, job, x, r);
    }
    r[SUN_SIGMA] = sig;
  }
}

/* Row ic (along axis c) of the current slice's nodes: the bilinear mix of
 * the rays around them. */
static void sun_fill_row(Job *job, ShadeInput *shi, int ic)
{
  const LightCache *lc = job->lc;
  const SunFace *f = &job->sun;
  const int a = f->axis, b = (a + 1) % 3, c = (a + 2) % 3;
  size_t st[3];
  lc_strides(lc, st);
  const size_t node0 = (size_t)f->slice * st[a] + (size_t)ic * st[c];
  const float fv = ((float)ic * lc->cell[c] - (float)f->rank * f->D[1]) / f->dX[1];
  int j0 = (int)floorf(fv);
  float wv = fv - (float)j0;
  if (j0 == f->j1 && wv == 0.0f) {
    j0--;
    wv = 1.0f;
  }
  const int row_ok = j0 >= f->j0 && j0 + 1 <= f->j1;
  const size_t ring_u = (size_t)f->ring[0];
  const float *row0 = &job->cur[SUN_FLOATS * (size_t)ring_slot(j0, f->ring[1]) * ring_u];
  const float *row1 = &job->cur[SUN_FLOATS * (size_t)ring_slot(j0 + 1, f->ring[1]) * ring_u];
  for (int ib = 0; ib < lc->n[b]; ib++) {
    const float fu = ((float)ib * lc->cell[b] - (float)f->rank * f->D[0]) / f->dX[0];
    int i0 = (int)floorf(fu);
    float wu = fu - (float)i0;
    if (i0 == f->i1 && wu == 0.0f) {
      i0--;
      wu = 1.0f;
    }
    float r[SUN_FLOATS];
    if (row_ok && i0 >= f->i0 && i0 + 1 <= f->i1) {
      const float *rec[4] = {row0 + SUN_FLOATS * (size_t)ring_slot(i0, f->ring[0]),
                             row0 + SUN_FLOATS * (size_t)ring_slot(i0 + 1, f->ring[0]),
                             row1 + SUN_FLOATS * (size_t)ring_slot(i0, f->ring[0]),
                             row1 + SUN_FLOATS * (size_t)ring_slot(i0 + 1, f->ring[0])};
      /* nested linear interpolations: four equal records mix to the same
       * value (surfaces' S = 1 stays 1: the cache then keeps no S) */
      for (int k = 0; k < SUN_SIGMA; k++) {
        const float x0 = rec[0][k] + wu * (rec[1][k] - rec[0][k]);
        const float x1 = rec[2][k] + wu * (rec[3][k] - rec[2][k]);
        r[k] = x0 + wv * (x1 - x0);
      }
    }
    else {
      /* not expected (the zone is wider than a ray spacing): its own ray */
      float p[3];
      int ijk[3];
      ijk[a] = f->slice;
      ijk[b] = ib;
      ijk[c] = ic;
      lc_node_pos(lc, ijk[0], ijk[1], ijk[2], p);
      sun_full_path(shi, job, p, r);
    }
    const float tr = expf(-r[SUN_TAU]);
    const size_t node = node0 + (size_t)ib * st[b];
    float *acc = &job->accum[3 * node];
    for (int k = 0; k < 3; k++) acc[k] += job->weight * (r[SUN_S + k] * tr);
    job->accum_k[node] += job->weight * tr;
  }
}

/* The ray spacing (world) along the two axes across slices of axis a and
 * the rings' sizes (rays kept along each). */
static void sun_layout(const LightCache *lc, int a, float r_dX[2], int r_ring[2])
{
  const int ax[2] = {(a + 1) % 3, (a + 2) % 3};
  float spacing = LC_SUN_RAY_SPACING;
  for (;;) {
    double rays = 1.0;
    for (int q = 0; q < 2; q++) {
      /* the window spans the zone: (n - 1 + 2 zone) cells, plus one ray for
       * its rounding at either end */
      const float span = (float)(lc->n[ax[q]] - 1) + 2.0f * LC_RAY_ZONE_CELLS;
      r_ring[q] = (int)floorf(span / spacing) + 2;
      r_dX[q] = spacing * lc->cell[ax[q]];
      rays *= (double)r_ring[q];
    }
    if (rays <= (double)LC_SUN_MAX_RAYS || spacing >= 1.0f) return;
    spacing = fminf(1.0f, spacing * (float)sqrt(rays / (double)LC_SUN_MAX_RAYS));
  }
}

size_t lc_sun_sweep_bytes(const LightCache *lc)
{
  size_t m = 0;
  for (int a = 0; a < 3; a++) {
    float dX[2];
    int ring[2];
    sun_layout(lc, a, dX, ring);
    const size_t bytes = sizeof(float) * SUN_FLOATS * (size_t)ring[0] * (size_t)ring[1];
    if (bytes > m) m = bytes;
  }
  return m;
}

int lc_sun_sweep(Job *job, Worker *workers, int threads)
{
  const LightCache *lc = job->lc;
  const float *l = job->dir;
  int a = 0;
  for (int k = 1; k < 3; k++) {
    if (fabsf(l[k]) > fabsf(l[a])) a = k;
  }
  SunFace *f = &job->sun;
  f->axis = a;
  const int b = (a + 1) % 3, c = (a + 2) % 3;
  sun_layout(lc, a, f->dX, f->ring);
  f->h = lc->cell[a] / fabsf(l[a]);
  f->D[0] = -f->h * l[b];
  f->D[1] = -f->h * l[c];
  float *rays = malloc(sizeof(float) * SUN_FLOATS * (size_t)f->ring[0] * (size_t)f->ring[1]);
  if (!rays) return 0;
  job->cur = rays;
  /* from the slice facing the sun */
  int started = 0;
  for (int k = 0; k < lc->n[a] && !lc_job_stopped(job); k++) {
    f->slice = l[a] > 0.0f ? lc->n[a] - 1 - k : k;
    f->rank = k;
    if (!sun_window(lc, f)) {
      started = 0;
      continue;
    }
    if (!started) f->pi0 = f->pj0 = 1, f->pi1 = f->pj1 = 0; /* no previous rays */
    started = 1;
    job->run(job, workers, threads, sun_ray_row, f->j1 - f->j0 + 1);
    job->run(job, workers, threads, sun_fill_row, lc->n[c]);
    f->pi0 = f->i0;
    f->pi1 = f->i1;
    f->pj0 = f->j0;
    f->pj1 = f->j1;
  }
  free(rays);
  job->cur = NULL;
  return 1;
}
