/* SPDX-License-Identifier: GPL-2.0-or-later
 * The sparse voxel grid (see voxel_grid.h): bricks, sampling with BI's
 * Voxel Data interpolations (BLI voxel.c: nearest, trilinear, triquadratic
 * B-spline, tricubic Catmull-Rom and B-spline) and extensions, and the
 * bricks' bound over a box. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "texture_types.h"
#include "voxel_grid.h"

#define BRICK_VOXELS (VOXEL_BRICK * VOXEL_BRICK * VOXEL_BRICK)

/* Catmull-Rom's negative weights: 1D they sum to f (1 - f) / 2 <= 1/8, so the
 * 3D tensor product's sum to ((1 + 2/8)^3 - 1) / 2 = 0.4765625; a value lies
 * within the taps' [m, M] widened by that times M - m on each side. */
#define VOXEL_CATMULL_OVERSHOOT 0.4765625
/* Relative widening of a bound for the float rounding of a sample's weighted
 * sum (64 taps in double, then one rounding to float: far below 1e-6). */
#define VOXEL_BOUND_ROUNDING 1e-6

static size_t table_bytes(size_t totbrick, int channels)
{
  return totbrick * (sizeof(int32_t) + sizeof(float) * (size_t)(channels + 2));
}

VoxelGrid *voxel_grid_new(const int res[3], int channels, size_t max_bytes, int *r_status)
{
  *r_status = VOXEL_NOMEM;
  VoxelGrid *g = calloc(1, sizeof(*g));
  if (!g) return NULL;
  g->channels = channels;
  g->totbrick = 1;
  for (int k = 0; k < 3; k++) {
    g->res[k] = res[k];
    g->bres[k] = (res[k] + VOXEL_BRICK - 1) / VOXEL_BRICK;
    g->totbrick *= (size_t)g->bres[k];
    for (int j = 0; j < 4; j++) g->box[k][j] = k == j ? 1.0f : 0.0f;
  }
  g->box[3][3] = 1.0f;
  g->max_bytes = max_bytes;
  g->bytes = table_bytes(g->totbrick, channels);
  if (g->bytes > max_bytes) {
    *r_status = VOXEL_BUDGET;
    free(g);
    return NULL;
  }
  g->dense = malloc(sizeof(int32_t) * g->totbrick);
  g->value = calloc(g->totbrick * (size_t)channels, sizeof(float));
  g->lo = calloc(g->totbrick, sizeof(float));
  g->hi = calloc(g->totbrick, sizeof(float));
  if (!g->dense || !g->value || !g->lo || !g->hi) {
    voxel_grid_free(g);
    return NULL;
  }
  for (size_t b = 0; b < g->totbrick; b++) g->dense[b] = -1;
  *r_status = VOXEL_OK;
  return g;
}

void voxel_grid_free(VoxelGrid *g)
{
  if (!g) return;
  free(g->dense);
  free(g->value);
  free(g->lo);
  free(g->hi);
  free(g->data);
  free(g);
}

/* Room for one more dense block, growing by half (the budget counts the blocks in use). */
static int grow_dense(VoxelGrid *g)
{
  const size_t block = sizeof(float) * BRICK_VOXELS * (size_t)g->channels;
  if (g->bytes + block > g->max_bytes) return VOXEL_BUDGET;
  if (g->totdense == INT32_MAX) return VOXEL_NOMEM;
  if (g->totdense == g->capdense) {
    size_t cap = g->capdense ? g->capdense + g->capdense / 2 + 1 : 16;
    float *d = realloc(g->data, cap * block);
    if (!d) return VOXEL_NOMEM;
    g->data = d;
    g->capdense = cap;
  }
  return VOXEL_OK;
}

