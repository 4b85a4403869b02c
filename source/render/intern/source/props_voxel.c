/* SPDX-License-Identifier: GPL-2.0-or-later
 * Field table of voxel datablocks (voxel_types.h): where the grid comes
 * from and the box it spans.  The voxels themselves come from the file or
 * from RE_scene_set_voxels, not from this table. */
#include "props.h"
#include "render_types.h"

#define F(fld) offsetof(VoxelData, fld)
#define I PROP_INF

static const char *const format_items[] = {"NONE", "BLENDER_VOXEL", "RAW_8BIT", "OPENVDB",
                                            "IMAGE_SEQUENCE", NULL};
_Static_assert(sizeof(format_items) / sizeof(format_items[0]) == VOX_FMT_COUNT + 1,
               "props_voxel.c: one \"file_format\" item per VOX_FMT_*");

/* The largest voxel count per axis a file or RE_scene_set_voxels may give
 * (voxel_grid.h VOXEL_MAX_RES): 4096^3 is far beyond any simulation. */
#define VOX_RES_MAX 4096

static const PropDef voxel_defs[] = {
    {"file_format", PROP_ENUM, F(src.file_format), {VOX_FMT_NONE}, 0, 0, format_items, 0, "where the voxels come from: NONE RE_scene_set_voxels (or the scene file's inline 'values'); BLENDER_VOXEL a .bvox file (int32 nx ny nz frames, then float32 frames, x fastest); RAW_8BIT nx*ny*nz bytes (x fastest, /255) of 'resolution'; OPENVDB a FloatGrid or Vec3SGrid of a .vdb file; IMAGE_SEQUENCE the slices of an image sequence stacked along z (BI's Image Sequence), given like NONE (the add-on reads them through Blender)"},
    {"filepath", PROP_STRING, F(src.filepath), {0}, 0, 0, 0, 0, "the file (relative paths: to the scene file's folder when read from a scene file, else to the working directory)", RE_MAX_PATH},
    {"grid", PROP_STRING, F(src.grid), {0}, 0, 0, 0, 0, "OPENVDB: the name of the grid read (empty: \"density\")", RE_MAX_NAME},
    {"resolution", PROP_VEC3, F(src.resolution), {32, 32, 32}, 1, VOX_RES_MAX, 0, 0, "RAW_8BIT: voxels along x, y, z (whole numbers)"},
    {"frame", PROP_INT, F(src.frame), {0}, 0, 1048574, 0, 0, "BLENDER_VOXEL: the frame of the file read, 0-based (past the last: the last, with a warning)"},
    {"box_min", PROP_VEC3, F(box_min), {-1, -1, -1}, -I, I, 0, 0, "NONE, BLENDER_VOXEL, RAW_8BIT, IMAGE_SEQUENCE: object-space corner of the box the grid spans (OPENVDB: the file's transform instead)"},
    {"box_max", PROP_VEC3, F(box_max), {1, 1, 1}, -I, I, 0, 0, "NONE, BLENDER_VOXEL, RAW_8BIT: the opposite corner (above box_min on every axis)"},
};

const PropTable prop_table_voxel = {RE_DATA_VOXEL, "voxels", sizeof(VoxelData), voxel_defs,
                                    PROP_COUNT(voxel_defs)};
