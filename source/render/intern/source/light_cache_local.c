/* SPDX-License-Identifier: GPL-2.0-or-later
 * The light cache's sweep for lamps at a point (Lamp, Spot, Area samples).
 *
 * The sun's sweep moves a slice of nodes along parallel rays.  A lamp at a
 * point P sends its rays out radially, so the grid is split into the six
 * faces of the cube around P (a node belongs to the face of its largest
 * |x_k - P_k|).  Per face of axis a, rays leave P through a grid of points
 * on the face's last plane; ray (u, v) meets the plane at distance z along
 * the axis at x = P + z (sign e_a + u e_b + v e_c).  The grid's planes along a
 * are crossed one after another, away from P, and each ray carries its own
 * optical depth and surface transmittance across them:
 *   tau(x_k) = tau(x_k-1) + h (sigma(x_k) + sigma(x_k-1)) / 2,
 *   S(x_k) = S(x_k-1) S(x_k, x_k-1),  T = S exp(-tau),
 * h = cell sqrt(1 + u^2 + v^2) (the trapezoid rule, as the sun's sweep and
 * the thesis's marches), sigma bilinear on the plane, S(x, y) the surfaces
 * on the segment (traced only near a caster).  A node of the plane takes the
 * bilinear mix of the four rays around it, their optical depths mixed as
 * mean extinction along their paths (tau / length, times the node's: rays
 * near P differ in length from P by a good part of a cell).  The rays are
 * never resampled, so no blur accumulates along them; the nodes' blur is
 * that of the rays' spacing, half a cell where they leave the grid and finer
 * toward P (thinning the rays where they crowd near P magnified the blur
 * of a caster near P: docs/design.md).  Cost: rays x planes, 4 a node where
 * the rays leave the grid and more toward P (light_cache_steps counts them;
 * figures in docs/benchmarks.md), against nodes x side for a march from
 * every node. */
#include <math.h>
#include <stdlib.h>

#include "light_cache_intern.h"
#include "shadow.h"

/* Spacing of a face's rays on its last plane, in cells.  Half a cell keeps
 * the error near a march from every node's; wider spacing saves steps but
 * samples the edges of shafts unevenly (figures in docs/benchmarks.md,
 * "Figures from code comments"). */
#define LC_RAY_SPACING 0.5f
/* Rays per face at most: bounds the two slices the sweep holds (20 bytes a
 * ray each) at 80 MiB; a face needing more spaces its rays wider. */
#define LC_LOCAL_MAX_RAYS (1 << 21)

static float plane_sigma(const LightCache *lc, int a, int plane, const float x[3])
{
  const int b = (a + 1) % 3, c = (a + 2) % 3;
  const float ub = (x[b] - lc->bmin[b]) * lc->inv_cell[b];
  const float uc = (x[c] - lc->bmin[c]) * lc->inv_cell[c];
  /* outside the grid: the margin nodes are outside every cloud */
  if (!(ub >= 0.0f && uc >= 0.0f && ub <= (float)(lc->n[b] - 1) && uc <= (float)(lc->n[c] - 1)))
    return 0.0f;
  int ib = (int)ub, ic = (int)uc;
  if (ib > lc->n[b] - 2) ib = lc->n[b] - 2;
  if (ic > lc->n[c] - 2) ic = lc->n[c] - 2;
  const float wb = ub - (float)ib, wc = uc - (float)ic;
  /* by index steps, not an index array written through run-time axes (see
   * sweep_row in light_cache.c) */
  size_t st[3];
  lc_strides(lc, st);
  const float *v = &lc->sigma[(size_t)plane * st[a] + (size_t)ib * st[b] + (size_t)ic * st[c]];
  float sum = 0.0f;
  for (int corner = 0; corner < 4; corner++) {
    const int db = corner & 1, dc = corner >> 1;
    sum += (db ? wb : 1.0f - wb) * (dc ? wc : 1.0f - wc) * v[db * st[b] + dc * st[c]];
  }
  return sum;
}

