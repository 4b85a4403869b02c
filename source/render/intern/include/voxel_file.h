/* SPDX-License-Identifier: GPL-2.0-or-later
 * Voxel files (voxel_file.c, voxel_vdb.cc): Blender Voxel (.bvox), 8-bit
 * raw and OpenVDB read into sparse grids.  Each reader gives NULL with a
 * message in err that names the file and the grid (missing, truncated,
 * wrong type, no such grid, non-finite voxels, over the budget). */
#ifndef VOXEL_FILE_H
#define VOXEL_FILE_H

#include "voxel_grid.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Status of a failed read (RE_StatusCode values, kept apart so the C++ TU needs no RE_ header). */
enum { VOXEL_FILE_IO = 3, VOXEL_FILE_NOMEM = 4, VOXEL_FILE_ARGUMENT = 1 };

/* .bvox: int32 LE nx ny nz frames, then frames x nx*ny*nz float32 (x fastest); frame
 * clamped to the last (*r_clamped 1). */
VoxelGrid *voxel_read_bvox(const char *path, int frame, size_t max_bytes, int *r_clamped,
                           int *r_status, char *err, size_t errlen);
/* 8-bit raw: res[0]*res[1]*res[2] bytes, x fastest, each / 255. */
VoxelGrid *voxel_read_raw8(const char *path, const int res[3], size_t max_bytes, int *r_status,
                           char *err, size_t errlen);
/* OpenVDB (voxel_vdb.cc): the FloatGrid or Vec3SGrid `grid` over its active
 * voxels' bounding box (inactive voxels inside it read as the background);
 * the grid's box maps the texture box onto those voxels' corners through the
 * file's transform, which must be scale and translation. */
VoxelGrid *voxel_read_vdb(const char *path, const char *grid, size_t max_bytes, int *r_status,
                          char *err, size_t errlen);

#ifdef __cplusplus
}
#endif
#endif
