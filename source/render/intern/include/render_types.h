/* SPDX-License-Identifier: GPL-2.0-or-later
 * The scene's datablocks as the renderer stores them.  Every field that a
 * user can set is listed in a props_*.c table; fields below a "derived"
 * comment are filled in when a render is prepared. */
#ifndef RENDER_TYPES_H
#define RENDER_TYPES_H

#include "RE_types.h"
#include "lamp_types.h"
#include "material_types.h"
#include "texture_types.h"
#include "voxel_types.h"

enum { ALPHA_SKY = 0, ALPHA_PREMUL, ALPHA_KEY };
enum { FILTER_BOX = 0, FILTER_TENT, FILTER_QUAD, FILTER_CUBIC, FILTER_GAUSS,
       FILTER_CATROM, FILTER_MITCH };
enum { CAM_PERSP = 0, CAM_ORTHO };
enum { SENSOR_FIT_AUTO = 0, SENSOR_FIT_HORIZONTAL, SENSOR_FIT_VERTICAL };

typedef struct RenderSettings {
  int resolution_x, resolution_y, percentage;
  float pixel_aspect_x, pixel_aspect_y;
  int osa;           /* 0 (off), 5, 8, 11, 16 samples per pixel */
  int filter;        /* FILTER_* */
  float filter_size; /* 0.5 .. 1.5 pixels */
  int tile_x, tile_y;
  int threads;       /* 0 = all cores */
  int thread_nice;   /* worker threads this much nicer than the caller (Linux) */
  int clear_unfinished; /* a cancelled frame's unfinished tiles get the empty values */
  int alpha_mode;    /* ALPHA_* */
  int use_shadows, use_raytrace, use_clouds, use_halo;
  int use_empty_skip;         /* skip cloud samples whose texture Alpha is provably 0 */
  int use_grid_centres;       /* the empty-space grid bounds only cells with Alpha 0 at the centre */
  int use_ray_packets;        /* camera rays traced in packets (raytrace_packet.c) */
  int use_light_cache;        /* cloud samples read lamp shadows from a grid (light_cache.h) */
  int light_cache_resolution; /* grid nodes along the clouds' longest axis */
  float light_cache_max_mb;   /* memory bound of the grids and the build's working memory */
  /* multiple scattering PATHS (light_cache_ms.c): the radiance grid's
   * resolution, random walks per node, spherical-harmonics order (1 or 2) */
  int ms_resolution, ms_walks, ms_order;
  float voxel_max_mb;         /* memory bound of each voxel grid's sparse store */
  int frame;
} RenderSettings;

typedef struct Camera {
  int type; /* CAM_* */
  float lens, sensor_width, sensor_height;
  int sensor_fit;
  float ortho_scale, shift_x, shift_y, clip_start, clip_end;
  float matrix[4][4]; /* camera to world */
} Camera;

typedef struct World {
  float horizon[3], zenith[3], ambient[3];
  int sky_blend, sky_real, sky_paper;
  int use_mist;
  float mist_start, mist_depth, mist_height, mist_intensity;
  int mist_falloff; /* 0 quadratic, 1 linear, 2 inverse quadratic (BI order) */
} World;

typedef struct Mesh {
  char name[RE_MAX_NAME];
  int auto_texspace;          /* texture space from the bounds of the vertices */
  float texspace_location[3]; /* used when auto_texspace is 0 (Blender's texspace) */
  float texspace_size[3];
  /* geometry, set by RE_scene_set_mesh */
  int totvert, tottri;
  float *co;       /* totvert * 3 */
  int *tris;       /* tottri * 3 */
  int *mat_index;  /* tottri */
} Mesh;

typedef struct Object {
  char name[RE_MAX_NAME];
  char mesh[RE_MAX_NAME]; /* "" for an Empty (used by Object texture mapping) */
  float matrix[4][4];     /* object to world */
  int visible;            /* seen by camera and shadow rays */
  char volume[RE_MAX_NAME]; /* a VOXEL datablock: the object is a box of that grid's medium */
  /* material slots, set by RE_scene_set_object_materials */
  int totmat;
  char materials[RE_MAX_OBJECT_MATERIALS][RE_MAX_NAME];
  /* derived */
  int mesh_id;   /* its mesh; a volume object's box mesh (past the scene's meshes: scene.h) */
  int volume_id; /* the VOXEL datablock of "volume", or -1 */
  int material_ids[RE_MAX_OBJECT_MATERIALS]; /* -1 = default material */
  float imat[4][4];
} Object;

#endif