/* A ray's record on a plane: the surfaces' transmittance from P (RGB), the
 * clouds' optical depth from P, and sigma at its point (< 0: not followed,
 * outside the zone).  The optical depth is kept apart from the surfaces so
 * that rays can be mixed as mean extinction along their paths (below). */
enum { RAY_S = 0, RAY_TAU = 3, RAY_SIGMA = 4, RAY_FLOATS = 5 };

/* From x to P by a march through the sigma grid and one surface ray: where
 * a ray starts.  r holds RAY_S and RAY_TAU. */
static void full_path(ShadeInput *shi, const Job *job, const float x[3], const float dir[3],
                      float dist, float *r)
{
  const float tmax = dist * (1.0f - SHADOW_BIAS_REL);
  const float tend = fminf(tmax, lc_grid_exit(job->lc, x, dir));
  r[RAY_TAU] = lc_sigma_march(job->lc, x, dir, tend, &shi->stats.light_cache_steps);
  lc_surface_trans(shi, job, x, dir, tmax, &r[RAY_S]);
}

/* The length of ray i, j per unit z (sqrt(1 + u^2 + v^2)). */
static inline float ray_norm(const LocalFace *f, int i, int j)
{
  const int b = (f->axis + 1) % 3, c = (f->axis + 2) % 3;
  const float u = (f->X0[0] + f->dX[0] * (float)i - f->P[b]) / f->zref;
  const float v = (f->X0[1] + f->dX[1] * (float)j - f->P[c]) / f->zref;
  return sqrtf(1.0f + u * u + v * v);
}

/* The bilinear mix of four rays' records (weights w, the rays' lengths per
 * unit z norms) for a path of length norm per unit z: surfaces mixed as
 * they are, the optical depth as mean extinction (tau / length), so rays of
 * different lengths from P (a lamp near the grid) mix without the bias of
 * mixing their depths (exact in a uniform medium). */
static void mix_rays(const float *const rec[4], const float w[4], const float norms[4],
                     float norm, float *r)
{
  for (int k = 0; k < RAY_FLOATS; k++) r[k] = 0.0f;
  float ext = 0.0f;
  for (int q = 0; q < 4; q++) {
    r[RAY_SIGMA] += w[q] * rec[q][RAY_SIGMA];
    ext += w[q] * rec[q][RAY_TAU] / norms[q];
  }
  r[RAY_TAU] = ext * norm;
  /* the surfaces as nested linear interpolations (w is bilinear: w[1] + w[3]
   * the weight of the second ray along u, w[2] + w[3] along v): four equal
   * records mix to the same value, so S = 1 stays 1 and the cache keeps no S */
  const float wu = w[1] + w[3], wv = w[2] + w[3];
  for (int k = RAY_S; k < RAY_S + 3; k++) {
    const float x0 = rec[0][k] + wu * (rec[1][k] - rec[0][k]);
    const float x1 = rec[2][k] + wu * (rec[3][k] - rec[2][k]);
    r[k] = x0 + wv * (x1 - x0);
  }
}

/* The z of plane `plane` (its distance from P along the face's axis), and
 * its distance dz below the reference plane (z_ref - z, exact from the
 * grid's indices, never a difference of two large numbers). */
static float plane_z(const LightCache *lc, const LocalFace *f, int plane, float *r_dz)
{
  const int a = f->axis;
  *r_dz = lc->cell[a] * (float)(f->sign * (f->ref - plane));
  return (float)f->sign * (lc->bmin[a] + lc->cell[a] * (float)plane - f->P[a]);
}

/* A ray is named by where it crosses the reference plane, X (world), so
 * its point on another plane is X - (X - P) dz / z_ref and a node p's ray is
 * p + (p - P) dz / z: a small correction to a position in the grid, precise
 * for a lamp far away (P - X large but only ever scaled down). */
static inline float ray_to_plane(float X, float P, float dz, float zref)
{
  return X - (X - P) * (dz / zref);
}
static inline float plane_to_ray(float p, float P, float dz, float z)
{
  return p + (p - P) * (dz / z);
}

/* Ray (i, j)'s record on the previous plane; NULL when there is none (the
 * first plane, or the ray was not followed there). */
