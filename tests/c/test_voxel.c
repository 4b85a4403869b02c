/* SPDX-License-Identifier: GPL-2.0-or-later
 * The sparse voxel grid (voxel_grid.c) against closed forms: every
 * interpolation reproduces a linear ramp inside the grid (nearest: the
 * voxel's value), each extension outside it, the bricks' bound holds every
 * sample of random boxes, and constant bricks cost no dense block. */
#include <math.h>
#include <stdlib.h>

#include "ctest.h"
#include "texture_types.h"
#include "voxel_grid.h"

#define N 20
static const double A = 0.5, B = -0.25, C = 0.125, D = 3.0; /* v = A i + B j + C k + D */

static VoxelGrid *ramp_grid(void)
{
  static float v[N * N * N];
  for (int k = 0; k < N; k++)
    for (int j = 0; j < N; j++)
      for (int i = 0; i < N; i++) v[(k * N + j) * N + i] = (float)(A * i + B * j + C * k + D);
  const int res[3] = {N, N, N};
  int st;
  size_t at;
  VoxelGrid *g = voxel_grid_from_dense(res, 1, v, (size_t)1 << 30, &st, &at);
  CHECK(g && st == VOXEL_OK, "ramp grid built (%d)", st);
  return g;
}

static double urand(unsigned *s) { return (*s = *s * 1103515245u + 12345u) / 4294967296.0; }

/* The ramp at texture coordinate co, in voxel index units (centres at i + 0.5). */
static double ramp_at(const float co[3])
{
  double x[3];
  for (int k = 0; k < 3; k++) x[k] = 0.5 * (co[k] + 1.0) * N - 0.5;
  return A * x[0] + B * x[1] + C * x[2] + D;
}

static void test_linear_reproduced(VoxelGrid *g)
{
  unsigned s = 7;
  for (int interp = VOX_INTERP_LINEAR; interp < VOX_INTERP_COUNT; interp++) {
    double worst = 0.0;
    for (int n = 0; n < 2000; n++) {
      float co[3], r;
      /* 3 voxels in from each edge: no kernel reaches the clamped border */
      for (int k = 0; k < 3; k++) co[k] = (float)(-1.0 + 2.0 * (3.0 + urand(&s) * (N - 6)) / N);
      voxel_grid_sample(g, co, interp, VOX_EXT_EXTEND, &r);
      const double e = fabs(r - ramp_at(co));
      worst = e > worst ? e : worst;
    }
    CHECK(worst < 2e-5, "interp %d reproduces the linear ramp (worst %g)", interp, worst);
  }
  for (int n = 0; n < 500; n++) {
    float co[3], r;
    int idx[3];
    for (int k = 0; k < 3; k++) {
      co[k] = (float)(-1.0 + 2.0 * urand(&s));
      idx[k] = (int)floor(0.5 * (co[k] + 1.0) * N);
      idx[k] = idx[k] >= N ? N - 1 : idx[k];
    }
    voxel_grid_sample(g, co, VOX_INTERP_NEAREST, VOX_EXT_EXTEND, &r);
    const double want = (float)(A * idx[0] + B * idx[1] + C * idx[2] + D);
    CHECK(r == want, "nearest gives the voxel's value (%g, want %g)", r, want);
  }
}

static void test_extensions(VoxelGrid *g)
{
  unsigned s = 11;
  for (int interp = 0; interp < VOX_INTERP_COUNT; interp++) {
    for (int n = 0; n < 200; n++) {
      float co[3], out[3], r0, r1;
      for (int k = 0; k < 3; k++) co[k] = (float)(-0.9 + 1.8 * urand(&s)), out[k] = co[k];
      out[n % 3] = (float)(1.05 + urand(&s));
      voxel_grid_sample(g, out, interp, VOX_EXT_CLIP, &r0);
      CHECK(r0 == 0.0f, "CLIP gives 0 outside (interp %d: %g)", interp, r0);
      /* REPEAT: the grid again two units on (2 = the texture box's width), exactly
       * representable shifts of a float in -0.9..0.9 */
      const float shifted[3] = {co[0] + 2.0f, co[1] - 4.0f, co[2]};
      voxel_grid_sample(g, co, interp, VOX_EXT_REPEAT, &r0);
      voxel_grid_sample(g, shifted, interp, VOX_EXT_REPEAT, &r1);
      CHECK(fabsf(r0 - r1) <= 2e-5f, "REPEAT wraps (interp %d: %g vs %g)", interp, r0, r1);
    }
  }
  /* EXTEND: far outside along x the edge voxel's column, nearest */
  const float co[3] = {5.0f, -1.0f + 1.0f / N, -1.0f + 1.0f / N};
  float r;
  voxel_grid_sample(g, co, VOX_INTERP_NEAREST, VOX_EXT_EXTEND, &r);
  CHECK(r == (float)(A * (N - 1) + D), "EXTEND repeats the edge (%g)", r);
  /* REPEAT wraps the interpolation too: between the last and the first voxel */
  const float edge[3] = {1.0f, -1.0f + 1.0f / N, -1.0f + 1.0f / N};
  voxel_grid_sample(g, edge, VOX_INTERP_LINEAR, VOX_EXT_REPEAT, &r);
  CHECK(fabsf(r - (float)(0.5 * (A * (N - 1) + A * 0) + D)) < 1e-5f, "REPEAT wraps linear (%g)", r);
}

