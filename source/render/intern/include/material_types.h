/* SPDX-License-Identifier: GPL-2.0-or-later
 * Materials: BI's Normal, Halo and Cloud types, and their texture slots. */
#ifndef MATERIAL_TYPES_H
#define MATERIAL_TYPES_H

#include "RE_types.h"

enum { MA_TYPE_NORMAL = 0, MA_TYPE_HALO, MA_TYPE_CLOUD };
enum { MA_DIFF_LAMBERT = 0, MA_DIFF_ORENNAYAR, MA_DIFF_TOON, MA_DIFF_MINNAERT,
       MA_DIFF_FRESNEL };
enum { MA_SPEC_COOKTORR = 0, MA_SPEC_PHONG, MA_SPEC_BLINN, MA_SPEC_TOON,
       MA_SPEC_WARDISO };
enum { MA_PHASE_ISOTROPIC = 0, MA_PHASE_RAYLEIGH, MA_PHASE_HG, MA_PHASE_SCHLICK,
       MA_PHASE_COUNT /* rows of medium.c's phase table */ };
/* Cloud scattering: single (the thesis), the octave approximation of
 * multiple scattering (cloud_ms.h), or multiple scattering by random walks
 * from the nodes of a grid (light_cache.h, light_cache_ms.c) */
enum { MA_SCATTER_SINGLE = 0, MA_SCATTER_OCTAVES, MA_SCATTER_PATHS };
/* Octave terms a Cloud material may ask for (ms_octaves' upper bound): with
 * the contribution b <= 1/2 the 16th adds b^15 < 3e-5 of the first. */
#define MA_MS_OCTAVES_MAX 16

/* texture coordinates of a slot */
enum { TEXCO_ORCO = 0, TEXCO_GLOBAL, TEXCO_OBJECT, TEXCO_UV, TEXCO_NORMAL, TEXCO_WINDOW };
/* projection selector per axis: none, X, Y, Z */
enum { PROJ_NONE = 0, PROJ_X, PROJ_Y, PROJ_Z };
/* blend modes, BI order */
enum { MTEX_BLEND_MIX = 0, MTEX_BLEND_ADD, MTEX_BLEND_SUB, MTEX_BLEND_MUL,
       MTEX_BLEND_SCREEN, MTEX_BLEND_OVERLAY, MTEX_BLEND_DIV, MTEX_BLEND_DIFF,
       MTEX_BLEND_DARK, MTEX_BLEND_LIGHT, MTEX_BLEND_HUE, MTEX_BLEND_SAT,
       MTEX_BLEND_VAL, MTEX_BLEND_COLOR };

/* One texture slot (BI MTex).  Map-To channels: 0 off, 1 on, -1 negative
 * (BI's third button state: the texture lowers the value). */
typedef struct MTex {
  char texture[RE_MAX_NAME]; /* "" = empty slot */
  int use;                   /* slot enabled */
  int texco;
  char object[RE_MAX_NAME];  /* TEXCO_OBJECT: the object whose inverse matrix maps */
  float ofs[3], size[3];
  int proj[3];
  int blend_type;
  int map_col, map_alpha, map_emit, map_ref, map_spec, map_hard, map_amb, map_nor;
  float color[3]; /* colour used by intensity textures mapped to Col */
  float def_var;  /* DVar */
  float colfac, alphafac, emitfac, reffac, specfac, hardfac, ambfac, norfac;
  int neg, no_rgb, stencil;
  /* derived */
  int texture_id, object_id;
} MTex;

typedef struct Material {
  char name[RE_MAX_NAME];
  int type; /* MA_TYPE_* */
  /* Normal */
  float color[3], ref, spec_color[3], spec, alpha, emit, amb;
  int hard;
  int diffuse_shader, specular_shader;
  float roughness;                 /* Oren-Nayar */
  float diffuse_toon_size, diffuse_toon_smooth;
  float darkness;                  /* Minnaert */
  float diffuse_fresnel, diffuse_fresnel_factor;
  float specular_ior;              /* Blinn */
  float specular_toon_size, specular_toon_smooth;
  float specular_slope;            /* WardIso rms */
  int shadeless, ztransp, traceable, receive_shadow, transparent_shadow, only_shadow;
  int cast_shadow;
  /* Halo: a sprite at each vertex (halo.c) */
  float halo_size; /* radius in Blender units */
  int halo_hard;   /* falloff steepness 1..127 */
  float halo_add;  /* 0: the halo covers what is behind; 1: it only adds light */
  /* Cloud */
  float density, samp_step, shad_density, shad_step;
  int phase;
  float asymmetry;    /* g of Henyey-Greenstein / Schlick, -1..1 */
  float emission;     /* emission factor of the Emit channel */
  int jitter;         /* 0: offset 0.5 (thesis); 1: per-pixel offset */
  float depth_cutoff; /* stop marching when transmittance falls below it */
  /* multiple scattering (cloud_ms.h): MA_SCATTER_*, the octaves' count and
   * their factors a (shadow extinction), b (contribution), c (asymmetry) */
  int scattering;
  int ms_octaves;
  float ms_attenuation, ms_contribution, ms_eccentricity;
  /* texture slots */
  MTex mtex[RE_MAX_MTEX];
} Material;

#endif
