/* SPDX-License-Identifier: GPL-2.0-or-later
 * The materials of volume objects (see render_volume.h).  A volume object's
 * medium is its first material's (a Cloud: voxel_scene.c refuses others)
 * with the grid as the first Alpha slot, as BI's smoke set-up made it by hand
 * (material density 0, a Voxel Data slot MIX 1 onto density):
 *   slot 0  = Voxel Data on the object's grid, TRILINEAR, CLIP, intensity 1,
 *             BRICONT neutral, clamped; Orco (-1..1 = the box), Map To Alpha,
 *             MIX, factor 1, DVar 1
 *   A       = MIX(A0 = 0, v) = v * 1 + (1 - v) * 0 = v, then the material's
 *             slots (a procedural Clouds slot MULTIPLY: A = v * tin ...),
 *             sigma_t = Density * A (thesis eq. 6.1's extinction);
 * so the variant's material is the first material with Alpha 0, and the
 * bound of A over a box starts at the grid bricks' bound (tex_bound_voxel):
 * the empty-space grid, the majorants and the light cache need nothing else. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "props.h"
#include "render_volume.h"

typedef struct VolumeMaterial {
  Material ma; /* the first material, Alpha 0 (the slot's MIX then gives the grid's value) */
  MTex mtex;   /* the implicit slot */
  Tex tex;     /* its Voxel Data texture, named after the VOXEL datablock */
} VolumeMaterial;

/* The implicit slot of grid vd: mt on tex (above). */
static void volume_slot(const VoxelData *vd, MTex *mt, Tex *tex)
{
  prop_init_defaults(&prop_table_mtex, mt);
  snprintf(mt->texture, sizeof(mt->texture), "%s", vd->name);
  mt->texco = TEXCO_ORCO;
  mt->blend_type = MTEX_BLEND_MIX;
  mt->map_col = 0;
  mt->map_alpha = 1;
  mt->alphafac = 1.0f;
  mt->def_var = 1.0f;
  mt->texture_id = mt->object_id = -1;
  prop_init_defaults(&prop_table_texture, tex);
  snprintf(tex->name, sizeof(tex->name), "%s", vd->name);
  tex->type = TEX_VOXEL;
  snprintf(tex->voxels, sizeof(tex->voxels), "%s", vd->name);
  tex->vox_interp = VOX_INTERP_LINEAR;
  tex->vox_extension = VOX_EXT_CLIP;
  tex->vox_intensity = 1.0f;
}

/* Objects with a volume (their box mesh made by scene_resolve). */
static int count_volumes(const RE_Scene *scene)
{
  int n = 0;
  for (int o = 0; o < scene->lists[RE_DATA_OBJECT].count; o++) {
    const Object *ob = &SCENE_OBJECTS(scene)[o];
    n += ob->volume_id >= 0 && ob->mesh_id >= 0;
  }
  return n;
}

/* Room for the variants: re->mats grown, the tables allocated.  0 when out
 * of memory. */
static int alloc_volumes(RE_Render *re, int totob, int n)
{
  MaterialRen *mats = realloc(re->mats, sizeof(MaterialRen) * (size_t)(re->totmat + 1 + n));
  if (!mats) return 0;
  re->mats = mats;
  memset(&mats[re->totmat + 1], 0, sizeof(MaterialRen) * (size_t)n);
  re->volumes = calloc((size_t)n, sizeof(VolumeMaterial));
  re->object_mat = malloc(sizeof(int) * (size_t)(totob > 0 ? totob : 1));
  if (!re->volumes || !re->object_mat) return 0;
  for (int o = 0; o < totob; o++) re->object_mat[o] = -1;
  return 1;
}

int render_volumes_prepare(RE_Render *re, RE_Scene *scene)
{
  const int n = count_volumes(scene), totob = scene->lists[RE_DATA_OBJECT].count;
  if (n == 0) return 1;
  if (!alloc_volumes(re, totob, n)) {
    scene_error(scene, RE_ERROR_NOMEM, "out of memory preparing volume objects");
    return 0;
  }
  for (int o = 0; o < totob; o++) {
    const Object *ob = &SCENE_OBJECTS(scene)[o];
    if (ob->volume_id < 0 || ob->mesh_id < 0) continue;
    const int id = ob->material_ids[0]; /* the box's faces are slot 0 */
    const Material *base = id >= 0 && id < re->totmat ? re->mats[id].ma : &re->default_material;
    VolumeMaterial *vm = &re->volumes[re->totvolume];
    MaterialRen *mr = &re->mats[re->totmat + 1 + re->totvolume];
    re->object_mat[o] = re->totmat + 1 + re->totvolume++;
    vm->ma = *base;
    vm->ma.alpha = 0.0f;
    volume_slot(&SCENE_VOXELS(scene)[ob->volume_id], &vm->mtex, &vm->tex);
    mr->ma = &vm->ma;
    int failed = 0;
    mr->stack = tex_stack_compile_first(scene, base, &vm->mtex, &vm->tex, &failed);
    if (failed) return 0;
  }
  return 1;
}

void render_volumes_free(RE_Render *re)
{
  if (re->mats) {
    for (int k = 0; k < re->totvolume; k++) tex_stack_free(re->mats[re->totmat + 1 + k].stack);
  }
  free(re->volumes);
  free(re->object_mat);
}
