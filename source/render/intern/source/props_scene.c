/* SPDX-License-Identifier: GPL-2.0-or-later
 * Field tables of the render settings, camera, world, meshes and objects.
 * Defaults follow Blender 2.49 / 3.4 where a BI user would expect them. */
#include <float.h>

#include "props.h"
#include "render_types.h"

#define F(st, fld) offsetof(st, fld)
#define I PROP_INF

static const char *const alpha_items[] = {"SKY", "PREMUL", "KEY", NULL};
static const char *const filter_items[] = {"BOX", "TENT", "QUAD", "CUBIC", "GAUSS",
                                           "CATROM", "MITCH", NULL};
static const char *const cam_items[] = {"PERSP", "ORTHO", NULL};
static const char *const fit_items[] = {"AUTO", "HORIZONTAL", "VERTICAL", NULL};
static const char *const mist_items[] = {"QUADRATIC", "LINEAR", "INVERSE_QUADRATIC", NULL};

/* Largest image side accepted: 65536 as Blender; the product is capped in
 * scene validation so the buffers stay allocatable. */
#define MAX_RESOLUTION 65536

static const PropDef settings_defs[] = {
    {"resolution_x", PROP_INT, F(RenderSettings, resolution_x), {640}, 1, MAX_RESOLUTION, 0, 0, "image width in pixels at 100%"},
    {"resolution_y", PROP_INT, F(RenderSettings, resolution_y), {480}, 1, MAX_RESOLUTION, 0, 0, "image height in pixels at 100%"},
    {"percentage", PROP_INT, F(RenderSettings, percentage), {100}, 1, 10000, 0, 0, "resolution scale in percent"},
    {"pixel_aspect_x", PROP_FLOAT, F(RenderSettings, pixel_aspect_x), {1}, 1, 200, 0, 0, "horizontal pixel aspect"},
    {"pixel_aspect_y", PROP_FLOAT, F(RenderSettings, pixel_aspect_y), {1}, 1, 200, 0, 0, "vertical pixel aspect"},
    {"osa", PROP_INT, F(RenderSettings, osa), {0}, 0, 16, 0, 0, "samples per pixel: 0 (off), 5, 8, 11 or 16"},
    {"filter", PROP_ENUM, F(RenderSettings, filter), {FILTER_GAUSS}, 0, 0, filter_items, 0, "OSA reconstruction filter"},
    {"filter_size", PROP_FLOAT, F(RenderSettings, filter_size), {1.0}, 0.5, 1.5, 0, 0, "filter width in pixels"},
    {"tile_x", PROP_INT, F(RenderSettings, tile_x), {64}, 8, MAX_RESOLUTION, 0, 0, "tile width in pixels"},
    {"tile_y", PROP_INT, F(RenderSettings, tile_y), {64}, 8, MAX_RESOLUTION, 0, 0, "tile height in pixels (without OSA a tile renders in bands of 8 rows that any thread takes)"},
    {"threads", PROP_INT, F(RenderSettings, threads), {0}, 0, 1024, 0, 0, "worker threads, 0 = all cores"},
    {"thread_nice", PROP_INT, F(RenderSettings, thread_nice), {0}, 0, 19, 0, 0, "the tile workers run this much nicer (lower priority) than the caller's thread, on Linux; an interactive caller (Blender's window) then keeps the CPU it needs to draw and answer Esc, while an idle one leaves the workers all of it; 0 = the caller's priority"},
    {"clear_unfinished", PROP_BOOL, F(RenderSettings, clear_unfinished), {1}, 0, 1, 0, 0, "after a cancelled or failed frame, the tiles it did not finish hold the passes' empty values (Combined and Cloud 0, Depth 1e10, Shadow 1); off, they keep whatever was there (zero pages in a render's first frame) and the frame returns at once: for a caller that reads only the tiles it was told are done (Blender's window, where clearing a 1920 x 1080 frame's passes took 0.1-0.15 s after Esc)"},
    {"alpha_mode", PROP_ENUM, F(RenderSettings, alpha_mode), {ALPHA_SKY}, 0, 0, alpha_items, 0, "SKY: sky under the image; PREMUL: premultiplied alpha; KEY: colour divided by alpha"},
    {"use_shadows", PROP_BOOL, F(RenderSettings, use_shadows), {1}, 0, 1, 0, 0, "compute shadows"},
    {"use_raytrace", PROP_BOOL, F(RenderSettings, use_raytrace), {1}, 0, 1, 0, 0, "ray tracing (ray shadows)"},
    {"use_clouds", PROP_BOOL, F(RenderSettings, use_clouds), {1}, 0, 1, 0, 0, "render Cloud materials"},
    {"use_empty_skip", PROP_BOOL, F(RenderSettings, use_empty_skip), {1}, 0, 1, 0, 0, "skip cloud samples where the textures provably give no density (the image does not change; only time does)"},
    {"use_grid_centres", PROP_BOOL, F(RenderSettings, use_grid_centres), {1}, 0, 1, 0, 0, "the empty-space grid bounds the Alpha only of cells whose centre has none (a cell dense at its centre cannot be empty); off, every cell is bounded (the image does not change; only time does)"},
    {"use_ray_packets", PROP_BOOL, F(RenderSettings, use_ray_packets), {1}, 0, 1, 0, 0, "trace camera rays in packets of 16 (the same face lists as one by one: the image does not change; only time does)"},
    {"use_light_cache", PROP_BOOL, F(RenderSettings, use_light_cache), {0}, 0, 1, 0, 0, "Cloud samples read lamp shadows from a world-space grid built once per frame instead of marching shadow rays: much faster, slightly blurred shadows"},
    {"light_cache_resolution", PROP_INT, F(RenderSettings, light_cache_resolution), {64}, 3, 256, 0, 0, "light cache resolution: about this many nodes cubed over the clouds' box (nodes per axis of a cube of its volume); memory and build time grow with its cube"},
    {"light_cache_max_mb", PROP_FLOAT, F(RenderSettings, light_cache_max_mb), {512}, 1, 1e6, 0, 0, "memory bound of the light cache in MiB, its grids and the build's working memory (the resolution is lowered to fit)"},
    {"ms_resolution", PROP_INT, F(RenderSettings, ms_resolution), {32}, 3, 256, 0, 0, "multiple scattering PATHS: resolution of the radiance grid, about this many nodes cubed over the clouds' box; the walks' time grows with its cube (cells of about a mean free path at the clouds' edge keep the glow's falloff there)"},
    {"ms_walks", PROP_INT, F(RenderSettings, ms_walks), {64}, 1, 65536, 0, 0, "multiple scattering PATHS: random walks per radiance node; the noise of the multiply scattered light falls as 1 / sqrt(walks), the build's time grows with them"},
    {"ms_order", PROP_INT, F(RenderSettings, ms_order), {1}, 0, 4, 0, 0, "multiple scattering PATHS: order of the spherical harmonics holding each node's radiance (1: 4 coefficients, enough for isotropic media; 2: 9; 3: 16 and 4: 25); 0: one value per node, the camera's phase lobe integrated for this view (strongly forward scattering; the radiance grid is rebuilt when the camera moves)"},
    {"voxel_max_mb", PROP_FLOAT, F(RenderSettings, voxel_max_mb), {4096}, 1, 1e6, 0, 0, "memory bound of each voxel grid's sparse store in MiB (bricks of 8^3 voxels; constant bricks cost one value): a grid needing more is refused with an error naming it"},
    {"use_halo", PROP_BOOL, F(RenderSettings, use_halo), {1}, 0, 1, 0, 0, "render Halo materials"},
    {"frame", PROP_INT, F(RenderSettings, frame), {1}, -1048574, 1048574, 0, 0, "frame number"},
};