static const float *prev_ray(const LocalFace *f, const float *prev, int i, int j)
{
  if (f->first || i < f->pi0 || i > f->pi1 || j < f->pj0 || j > f->pj1) return NULL;
  const float *in = &prev[RAY_FLOATS * ((size_t)j * f->nu + i)];
  return in[RAY_SIGMA] < 0.0f ? NULL : in;
}

/* Row j of the face's rays at the current plane, their records into
 * job->cur from those on the previous plane in job->prev. */
static void ray_row(Job *job, ShadeInput *shi, int row)
{
  const LightCache *lc = job->lc;
  const LocalFace *f = &job->face;
  const int j = f->j0 + row;
  const int a = f->axis, b = (a + 1) % 3, c = (a + 2) % 3;
  float dz;
  const float z = plane_z(lc, f, f->plane, &dz);
  const float Xc = f->X0[1] + f->dX[1] * (float)j;
  const float v = (Xc - f->P[c]) / f->zref;
  for (int i = f->i0; i <= f->i1; i++) {
    const float Xb = f->X0[0] + f->dX[0] * (float)i;
    const float u = (Xb - f->P[b]) / f->zref;
    float *out = &job->cur[RAY_FLOATS * ((size_t)j * f->nu + i)];
    float x[3];
    x[a] = lc->bmin[a] + lc->cell[a] * (float)f->plane;
    x[b] = ray_to_plane(Xb, f->P[b], dz, f->zref);
    x[c] = ray_to_plane(Xc, f->P[c], dz, f->zref);
    if (!(x[b] >= f->lo[b] && x[b] <= f->hi[b] && x[c] >= f->lo[c] && x[c] <= f->hi[c])) {
      out[RAY_SIGMA] = -1.0f;
      continue;
    }
    const float sig = plane_sigma(lc, a, f->plane, x);
    shi->stats.light_cache_steps++;
    const float norm = sqrtf(1.0f + u * u + v * v), inv = 1.0f / norm;
    float dir[3]; /* toward P */
    dir[a] = -(float)f->sign * inv;
    dir[b] = -u * inv;
    dir[c] = -v * inv;
    const float *in = prev_ray(f, job->prev, i, j);
    if (in == NULL) {
      full_path(shi, job, x, dir, z * norm, out);
    }
    else {
      const float h = lc->cell[a] * norm;
      out[RAY_TAU] = in[RAY_TAU] + 0.5f * h * (sig + in[RAY_SIGMA]);
      float st[3] = {1.0f, 1.0f, 1.0f};
      if (f->nslab != 0 && lc_segment_near_caster(lc, x, dir, h, f->slab, f->nslab))
        lc_surface_trans(shi, job, x, dir, h, st);
      for (int k = 0; k < 3; k++) out[RAY_S + k] = in[RAY_S + k] * st[k];
    }
    out[RAY_SIGMA] = sig;
  }
}

/* Whether node offset d (from P) belongs to the face of axis a and sign s:
 * |d_a| the largest (ties to the lowest axis), on the face's side. */
static int owns(const float d[3], int a, int s)
{
  if (!((float)s * d[a] > 0.0f)) return 0;
  for (int k = 0; k < 3; k++) {
    if (k == a) continue;
    if (k < a ? !(fabsf(d[a]) > fabsf(d[k])) : !(fabsf(d[a]) >= fabsf(d[k]))) return 0;
  }
  return 1;
}

/* The fractional ray index of world position p on the current plane along
 * the face's lateral axis q (0: b, 1: c), clamped to the rays. */
static float ray_coord(const LocalFace *f, int q, float p, float P, float dz, float z)
{
  const float t = f->dX[q] > 0.0f ? (plane_to_ray(p, P, dz, z) - f->X0[q]) / f->dX[q] : 0.0f;
  return fminf(fmaxf(t, 0.0f), (float)((q ? f->nv : f->nu) - 1));
}

/* Row ic (along axis c) of the current plane's nodes that the face owns:
 * the bilinear mix of the rays around them in job->cur. */