int voxel_grid_put_brick(VoxelGrid *g, int bx, int by, int bz, const float *vals, int *r_at)
{
  const int ch = g->channels;
  const size_t b = ((size_t)bz * g->bres[1] + by) * g->bres[0] + bx;
  float lo = INFINITY, hi = -INFINITY;
  int constant = 1;
  for (int v = 0; v < BRICK_VOXELS; v++) {
    const int x = bx * VOXEL_BRICK + v % VOXEL_BRICK;
    const int y = by * VOXEL_BRICK + (v / VOXEL_BRICK) % VOXEL_BRICK;
    const int z = bz * VOXEL_BRICK + v / (VOXEL_BRICK * VOXEL_BRICK);
    if (x >= g->res[0] || y >= g->res[1] || z >= g->res[2]) continue;
    for (int c = 0; c < ch; c++) {
      const float f = vals[v * ch + c];
      if (!isfinite(f)) {
        *r_at = v;
        return VOXEL_NONFINITE;
      }
      if (f < lo) lo = f;
      if (f > hi) hi = f;
      if (f != vals[c]) constant = 0;
    }
  }
  g->lo[b] = lo;
  g->hi[b] = hi;
  if (constant) {
    for (int c = 0; c < ch; c++) g->value[b * ch + c] = vals[c];
    g->dense[b] = -1; /* a dense block it had stays allocated but unused */
    return VOXEL_OK;
  }
  if (g->dense[b] < 0) {
    const int st = grow_dense(g);
    if (st != VOXEL_OK) return st;
    g->dense[b] = (int32_t)g->totdense++;
    g->bytes += sizeof(float) * BRICK_VOXELS * (size_t)ch;
  }
  memcpy(g->data + (size_t)g->dense[b] * BRICK_VOXELS * ch, vals,
         sizeof(float) * BRICK_VOXELS * (size_t)ch);
  return VOXEL_OK;
}

/* FNV-1a over 32-bit words (the published 64-bit offset basis and prime;
 * words, not bytes: a grid of 100 MB hashes in tens of milliseconds). */
#define DIGEST_PRIME 1099511628211ull
uint64_t voxel_digest(uint64_t h, const void *data, size_t bytes)
{
  const unsigned char *p = data;
  size_t i = 0;
  for (; i + 4 <= bytes; i += 4) {
    uint32_t w;
    memcpy(&w, p + i, 4);
    h = (h ^ w) * DIGEST_PRIME;
  }
  for (; i < bytes; i++) h = (h ^ p[i]) * DIGEST_PRIME;
  return h;
}

uint64_t voxel_grid_digest(const VoxelGrid *g)
{
  uint64_t h = VOXEL_DIGEST_OFFSET;
  h = voxel_digest(h, g->res, sizeof(g->res));
  h = voxel_digest(h, &g->channels, sizeof(int));
  h = voxel_digest(h, g->box, sizeof(g->box));
  const size_t block = (size_t)BRICK_VOXELS * (size_t)g->channels;
  for (size_t b = 0; b < g->totbrick; b++) {
    const int32_t d = g->dense[b];
    h = voxel_digest(h, &d, sizeof(d) * (d < 0)); /* constant: a marker, then its value */
    h = d < 0 ? voxel_digest(h, &g->value[b * g->channels], sizeof(float) * g->channels)
              : voxel_digest(h, &g->data[(size_t)d * block], sizeof(float) * block);
  }
  return h;
}

VoxelGrid *voxel_grid_from_dense(const int res[3], int channels, const float *values,
                                 size_t max_bytes, int *r_status, size_t *r_at)
{
  VoxelGrid *g = voxel_grid_new(res, channels, max_bytes, r_status);
  if (!g) return NULL;
  float *buf = malloc(sizeof(float) * BRICK_VOXELS * (size_t)channels);
  if (!buf) {
    *r_status = VOXEL_NOMEM;
    voxel_grid_free(g);
    return NULL;
  }
  for (int bz = 0; bz < g->bres[2] && *r_status == VOXEL_OK; bz++)
    for (int by = 0; by < g->bres[1] && *r_status == VOXEL_OK; by++)
      for (int bx = 0; bx < g->bres[0] && *r_status == VOXEL_OK; bx++) {
        for (int v = 0; v < BRICK_VOXELS; v++) {
          int x = bx * VOXEL_BRICK + v % VOXEL_BRICK;
          int y = by * VOXEL_BRICK + (v / VOXEL_BRICK) % VOXEL_BRICK;
          int z = bz * VOXEL_BRICK + v / (VOXEL_BRICK * VOXEL_BRICK);
          x = x < res[0] ? x : res[0] - 1, y = y < res[1] ? y : res[1] - 1;
          z = z < res[2] ? z : res[2] - 1; /* past the edge: a copy of it (ignored) */
          const size_t i = ((size_t)z * res[1] + y) * res[0] + x;
          memcpy(&buf[v * channels], &values[i * channels], sizeof(float) * channels);
        }
        int at;
        *r_status = voxel_grid_put_brick(g, bx, by, bz, buf, &at);
        if (*r_status == VOXEL_NONFINITE) {
          const int x = bx * VOXEL_BRICK + at % VOXEL_BRICK;
          const int y = by * VOXEL_BRICK + (at / VOXEL_BRICK) % VOXEL_BRICK;
          const int z = bz * VOXEL_BRICK + at / (VOXEL_BRICK * VOXEL_BRICK);
          *r_at = ((size_t)z * res[1] + y) * res[0] + x;
        }
      }
  free(buf);
  if (*r_status != VOXEL_OK) {
    voxel_grid_free(g);
    return NULL;
  }
  return g;
}

