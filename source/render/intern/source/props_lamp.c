/* SPDX-License-Identifier: GPL-2.0-or-later
 * Field tables of lamps.  Defaults: BI 2.49 (distance 20, Inverse Linear,
 * soft 3, samples 1, threshold 0.001, spot 45 degrees blend 0.15). */
#include "props.h"
#include "render_types.h"

#define F(st, fld) offsetof(st, fld)
#define I PROP_INF

static const char *const type_items[] = {"LOCAL", "SUN", "SPOT", "HEMI", "AREA", NULL};
static const char *const falloff_items[] = {"CONSTANT", "INVERSE_LINEAR", "INVERSE_SQUARE",
                                            "LINEAR_QUADRATIC_WEIGHTED", NULL};
static const char *const method_items[] = {"CONSTANT_QMC", "ADAPTIVE_QMC",
                                           "CONSTANT_JITTERED", NULL};
static const char *const shape_items[] = {"SQUARE", "RECTANGLE", NULL};

static const PropDef lamp_defs[] = {
    {"type", PROP_ENUM, F(Lamp, type), {LA_LOCAL}, 0, 0, type_items, 0, "lamp type"},
    {"matrix", PROP_MATRIX, F(Lamp, matrix), {0}, -I, I, 0, 0, "lamp to world, row-major; shines down local -Z"},
    {"color", PROP_COLOR, F(Lamp, color), {1, 1, 1}, 0, I, 0, 0, "lamp colour"},
    {"energy", PROP_FLOAT, F(Lamp, energy), {1}, 0, 1e9, 0, 0, "lamp energy (intensity multiplier)"},
    {"distance", PROP_FLOAT, F(Lamp, distance), {20}, 1e-6, 1e12, 0, 0, "falloff distance in Blender units"},
    {"falloff_type", PROP_ENUM, F(Lamp, falloff), {LA_FALLOFF_INVLINEAR}, 0, 0, falloff_items, 0, "falloff with distance"},
    {"linear_attenuation", PROP_FLOAT, F(Lamp, linear), {1}, 0, 1, 0, 0, "Lin/Quad weighted: linear weight"},
    {"quadratic_attenuation", PROP_FLOAT, F(Lamp, quadratic), {1}, 0, 1, 0, 0, "Lin/Quad weighted: quadratic weight"},
    {"use_sphere", PROP_BOOL, F(Lamp, sphere), {0}, 0, 1, 0, 0, "light ends at the falloff distance"},
    {"use_negative", PROP_BOOL, F(Lamp, negative), {0}, 0, 1, 0, 0, "the lamp removes light"},
    {"no_diffuse", PROP_BOOL, F(Lamp, no_diffuse), {0}, 0, 1, 0, 0, "No Diffuse: the lamp gives no diffuse light"},
    {"no_specular", PROP_BOOL, F(Lamp, no_specular), {0}, 0, 1, 0, 0, "No Specular: the lamp gives no specular light"},
    {"spot_size", PROP_FLOAT, F(Lamp, spot_size), {0.785398}, 0.0174533, 3.14159265, 0, 0, "spot cone angle in radians"},
    {"spot_blend", PROP_FLOAT, F(Lamp, spot_blend), {0.15}, 0, 1, 0, 0, "spot edge softness"},
    {"use_square", PROP_BOOL, F(Lamp, spot_square), {0}, 0, 1, 0, 0, "square spot"},
    {"shape", PROP_ENUM, F(Lamp, area_shape), {LA_AREA_SQUARE}, 0, 0, shape_items, 0, "area lamp shape"},
    {"size", PROP_FLOAT, F(Lamp, area_size), {1}, 0, 1e9, 0, 0, "area lamp size in Blender units"},
    {"size_y", PROP_FLOAT, F(Lamp, area_size_y), {1}, 0, 1e9, 0, 0, "area lamp height (rectangle)"},
    {"use_shadow", PROP_BOOL, F(Lamp, shadow), {0}, 0, 1, 0, 0, "ray shadows"},
    {"shadow_soft_size", PROP_FLOAT, F(Lamp, soft), {3}, 0, 1e9, 0, 0, "soft shadow size in Blender units (0: sharp)"},
    {"shadow_ray_samples", PROP_INT, F(Lamp, samples), {1}, 1, 64, 0, 0, "shadow samples N (N*N rays): more is smoother and slower"},
    {"shadow_ray_samples_y", PROP_INT, F(Lamp, samples_y), {1}, 1, 64, 0, 0, "area rectangle: samples along Y"},
    {"shadow_ray_sample_method", PROP_ENUM, F(Lamp, sample_method), {LA_SAMP_ADAPTIVE_QMC}, 0, 0, method_items, 0, "shadow sampling"},
    {"shadow_adaptive_threshold", PROP_FLOAT, F(Lamp, threshold), {0.001}, 0, 1, 0, 0, "Adaptive QMC: stop when the lit fraction is this close to 0 or 1"},
    {"shadow_color", PROP_COLOR, F(Lamp, shadow_color), {0, 0, 0}, 0, I, 0, 0, "colour of the shadow"},
};

const PropTable prop_table_lamp = {RE_DATA_LAMP, "lamps", sizeof(Lamp), lamp_defs,
                                   PROP_COUNT(lamp_defs)};
