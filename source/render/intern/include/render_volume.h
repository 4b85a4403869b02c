/* SPDX-License-Identifier: GPL-2.0-or-later
 * The materials of volume objects (objects whose field "volume" names a
 * VOXEL datablock; render_volume.c): each gets a variant of its first
 * material, past the default one in re->mats, whose texture stack is an
 * implicit Voxel Data slot on its grid followed by the material's own
 * slots.  Hits find it through render_material (render.h). */
#ifndef RENDER_VOLUME_H
#define RENDER_VOLUME_H

#include "render.h"

/* Give every volume object of the scene its variant (after re->mats holds
 * the scene's materials and the default): re->mats grows by re->totvolume
 * entries and re->object_mat maps objects to them.  Returns 0 on failure
 * (the scene error set); re is then freed by render_volumes_free as usual. */
int render_volumes_prepare(RE_Render *re, RE_Scene *scene);

/* Free the variants' stacks and tables (RE_render_free). */
void render_volumes_free(RE_Render *re);

#endif