/* ------------------------------------------------------------- sampling */

/* Voxel (x, y, z), inside the grid, channel by channel into r. */
static inline void voxel_at(const VoxelGrid *g, int x, int y, int z, float *r)
{
  const size_t b = ((size_t)(z / VOXEL_BRICK) * g->bres[1] + y / VOXEL_BRICK) * g->bres[0] +
                   x / VOXEL_BRICK;
  const int ch = g->channels;
  if (g->dense[b] < 0) {
    for (int c = 0; c < ch; c++) r[c] = g->value[b * ch + c];
    return;
  }
  const int v = ((z % VOXEL_BRICK) * VOXEL_BRICK + y % VOXEL_BRICK) * VOXEL_BRICK + x % VOXEL_BRICK;
  const float *d = g->data + ((size_t)g->dense[b] * BRICK_VOXELS + v) * ch;
  for (int c = 0; c < ch; c++) r[c] = d[c];
}

/* An index along an axis of n voxels: clamped to the edge (EXTEND, CLIP) or wrapped (REPEAT). */
static inline int axis_index(int i, int n, int repeat)
{
  if (repeat) {
    i %= n;
    return i < 0 ? i + n : i;
  }
  return i < 0 ? 0 : (i >= n ? n - 1 : i);
}

/* The taps of one axis: the first voxel and the weights of the kernel at u
 * (0..1 across the grid), BLI voxel.c's formulas; returns the tap count. */
static int axis_taps(int interp, double u, int n, int *r_first, double w[4])
{
  double x;
  int i;
  switch (interp) {
    case VOX_INTERP_NEAREST:
      *r_first = (int)floor(u * n);
      w[0] = 1.0;
      return 1;
    case VOX_INTERP_QUADRATIC: { /* quadratic B-spline around voxel i: centres at i + 0.5 */
      x = u * n, i = (int)floor(x);
      const double f = x - i;
      *r_first = i - 1;
      w[0] = 0.5 * (1.0 - f) * (1.0 - f), w[1] = 0.75 - (f - 0.5) * (f - 0.5), w[2] = 0.5 * f * f;
      return 3;
    }
    case VOX_INTERP_CATMULL:
    case VOX_INTERP_BSPLINE: {
      x = u * n - 0.5, i = (int)floor(x);
      const double f = x - i, f2 = f * f, f3 = f2 * f;
      *r_first = i - 1;
      if (interp == VOX_INTERP_CATMULL) {
        w[0] = -0.5 * f3 + f2 - 0.5 * f, w[1] = 1.5 * f3 - 2.5 * f2 + 1.0;
        w[2] = -1.5 * f3 + 2.0 * f2 + 0.5 * f, w[3] = 0.5 * f3 - 0.5 * f2;
      }
      else {
        w[0] = (1.0 - f) * (1.0 - f) * (1.0 - f) / 6.0, w[1] = (3.0 * f3 - 6.0 * f2 + 4.0) / 6.0;
        w[2] = (-3.0 * f3 + 3.0 * f2 + 3.0 * f + 1.0) / 6.0, w[3] = f3 / 6.0;
      }
      return 4;
    }
    default: /* trilinear between the centres i + 0.5 and i + 1.5 */
      x = u * n - 0.5, i = (int)floor(x);
      *r_first = i;
      w[0] = 1.0 - (x - i), w[1] = x - i;
      return 2;
  }
}

void voxel_grid_sample(const VoxelGrid *g, const float co[3], int interp, int ext, float *r)
{
  const int ch = g->channels, repeat = ext == VOX_EXT_REPEAT;
  double u[3], w[3][4], acc[4] = {0.0, 0.0, 0.0, 0.0};
  int first[3], taps[3];
  for (int c = 0; c < ch; c++) r[c] = 0.0f;
  for (int k = 0; k < 3; k++) {
    u[k] = 0.5 * ((double)co[k] + 1.0);
    if (!isfinite(u[k])) return;
    if (ext == VOX_EXT_CLIP && (u[k] < 0.0 || u[k] > 1.0)) return; /* BI: outside is 0 */
    if (repeat) u[k] -= floor(u[k]);
    taps[k] = axis_taps(interp, u[k], g->res[k], &first[k], w[k]);
  }
  for (int c = 0; c < taps[2]; c++) {
    const int z = axis_index(first[2] + c, g->res[2], repeat);
    for (int b = 0; b < taps[1]; b++) {
      const int y = axis_index(first[1] + b, g->res[1], repeat);
      const double wyz = w[2][c] * w[1][b];
      for (int a = 0; a < taps[0]; a++) {
        float v[4];
        voxel_at(g, axis_index(first[0] + a, g->res[0], repeat), y, z, v);
        const double wt = wyz * w[0][a];
        for (int q = 0; q < ch; q++) acc[q] += wt * v[q];
      }
    }
  }
  for (int q = 0; q < ch; q++) r[q] = (float)acc[q];
}