static void fill_row(Job *job, ShadeInput *shi, int ic)
{
  const LightCache *lc = job->lc;
  const LocalFace *f = &job->face;
  const int a = f->axis, b = (a + 1) % 3, c = (a + 2) % 3;
  float dz;
  const float z = plane_z(lc, f, f->plane, &dz);
  /* the row's first node and the index step along it (positions written
   * axis by axis: see sweep_row in light_cache.c) */
  int ijk0[3];
  ijk0[a] = f->plane;
  ijk0[b] = 0;
  ijk0[c] = ic;
  float p0[3];
  lc_node_pos(lc, ijk0[0], ijk0[1], ijk0[2], p0);
  size_t stride[3];
  lc_strides(lc, stride);
  const size_t node0 = lc_node_index(lc, ijk0[0], ijk0[1], ijk0[2]);
  for (int ib = 0; ib < lc->n[b]; ib++) {
    float p[3], d[3];
    for (int k = 0; k < 3; k++) p[k] = k == b ? lc->bmin[b] + lc->cell[b] * (float)ib : p0[k];
    for (int k = 0; k < 3; k++) d[k] = p[k] - f->P[k];
    if (!owns(d, a, f->sign)) continue;
    const float fu = ray_coord(f, 0, p[b], f->P[b], dz, z);
    const float fv = ray_coord(f, 1, p[c], f->P[c], dz, z);
    const int i0 = fu < (float)(f->nu - 1) ? (int)fu : f->nu - 2, i1 = i0 + 1;
    const int j0 = fv < (float)(f->nv - 1) ? (int)fv : f->nv - 2, j1 = j0 + 1;
    const float wu = fu - (float)i0, wv = fv - (float)j0;
    const float *rec[4];
    float w[4], norms[4];
    int followed = 1;
    for (int q = 0; q < 4; q++) {
      const int ri = (q & 1) ? i1 : i0, rj = (q >> 1) ? j1 : j0;
      rec[q] = &job->cur[RAY_FLOATS * ((size_t)rj * f->nu + ri)];
      followed &= ri >= f->i0 && ri <= f->i1 && rj >= f->j0 && rj <= f->j1 &&
                  rec[q][RAY_SIGMA] >= 0.0f;
      w[q] = ((q & 1) ? wu : 1.0f - wu) * ((q >> 1) ? wv : 1.0f - wv);
      norms[q] = ray_norm(f, ri, rj);
    }
    float r[RAY_FLOATS];
    const float dist = sqrtf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (followed) {
      mix_rays(rec, w, norms, dist / ((float)f->sign * d[a]), r);
    }
    else {
      /* a ray around it left the zone (not expected: the zone is wider
       * than a ray spacing); its own shadow ray then */
      const float dir[3] = {-d[0] / dist, -d[1] / dist, -d[2] / dist};
      full_path(shi, job, p, dir, dist, r);
    }
    const float tr = expf(-r[RAY_TAU]);
    float T[3];
    for (int k = 0; k < 3; k++) T[k] = r[RAY_S + k] * tr;
    const size_t node = node0 + (size_t)ib * stride[b];
    float *acc = &job->accum[3 * node];
    for (int k = 0; k < 3; k++) acc[k] += job->weight * T[k];
    job->accum_k[node] += job->weight * tr;
  }
}

/* The face of axis a and sign s: its planes first..last (in sweep order)
 * and its rays, named on the last plane (the reference).  0 when it owns no
 * node. */
