/* SPDX-License-Identifier: GPL-2.0-or-later
 * The empty-space grid of a cloud (clouds_empty_grid.c; part of
 * cloud_prepare, clouds.h; issue 8): CLOUD_EMPTY_CELLS^3 cells over the
 * cloud's bounds, each 1 where the texture stack's Alpha is provably 0
 * everywhere in it (tex_stack_alpha_bounds), looked up by the march
 * (cloud_cell_empty) to skip the samples there. */
#ifndef CLOUDS_EMPTY_GRID_H
#define CLOUDS_EMPTY_GRID_H

#include "clouds.h"

/* Build co->empty for cloud co (its bounds set), every cell settled: shown
 * not empty by its centre's Alpha, or bounded; the z layers run on the
 * render's threads (the task pool).  Sets co->empty_mr, the grid's origin
 * and cell size, and the counters cells_bounded / dense / proven.  The grid
 * is dropped (co->empty NULL) when no cell is proven empty or none of the
 * empty ones has its centre inside the mesh; a cloud without texture gets
 * none.  Returns 0 when out of memory, else 1 (no grid is no error). */
int cloud_empty_grid_build(RE_Render *re, CloudObject *co);

#endif
