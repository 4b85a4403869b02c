/* SPDX-License-Identifier: GPL-2.0-or-later
 * The Voxel Data texture (BI 2.79 voxeldata.c): a voxel grid sampled at the
 * texture coordinate, -1..1 = the grid, times the intensity, then BRICONT. */
#include "texture_table.h"
#include "voxel_grid.h"

int tex_eval_voxel(const Tex *tex, const float co[3], unsigned seed, TexResult *r)
{
  (void)seed; /* deterministic type */
  const VoxelGrid *g = tex->vox;
  if (!g) return TEX_RESULT_INT; /* no grid: 0 (a warning at compile) */
  float v[4];
  voxel_grid_sample(g, co, tex->vox_interp, tex->vox_extension, v);
  if (g->channels == 1) {
    r->tin = tex_bricont(tex, tex->vox_intensity * v[0]);
    return TEX_RESULT_INT;
  }
  /* colour grids: the colour times the intensity, its mean the intensity
   * (BI's VD_RGB), alpha the fourth channel (else 1) */
  float rgb[3] = {tex->vox_intensity * v[0], tex->vox_intensity * v[1], tex->vox_intensity * v[2]};
  r->tin = tex_bricont(tex, (rgb[0] + rgb[1] + rgb[2]) / 3.0f);
  tex_bricont_rgb(tex, rgb);
  r->tr = rgb[0], r->tg = rgb[1], r->tb = rgb[2];
  r->ta = g->channels == 4 ? v[3] : 1.0f;
  return TEX_RESULT_RGB;
}
