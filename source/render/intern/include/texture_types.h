/* SPDX-License-Identifier: GPL-2.0-or-later
 * Textures (BI's Tex): every setting of the ten procedural types and of the
 * Image type, BRICONT and the colour ramp; the images Image textures sample.  Field names in props_texture.c are Blender's
 * Python names (bpy.types.Texture and its subclasses). */
#ifndef TEXTURE_TYPES_H
#define TEXTURE_TYPES_H

#include "RE_types.h"

/* texture types (props "type") */
enum { TEX_NONE = 0, TEX_CLOUDS, TEX_BLEND, TEX_WOOD, TEX_MARBLE, TEX_MAGIC, TEX_STUCCI,
       TEX_NOISE, TEX_MUSGRAVE, TEX_VORONOI, TEX_DISTNOISE,
       TEX_IMAGE /* texture_image.c */, TEX_VOXEL /* texture_voxel.c */, TEX_TYPES };
/* noise bases ("noise_basis", "noise_basis" of musgrave/distorted, "noise_distortion") */
enum { NOISE_BLENDER = 0, NOISE_PERLIN, NOISE_IMPROVED, NOISE_VORONOI_F1, NOISE_VORONOI_F2,
       NOISE_VORONOI_F3, NOISE_VORONOI_F4, NOISE_VORONOI_F2F1, NOISE_VORONOI_CRACKLE,
       NOISE_CELL, NOISE_BASES };
enum { TEX_CLOUD_GREY = 0, TEX_CLOUD_COLOR };
enum { TEX_BLEND_LIN = 0, TEX_BLEND_QUAD, TEX_BLEND_EASE, TEX_BLEND_DIAG, TEX_BLEND_SPHERE,
       TEX_BLEND_HALO, TEX_BLEND_RAD };
enum { TEX_WOOD_BANDS = 0, TEX_WOOD_RINGS, TEX_WOOD_BANDNOISE, TEX_WOOD_RINGNOISE };
enum { TEX_WAVE_SIN = 0, TEX_WAVE_SAW, TEX_WAVE_TRI };
enum { TEX_MARBLE_SOFT = 0, TEX_MARBLE_SHARP, TEX_MARBLE_SHARPER };
enum { TEX_STUCCI_PLASTIC = 0, TEX_STUCCI_WALLIN, TEX_STUCCI_WALLOUT };
enum { TEX_MG_MULTI = 0, TEX_MG_RIDGED, TEX_MG_HYBRID, TEX_MG_FBM, TEX_MG_HETERO };
enum { VOR_DIST = 0, VOR_DIST_SQUARED, VOR_MANHATTAN, VOR_CHEBYCHEV, VOR_MINK_HALF,
       VOR_MINK_FOUR, VOR_MINKOVSKY };
enum { VOR_COL_INTENSITY = 0, VOR_COL_POSITION, VOR_COL_OUTLINE, VOR_COL_OUTLINE_INTENSITY };
enum { RAMP_LINEAR = 0, RAMP_EASE, RAMP_BSPLINE, RAMP_CARDINAL, RAMP_CONSTANT };
/* colour ramp blending ("color_ramp_color_mode") and hue path ("color_ramp_hue_interpolation") */
enum { RAMP_RGB = 0, RAMP_HSV, RAMP_HSL };
enum { RAMP_HUE_NEAR = 0, RAMP_HUE_FAR, RAMP_HUE_CW, RAMP_HUE_CCW };

/* Image texture extension ("extension"), Blender's item order */
enum { TEX_EXT_EXTEND = 0, TEX_EXT_CLIP, TEX_EXT_CLIP_CUBE, TEX_EXT_REPEAT, TEX_EXT_CHECKER };
/* Image texture filters ("filter_type"): only BOX is evaluated (texture_image.c) */
enum { TEX_FILTER_BOX = 0, TEX_FILTER_EWA, TEX_FILTER_FELINE, TEX_FILTER_AREA };
/* Voxel Data interpolation ("interpolation") and extension ("voxel_extension"), BI's order
 * and spelling (NEREASTNEIGHBOR is BI 2.79's RNA identifier) */