/* ---------------------------------------------------------------- bound */

/* Voxels a kernel may reach from u in [ulo, uhi], per axis: the taps of
 * axis_taps at both ends, one voxel more each way for the rounding of u. */
static void axis_reach(int interp, double ulo, double uhi, int n, int *r_lo, int *r_hi)
{
  int f0, f1;
  double w[4];
  axis_taps(interp, ulo, n, &f0, w);
  const int taps = axis_taps(interp, uhi, n, &f1, w);
  *r_lo = f0 - 1;
  *r_hi = f1 + taps; /* the last tap plus one */
}

void voxel_grid_bound(const VoxelGrid *g, const double lo[3], const double hi[3], int interp,
                      int ext, double *r_lo, double *r_hi)
{
  int ilo[3], ihi[3], outside = 0;
  for (int k = 0; k < 3; k++) {
    double ulo = 0.5 * (lo[k] + 1.0), uhi = 0.5 * (hi[k] + 1.0);
    if (!(ulo <= uhi) || !isfinite(ulo) || !isfinite(uhi)) ulo = -INFINITY, uhi = INFINITY;
    if (ext == VOX_EXT_CLIP) {
      if (ulo < 0.0 || uhi > 1.0) outside = 1; /* those points give 0 */
      if (uhi < 0.0 || ulo > 1.0) { /* the box misses the grid: 0 everywhere */
        *r_lo = *r_hi = 0.0;
        return;
      }
      ulo = ulo < 0.0 ? 0.0 : ulo, uhi = uhi > 1.0 ? 1.0 : uhi;
    }
    int repeat_all = 0;
    if (ext == VOX_EXT_REPEAT) {
      const double base = floor(ulo);
      repeat_all = !(uhi - base < 1.0);
      ulo -= base, uhi -= base;
    }
    if (!repeat_all) {
      if (ulo < -1.0) ulo = -1.0; /* EXTEND: clamped taps; keeps the index in int range */
      if (uhi > 2.0) uhi = 2.0;
      axis_reach(interp, ulo, uhi, g->res[k], &ilo[k], &ihi[k]);
    }
    if (repeat_all || (ext == VOX_EXT_REPEAT && (ilo[k] < 0 || ihi[k] >= g->res[k])))
      ilo[k] = 0, ihi[k] = g->res[k] - 1; /* wraps: the whole axis */
    ilo[k] = ilo[k] < 0 ? 0 : (ilo[k] >= g->res[k] ? g->res[k] - 1 : ilo[k]);
    ihi[k] = ihi[k] < 0 ? 0 : (ihi[k] >= g->res[k] ? g->res[k] - 1 : ihi[k]);
  }
  double m = outside ? 0.0 : INFINITY, M = outside ? 0.0 : -INFINITY;
  for (int bz = ilo[2] / VOXEL_BRICK; bz <= ihi[2] / VOXEL_BRICK; bz++)
    for (int by = ilo[1] / VOXEL_BRICK; by <= ihi[1] / VOXEL_BRICK; by++)
      for (int bx = ilo[0] / VOXEL_BRICK; bx <= ihi[0] / VOXEL_BRICK; bx++) {
        const size_t b = ((size_t)bz * g->bres[1] + by) * g->bres[0] + bx;
        if (g->lo[b] < m) m = g->lo[b];
        if (g->hi[b] > M) M = g->hi[b];
      }
  if (interp == VOX_INTERP_CATMULL) {
    const double over = VOXEL_CATMULL_OVERSHOOT * (M - m);
    m -= over, M += over;
  }
  const double round = VOXEL_BOUND_ROUNDING * (fabs(m) > fabs(M) ? fabs(m) : fabs(M));
  *r_lo = m - round;
  *r_hi = M + round;
}