static int face_setup(const LightCache *lc, const float P[3], int a, int s, LocalFace *f,
                      int *r_first, int *r_last)
{
  const int b = (a + 1) % 3, c = (a + 2) % 3;
  int first = -1, last = -1;
  for (int k = 0; k < lc->n[a]; k++) {
    const int i = s > 0 ? k : lc->n[a] - 1 - k;
    const float z = (float)s * (lc->bmin[a] + lc->cell[a] * (float)i - P[a]);
    if (!(z > 0.0f)) continue;
    if (first < 0) first = i;
    last = i;
  }
  if (first < 0) return 0;
  f->axis = a;
  f->sign = s;
  f->ref = last;
  for (int k = 0; k < 3; k++) {
    f->P[k] = P[k];
    f->lo[k] = lc->bmin[k] - LC_RAY_ZONE_CELLS * lc->cell[k];
    f->hi[k] = lc->bmin[k] + lc->cell[k] * ((float)(lc->n[k] - 1) + LC_RAY_ZONE_CELLS);
  }
  float dz0, dz1;
  const float z0 = plane_z(lc, f, first, &dz0);
  f->zref = plane_z(lc, f, last, &dz1);
  /* where the rays through the grid's nodes cross the reference plane: the
   * map is monotone in the node's position and its plane, so the range is
   * that of the box's corners on the first and last planes; within the
   * face's own pyramid (|u| <= 1: X within zref of P) */
  const int ax[2] = {b, c};
  float nray[2];
  for (int q = 0; q < 2; q++) {
    const int k = ax[q];
    const float e0 = lc->bmin[k], e1 = lc->bmin[k] + lc->cell[k] * (float)(lc->n[k] - 1);
    const float n0 = plane_to_ray(e0, P[k], dz0, z0), n1 = plane_to_ray(e1, P[k], dz0, z0);
    float lo = fminf(fminf(n0, n1), fminf(e0, e1)), hi = fmaxf(fmaxf(n0, n1), fmaxf(e0, e1));
    lo = fmaxf(lo, P[k] - f->zref);
    hi = fminf(hi, P[k] + f->zref);
    if (!(lo <= hi)) return 0;
    f->X0[q] = lo;
    f->dX[q] = hi - lo; /* divided by the rays' count below */
    nray[q] = ceilf((hi - lo) / (LC_RAY_SPACING * lc->cell[a])) + 1.0f;
    nray[q] = fminf(nray[q], (float)LC_LOCAL_MAX_RAYS); /* each, then their product below */
  }
  if (nray[0] * nray[1] > (float)LC_LOCAL_MAX_RAYS) {
    const float shrink = sqrtf((float)LC_LOCAL_MAX_RAYS / (nray[0] * nray[1]));
    nray[0] = floorf(nray[0] * shrink);
    nray[1] = floorf(nray[1] * shrink);
  }
  f->nu = nray[0] > 2.0f ? (int)nray[0] : 2;
  f->nv = nray[1] > 2.0f ? (int)nray[1] : 2;
  f->dX[0] /= (float)(f->nu - 1);
  f->dX[1] /= (float)(f->nv - 1);
  *r_first = first;
  *r_last = last;
  return 1;
}

/* The rays (i0..i1, j0..j1) whose points on the current plane lie in the
 * zone; 0 when none. */
static int ray_range(const LightCache *lc, LocalFace *f)
{
  const int a = f->axis, ax[2] = {(a + 1) % 3, (a + 2) % 3};
  float dz;
  const float z = plane_z(lc, f, f->plane, &dz);
  const int count[2] = {f->nu, f->nv};
  int r0[2], r1[2];
  for (int q = 0; q < 2; q++) {
    const int k = ax[q];
    /* the zone's edges on this plane, as rays (rounded outward by a ray) */
    const float lo = plane_to_ray(f->lo[k], f->P[k], dz, z);
    const float hi = plane_to_ray(f->hi[k], f->P[k], dz, z);
    if (f->dX[q] > 0.0f) {
      /* clamped in float before the casts: a zone far off gives any size */
      const float t0 = floorf((lo - f->X0[q]) / f->dX[q]), t1 = ceilf((hi - f->X0[q]) / f->dX[q]);
      r0[q] = (int)fminf(fmaxf(t0, 0.0f), (float)count[q]);
      r1[q] = (int)fmaxf(fminf(t1, (float)(count[q] - 1)), -1.0f);
    }
    else {
      r0[q] = 0;
      r1[q] = count[q] - 1;
    }
    if (r0[q] > r1[q]) return 0;
  }
  f->i0 = r0[0];
  f->i1 = r1[0];
  f->j0 = r0[1];
  f->j1 = r1[1];
  return 1;
}

/* The casters' boxes overlapping the slab between planes p0 and p1 of axis
 * a into f->slab (the segments of the rays there may cross only those): none
 * for the first plane (p0 < 0); nslab -1 when the cache keeps no boxes (every
 * segment near a caster). */
