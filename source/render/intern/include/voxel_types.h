/* SPDX-License-Identifier: GPL-2.0-or-later
 * Voxel datablocks (RE_DATA_VOXEL, "voxels"): a scalar or colour grid read
 * from a file (Blender Voxel .bvox, 8-bit raw, OpenVDB) or given through
 * RE_scene_set_voxels, stored sparse (voxel_grid.h).  Field names in
 * props_voxel.c. */
#ifndef VOXEL_TYPES_H
#define VOXEL_TYPES_H

#include "RE_types.h"

/* "file_format" (IMAGE_SEQUENCE: slices the caller read, stacked along z) */
enum {
  VOX_FMT_NONE = 0,
  VOX_FMT_BVOX,
  VOX_FMT_RAW8,
  VOX_FMT_OPENVDB,
  VOX_FMT_IMAGE_SEQ,
  VOX_FMT_COUNT
};

/* Whether a file_format's voxels are the ones RE_scene_set_voxels gave (NONE,
 * IMAGE_SEQUENCE: the add-on reads an image sequence's slices through
 * Blender, which reads every image format), not a file the library reads. */
static inline int vox_fmt_given(int file_format)
{
  return file_format == VOX_FMT_NONE || file_format == VOX_FMT_IMAGE_SEQ;
}

struct VoxelGrid;

/* The fields a loaded grid came from: a grid is loaded again when they change. */
typedef struct VoxelSource {
  int file_format;
  char filepath[RE_MAX_PATH];
  char grid[RE_MAX_NAME];
  float resolution[3];
  int frame;
} VoxelSource;

typedef struct VoxelData {
  char name[RE_MAX_NAME]; /* must stay first */
  VoxelSource src;        /* file_format, filepath, grid, resolution, frame (props_voxel.c) */
  float box_min[3], box_max[3]; /* object-space box of NONE / BLENDER_VOXEL / RAW_8BIT grids */
  /* set by RE_scene_set_voxels (used while file_format is NONE) */
  struct VoxelGrid *given;
  /* derived: the grid loaded from the file (loaded_src says from what), or NULL */
  struct VoxelGrid *loaded;
  VoxelSource loaded_src;
} VoxelData;

#endif