static const PropDef camera_defs[] = {
    {"type", PROP_ENUM, F(Camera, type), {CAM_PERSP}, 0, 0, cam_items, 0, "projection"},
    {"lens", PROP_FLOAT, F(Camera, lens), {50}, 1e-3, 1e6, 0, 0, "focal length in mm"},
    {"sensor_width", PROP_FLOAT, F(Camera, sensor_width), {36}, 1e-3, 1e6, 0, 0, "sensor width in mm"},
    {"sensor_height", PROP_FLOAT, F(Camera, sensor_height), {24}, 1e-3, 1e6, 0, 0, "sensor height in mm"},
    {"sensor_fit", PROP_ENUM, F(Camera, sensor_fit), {SENSOR_FIT_AUTO}, 0, 0, fit_items, 0, "which sensor side fits the image"},
    {"ortho_scale", PROP_FLOAT, F(Camera, ortho_scale), {6}, 1e-6, 1e12, 0, 0, "orthographic view width in Blender units"},
    {"shift_x", PROP_FLOAT, F(Camera, shift_x), {0}, -1e4, 1e4, 0, 0, "lens shift, in frame widths"},
    {"shift_y", PROP_FLOAT, F(Camera, shift_y), {0}, -1e4, 1e4, 0, 0, "lens shift, in frame widths"},
    {"clip_start", PROP_FLOAT, F(Camera, clip_start), {0.1}, 1e-6, 1e12, 0, 0, "near clip distance in Blender units"},
    {"clip_end", PROP_FLOAT, F(Camera, clip_end), {100}, 1e-6, 1e12, 0, 0, "far clip distance in Blender units"},
    {"matrix", PROP_MATRIX, F(Camera, matrix), {0}, -I, I, 0, 0, "camera to world, row-major"},
};

