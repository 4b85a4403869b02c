/* SPDX-License-Identifier: GPL-2.0-or-later
 * Field table of textures.  Names, items and defaults are Blender 3.4's Python
 * API (bpy.data.textures.new(name, type)), so the add-on copies them 1:1;
 * and the field table of images. */
#include "props.h"
#include "render_types.h"

#define F(fld) offsetof(Tex, fld)
#define F2(type, fld) offsetof(type, fld)
#define I PROP_INF

static const char *const type_items[] = {"NONE", "CLOUDS", "BLEND", "WOOD", "MARBLE", "MAGIC",
                                         "STUCCI", "NOISE", "MUSGRAVE", "VORONOI",
                                         "DISTORTED_NOISE", "IMAGE", "VOXEL_DATA", NULL};
/* the "type" items are the texture-type table's rows (texture_table.c), plus the terminator */
_Static_assert(sizeof(type_items) / sizeof(type_items[0]) == TEX_TYPES + 1,
               "props_texture.c: one \"type\" item per TEX_* type");
static const char *const basis_items[] = {"BLENDER_ORIGINAL", "ORIGINAL_PERLIN",
                                          "IMPROVED_PERLIN", "VORONOI_F1", "VORONOI_F2",
                                          "VORONOI_F3", "VORONOI_F4", "VORONOI_F2_F1",
                                          "VORONOI_CRACKLE", "CELL_NOISE", NULL};
static const char *const noise_type_items[] = {"SOFT_NOISE", "HARD_NOISE", NULL};
static const char *const cloud_items[] = {"GRAYSCALE", "COLOR", NULL};
static const char *const prog_items[] = {"LINEAR", "QUADRATIC", "EASING", "DIAGONAL",
                                         "SPHERICAL", "QUADRATIC_SPHERE", "RADIAL", NULL};
static const char *const flip_items[] = {"HORIZONTAL", "VERTICAL", NULL};
static const char *const wood_items[] = {"BANDS", "RINGS", "BANDNOISE", "RINGNOISE", NULL};
static const char *const wave_items[] = {"SIN", "SAW", "TRI", NULL};
static const char *const marble_items[] = {"SOFT", "SHARP", "SHARPER", NULL};
static const char *const stucci_items[] = {"PLASTIC", "WALL_IN", "WALL_OUT", NULL};
static const char *const metric_items[] = {"DISTANCE", "DISTANCE_SQUARED", "MANHATTAN",
                                           "CHEBYCHEV", "MINKOVSKY_HALF", "MINKOVSKY_FOUR",
                                           "MINKOVSKY", NULL};
static const char *const vcol_items[] = {"INTENSITY", "POSITION", "POSITION_OUTLINE",
                                         "POSITION_OUTLINE_INTENSITY", NULL};
static const char *const mg_items[] = {"MULTIFRACTAL", "RIDGED_MULTIFRACTAL",
                                       "HYBRID_MULTIFRACTAL", "FBM", "HETERO_TERRAIN", NULL};
static const char *const ext_items[] = {"EXTEND", "CLIP", "CLIP_CUBE", "REPEAT", "CHECKER",
                                        NULL};
static const char *const filter_items[] = {"BOX", "EWA", "FELINE", "AREA", NULL};
static const char *const interp_items[] = {"LINEAR", "EASE", "B_SPLINE", "CARDINAL",
                                           "CONSTANT", NULL};
static const char *const vox_interp_items[] = {"NEREASTNEIGHBOR", "TRILINEAR", "QUADRATIC",
                                               "TRICUBIC_CATMULL", "TRICUBIC_BSPLINE", NULL};
static const char *const vox_ext_items[] = {"EXTEND", "CLIP", "REPEAT", NULL};
static const char *const ramp_mode_items[] = {"RGB", "HSV", "HSL", NULL};
static const char *const hue_items[] = {"NEAR", "FAR", "CW", "CCW", NULL};

