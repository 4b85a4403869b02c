/* SPDX-License-Identifier: GPL-2.0-or-later
 * Blender Voxel (.bvox) and 8-bit raw files (see voxel_file.h): BI 2.79's
 * voxeldata.c formats, read into sparse grids a z slab of bricks at a time. */
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "voxel_file.h"

/* A failed read: the message, and the status it returns. */
static VoxelGrid *read_fail(int *r_status, int status, char *err, size_t errlen, const char *fmt,
                            const char *path, const char *why)
{
  snprintf(err, errlen, fmt, path, why);
  *r_status = status;
  return NULL;
}

static const char *grid_status_word(int st)
{
  return st == VOXEL_BUDGET ? "more memory than voxel_max_mb"
         : st == VOXEL_NONFINITE ? "a voxel that is NaN or infinite" : "out of memory";
}

/* One slab of VOXEL_BRICK z layers (values of the whole x-y plane, x fastest)
 * into bricks of row bz. */
static int put_slab(VoxelGrid *g, int bz, const float *slab, int nz, float *buf, int *r_at)
{
  const int nx = g->res[0], ny = g->res[1];
  for (int by = 0; by < g->bres[1]; by++)
    for (int bx = 0; bx < g->bres[0]; bx++) {
      for (int v = 0; v < VOXEL_BRICK * VOXEL_BRICK * VOXEL_BRICK; v++) {
        int x = bx * VOXEL_BRICK + v % VOXEL_BRICK, y = by * VOXEL_BRICK + (v / VOXEL_BRICK) % VOXEL_BRICK;
        int z = v / (VOXEL_BRICK * VOXEL_BRICK);
        x = x < nx ? x : nx - 1, y = y < ny ? y : ny - 1, z = z < nz ? z : nz - 1;
        buf[v] = slab[((size_t)z * ny + y) * nx + x];
      }
      const int st = voxel_grid_put_brick(g, bx, by, bz, buf, r_at);
      if (st != VOXEL_OK) return st;
    }
  return VOXEL_OK;
}

/* nx*ny*nz voxels from f (float32 LE, or bytes / 255 when raw8) into a new grid. */
static VoxelGrid *read_voxels(FILE *f, const int res[3], int raw8, size_t max_bytes,
                              const char *path, int *r_status, char *err, size_t errlen)
{
  int st;
  VoxelGrid *g = voxel_grid_new(res, 1, max_bytes, &st);
  if (!g) return read_fail(r_status, VOXEL_FILE_NOMEM, err, errlen, "file '%s': %s", path,
                           grid_status_word(st));
  const size_t plane = (size_t)res[0] * res[1];
  float *slab = malloc(sizeof(float) * plane * VOXEL_BRICK), buf[VOXEL_BRICK * VOXEL_BRICK * VOXEL_BRICK];
  unsigned char *bytes = raw8 ? malloc(plane * VOXEL_BRICK) : NULL;
  st = (!slab || (raw8 && !bytes)) ? VOXEL_NOMEM : VOXEL_OK;
  int truncated = 0, at = 0;
  for (int bz = 0; bz < g->bres[2] && st == VOXEL_OK && !truncated; bz++) {
    const int nz = res[2] - bz * VOXEL_BRICK < VOXEL_BRICK ? res[2] - bz * VOXEL_BRICK : VOXEL_BRICK;
    const size_t n = plane * (size_t)nz;
    if (raw8) {
      truncated = fread(bytes, 1, n, f) != n;
      for (size_t i = 0; i < n && !truncated; i++) slab[i] = bytes[i] / 255.0f;
    }
    else truncated = fread(slab, sizeof(float), n, f) != n; /* little-endian hosts (x86, arm) */
    if (!truncated) st = put_slab(g, bz, slab, nz, buf, &at);
  }
  free(slab);
  free(bytes);
  if (truncated || st != VOXEL_OK) {
    voxel_grid_free(g);
    if (truncated)
      return read_fail(r_status, VOXEL_FILE_IO, err, errlen,
                       "file '%s': truncated (%s)", path, "ends before its last voxel");
    return read_fail(r_status, st == VOXEL_NONFINITE ? VOXEL_FILE_ARGUMENT : VOXEL_FILE_NOMEM, err,
                     errlen, "file '%s': %s", path, grid_status_word(st));
  }
  return g;
}

VoxelGrid *voxel_read_bvox(const char *path, int frame, size_t max_bytes, int *r_clamped,
                           int *r_status, char *err, size_t errlen)
{
  *r_clamped = 0;
  FILE *f = fopen(path, "rb");
  if (!f) return read_fail(r_status, VOXEL_FILE_IO, err, errlen, "file '%s': cannot open (%s)",
                           path, strerror(errno));
  int32_t h[4];
  if (fread(h, sizeof(int32_t), 4, f) != 4) {
    fclose(f);
    return read_fail(r_status, VOXEL_FILE_IO, err, errlen, "file '%s': truncated (%s)", path,
                     "no 16-byte header");
  }
  if (h[0] < 1 || h[1] < 1 || h[2] < 1 || h[3] < 1 || h[0] > VOXEL_MAX_RES ||
      h[1] > VOXEL_MAX_RES || h[2] > VOXEL_MAX_RES) {
    fclose(f);
    return read_fail(r_status, VOXEL_FILE_IO, err, errlen, "file '%s': wrong type (%s)", path,
                     "its header is no Blender Voxel size: nx ny nz 1..4096, frames >= 1");
  }
  if (frame >= h[3]) frame = h[3] - 1, *r_clamped = 1;
  const int res[3] = {h[0], h[1], h[2]};
  const long long skip = (long long)frame * h[0] * h[1] * h[2] * (long long)sizeof(float);
  VoxelGrid *g = NULL;
  if (fseeko(f, (off_t)(16 + skip), SEEK_SET) == 0)
    g = read_voxels(f, res, 0, max_bytes, path, r_status, err, errlen);
  else read_fail(r_status, VOXEL_FILE_IO, err, errlen, "file '%s': truncated (%s)", path,
                 "ends before the frame");
  fclose(f);
  return g;
}

VoxelGrid *voxel_read_raw8(const char *path, const int res[3], size_t max_bytes, int *r_status,
                           char *err, size_t errlen)
{
  FILE *f = fopen(path, "rb");
  if (!f) return read_fail(r_status, VOXEL_FILE_IO, err, errlen, "file '%s': cannot open (%s)",
                           path, strerror(errno));
  VoxelGrid *g = read_voxels(f, res, 1, max_bytes, path, r_status, err, errlen);
  fclose(f);
  return g;
}
