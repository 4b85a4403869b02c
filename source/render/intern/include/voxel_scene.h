/* SPDX-License-Identifier: GPL-2.0-or-later
 * Voxel datablocks in the scene (voxel_scene.c): their grids loaded (files
 * or RE_scene_set_voxels), and the box meshes of volume objects. */
#ifndef VOXEL_SCENE_H
#define VOXEL_SCENE_H

#include "scene.h"
#include "voxel_grid.h"

/* The grid of voxel datablock `id`, loaded if needed; NULL with the scene
 * error set (naming the datablock, the file and the grid) when it does not load. */
const VoxelGrid *voxel_scene_grid(RE_Scene *scene, int id);

/* A hash of the scene's voxel datablocks: their fields and the contents of
 * the grids in use (voxel_grid_digest), for the light cache store's key. */
uint64_t voxel_scene_digest(const RE_Scene *scene);

/* The grids a validated scene's render samples (named by a VOXEL_DATA
 * texture or a volume object, loaded by scene_resolve) and their bytes
 * (RE_Stats voxel_grids, voxel_bytes). */
void voxel_scene_usage(const RE_Scene *scene, uint64_t *r_grids, uint64_t *r_bytes);

/* Load the grids that textures and volume objects name and give each
 * volume object its box mesh (ob->mesh_id past the scene's meshes); part
 * of scene_resolve, after the references resolved. */
RE_StatusCode voxel_scene_resolve(RE_Scene *scene);

#endif