static void slab_casters(const LightCache *lc, LocalFace *f, int a, int p0, int p1)
{
  f->nslab = 0;
  if (p0 < 0 || !lc->casters_inside) return;
  if (lc->ncaster_box < 0) {
    f->nslab = -1;
    return;
  }
  const float x0 = lc->bmin[a] + lc->cell[a] * (float)p0;
  const float x1 = lc->bmin[a] + lc->cell[a] * (float)p1;
  const float lo = fminf(x0, x1), hi = fmaxf(x0, x1);
  for (int b = 0; b < lc->ncaster_box; b++) {
    if (lo <= lc->caster_hi[b][a] && hi >= lc->caster_lo[b][a])
      f->slab[f->nslab++] = (unsigned char)b;
  }
}

/* Rays of the largest face of the sweep from P. */
static size_t max_face_rays(const LightCache *lc, const float P[3])
{
  size_t maxrays = 0;
  for (int a = 0; a < 3; a++) {
    for (int s = -1; s <= 1; s += 2) {
      LocalFace f;
      int first, last;
      if (face_setup(lc, P, a, s, &f, &first, &last) && (size_t)f.nu * f.nv > maxrays)
        maxrays = (size_t)f.nu * f.nv;
    }
  }
  return maxrays;
}

size_t lc_local_sweep_bytes(const LightCache *lc, const float P[3])
{
  return sizeof(float) * 2 * RAY_FLOATS * max_face_rays(lc, P);
}

int lc_local_sweep(Job *job, Worker *workers, int threads)
{
  const LightCache *lc = job->lc;
  const float P[3] = {job->face.P[0], job->face.P[1], job->face.P[2]};
  /* room for the two slices of the largest face */
  const size_t maxrays = max_face_rays(lc, P);
  float *rays = malloc(sizeof(float) * 2 * RAY_FLOATS * (maxrays > 0 ? maxrays : 1));
  if (!rays) return 0;
  for (int a = 0; a < 3; a++) {
    for (int s = -1; s <= 1; s += 2) {
      LocalFace f;
      int first, last;
      if (!face_setup(lc, P, a, s, &f, &first, &last)) continue;
      job->face = f;
      job->prev = rays;
      job->cur = rays + RAY_FLOATS * maxrays;
      const int step = first <= last ? 1 : -1, planes = abs(last - first) + 1;
      int started = 0;
      for (int k = 0; k < planes && !lc_job_stopped(job); k++) {
        const int plane = first + step * k;
        job->face.plane = plane;
        job->face.first = !started;
        slab_casters(lc, &job->face, a, started ? plane - step : -1, plane);
        if (!ray_range(lc, &job->face)) {
          started = 0; /* no ray in the zone: a later plane starts afresh */
          continue;
        }
        started = 1;
        job->run(job, workers, threads, ray_row, job->face.j1 - job->face.j0 + 1);
        job->run(job, workers, threads, fill_row, lc->n[(a + 2) % 3]);
        float *t = job->prev;
        job->prev = job->cur;
        job->cur = t;
        job->face.pi0 = job->face.i0;
        job->face.pi1 = job->face.i1;
        job->face.pj0 = job->face.j0;
        job->face.pj1 = job->face.j1;
      }
    }
  }
  /* a node at P itself belongs to no face: nothing lies between */
  int ijk[3], at = 1;
  for (int k = 0; k < 3 && at; k++) {
    const float u = (P[k] - lc->bmin[k]) * lc->inv_cell[k];
    if (!(u > -1.0f && u < (float)lc->n[k])) {
      at = 0;
      break;
    }
    ijk[k] = (int)floorf(u + 0.5f);
    at = ijk[k] >= 0 && ijk[k] < lc->n[k] && lc->bmin[k] + lc->cell[k] * (float)ijk[k] == P[k];
  }
  if (at) {
    const size_t node = lc_node_index(lc, ijk[0], ijk[1], ijk[2]);
    float *acc = &job->accum[3 * node];
    for (int k = 0; k < 3; k++) acc[k] += job->weight;
    job->accum_k[node] += job->weight;
  }
  free(rays);
  return 1;
}