static const PropDef texture_defs[] = {
    {"type", PROP_ENUM, F(type), {TEX_CLOUDS}, 0, 0, type_items, 0, "texture type"},
    {"intensity", PROP_FLOAT, F(bright), {1}, 0, 2, 0, 0, "brightness (1 neutral)"},
    {"contrast", PROP_FLOAT, F(contrast), {1}, 0, 5, 0, 0, "contrast (1 neutral)"},
    {"saturation", PROP_FLOAT, F(saturation), {1}, 0, 2, 0, 0, "colour saturation (1 neutral)"},
    {"factor_red", PROP_FLOAT, F(rfac), {1}, 0, 2, 0, 0, "red factor"},
    {"factor_green", PROP_FLOAT, F(gfac), {1}, 0, 2, 0, 0, "green factor"},
    {"factor_blue", PROP_FLOAT, F(bfac), {1}, 0, 2, 0, 0, "blue factor"},
    {"use_clamp", PROP_BOOL, F(use_clamp), {1}, 0, 1, 0, 0, "clamp intensity to 0..1 and colour below 0"},
    {"use_color_ramp", PROP_BOOL, F(use_ramp), {0}, 0, 1, 0, 0, "map intensity through the colour ramp"},
    {"color_ramp_interpolation", PROP_ENUM, F(ramp_interp), {RAMP_LINEAR}, 0, 0, interp_items, 0, "colour ramp interpolation"},
    {"color_ramp_color_mode", PROP_ENUM, F(ramp_color_mode), {RAMP_RGB}, 0, 0, ramp_mode_items, 0, "colour ramp blending: RGB, or HSV / HSL (then always linear in position, as Blender)"},
    {"color_ramp_hue_interpolation", PROP_ENUM, F(ramp_hue_interp), {RAMP_HUE_NEAR}, 0, 0, hue_items, 0, "colour ramp hue path in HSV / HSL: nearest, farthest, clockwise, counter-clockwise"},
    {"color_ramp_positions", PROP_FLOATS, F(ramp_pos), {0}, 0, 1, 0, 0, "colour ramp element positions 0..1 (none: Blender's default black-transparent to white ramp)", TEX_MAX_RAMP, F(ramp_count)},
    {"color_ramp_colors", PROP_FLOATS, F(ramp_col), {0}, 0, I, 0, 0, "colour ramp element colours, rgba per element", TEX_MAX_RAMP * 4, F(ramp_color_count)},
    {"noise_scale", PROP_FLOAT, F(noise_size), {0.25}, 0.0001, I, 0, 0, "noise size: coordinates are divided by it"},
    {"noise_depth", PROP_INT, F(noise_depth), {2}, 0, 30, 0, 0, "octaves of turbulence above the first"},
    {"noise_basis", PROP_ENUM, F(noise_basis), {NOISE_BLENDER}, 0, 0, basis_items, 0, "noise basis"},
    {"noise_type", PROP_ENUM, F(noise_hard), {0}, 0, 0, noise_type_items, 0, "soft or hard (|2n-1|) noise"},
    {"cloud_type", PROP_ENUM, F(cloud_type), {TEX_CLOUD_GREY}, 0, 0, cloud_items, 0, "Clouds: greyscale or colour"},
    {"progression", PROP_ENUM, F(progression), {TEX_BLEND_LIN}, 0, 0, prog_items, 0, "Blend: progression"},
    {"use_flip_axis", PROP_ENUM, F(flip_axis), {0}, 0, 0, flip_items, 0, "Blend: HORIZONTAL along X, VERTICAL swaps X and Y; Image: VERTICAL swaps X and Y (Blender's boolean use_flip_axis True)"},
    {"turbulence", PROP_FLOAT, F(turbulence), {5}, 0.0001, I, 0, 0, "Wood, Marble, Magic, Stucci: turbulence"},
    {"wood_type", PROP_ENUM, F(wood_type), {TEX_WOOD_BANDS}, 0, 0, wood_items, 0, "Wood: type"},
    {"noise_basis_2", PROP_ENUM, F(wave), {TEX_WAVE_SIN}, 0, 0, wave_items, 0, "Wood, Marble: wave shape"},
    {"marble_type", PROP_ENUM, F(marble_type), {TEX_MARBLE_SOFT}, 0, 0, marble_items, 0, "Marble: type"},
    {"stucci_type", PROP_ENUM, F(stucci_type), {TEX_STUCCI_PLASTIC}, 0, 0, stucci_items, 0, "Stucci: type"},
    {"weight_1", PROP_FLOAT, F(vn_w[0]), {1}, -2, 2, 0, 0, "Voronoi: weight of F1"},
    {"weight_2", PROP_FLOAT, F(vn_w[1]), {0}, -2, 2, 0, 0, "Voronoi: weight of F2"},
    {"weight_3", PROP_FLOAT, F(vn_w[2]), {0}, -2, 2, 0, 0, "Voronoi: weight of F3"},
    {"weight_4", PROP_FLOAT, F(vn_w[3]), {0}, -2, 2, 0, 0, "Voronoi: weight of F4"},
    {"minkovsky_exponent", PROP_FLOAT, F(vn_mexp), {2.5}, 0.01, 10, 0, 0, "Voronoi: Minkowski exponent"},
    {"distance_metric", PROP_ENUM, F(vn_metric), {VOR_DIST}, 0, 0, metric_items, 0, "Voronoi: distance metric"},
    {"color_mode", PROP_ENUM, F(vn_coltype), {VOR_COL_INTENSITY}, 0, 0, vcol_items, 0, "Voronoi: colour mode"},
    {"noise_intensity", PROP_FLOAT, F(ns_outscale), {1}, 0, 10, 0, 0, "Voronoi, Musgrave: output scale"},
    {"musgrave_type", PROP_ENUM, F(mg_type), {TEX_MG_MULTI}, 0, 0, mg_items, 0, "Musgrave: type"},
    {"dimension_max", PROP_FLOAT, F(mg_H), {1}, 0.0001, 2, 0, 0, "Musgrave: highest fractal dimension H"},
    {"lacunarity", PROP_FLOAT, F(mg_lacunarity), {2}, 0, 6, 0, 0, "Musgrave: gap between octaves"},
    {"octaves", PROP_FLOAT, F(mg_octaves), {2}, 0, 8, 0, 0, "Musgrave: number of octaves (fractional allowed)"},
    {"offset", PROP_FLOAT, F(mg_offset), {1}, 0, 6, 0, 0, "Musgrave: offset (ridged, hybrid, hetero)"},
    {"gain", PROP_FLOAT, F(mg_gain), {1}, 0, 6, 0, 0, "Musgrave: gain (ridged, hybrid)"},
    {"distortion", PROP_FLOAT, F(dist_amount), {1}, 0, 10, 0, 0, "Distorted Noise: amount of distortion"},
    {"noise_distortion", PROP_ENUM, F(dist_basis), {NOISE_BLENDER}, 0, 0, basis_items, 0, "Distorted Noise: basis of the distortion"},
    {"image", PROP_REF, F(image), {0}, 0, 0, 0, RE_DATA_IMAGE, "Image: the image sampled (none: the texture gives 0, with a warning)"},
    {"extension", PROP_ENUM, F(extension), {TEX_EXT_REPEAT}, 0, 0, ext_items, 0, "Image: outside 0..1 EXTEND repeats the edge, CLIP gives 0, CLIP_CUBE also beyond z -1..1, REPEAT tiles, CHECKER tiles a checkerboard"},
    {"repeat_x", PROP_INT, F(repeat_x), {1}, 1, 512, 0, 0, "Image: REPEAT tiles along X"},
    {"repeat_y", PROP_INT, F(repeat_y), {1}, 1, 512, 0, 0, "Image: REPEAT tiles along Y"},
    {"use_mirror_x", PROP_BOOL, F(mirror_x), {0}, 0, 1, 0, 0, "Image: REPEAT mirrors every other tile along X"},
    {"use_mirror_y", PROP_BOOL, F(mirror_y), {0}, 0, 1, 0, 0, "Image: REPEAT mirrors every other tile along Y"},
    {"use_checker_odd", PROP_BOOL, F(checker_odd), {1}, 0, 1, 0, 0, "Image: CHECKER fills the odd tiles"},
    {"use_checker_even", PROP_BOOL, F(checker_even), {0}, 0, 1, 0, 0, "Image: CHECKER fills the even tiles"},
    {"checker_distance", PROP_FLOAT, F(checker_distance), {0}, 0, 0.99, 0, 0, "Image: CHECKER gap between tiles (fraction of a tile)"},
    {"crop_min_x", PROP_FLOAT, F(crop_min_x), {0}, -10, 10, 0, 0, "Image: crop, image X at texture 0"},
    {"crop_min_y", PROP_FLOAT, F(crop_min_y), {0}, -10, 10, 0, 0, "Image: crop, image Y at texture 0"},
    {"crop_max_x", PROP_FLOAT, F(crop_max_x), {1}, -10, 10, 0, 0, "Image: crop, image X at texture 1"},
    {"crop_max_y", PROP_FLOAT, F(crop_max_y), {1}, -10, 10, 0, 0, "Image: crop, image Y at texture 1"},
    {"use_interpolation", PROP_BOOL, F(use_interpolation), {1}, 0, 1, 0, 0, "Image: box filter of filter_size pixels (bilinear at 1); off: nearest pixel"},
    {"use_alpha", PROP_BOOL, F(use_alpha), {1}, 0, 1, 0, 0, "Image: intensity and alpha from the image's alpha (else 1)"},
    {"use_calculate_alpha", PROP_BOOL, F(use_calc_alpha), {0}, 0, 1, 0, 0, "Image: intensity and alpha = max(R, G, B)"},
    {"invert_alpha", PROP_BOOL, F(invert_alpha), {0}, 0, 1, 0, 0, "Image: alpha becomes 1 - alpha (the intensity keeps it)"},
    {"filter_type", PROP_ENUM, F(filter_type), {TEX_FILTER_BOX}, 0, 0, filter_items, 0, "Image: only BOX is evaluated; EWA, FELINE and AREA are sampled as BOX with a warning"},
    {"filter_size", PROP_FLOAT, F(filter_size), {1}, 0.1, 50, 0, 0, "Image: width of the interpolation box in pixels"},
    {"use_filter_size_min", PROP_BOOL, F(use_filter_size_min), {0}, 0, 1, 0, 0, "Image: the box at least filter_size pixels of the image's shorter side"},
    {"voxels", PROP_REF, F(voxels), {0}, 0, 0, 0, RE_DATA_VOXEL, "Voxel Data: the grid sampled, texture coordinates -1..1 = the grid (none: the texture gives 0, with a warning)"},
    {"interpolation", PROP_ENUM, F(vox_interp), {VOX_INTERP_LINEAR}, 0, 0, vox_interp_items, 0, "Voxel Data: nearest voxel (BI's spelling), trilinear, quadratic B-spline, tricubic Catmull-Rom (overshoots), tricubic B-spline"},
    {"voxel_extension", PROP_ENUM, F(vox_extension), {VOX_EXT_EXTEND}, 0, 0, vox_ext_items, 0, "Voxel Data: outside the grid EXTEND repeats the edge voxels, CLIP gives 0, REPEAT tiles the grid (interpolation wraps too)"},
    {"voxel_intensity", PROP_FLOAT, F(vox_intensity), {1}, 0, 1e6, 0, 0, "Voxel Data: the grid's values are multiplied by it (BI's voxel_data.intensity)"},
};

const PropTable prop_table_texture = {RE_DATA_TEXTURE, "textures", sizeof(Tex), texture_defs,
                                      PROP_COUNT(texture_defs)};

static const char *const colorspace_items[] = {"LINEAR", "SRGB", NULL};

/* The pixels themselves come from RE_scene_set_image (or the scene file's
 * "pixels" / "filepath"), not from this table. */
static const PropDef image_defs[] = {
    {"colorspace", PROP_ENUM, F2(Image, colorspace), {IMA_CS_LINEAR}, 0, 0, colorspace_items, 0, "colour space of the pixels: SRGB colours are made linear after sampling (as Blender does for byte images)"},
    {"use_alpha", PROP_BOOL, F2(Image, use_alpha), {1}, 0, 1, 0, 0, "the alpha channel is used (0: Blender's alpha mode None)"},
};

const PropTable prop_table_image = {RE_DATA_IMAGE, "images", sizeof(Image), image_defs,
                                    PROP_COUNT(image_defs)};
