/* SPDX-License-Identifier: GPL-2.0-or-later
 * The empty-space grid of a cloud (see clouds_empty_grid.h): each cell
 * settled by its centre's Alpha or by an interval bound of the texture
 * stack over its Orco box, its layers on the task pool. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "clouds_empty_grid.h"
#include "clouds_object.h"
#include "medium.h"
#include "task_pool.h"

/* Threads that settle a grid's layers: bounding all 16^3 cells would be 4 ms
 * (~1 us each), half that on two cores; more would idle on 16 layers. */
#define GRID_THREADS_MAX 16

/* Whether cell (x, y, z) of cloud co's grid is provably empty.  The cell's
 * Orco box is the hull of its eight corners mapped in double (the affine map
 * takes boxes to parallelepipeds whose hull those corners span), rounded
 * outward to float, as medium_eval rounds the coordinates it evaluates
 * (medium_alpha_bound: the medium's own bound, so the march and the grid
 * agree on what is empty). */
static int cell_bound_empty(const CloudObject *co, int x, int y, int z)
{
  const int ijk[3] = {x, y, z};
  double lo[3], hi[3];
  for (int k = 0; k < 3; k++) {
    lo[k] = co->empty_org[k] + co->empty_size[k] * ijk[k];
    hi[k] = co->empty_org[k] + co->empty_size[k] * (ijk[k] + 1);
  }
  return medium_alpha_bound(co, co->empty_mr, lo, hi) == 0.0f;
}

/* The grid's layers as the task pool runs them, with each thread's counts. */
typedef struct GridRun {
  CloudObject *co;
  int centres; /* test each row's centres before bounding */
  uint64_t dense[GRID_THREADS_MAX], proven[GRID_THREADS_MAX]; /* per thread: cells shown
                                                               * not empty by a centre,
                                                               * cells proven empty */
} GridRun;

/* Which cells of row (y, z) are shown not empty by their centre: Alpha > 0
 * there, as the march evaluates it (medium_eval: the material's channels
 * blended by tex_stack_eval_n, clamped; NaN is no proof).  The bound holds
 * for every point of the cell, so it cannot be 0 where one point is not;
 * such a cell needs no bound (a centre, in one batch per row, costs a small
 * part of a bound: docs/benchmarks.md). */
static void row_dense(const CloudObject *co, int y, int z, unsigned char *dense)
{
  const int n = CLOUD_EMPTY_CELLS;
  const TexChannels base = cloud_base_channels(co->empty_mr->ma);
  TexInput in[CLOUD_EMPTY_CELLS];
  TexChannels ch[CLOUD_EMPTY_CELLS];
  memset(in, 0, sizeof(in)); /* media have no normal, UV or window position */
  for (int x = 0; x < n; x++) {
    const int ijk[3] = {x, y, z};
    double p[3];
    for (int k = 0; k < 3; k++) {
      p[k] = co->empty_org[k] + co->empty_size[k] * (ijk[k] + 0.5);
      in[x].glob[k] = (float)p[k];
    }
    for (int i = 0; i < 3; i++)
      in[x].orco[i] = (float)(co->orco[i][0] * p[0] + co->orco[i][1] * p[1] +
                              co->orco[i][2] * p[2] + co->orco[i][3]);
    ch[x] = base;
  }
  tex_stack_eval_n(co->empty_mr->stack, in, ch, n);
  for (int x = 0; x < n; x++) dense[x] = ch[x].alpha > 0.0f; /* after clamping too */
}

/* Settle layer z of the grid (a task of the pool, on thread `thread`). */
static void grid_layer(void *user, int thread, int z)
{
  GridRun *run = user;
  const int n = CLOUD_EMPTY_CELLS;
  unsigned char dense[CLOUD_EMPTY_CELLS] = {0};
  for (int y = 0; y < n; y++) {
    if (run->centres) row_dense(run->co, y, z, dense);
    for (int x = 0; x < n; x++) {
      const int e = dense[x] ? 0 : cell_bound_empty(run->co, x, y, z);
      run->co->empty[((size_t)z * n + y) * n + x] = (unsigned char)e;
      run->dense[thread] += dense[x];
      run->proven[thread] += (uint64_t)e;
    }
  }
}

static int all_transparent(const RayHit *h, void *user) { return 0; }

/* Whether some empty cell of co's grid has its centre inside co's mesh, so
 * that a march can sample it.  Empty cells outside the mesh (a cylinder's
 * bounding-box corners, where its Blend sphere is 0) skip nothing, and a grid
 * of only those would cost every sample a look-up for nothing (demo_smoke
 * without shadows: 11 % of its frame).  The centres are classified by parity
 * along one ray per row of cells, 256 rays for the 16^3 grid. */