enum { VOX_INTERP_NEAREST = 0, VOX_INTERP_LINEAR, VOX_INTERP_QUADRATIC, VOX_INTERP_CATMULL,
       VOX_INTERP_BSPLINE, VOX_INTERP_COUNT };
enum { VOX_EXT_EXTEND = 0, VOX_EXT_CLIP, VOX_EXT_REPEAT };
/* colour space of an image's pixels ("colorspace") */
enum { IMA_CS_LINEAR = 0, IMA_CS_SRGB };

/* An image (RE_DATA_IMAGE): RGBA float pixels, shared by every texture naming it. */
typedef struct Image {
  char name[RE_MAX_NAME]; /* must stay first */
  int colorspace;         /* IMA_CS_*: sampled colours of SRGB images are made linear */
  int use_alpha;          /* 0: the alpha channel is ignored (Blender alpha_mode NONE) */
  /* set by RE_scene_set_image */
  int width, height;
  float *pixels; /* width * height RGBA, premultiplied, rows bottom to top */
} Image;

#define TEX_MAX_RAMP 32 /* colour ramp elements, as Blender's MAXCOLORBAND */

typedef struct Tex {
  char name[RE_MAX_NAME]; /* must stay first */
  int type;               /* TEX_* */
  /* colours (all types) */
  float bright, contrast, saturation; /* "intensity", "contrast", "saturation" */
  float rfac, gfac, bfac;             /* "factor_red/green/blue" */
  int use_clamp;
  /* colour ramp */
  int use_ramp, ramp_interp, ramp_count, ramp_color_count;
  int ramp_color_mode, ramp_hue_interp; /* RAMP_RGB/HSV/HSL, RAMP_HUE_* */
  float ramp_pos[TEX_MAX_RAMP];
  float ramp_col[TEX_MAX_RAMP * 4]; /* rgba per element */
  /* noise */
  float noise_size;
  int noise_depth, noise_basis, noise_hard;
  /* per type */
  int cloud_type, progression, flip_axis;
  float turbulence;
  int wood_type, wave;     /* wave = "noise_basis_2" of Wood and Marble */
  int marble_type, stucci_type;
  float vn_w[4], vn_mexp;  /* Voronoi weights, Minkowski exponent */
  int vn_metric, vn_coltype;
  float ns_outscale;       /* "noise_intensity" of Voronoi / Musgrave */
  int mg_type;
  float mg_H, mg_lacunarity, mg_octaves, mg_offset, mg_gain;
  float dist_amount;       /* Distorted Noise "distortion" */
  int dist_basis;          /* Distorted Noise "noise_distortion" */
  /* Image */
  char image[RE_MAX_NAME]; /* "image": name of an Image datablock, "" none */
  int extension;           /* TEX_EXT_* */
  int repeat_x, repeat_y, mirror_x, mirror_y, checker_odd, checker_even;
  float checker_distance;
  float crop_min_x, crop_min_y, crop_max_x, crop_max_y;
  int use_interpolation, use_alpha, use_calc_alpha, invert_alpha;
  int filter_type, use_filter_size_min;
  float filter_size;
  /* Voxel Data */
  char voxels[RE_MAX_NAME]; /* "voxels": name of a VOXEL datablock, "" none */
  int vox_interp;           /* VOX_INTERP_* */
  int vox_extension;        /* VOX_EXT_* */
  float vox_intensity;      /* "voxel_intensity": the grid's values are multiplied by it */
  /* derived: only in the copies that evaluate (slots, RE_texture_evaluate),
   * never in the scene's own Tex (the light cache hashes those bytes) */
  const Image *ima;         /* the image named, or NULL (the texture gives 0) */
  int ima_slot;             /* 1: a slot's copy; co is its raw projected coordinate */
  float ima_size[3], ima_ofs[3]; /* the slot's size and offset (applied after the 2D map) */
  const struct VoxelGrid *vox;   /* the grid of "voxels", or NULL (the texture gives 0) */
} Tex;

#endif