static const PropDef world_defs[] = {
    {"horizon", PROP_COLOR, F(World, horizon), {0.0, 0.0, 0.6}, 0, I, 0, 0, "horizon colour"},
    {"zenith", PROP_COLOR, F(World, zenith), {0.0, 0.0, 0.0}, 0, I, 0, 0, "zenith colour"},
    {"ambient", PROP_COLOR, F(World, ambient), {0.0, 0.0, 0.0}, 0, I, 0, 0, "ambient colour"},
    {"sky_blend", PROP_BOOL, F(World, sky_blend), {0}, 0, 1, 0, 0, "blend horizon to zenith"},
    {"sky_real", PROP_BOOL, F(World, sky_real), {0}, 0, 1, 0, 0, "real horizon (blend by elevation)"},
    {"sky_paper", PROP_BOOL, F(World, sky_paper), {0}, 0, 1, 0, 0, "paper sky (blend over the image)"},
    {"use_mist", PROP_BOOL, F(World, use_mist), {0}, 0, 1, 0, 0, "mist fades surfaces into the sky"},
    {"mist_start", PROP_FLOAT, F(World, mist_start), {5}, 0, I, 0, 0, "mist start distance in Blender units"},
    {"mist_depth", PROP_FLOAT, F(World, mist_depth), {25}, 0, I, 0, 0, "mist depth in Blender units"},
    {"mist_height", PROP_FLOAT, F(World, mist_height), {0}, 0, I, 0, 0, "mist height falloff in Blender units (0: none)"},
    {"mist_intensity", PROP_FLOAT, F(World, mist_intensity), {0}, 0, 1, 0, 0, "minimum mist"},
    {"mist_falloff", PROP_ENUM, F(World, mist_falloff), {0}, 0, 0, mist_items, 0, "mist curve"},
};

static const PropDef mesh_defs[] = {
    {"auto_texspace", PROP_BOOL, F(Mesh, auto_texspace), {1}, 0, 1, 0, 0, "texture space from the vertex bounds"},
    {"texspace_location", PROP_VEC3, F(Mesh, texspace_location), {0, 0, 0}, -I, I, 0, 0, "texture space centre (object space)"},
    {"texspace_size", PROP_VEC3, F(Mesh, texspace_size), {1, 1, 1}, -I, I, 0, 0, "texture space half size (object space)"},
};

static const PropDef object_defs[] = {
    {"mesh", PROP_REF, F(Object, mesh), {0}, 0, 0, 0, RE_DATA_MESH, "mesh data; empty for an Empty"},
    {"matrix", PROP_MATRIX, F(Object, matrix), {0}, -I, I, 0, 0, "object to world, row-major"},
    {"visible", PROP_BOOL, F(Object, visible), {1}, 0, 1, 0, 0, "seen by camera and shadow rays"},
    {"volume", PROP_REF, F(Object, volume), {0}, 0, 0, 0, RE_DATA_VOXEL, "a voxel grid: the object is the box of the grid (RE_scene_voxel_box; its mesh, if any, is not used) and its first material must be a Cloud, whose Alpha is the grid instead of its own (an implicit first slot: Voxel Data, trilinear, Clip, Orco, Map To Alpha, MIX 1) before its texture slots; Orco -1..1 = the box"},
};

#define TABLE(var, type, key, st, defs) \
  const PropTable var = {type, key, sizeof(st), defs, PROP_COUNT(defs)}

TABLE(prop_table_settings, RE_DATA_SETTINGS, "settings", RenderSettings, settings_defs);
TABLE(prop_table_camera, RE_DATA_CAMERA, "camera", Camera, camera_defs);
TABLE(prop_table_world, RE_DATA_WORLD, "world", World, world_defs);
TABLE(prop_table_mesh, RE_DATA_MESH, "meshes", Mesh, mesh_defs);
TABLE(prop_table_object, RE_DATA_OBJECT, "objects", Object, object_defs);