static int empty_cell_inside(const RE_Render *re, const CloudObject *co)
{
  const int n = CLOUD_EMPTY_CELLS;
  const double x0 = co->empty_org[0] - co->empty_size[0]; /* a cell before the grid */
  const float dir[3] = {1.0f, 0.0f, 0.0f};
  RayHit hits[RAY_MAX_HITS];
  for (int z = 0; z < n; z++) {
    for (int y = 0; y < n; y++) {
      int row_empty = 0;
      for (int x = 0; x < n && !row_empty; x++)
        row_empty = co->empty[((size_t)z * n + y) * n + x];
      if (!row_empty) continue;
      const float orig[3] = {(float)x0, (float)(co->empty_org[1] + co->empty_size[1] * (y + 0.5)),
                             (float)(co->empty_org[2] + co->empty_size[2] * (z + 0.5))};
      const float tmax = (float)(co->empty_size[0] * (n + 2));
      const int nh = ray_facelist(re->tracer, orig, dir, 0.0f, tmax, all_transparent, NULL, hits,
                                  NULL);
      int h = 0, inside = 0;
      for (int x = 0; x < n; x++) {
        /* the centre's distance along the row from the ray's origin */
        const double tc = co->empty_size[0] * (x + 1.5);
        for (; h < nh && hits[h].t < tc; h++) inside ^= hits[h].object == co->object;
        if (inside && co->empty[((size_t)z * n + y) * n + x]) return 1;
      }
    }
  }
  return 0;
}

/* The empty-space grid of cloud co, every cell settled (dense at its centre,
 * or bounded), on the render's threads.  BI_CLOUDS_GRID_CENTRES=off in the
 * environment bounds every cell, for comparison (the same grid).  A grid
 * without an empty cell inside the mesh is dropped, so the march looks
 * nothing up (demo_clouds, demo_dust: their noise textures reach 0 nowhere
 * over a whole cell; demo_smoke: only outside its cylinder).
 * Returns 0 when out of memory (no grid is not an error: a cloud without
 * texture has none). */
int cloud_empty_grid_build(RE_Render *re, CloudObject *co)
{
  const MaterialRen *mr = cloud_object_material(re, co->object);
  if (mr->stack == NULL) return 1;
  const int n = CLOUD_EMPTY_CELLS;
  co->empty = malloc((size_t)n * n * n);
  if (!co->empty) return 0;
  co->empty_mr = mr;
  for (int k = 0; k < 3; k++) {
    co->empty_org[k] = co->bmin[k];
    co->empty_size[k] = ((double)co->bmax[k] - co->bmin[k]) / n;
    if (!(co->empty_size[k] > 0.0)) co->empty_size[k] = 1.0; /* a flat cloud: one layer */
    co->empty_inv[k] = 1.0 / co->empty_size[k];
  }
  int threads = task_pool_threads(re->rs->threads);
  if (threads > GRID_THREADS_MAX) threads = GRID_THREADS_MAX;
  const int centres = re->rs->use_grid_centres;
  GridRun run = {.co = co, .centres = centres};
  TaskPool pool = task_pool_init(n, threads, grid_layer, &run);
  pool.caller_works = 1; /* the caller settles layers too */
  task_pool_run(&pool);
  uint64_t dense = 0, proven = 0;
  for (int t = 0; t < GRID_THREADS_MAX; t++) dense += run.dense[t], proven += run.proven[t];
  co->cells_dense = dense;
  co->cells_proven = proven;
  co->cells_bounded = (uint64_t)n * n * n - dense;
  if (!proven || !empty_cell_inside(re, co)) {
    free(co->empty);
    co->empty = NULL;
  }
  return 1;
}

uint64_t cloud_cells_bounded(const CloudSet *cs)
{
  uint64_t n = 0;
  for (int c = 0; cs && c < cs->totcloud; c++) n += cs->objects[c].cells_bounded;
  return n;
}

uint64_t cloud_cells_dense(const CloudSet *cs)
{
  uint64_t n = 0;
  for (int c = 0; cs && c < cs->totcloud; c++) n += cs->objects[c].cells_dense;
  return n;
}

uint64_t cloud_cells_proven(const CloudSet *cs)
{
  uint64_t n = 0;
  for (int c = 0; cs && c < cs->totcloud; c++) n += cs->objects[c].cells_proven;
  return n;
}
