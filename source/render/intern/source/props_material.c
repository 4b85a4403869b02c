/* SPDX-License-Identifier: GPL-2.0-or-later
 * Field tables of materials (Normal, Halo, Cloud) and their texture slots.
 * Defaults: BI 2.49 (colour 0.8, Ref 0.8, Spec 0.5, Hard 50, Amb 0.5, Alpha 1). */
#include "props.h"
#include "render_types.h"

#define F(st, fld) offsetof(st, fld)
#define I PROP_INF

static const char *const type_items[] = {"NORMAL", "HALO", "CLOUD", NULL};
static const char *const diff_items[] = {"LAMBERT", "OREN_NAYAR", "TOON", "MINNAERT",
                                         "FRESNEL", NULL};
static const char *const spec_items[] = {"COOKTORR", "PHONG", "BLINN", "TOON", "WARDISO",
                                         NULL};
static const char *const phase_items[] = {"ISOTROPIC", "RAYLEIGH", "HENYEY_GREENSTEIN",
                                          "SCHLICK", NULL};
/* the "phase" items are medium.c's phase-table rows (MA_PHASE_*), plus the terminator */
_Static_assert(sizeof(phase_items) / sizeof(phase_items[0]) == MA_PHASE_COUNT + 1,
               "props_material.c: one \"phase\" item per MA_PHASE_* row");
static const char *const scattering_items[] = {"SINGLE", "OCTAVES", "PATHS", NULL};

