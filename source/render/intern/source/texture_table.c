/* SPDX-License-Identifier: GPL-2.0-or-later
 * The texture-type table (texture_table.h): one row per TEX_* type. */
#include <stddef.h>

#include "texture_table.h"

/* Rows in TEX_* order; designated initialisers keep a row at its type. */
static const TexTypeDef tex_types[] = {
    [TEX_NONE] = {"NONE", NULL, NULL, NULL, NULL, 0},
    [TEX_CLOUDS] = {"CLOUDS", tex_eval_clouds, TEX_TABLE_SIMD(tex_batch_clouds),
                    tex_batch_covers_basis, tex_bound_clouds, 0},
    [TEX_BLEND] = {"BLEND", tex_eval_blend, TEX_TABLE_SIMD(tex_batch_blend),
                   tex_batch_covers_blend, tex_bound_blend, 0},
    [TEX_WOOD] = {"WOOD", tex_eval_wood, TEX_TABLE_SIMD(tex_batch_wood), tex_batch_covers_wood,
                  tex_bound_wood, 0},
    [TEX_MARBLE] = {"MARBLE", tex_eval_marble, TEX_TABLE_SIMD(tex_batch_marble),
                    tex_batch_covers_basis, tex_bound_marble, 0},
    [TEX_MAGIC] = {"MAGIC", tex_eval_magic, NULL, NULL, tex_bound_magic, 0},
    [TEX_STUCCI] = {"STUCCI", tex_eval_stucci, TEX_TABLE_SIMD(tex_batch_stucci),
                    tex_batch_covers_basis, tex_bound_stucci, 0},
    [TEX_NOISE] = {"NOISE", tex_eval_noise, NULL, NULL, tex_bound_noise, 0},
    [TEX_MUSGRAVE] = {"MUSGRAVE", tex_eval_musgrave, NULL, NULL, tex_bound_musgrave, 0},
    [TEX_VORONOI] = {"VORONOI", tex_eval_voronoi, NULL, NULL, tex_bound_voronoi, 0},
    [TEX_DISTNOISE] = {"DISTORTED_NOISE", tex_eval_distnoise, NULL, NULL, tex_bound_distnoise,
                       0},
    [TEX_IMAGE] = {"IMAGE", tex_eval_image, NULL, NULL, tex_bound_image, TEX_TYPE_IMAGE_COLOR},
    [TEX_VOXEL] = {"VOXEL_DATA", tex_eval_voxel, NULL, NULL, tex_bound_voxel, 0},
};
/* One row per type: a type added to the enum without its row fails to build. */
_Static_assert(sizeof(tex_types) / sizeof(tex_types[0]) == TEX_TYPES,
               "texture_table.c: one row per TEX_* type");

const TexTypeDef *tex_type_def(int type)
{
  if (type < 0 || type >= TEX_TYPES) return NULL;
  return &tex_types[type];
}
