/* SPDX-License-Identifier: GPL-2.0-or-later
 * The light cache (issue 8; the thesis's chapter 7 names per-sample lighting
 * as its main cost): per shadow-casting lamp, a world-space grid over the
 * bounds of the clouds holding the lamp's shadow transmittance (RGB) at each
 * node, through clouds and surfaces, kept as its two factors: the clouds'
 * optical depth tau and the surfaces' transmittance S (T = S exp(-tau)).
 * Cloud samples look it up by trilinear interpolation of tau and S apart
 * (T is convex in tau, so interpolating T itself would be biased bright;
 * docs/design.md) instead of casting and marching shadow rays.
 *
 * The grid is fixed in world space (its nodes depend on the clouds' bounds
 * and the resolution only), so the cached lighting does not change when only
 * the camera moves: no flicker (BI 2.79's screen-aligned cache did).
 *
 * Built when a render is prepared, i.e. once per frame (light_cache_build,
 * in parallel):
 *  1. the shadow extinction sigma(x) = sum cov ShadDensity * A(x) of the
 *     clouds covering each node, cov its cell's inside fraction across the
 *     cloud's face (from lines of nodes along X, Y and Z): interpolated, it
 *     keeps the optical depth across a face lying anywhere between nodes;
 *  2. sun lamps: a light-aligned map instead of the grid (deep shadow maps,
 *     the thesis's reference [5]; light_cache_sunmap.c): texels across the
 *     light over the clouds' projected bounds, each holding its light ray's
 *     optical depth through the real medium (the texture stack at ShadStep
 *     cells, as a marched shadow ray) and surfaces' transmittance as
 *     piecewise-linear functions of depth; a lookup mixes four texels,
 *     each linear in depth;
 *     Spot lamps: perspective maps from the lamp, the same code (texels
 *     across its cone, each ray from the lamp; lc_localmap_build), unless
 *     their view of the clouds is too wide for one;
 *     other lamps at a point (Lamp, each sample of an Area lamp): the same
 *     sweep along rays from the point, over the six faces of a cube around
 *     it, each ray carrying its own transmittance across the grid's planes
 *     and the nodes of a plane mixing the four rays around them
 *     (light_cache_local.c): cost linear in the grid as well (a march from
 *     every node costs N^3 x N lookups: docs/design.md; its error and time
 *     beside the sweep's in docs/benchmarks.md, "Light cache").
 *  Soft lamps average their Constant QMC (Hammersley) sample directions (the
 *  disc of a soft Lamp or Spot facing the grid's centre). */
#ifndef LIGHT_CACHE_H
#define LIGHT_CACHE_H

#include <stdint.h>

#include "shading.h"

typedef struct LightCache LightCache;

/* Build the cache for render re (settings use_light_cache, resolution along
 * about light_cache_resolution^3 nodes over the clouds' box, memory bound
 * light_cache_max_mb over the grids as built and the largest sweep's working
 * memory: the resolution is lowered, with a warning, until they fit; the
 * Lamp and Spot rays are sized for the lamp's centre, so a soft lamp's
 * samples may take a little more; a sun's maps take what the grid leaves,
 * their texels widened, with a warning, until their estimate fits).  NULL when the
 * cache is off or nothing needs it (no cloud, no lamp with shadows that a
 * Cloud material receives); NULL with *r_failed = 1 and re->error set when
 * out of memory.  Counters of the build (shadow rays, texture evaluations,
 * nodes, bytes) are added to r_stats.  cb (may be NULL) is polled on the
 * calling thread, about every LC_CANCEL_POLL_SECONDS, between rows: when its
 * cancel returns nonzero the build stops, frees what it built and returns
 * NULL with *r_cancelled = 1. */
LightCache *light_cache_build(RE_Render *re, int threads, const RE_Callbacks *cb,
                              RE_Stats *r_stats, int *r_failed, int *r_cancelled);
void light_cache_free(LightCache *lc);

/* The cached shadow transmittance of lamp `lamp` (index in re->lamps) at
 * world point co: S exp(-tau), S and tau trilinear between the nodes
 * (clamped to the grid).  Returns 0 (r_shadow untouched) when the lamp has
 * no grid. */
int light_cache_lookup(const LightCache *lc, int lamp, const float co[3], float r_shadow[3]);
/* What a lookup returns besides 1 and 0 (it and every lookup below): the
 * shadow was read, but a sun's or Spot's map cannot place it at co (its
 * texels there disagree: light_cache_sunmap.c, LC_SPREAD_T); the caller
 * marches that shadow ray instead (the camera march does, counting it in
 * light_cache_marched) or takes the value as it is. */
#define LC_LOOKUP_MARCH 2