static const PropDef material_defs[] = {
    {"type", PROP_ENUM, F(Material, type), {MA_TYPE_NORMAL}, 0, 0, type_items, 0, "NORMAL surface, HALO points, CLOUD medium"},
    {"color", PROP_COLOR, F(Material, color), {0.8, 0.8, 0.8}, 0, I, 0, 0, "diffuse colour (Col); for clouds the medium's albedo"},
    {"ref", PROP_FLOAT, F(Material, ref), {0.8}, 0, 1, 0, 0, "diffuse reflectivity (Ref)"},
    {"spec_color", PROP_COLOR, F(Material, spec_color), {1, 1, 1}, 0, I, 0, 0, "specular colour"},
    {"spec", PROP_FLOAT, F(Material, spec), {0.5}, 0, 2, 0, 0, "specular intensity (Spec)"},
    {"hard", PROP_INT, F(Material, hard), {50}, 1, 511, 0, 0, "specular hardness (Hard)"},
    {"alpha", PROP_FLOAT, F(Material, alpha), {1}, 0, 1, 0, 0, "alpha (with ZTransp)"},
    {"emit", PROP_FLOAT, F(Material, emit), {0}, 0, I, 0, 0, "emission (Emit)"},
    {"amb", PROP_FLOAT, F(Material, amb), {0.5}, 0, 1, 0, 0, "ambient factor (Amb)"},
    {"diffuse_shader", PROP_ENUM, F(Material, diffuse_shader), {MA_DIFF_LAMBERT}, 0, 0, diff_items, 0, "diffuse shader"},
    {"specular_shader", PROP_ENUM, F(Material, specular_shader), {MA_SPEC_COOKTORR}, 0, 0, spec_items, 0, "specular shader"},
    {"roughness", PROP_FLOAT, F(Material, roughness), {0.5}, 0, 3.14, 0, 0, "Oren-Nayar roughness"},
    {"diffuse_toon_size", PROP_FLOAT, F(Material, diffuse_toon_size), {0.5}, 0, 3.14, 0, 0, "Toon diffuse size (radians)"},
    {"diffuse_toon_smooth", PROP_FLOAT, F(Material, diffuse_toon_smooth), {0.1}, 0, 1, 0, 0, "Toon diffuse smoothness"},
    {"darkness", PROP_FLOAT, F(Material, darkness), {1}, 0, 2, 0, 0, "Minnaert darkness"},
    {"diffuse_fresnel", PROP_FLOAT, F(Material, diffuse_fresnel), {0.5}, 0, 5, 0, 0, "Fresnel diffuse power"},
    {"diffuse_fresnel_factor", PROP_FLOAT, F(Material, diffuse_fresnel_factor), {0.5}, 0, 5, 0, 0, "Fresnel diffuse blend factor"},
    {"specular_ior", PROP_FLOAT, F(Material, specular_ior), {4}, 1, 10, 0, 0, "Blinn index of refraction"},
    {"specular_toon_size", PROP_FLOAT, F(Material, specular_toon_size), {0.5}, 0, 1.53, 0, 0, "Toon specular size (radians)"},
    {"specular_toon_smooth", PROP_FLOAT, F(Material, specular_toon_smooth), {0.1}, 0, 1, 0, 0, "Toon specular smoothness"},
    {"specular_slope", PROP_FLOAT, F(Material, specular_slope), {0.1}, 0, 0.4, 0, 0, "WardIso rms slope"},
    {"shadeless", PROP_BOOL, F(Material, shadeless), {0}, 0, 1, 0, 0, "no lighting: colour as is"},
    {"ztransp", PROP_BOOL, F(Material, ztransp), {0}, 0, 1, 0, 0, "alpha transparency (ZTransp)"},
    {"traceable", PROP_BOOL, F(Material, traceable), {1}, 0, 1, 0, 0, "seen by shadow rays (Traceable)"},
    {"receive_shadow", PROP_BOOL, F(Material, receive_shadow), {1}, 0, 1, 0, 0, "receives shadows (Shadow)"},
    {"transparent_shadow", PROP_BOOL, F(Material, transparent_shadow), {0}, 0, 1, 0, 0, "receives coloured transparent shadows (TraShadow)"},
    {"only_shadow", PROP_BOOL, F(Material, only_shadow), {0}, 0, 1, 0, 0, "renders only the shadow it receives (OnlyShadow)"},
    {"cast_shadow", PROP_BOOL, F(Material, cast_shadow), {1}, 0, 1, 0, 0, "casts shadows"},
    {"halo_size", PROP_FLOAT, F(Material, halo_size), {0.5}, 0, 100, 0, 0, "halo radius in Blender units"},
    {"halo_hard", PROP_INT, F(Material, halo_hard), {50}, 1, 127, 0, 0, "halo hardness"},
    {"halo_add", PROP_FLOAT, F(Material, halo_add), {0}, 0, 1, 0, 0, "halo additive blending (Add)"},
    {"density", PROP_FLOAT, F(Material, density), {1}, 0, 1e9, 0, 0, "cloud extinction per Blender unit at texture alpha 1 (Density)"},
    {"samp_step", PROP_FLOAT, F(Material, samp_step), {0.1}, 1e-6, 1e9, 0, 0, "cloud ray-march step in Blender units (SampStep): halving it doubles the cloud's render time"},
    {"shad_density", PROP_FLOAT, F(Material, shad_density), {1}, 0, 1e9, 0, 0, "cloud extinction on shadow rays per Blender unit (ShadDensity)"},
    {"shad_step", PROP_FLOAT, F(Material, shad_step), {0.1}, 1e-6, 1e9, 0, 0, "shadow-ray march step in Blender units (ShadStep): halving it doubles shadow time"},
    {"phase", PROP_ENUM, F(Material, phase), {MA_PHASE_ISOTROPIC}, 0, 0, phase_items, 0, "phase function, normalised to mean 1"},
    {"asymmetry", PROP_FLOAT, F(Material, asymmetry), {0}, -0.999, 0.999, 0, 0, "phase asymmetry g: >0 forward scattering"},
    {"emission", PROP_FLOAT, F(Material, emission), {1}, 0, I, 0, 0, "factor of the cloud's Emit channel (fire)"},
    {"jitter", PROP_BOOL, F(Material, jitter), {0}, 0, 1, 0, 0, "per-pixel march offset (noise instead of stripes)"},
    {"depth_cutoff", PROP_FLOAT, F(Material, depth_cutoff), {0}, 0, 1, 0, 0, "stop marching when transmittance falls below this"},
    {"scattering", PROP_ENUM, F(Material, scattering), {MA_SCATTER_SINGLE}, 0, 0, scattering_items, 0, "SINGLE: light scattered once (the thesis; thick clouds look grey); OCTAVES: multiple scattering approximated by octaves of single scattering through a thinner shadow (Wrenninge et al. 2013): the soft glow of thick clouds, for about the time of one more cheap term per lamp and sample; PATHS: multiple scattering by random walks from the nodes of a radiance grid built with the light cache (physically based, energy conserving; needs use_light_cache; build time grows with ms_resolution^3 x ms_walks)"},
    {"ms_octaves", PROP_INT, F(Material, ms_octaves), {8}, 1, MA_MS_OCTAVES_MAX, 0, 0, "OCTAVES: terms of the octave sum, the first being single scattering; each adds b^i of the light, for one exponential and one phase value per lamp and sample (shadows are not traced again)"},
    {"ms_attenuation", PROP_FLOAT, F(Material, ms_attenuation), {0.5}, 0, 1, 0, 0, "OCTAVES: a, octave i sees the shadow's extinction times a^i: lower lets the higher octaves light the cloud's core (keep b <= a)"},
    {"ms_contribution", PROP_FLOAT, F(Material, ms_contribution), {0.5}, 0, 1, 0, 0, "OCTAVES: b, octave i adds b^i of the single-scattering light: higher is brighter (keep b <= a: no octave scatters more than it is lit by)"},
    {"ms_eccentricity", PROP_FLOAT, F(Material, ms_eccentricity), {0.5}, 0, 1, 0, 0, "OCTAVES: c, octave i scatters with asymmetry c^i g: lower makes the multiply scattered light more isotropic"},
};