/* Random boxes: every sample inside lies in the bound; a grid of zeros bounds 0 exactly. */
static void test_bounds(void)
{
  static float v[N * N * N];
  unsigned s = 3;
  for (int i = 0; i < N * N * N; i++) v[i] = 0.0f;
  for (int i = 0; i < 40; i++) { /* a few blobs, the rest zero bricks */
    const int x = (int)(urand(&s) * N), y = (int)(urand(&s) * N), z = (int)(urand(&s) * N);
    v[(z * N + y) * N + x] = (float)(urand(&s) * 2.0 - 0.5);
  }
  const int res[3] = {N, N, N};
  int st;
  size_t at;
  VoxelGrid *g = voxel_grid_from_dense(res, 1, v, (size_t)1 << 30, &st, &at);
  int fails = 0, zeros = 0;
  for (int box = 0; box < 3000; box++) {
    const int interp = box % VOX_INTERP_COUNT, ext = (box / VOX_INTERP_COUNT) % 3;
    double lo[3], hi[3], blo, bhi;
    for (int k = 0; k < 3; k++) {
      const double c = -1.6 + 3.2 * urand(&s), w = 0.3 * urand(&s) * urand(&s);
      lo[k] = c - w, hi[k] = c + w;
    }
    voxel_grid_bound(g, lo, hi, interp, ext, &blo, &bhi);
    zeros += blo == 0.0 && bhi == 0.0;
    for (int n = 0; n < 60; n++) {
      float co[3], r;
      for (int k = 0; k < 3; k++) co[k] = (float)(lo[k] + (hi[k] - lo[k]) * (n < 8 ? (n >> k & 1) : urand(&s)));
      int inside = 1;
      for (int k = 0; k < 3; k++) inside &= co[k] >= lo[k] && co[k] <= hi[k];
      if (!inside) continue;
      voxel_grid_sample(g, co, interp, ext, &r);
      if (!(r >= blo && r <= bhi)) fails++;
      if (blo == 0.0 && bhi == 0.0 && r != 0.0f) fails++;
    }
  }
  CHECK(fails == 0, "every sample within its box's bound (%d outside)", fails);
  CHECK(zeros > 100, "many boxes are proven empty (%d)", zeros);
  voxel_grid_free(g);
}

static void test_sparse_memory(void)
{
  const int n = 256;
  float *v = calloc((size_t)n * n * n, sizeof(float));
  for (int z = 100; z < 120; z++)
    for (int y = 100; y < 120; y++)
      for (int x = 100; x < 120; x++) v[((size_t)z * n + y) * n + x] = 1.0f + 0.01f * x;
  const int res[3] = {n, n, n};
  int st;
  size_t at;
  VoxelGrid *g = voxel_grid_from_dense(res, 1, v, (size_t)1 << 30, &st, &at);
  const double dense = 4.0 * n * n * n;
  CHECK(g && g->bytes < dense / 50, "a mostly empty 256^3 grid: %zu bytes, dense %g", g ? g->bytes : 0, dense);
  CHECK(g && g->totdense == 27, "its 20^3 blob spans 27 dense bricks (%zu)", g ? g->totdense : 0);
  voxel_grid_free(g);
  /* over the budget: refused */
  g = voxel_grid_from_dense(res, 1, v, 300000, &st, &at);
  CHECK(!g && st == VOXEL_BUDGET, "a budget below its size refuses it (%d)", st);
  v[5] = NAN;
  g = voxel_grid_from_dense(res, 1, v, (size_t)1 << 30, &st, &at);
  CHECK(!g && st == VOXEL_NONFINITE && at == 5, "a NaN voxel is refused at its index (%zu)", at);
  free(v);
}

int main(void)
{
  VoxelGrid *g = ramp_grid();
  if (g) {
    test_linear_reproduced(g);
    test_extensions(g);
    voxel_grid_free(g);
  }
  test_bounds();
  test_sparse_memory();
  return ctest_finish();
}