/* Texels a lookup cursor remembers: the four around a lookup in slots
 * (i mod 4) + 4 (j mod 2) of their column i and row j, so that a quad's
 * four never share a slot and a quad one texel over keeps the two it
 * shares with the last (a camera ray crosses texels a few samples each). */
#define LC_CURSOR_TEXELS 8

/* One remembered texel: its index t (UINT32_MAX: none), its nodes b .. e - 1
 * and the node k whose segment held the last depth looked up in it. */
typedef struct LightCacheTexelHint {
  uint32_t t, b, e, k;
} LightCacheTexelHint;

/* A lookup cursor (light_cache_lookup_cursor): where the last lookups of one
 * lamp along a ray were in its light-aligned map, so that the next, a
 * little farther along the ray, starts its depth searches there instead of
 * bisecting each texel's nodes.  Only a sharp sun's or Spot's single map
 * keeps one (a soft lamp's maps search as without).  It holds no result: a
 * lookup returns the same bits with any cursor, a stale one included. */
typedef struct LightCacheCursor {
  const void *map; /* the map its texels belong to (NULL: none yet) */
  LightCacheTexelHint tex[LC_CURSOR_TEXELS];
} LightCacheCursor;

/* Start cursor cur empty (before a ray's first lookup). */
static inline void light_cache_cursor_init(LightCacheCursor *cur) { cur->map = NULL; }

/* light_cache_lookup with a cursor (cur: one per lamp and ray, initialised
 * by light_cache_cursor_init, updated here; NULL: none): the same value and
 * return bit for bit, found faster where successive lookups fall in the same
 * texels. */
int light_cache_lookup_cursor(const LightCache *lc, int lamp, const float co[3],
                              LightCacheCursor *cur, float r_shadow[3]);
/* light_cache_lookup's two factors apart: the clouds' optical depth tau
 * into *r_tau and the surfaces' transmittance S into r_surf (1 where the
 * lamp's grid keeps none), so that light_cache_lookup's value is
 * S exp(-tau) bit for bit; the octaves of multiple scattering (cloud_ms.h)
 * scale tau.  Returns 0 (outputs untouched) when the lamp has no grid. */
int light_cache_lookup_parts(const LightCache *lc, int lamp, const float co[3], float *r_tau,
                             float r_surf[3]);
/* light_cache_lookup_parts with a cursor (as light_cache_lookup_cursor's). */
int light_cache_lookup_parts_cursor(const LightCache *lc, int lamp, const float co[3],
                                    LightCacheCursor *cur, float *r_tau, float r_surf[3]);
/* Multiple scattering PATHS (light_cache_ms.c): the light a Cloud sample at
 * co scatters toward the viewer (view: the camera ray's direction) from the
 * multiply scattered radiance L_ms of the cache's radiance grid, per unit
 * albedo of material ma and in BI's units (phase of mean 1):
 *   r_L = 4 pi sum_lm k_l(ma) c_lm(co) Y_lm(view), clamped to >= 0,
 * c_lm trilinear between the nodes, k_l ma's phase's zonal coefficients
 * (Henyey-Greenstein: g^l); the delta-Eddington term from re's lamps (the
 * frame being rendered: the cache may be another render's).  Returns 0
 * (r_L untouched) when the cache has no radiance grid. */
int light_cache_ms_eval(const RE_Render *re, const LightCache *lc, const Material *ma,
                        const float co[3], const float view[3], float r_L[3]);
/* Whether lc holds a radiance grid (some material scatters by PATHS). */
int light_cache_has_ms(const LightCache *lc);
/* The radiance grid's SH coefficients of L_ms at co, trilinear (nc x RGB,
 * r_coef[3 c + k], the real SH basis Y_00, Y_1-1, Y_10, Y_11, Y_2-2 ...);
 * returns nc, 0 without a grid.  For tests (RE_render_ms_radiance). */
int light_cache_ms_coefs(const LightCache *lc, const float co[3], float *r_coef);

/* Whether lamp `lamp` has a grid (light_cache_lookup serves it); 0 for NULL. */
int light_cache_has(const LightCache *lc, int lamp);

/* What the cache of render re depends on, hashed (FNV-1a 64 over the
 * textures, materials, meshes with their vertices, objects, lamps, images'
 * pixels, voxel grids' contents (voxel_scene_digest) and the settings that
 * shape the cache; not the camera, the world or the frame
 * number, nor Empties that no texture slot maps through): equal keys mean
 * a cache can be reused for another frame. */
uint64_t light_cache_key(const RE_Render *re);
uint64_t light_cache_key_of(const LightCache *lc);
/* Memory of the cache in bytes. */
uint64_t light_cache_bytes(const LightCache *lc);

#endif