static const char *const texco_items[] = {"ORCO", "GLOBAL", "OBJECT", "UV", "NORMAL",
                                          "WINDOW", NULL};
static const char *const proj_items[] = {"NONE", "X", "Y", "Z", NULL};
static const char *const blend_items[] = {"MIX", "ADD", "SUBTRACT", "MULTIPLY", "SCREEN",
                                          "OVERLAY", "DIVIDE", "DIFFERENCE", "DARKEN",
                                          "LIGHTEN", "HUE", "SATURATION", "VALUE", "COLOR",
                                          NULL};

static const PropDef mtex_defs[] = {
    {"texture", PROP_REF, F(MTex, texture), {0}, 0, 0, 0, RE_DATA_TEXTURE, "texture of the slot; empty: slot unused"},
    {"use", PROP_BOOL, F(MTex, use), {1}, 0, 1, 0, 0, "slot enabled"},
    {"texture_coords", PROP_ENUM, F(MTex, texco), {TEXCO_ORCO}, 0, 0, texco_items, 0, "texture coordinates"},
    {"object", PROP_REF, F(MTex, object), {0}, 0, 0, 0, RE_DATA_OBJECT, "object for OBJECT coordinates"},
    {"offset", PROP_VEC3, F(MTex, ofs), {0, 0, 0}, -I, I, 0, 0, "offset (ofs)"},
    {"scale", PROP_VEC3, F(MTex, size), {1, 1, 1}, -I, I, 0, 0, "scale (size)"},
    {"mapping_x", PROP_ENUM, F(MTex, proj[0]), {PROJ_X}, 0, 0, proj_items, 0, "which coordinate feeds texture X"},
    {"mapping_y", PROP_ENUM, F(MTex, proj[1]), {PROJ_Y}, 0, 0, proj_items, 0, "which coordinate feeds texture Y"},
    {"mapping_z", PROP_ENUM, F(MTex, proj[2]), {PROJ_Z}, 0, 0, proj_items, 0, "which coordinate feeds texture Z"},
    {"blend_type", PROP_ENUM, F(MTex, blend_type), {MTEX_BLEND_MIX}, 0, 0, blend_items, 0, "how the slot blends into the channels below"},
    {"map_color", PROP_INT, F(MTex, map_col), {1}, -1, 1, 0, 0, "Map To Col (1 on, 0 off)"},
    {"map_alpha", PROP_INT, F(MTex, map_alpha), {0}, -1, 1, 0, 0, "Map To Alpha (1 on, -1 negative, 0 off)"},
    {"map_emit", PROP_INT, F(MTex, map_emit), {0}, -1, 1, 0, 0, "Map To Emit (1 on, -1 negative, 0 off)"},
    {"map_ref", PROP_INT, F(MTex, map_ref), {0}, -1, 1, 0, 0, "Map To Ref (1 on, -1 negative, 0 off)"},
    {"map_spec", PROP_INT, F(MTex, map_spec), {0}, -1, 1, 0, 0, "Map To Spec (1 on, -1 negative, 0 off)"},
    {"map_hard", PROP_INT, F(MTex, map_hard), {0}, -1, 1, 0, 0, "Map To Hard (1 on, -1 negative, 0 off)"},
    {"map_amb", PROP_INT, F(MTex, map_amb), {0}, -1, 1, 0, 0, "Map To Amb (1 on, -1 negative, 0 off)"},
    {"map_normal", PROP_INT, F(MTex, map_nor), {0}, -1, 1, 0, 0, "Map To Nor (bump; surfaces only)"},
    {"color", PROP_COLOR, F(MTex, color), {1, 0, 1}, 0, I, 0, 0, "colour blended by intensity textures mapped to Col"},
    {"default_value", PROP_FLOAT, F(MTex, def_var), {1}, 0, 1, 0, 0, "value blended into scalar channels (DVar)"},
    {"color_factor", PROP_FLOAT, F(MTex, colfac), {1}, -I, I, 0, 0, "Col factor"},
    {"alpha_factor", PROP_FLOAT, F(MTex, alphafac), {1}, -I, I, 0, 0, "Alpha factor"},
    {"emit_factor", PROP_FLOAT, F(MTex, emitfac), {1}, -I, I, 0, 0, "Emit factor"},
    {"ref_factor", PROP_FLOAT, F(MTex, reffac), {1}, -I, I, 0, 0, "Ref factor"},
    {"spec_factor", PROP_FLOAT, F(MTex, specfac), {1}, -I, I, 0, 0, "Spec factor"},
    {"hard_factor", PROP_FLOAT, F(MTex, hardfac), {1}, -I, I, 0, 0, "Hard factor"},
    {"amb_factor", PROP_FLOAT, F(MTex, ambfac), {1}, -I, I, 0, 0, "Amb factor"},
    {"normal_factor", PROP_FLOAT, F(MTex, norfac), {0.5}, -I, I, 0, 0, "Nor factor"},
    {"invert", PROP_BOOL, F(MTex, neg), {0}, 0, 1, 0, 0, "Neg: use 1 - texture"},
    {"use_rgb_to_intensity", PROP_BOOL, F(MTex, no_rgb), {0}, 0, 1, 0, 0, "No RGB: colour texture as intensity"},
    {"use_stencil", PROP_BOOL, F(MTex, stencil), {0}, 0, 1, 0, 0, "Stencil: mask the slots after this one"},
};

const PropTable prop_table_material = {RE_DATA_MATERIAL, "materials", sizeof(Material),
                                       material_defs, PROP_COUNT(material_defs)};
const PropTable prop_table_mtex = {RE_DATA_MTEX, "mtex", sizeof(MTex), mtex_defs,
                                   PROP_COUNT(mtex_defs)};
