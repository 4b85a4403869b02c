/* SPDX-License-Identifier: GPL-2.0-or-later
 * A sparse voxel grid (voxel_grid.c): bricks of 8^3 voxels, each with the
 * min and max of its voxels; a brick whose voxels are all equal is kept as
 * that one value (empty smoke costs a brick-table entry).  Sampled with BI's
 * Voxel Data interpolations and extensions; bounded over boxes from the
 * bricks (conservative: no sample in the box lies outside).  Read-only once
 * built, so renders share it across threads. */
#ifndef VOXEL_GRID_H
#define VOXEL_GRID_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define VOXEL_BRICK 8 /* voxels per brick side: 512 floats a channel, 2 KiB, one page half */
#define VOXEL_MAX_RES 4096 /* voxels per axis: a simulation is at most ~1000 */

typedef struct VoxelGrid {
  int res[3];        /* voxels per axis */
  int channels;      /* 1, 3 or 4 */
  int bres[3];       /* bricks per axis: ceil(res / VOXEL_BRICK) */
  size_t totbrick;
  int32_t *dense;    /* per brick: its block in data, or -1 when constant */
  float *value;      /* per brick and channel: the constant of a constant brick */
  float *lo, *hi;    /* per brick: min and max of its voxels over every channel */
  float *data;       /* dense blocks: VOXEL_BRICK^3 * channels floats each, voxel-major */
  size_t totdense, capdense;
  size_t max_bytes;  /* the budget (voxel_max_mb) */
  size_t bytes;      /* memory of the tables and the dense blocks in use */
  float box[4][4];   /* texture box [-1, 1]^3 -> object space (row-major, affine) */
} VoxelGrid;

/* Status of the builders. */
enum { VOXEL_OK = 0, VOXEL_NOMEM = 1, VOXEL_BUDGET = 2, VOXEL_NONFINITE = 3 };

/* A grid of res voxels and channels, every brick constant 0, its box the
 * texture box itself; NULL when out of memory or when the brick tables alone
 * exceed max_bytes (*r_status says which). */
VoxelGrid *voxel_grid_new(const int res[3], int channels, size_t max_bytes, int *r_status);
void voxel_grid_free(VoxelGrid *g);

/* Set brick (bx, by, bz) from vals: VOXEL_BRICK^3 voxels of `channels`
 * floats, x fastest, brick-local (voxels past the grid's edge are ignored).
 * VOXEL_NONFINITE with *r_at the brick-local voxel index of the first NaN/Inf,
 * VOXEL_BUDGET when the grid would exceed its budget, VOXEL_NOMEM. */
int voxel_grid_put_brick(VoxelGrid *g, int bx, int by, int bz, const float *vals, int *r_at);

/* A grid from a dense array (x fastest, then y, z; channels per voxel).
 * *r_at: on VOXEL_NONFINITE the index of the first non-finite value. */
VoxelGrid *voxel_grid_from_dense(const int res[3], int channels, const float *values,
                                 size_t max_bytes, int *r_status, size_t *r_at);

/* FNV-1a (64 bits) of `bytes` bytes at data continued from h, over 32-bit
 * words; start from VOXEL_DIGEST_OFFSET. */
#define VOXEL_DIGEST_OFFSET 14695981039346656037ull
uint64_t voxel_digest(uint64_t h, const void *data, size_t bytes);

/* A 64-bit hash of what the grid samples to: its size, channels, box and
 * every brick's voxels (a constant brick by its value), not its memory
 * layout; the light cache store's key (light_cache_key). */
uint64_t voxel_grid_digest(const VoxelGrid *g);

/* The grid at texture coordinate co (-1..1 = the grid, voxel i centred at
 * -1 + 2 (i + 0.5) / res) with interpolation interp (VOX_INTERP_*) and
 * extension ext (VOX_EXT_*) into r[0 .. channels-1]. */
void voxel_grid_sample(const VoxelGrid *g, const float co[3], int interp, int ext, float *r);

/* Bounds [*r_lo, *r_hi] of every channel of voxel_grid_sample over the
 * texture-coordinate box lo..hi (conservative, from the bricks' min / max;
 * widened by the Catmull-Rom overshoot; exactly [0, 0] where the bricks
 * reached are all 0). */
void voxel_grid_bound(const VoxelGrid *g, const double lo[3], const double hi[3], int interp,
                      int ext, double *r_lo, double *r_hi);

#ifdef __cplusplus
}
#endif
#endif
