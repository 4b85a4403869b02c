/* SPDX-License-Identifier: GPL-2.0-or-later
 * The Cloud material's camera march (see clouds.h; thesis chapter 6.2-6.4,
 * appendix 3; DESIGN pipeline step 5): the media of the open cloud slots
 * sampled on a grid fixed along the ray (medium.h), lit by the lamps through
 * their shadows (shadow.h, light_cache.h), composited front to back.
 *
 * The integrator, one loop over the cells of a segment, in three stages:
 *   weights:  sigma_t = sum_slots Density A(x), a = 1 - exp(-sigma_t len),
 *             T *= exp(-sigma_t len)  (thesis eqs. 2-3, Beer-Lambert);
 *   light:    L_s at the cell, from the segment's LightPlan (light_plan_make:
 *             each lamp constant, cached or marched, decided once);
 *   accumulation: C += T (L_s,const a + L_s,var W), W the cell's exact weight
 *             (cloud_cell.h; thesis eq. 10 over the cell), once the
 *             neighbours' light gives the light's log-slope.
 * march_lit runs them cell by cell (with a window of three cells for the
 * slopes); march_constant, where every lamp is constant (W = a), runs them
 * batch-wise: the weights of a batch, then its light summed.
 *
 * Radiometric convention.  With isotropic phase, no ambient, a black world
 * and sun lamps, a sample of length len at transmittance T adds
 *   T (1 - exp(-sigma_t len)) c E T_sun,
 * the exact integral over the cell of T(s) sigma_t c E T_sun when the
 * lighting is constant across it; so RGB / 4 pi is the single-scattering
 * solution of the transfer equation (thesis eq. 10) with extinction sigma_t,
 * albedo c, sun irradiance E and the phase function p / 4 pi (medium.h's
 * phases have mean 1; the isotropic one, thesis eq. 5, is 1 / 4 pi).
 * Alpha is 1 - T. */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "cloud_cell.h"
#include "cloud_ms.h"
#include "clouds.h"
#include "light_cache.h"
#include "math_exp.h"
#include "medium.h"
#include "shadow.h"

/* Salt of the per-pixel march offsets (jitter on): decorrelates the camera
 * grid from the shadow grid (shadow.c) and from the lamps' QMC offsets. */
#define CLOUD_JITTER_SALT 0x636c6f75u

/* The slots' media at one sample, mixed by density (overlapping clouds sum
 * their extinctions; colours, phases, Amb and Emit weigh by extinction). */
typedef struct SampleMix {
  int n;
  float sigma_t; /* sum of the media's extinctions */
  float w[CLOUD_MAX_SLOTS];
  MediumPoint m[CLOUD_MAX_SLOTS];
  int receiver; /* the slot whose material receives the shadows: the densest */
  int isotropic;
} SampleMix;

/* The octaves' light of lamp lr (index li, energy e, direction toward it lv)
 * at co, added to r_L (cloud_ms.h):
 *   e sum_i (T_i col + (1 - T_i) shadow_color) sum_m w_m c_m b^i p_m(c^i g_m),
 * the octaves o those of the receiving medium, T_i its shadow through a
 * medium thinned by a^i: from the light cache's factors where it holds the
 * lamp (exact), else sh^(a^i) of the shadow rays' sh. */
static void sample_lighting_octaves(ShadeInput *shi, const CloudSlots *sl, const SampleMix *mx,
                                    const MsOctaves *o, const ShadowReceiver *rcv, int li,
                                    float e, const float lv[3], const float co[3], float r_L[3])
{
  const RE_Render *re = shi->re;
  const LampRen *lr = &re->lamps[li];
  /* light travels along -lv; the viewer is along -view */
  const float cos_t = lv[0] * shi->view[0] + lv[1] * shi->view[1] + lv[2] * shi->view[2];
  float w[CLOUD_MAX_SLOTS][MA_MS_OCTAVES_MAX];
  for (int m = 0; m < mx->n; m++) ms_phase_weights(o, sl->s[m].mr->ma, cos_t, w[m]);
  float sh[3] = {1.0f, 1.0f, 1.0f}, tau = 0.0f, surf[3];
  int cached = 0;
  if (shadow_enabled(re, rcv->ma, lr)) {
    cached = light_cache_lookup_parts(re->light_cache, li, co, &tau, surf);
    if (cached) shi->stats.light_cache_lookups++;
    if (cached == LC_LOOKUP_MARCH) { /* the map cannot place it: marched */
      cached = 0;
      shi->stats.light_cache_marched++;
    }
    if (!cached) shadow_lamp(shi, lr, rcv, co, NULL, sh);
  }
  shi->stats.ms_octave_terms += (uint64_t)(o->n - 1);
  for (int i = 0; i < o->n; i++) {
    float T[3], pc[3] = {0.0f, 0.0f, 0.0f};
    if (cached) ms_octave_shadow_parts(o, i, tau, surf, T);
    else ms_octave_shadow(o, i, sh, T);
    for (int m = 0; m < mx->n; m++) {
      const float p = mx->w[m] * w[m][i];
      for (int k = 0; k < 3; k++) pc[k] += p * mx->m[m].col[k];
    }
    for (int k = 0; k < 3; k++) {
      const float lc = T[k] * lr->col[k] + (1.0f - T[k]) * lr->la->shadow_color[k];
      r_L[k] += e * lc * pc[k];
    }
  }
}

/* Light arriving at the sample point co and scattered toward the viewer,
 * per unit albedo mix: sum_lamps E * falloff * spot * T_shadow * sum_i w_i c_i p_i;
 * the octaves' sum (sample_lighting_octaves) where ms (per slot) has them for
 * the receiving medium. */
static void sample_lighting(ShadeInput *shi, const CloudSlots *sl, const SampleMix *mx,
                            const float co[3], const unsigned char *skip, const MsOctaves *ms,
                            float r_L[3])
{
  const RE_Render *re = shi->re;
  float cmix[3] = {0.0f, 0.0f, 0.0f};
  for (int i = 0; i < mx->n; i++) {
    for (int k = 0; k < 3; k++) cmix[k] += mx->w[i] * mx->m[i].col[k];
  }
  r_L[0] = r_L[1] = r_L[2] = 0.0f;
  /* the densest medium receives the shadows; its rays start inside every open one */
  const ShadowReceiver rcv = {sl->s[mx->receiver].mr->ma, NULL, sl};
  for (int li = 0; li < re->totlamp; li++) {
    if (skip && skip[li]) continue;
    const LampRen *lr = &re->lamps[li];
    float lv[3], dist;
    float e = lamp_visibility(lr, co, lv, &dist);
    if (e <= 0.0f) continue;
    if (lr->type == LA_AREA) e *= lamp_area_energy(lr, co, lv);
    if (e <= 0.0f) continue;
    if (ms && ms_enabled(rcv.ma)) {
      sample_lighting_octaves(shi, sl, mx, &ms[mx->receiver], &rcv, li, e, lv, co, r_L);
      continue;
    }
    float pc[3];
    if (mx->isotropic) {
      for (int k = 0; k < 3; k++) pc[k] = cmix[k];
    }
    else {
      /* light travels along -lv; the viewer is along -view */
      const float cos_t = lv[0] * shi->view[0] + lv[1] * shi->view[1] + lv[2] * shi->view[2];
      pc[0] = pc[1] = pc[2] = 0.0f;
      for (int i = 0; i < mx->n; i++) {
        const float p = mx->w[i] * medium_phase(sl->s[i].mr->ma, cos_t);
        for (int k = 0; k < 3; k++) pc[k] += p * mx->m[i].col[k];
      }
    }
    float sh[3] = {1.0f, 1.0f, 1.0f};
    if (shadow_enabled(re, rcv.ma, lr)) {
      const int cached = light_cache_lookup(re->light_cache, li, co, sh);
      if (cached) shi->stats.light_cache_lookups++;
      if (cached == LC_LOOKUP_MARCH) shi->stats.light_cache_marched++;
      if (cached != 1) shadow_lamp(shi, lr, &rcv, co, NULL, sh);
    }
    for (int k = 0; k < 3; k++) {
      const float lc = sh[k] * lr->col[k] + (1.0f - sh[k]) * lr->la->shadow_color[k];
      r_L[k] += e * lc * pc[k];
    }
  }
}

/* Lamps a constant_lamps mask can hold (more: no lamp is taken as constant). */
#define CLOUD_CONST_LAMPS 64
/* Cached lamps (constant_lamps) a march handles itself; more go through
 * sample_lighting (scenes have a sun or two). */
#define CLOUD_CACHED_LAMPS 8

/* Cells whose optical depth max(sigma_t, sigma_shadow) len exceeds this are
 * integrated in sub-cells (march_thick_cell): the light's log-slope taken from
 * neighbours a cell apart stays exact for a sun through a homogeneous medium,
 * but a thick cell's light at its sample point may have underflowed, and
 * light that is not exponential along the cell (a sphere lit from the side)
 * needs points closer than a cell.  The demos' cells reach 1 (Density 5 x
 * SampStep 0.2, 10 x 0.1), so they take no sub-cells. */
#define CLOUD_THICK_CELL 1.5
/* A lit cell with no lit neighbour has no log-slope: the midpoint rule's
 * error there is up to x^2 / 8 (a slab lit from the front); past this x it
 * would exceed 0.1 %, so such a cell takes sub-cells too. */
#define CLOUD_LONE_CELL 0.09
/* Sub-cells span at most this optical depth (of the larger of the camera's
 * and the shadow's extinction): each one thin in the sense above. */
#define CLOUD_SUBCELL_TAU 1.0
/* Past this camera optical depth inside one cell, the rest of the cell is one
 * more sub-cell: it holds exp(-16) ~ 1e-7 of the cell's light, which is still
 * added (lit at its own point), only not resolved further. */
#define CLOUD_SUBCELL_LUMP 16.0
/* At most this many sub-cells per cell (and one for the rest): a cell whose
 * shadow optical depth is far larger than its camera one (ShadDensity >>
 * Density) resolves its light to 1/32 of its length. */
#define CLOUD_SUBCELLS_MAX 32
/* A cell whose light's log-slope changes by more than this across it (or
 * that starts a medium with a slope above it) is refined: the exponential
 * model's error grows with the square of that change. */
#define CLOUD_BEND 0.25
/* A cell that ends a medium is refined when one more light sample toward the
 * open side (end_bends) shows its log-slope changing by more than this: the
 * model's error at an end is not halved by a second neighbour, and the
 * side-lit sphere at two or three cells per chord needs 0.1 for 1 %
 * (0.15 leaves 1.0 %). */
#define CLOUD_END_BEND 0.1
/* Only grid cells (and their sub-cells) of at least this optical depth
 * max(sigma_t, sigma_shadow) len are refined: through a thinner one the
 * light's change is not the medium's own (a shadow's edge of another
 * object crossing the cell, a spot's cone), the march's ordinary sampling
 * error, which a smaller SampStep resolves, and no bias of thickness. */
#define CLOUD_REFINE_TAU 0.25
/* Only cells that hold at least this much of the pixel's opacity (T a) are
 * refined: what the others may be off by is bounded by their small share
 * (most of a ray's cells, deep behind the front, in a dense medium).  0.1
 * keeps the closed-form tests within 1 % at a third of 0.05's refinement
 * on demo_smoke (docs/benchmarks.md, "Cell integration"). */
#define CLOUD_REFINE_WEIGHT 0.1
/* Cells thinner than this (and not refinable) take the midpoint rule W = a:
 * the light's slope would change W by x kappa len / 12 + (kappa len)^2 / 24,
 * whose first term is the thickness bias (x^2 / 8 = 3e-4 at most through
 * the medium's own shadow, |kappa len| <= x) and whose second the midpoint
 * rule's ordinary sampling error; and they skip two logarithms and two
 * exponentials (a tenth of a thin medium's sample, demo_dust). */
#define CLOUD_MIDPOINT_TAU 0.05
/* Refinement goes at most this many levels below a grid cell. */
#define CLOUD_REFINE_LEVELS 5

/* One cell of the lit march (a grid cell or a sub-cell), as the light
 * integration needs it once its neighbours' light is known. */
typedef struct MarchCell {
  double t, lo, hi; /* where the light was taken, the cell's extent */
  double T;         /* transmittance at lo */
  double a;         /* opacity 1 - exp(-sigma_t len) */
  double sigma_t;   /* extinction */
  /* its light L_s per unit weight T a (in-scattered and emitted), in two parts: */
  float Ls_const[3]; /* the same across the cell: Amb, Emit, the plan's K */
  float Ls_var[3];   /* what varies along the ray (marched and cached lamps), at t */
  float Ls_var_sum;  /* Ls_var[0] + Ls_var[1] + Ls_var[2]: its log-slope's measure */
  int lit;          /* a > 0 at T > 0: the light was taken */
  int level;        /* 0 a grid cell, 1 and more: sub-cells (thick or refined) */
  int refinable;    /* its grid cell's optical depth reaches CLOUD_REFINE_TAU */
  float x;          /* its optical depth max(sigma_t, sigma_shadow) len */
  const SampleMix *mix; /* its media (the grid cell's) */
} MarchCell;

/* How the lamps light a segment, decided once in march_begin (light_plan_make)
 * and followed by every cell: each lamp is constant (its light the same at
 * every point of the ray: summed once into K), cached (its shadow from the
 * light cache: a factor B times the cached transmittance) or marched
 * (sample_lighting: falloff, spot, a shadow ray or a cache lookup). */
typedef struct LightPlan {
  /* a single medium: the constant and cached lamps are set apart
   * (light_plan_constant); with several, every lamp is marched */
  int single;
  int marched;  /* some lamp is marched */
  float K[3];   /* the constant lamps' light toward the viewer per unit albedo */
  int ncached;  /* cached lamps, their index and factor B */
  int cached_lamp[CLOUD_CACHED_LAMPS];
  float cached_B[CLOUD_CACHED_LAMPS][3];
  unsigned char skip[CLOUD_CONST_LAMPS]; /* constant or cached: not marched */
  /* the single medium's octaves of multiple scattering (cloud_ms.h; NULL:
   * single scattering): the cached lamps' factor per octave, ms_B[l][i] =
   * b^i p(c^i g) (col - shadow_color), each times its T_i */
  const MsOctaves *ms;
  float ms_B[CLOUD_CACHED_LAMPS][MA_MS_OCTAVES_MAX][3];
  /* a single medium whose colour, Amb and Emit do not vary (no texture, or
   * textures to Alpha only), no marched or cached lamp: the light L_u per
   * unit weight T a, the same at every sample (0 where not finite) */
  int uniform;
  float Lu[3];
  /* some open slot's material scatters multiply by PATHS and the light
   * cache holds the radiance grid (light_cache_ms_eval): the light varies
   * at every sample (neither uniform nor constant-only) */
  int paths;
} LightPlan;

typedef struct MarchCtx {
  ShadeInput *shi;
  const CloudSlots *sl;
  CloudAccum *acc;
  float t_stop;
  int n; /* cells of the batch: positions t, starts lo, lengths len (cloud_grid_next) */
  double t[MEDIUM_BATCH], lo[MEDIUM_BATCH], len[MEDIUM_BATCH];
  int more; /* the grid has cells after this batch */
  LightPlan plan;
  /* ShadDensity / Density of each slot: the shadow extinction of its medium */
  float shad_ratio[CLOUD_MAX_SLOTS];
  /* the lit march's window, a ring of three cells: the last two marched
   * (prev, and cur waiting for its successor's light) and the slot the next
   * one is written into; no cell is copied.  Their media in two of three
   * mixes (the third takes the next grid cell's). */
  int nwin;    /* cells in the window: 0, 1 (cur) or 2 (prev, cur) */
  int cur;     /* ring index of cur; prev is the one before it */
  MarchCell ring[3];
  SampleMix mixes[3];
  MediumRay ray[CLOUD_MAX_SLOTS]; /* the open slots' media along the ray */
  /* the slots' octaves of multiple scattering (one term each for SINGLE),
   * and whether any slot has more (else ms_use is NULL) */
  MsOctaves ms[CLOUD_MAX_SLOTS];
  const MsOctaves *ms_use;
  /* the plan's cached lamps' lookup cursors (light_cache.h): the ray's
   * successive samples search their texels from the last sample's nodes */
  LightCacheCursor cursor[CLOUD_CACHED_LAMPS];
} MarchCtx;

/* light_plan_constant's lamp lr for the octaves p->ms of material ma:
 * constant, K += sum_i w_i col; cached, K += sum_i w_i shadow_color and
 * ms_B[l][i] = w_i (col - shadow_color), w_i = b^i p(c^i g, cos_t). */
static void light_plan_octaves(LightPlan *p, int li, const LampRen *lr, const Material *ma,
                               float cos_t, int cached)
{
  const MsOctaves *o = p->ms;
  float w[MA_MS_OCTAVES_MAX];
  ms_phase_weights(o, ma, cos_t, w);
  if (!cached) {
    for (int i = 0; i < o->n; i++)
      for (int k = 0; k < 3; k++) p->K[k] += w[i] * lr->col[k];
    return;
  }
  const float *sc = lr->la->shadow_color;
  for (int i = 0; i < o->n; i++) {
    for (int k = 0; k < 3; k++) {
      p->K[k] += w[i] * sc[k];
      p->ms_B[p->ncached][i][k] = w[i] * (lr->col[k] - sc[k]);
    }
  }
  p->cached_lamp[p->ncached++] = li;
}

/* The constant and cached lamps of a ray through the single medium of slot
 * s.  Constant: Sun and Hemi lamps (no falloff, one direction) that cast no
 * shadow ray toward its material; their light, times the phase toward this
 * ray's viewer, is summed once into p->K (per unit albedo).  Cached: Sun and
 * Hemi lamps whose shadows the light cache holds (at most CLOUD_CACHED_LAMPS),
 * which vary only by their cached transmittance T:
 *   ph (T col + (1 - T) shadow_color) = ph shadow_color + T ph (col - shadow_color),
 * the first term goes into K, the second's factor into p->cached_B.  Both are
 * marked in p->skip. */
static void light_plan_constant(LightPlan *p, ShadeInput *shi, const CloudSlot *s)
{
  const RE_Render *re = shi->re;
  p->K[0] = p->K[1] = p->K[2] = 0.0f;
  p->ncached = 0;
  for (int li = 0; li < re->totlamp; li++) {
    const LampRen *lr = &re->lamps[li];
    const int directional = lr->type == LA_SUN || lr->type == LA_HEMI;
    const int shadowed = shadow_enabled(re, s->mr->ma, lr);
    const int cached = directional && shadowed && p->ncached < CLOUD_CACHED_LAMPS &&
                       light_cache_has(re->light_cache, li);
    p->skip[li] = (directional && !shadowed) || cached;
    if (!p->skip[li]) continue;
    /* light travels along vec; the viewer is along -view */
    const float cos_t = -(lr->vec[0] * shi->view[0] + lr->vec[1] * shi->view[1] +
                          lr->vec[2] * shi->view[2]);
    if (p->ms) {
      light_plan_octaves(p, li, lr, s->mr->ma, cos_t, cached);
      continue;
    }
    const float ph = medium_phase(s->mr->ma, cos_t);
    if (!cached) {
      for (int k = 0; k < 3; k++) p->K[k] += ph * lr->col[k];
      continue;
    }
    const float *sc = lr->la->shadow_color;
    for (int k = 0; k < 3; k++) {
      p->K[k] += ph * sc[k];
      p->cached_B[p->ncached][k] = ph * (lr->col[k] - sc[k]);
    }
    p->cached_lamp[p->ncached++] = li;
  }
}

/* The plan of the segment whose open slots are sl's, r their media along the
 * ray: which lamps are constant, cached or marched, and the uniform light
 * L_u = c (K + Amb ambient + Emission Emit) where nothing varies. */
static void light_plan_make(LightPlan *p, ShadeInput *shi, const CloudSlots *sl,
                            const MediumRay *r, const MsOctaves *ms)
{
  const RE_Render *re = shi->re;
  p->single = sl->n == 1 && re->totlamp <= CLOUD_CONST_LAMPS;
  p->marched = re->totlamp > 0;
  p->K[0] = p->K[1] = p->K[2] = 0.0f;
  p->ncached = 0;
  p->ms = ms && ms_enabled(sl->s[0].mr->ma) ? &ms[0] : NULL;
  if (p->single) {
    light_plan_constant(p, shi, &sl->s[0]);
    p->marched = 0;
    for (int li = 0; li < re->totlamp; li++) p->marched |= !p->skip[li];
  }
  p->uniform = p->single && !p->marched && p->ncached == 0 && !p->paths &&
               (r->stack == NULL || !r->maps_other);
  if (!p->uniform) return;
  const MediumPoint *u = r->stack ? &r->fixed : &r->flat;
  const float *amb = re->scene->world.ambient;
  const float e = sl->s[0].mr->ma->emission * u->emit;
  for (int k = 0; k < 3; k++) {
    const float l = u->col[k] * (p->K[k] + u->amb * amb[k] + e);
    p->Lu[k] = isfinite(l) ? l : 0.0f;
    shi->stats.nonfinite_march += !isfinite(l);
  }
}

/* Whether the plan's light is the same across every cell (a single medium,
 * every lamp constant): march_constant's case. */
static inline int light_plan_constant_only(const LightPlan *p)
{
  return p->single && !p->marched && p->ncached == 0 && !p->paths;
}

/* The weights T a of a batch's cells, in order (the one dependency from cell
 * to cell): a = 1 - exp(-sigma_t len) and T *= exp(-sigma_t len) (thesis eqs.
 * 2-3, Beer-Lambert over the cell), until T reaches 0 or the depth cutoff.
 * Returns how many cells were taken; *r_T the transmittance behind them,
 * *r_empty the empty ones (a = 0: weight 0, no lighting, thesis 6.4),
 * *r_going whether the march goes on. */
static int batch_weights(const MarchCtx *m, const MediumPoint *med, int n, float w[MEDIUM_BATCH],
                         double *r_T, uint64_t *r_empty, int *r_going)
{
  /* in double, 1 - exp(-x) keeps 7 digits down to x ~ 1e-9 (a thin medium
   * stays continuous) */
  double tr[MEDIUM_BATCH];
  for (int c = 0; c < n; c++) tr[c] = (double)med[c].sigma * m->len[c];
  math_exp_neg_n(tr, tr, n);
  double T = m->acc->T;
  uint64_t empty = 0;
  int going = 1, c = 0;
  for (; c < n && going; c++) {
    const float a = (float)(1.0 - tr[c]);
    if (!(a > 0.0f)) {
      w[c] = 0.0f;
      empty++;
      continue;
    }
    w[c] = (float)(T * a);
    T *= tr[c];
    going = T > 0.0 && T >= m->t_stop; /* T = 0: nothing behind can add light */
  }
  *r_T = T;
  *r_empty = empty;
  *r_going = going;
  return c;
}

/* The light L_s = c (K + Amb ambient + Emission Emit) of cell j of a batch
 * through the single medium of the plan (its lamps all constant). */
static inline void batch_cell_light(const MarchCtx *m, const MediumPoint *mp, float r_L[3])
{
  const float *amb = m->shi->re->scene->world.ambient;
  const float e = m->sl->s[0].mr->ma->emission * mp->emit;
  const float *K = m->plan.K;
  r_L[0] = mp->col[0] * (K[0] + mp->amb * amb[0] + e);
  r_L[1] = mp->col[1] * (K[1] + mp->amb * amb[1] + e);
  r_L[2] = mp->col[2] * (K[2] + mp->amb * amb[2] + e);
}

/* sum_j w_j L_s,j over the c cells of a batch into r_s[0..2], and sum_j w_j
 * into r_s[3]: uniform light once, else cell by cell, without a branch
 * (loops the compiler keeps in registers); where some light is infinite
 * (absurd settings), the cells whose light is finite (counted). */
static void batch_light(const MarchCtx *m, const MediumPoint *med, const float *w, int c,
                        float r_s[4])
{
  float s0 = 0.0f, s1 = 0.0f, s2 = 0.0f, s3 = 0.0f;
  for (int j = 0; j < c; j++) s3 += w[j];
  if (m->plan.uniform) {
    s0 = m->plan.Lu[0] * s3;
    s1 = m->plan.Lu[1] * s3;
    s2 = m->plan.Lu[2] * s3;
  }
  else {
    for (int j = 0; j < c; j++) {
      float L[3];
      batch_cell_light(m, &med[j], L);
      s0 += w[j] * L[0];
      s1 += w[j] * L[1];
      s2 += w[j] * L[2];
    }
  }
  if (!isfinite(s0) || !isfinite(s1) || !isfinite(s2)) {
    s0 = s1 = s2 = 0.0f;
    for (int j = 0; j < c; j++) {
      float L[3];
      batch_cell_light(m, &med[j], L);
      if (!(w[j] > 0.0f)) continue;
      s0 += isfinite(L[0]) ? w[j] * L[0] : 0.0f;
      s1 += isfinite(L[1]) ? w[j] * L[1] : 0.0f;
      s2 += isfinite(L[2]) ? w[j] * L[2] : 0.0f;
      m->shi->stats.nonfinite_march += !isfinite(L[0]) + !isfinite(L[1]) + !isfinite(L[2]);
    }
  }
  r_s[0] = s0;
  r_s[1] = s1;
  r_s[2] = s2;
  r_s[3] = s3;
}

/* The cells of a batch through a single medium whose light does not vary
 * along the ray (the plan's lamps all constant: light_plan_constant_only):
 * the light is constant across every cell, so T a L_s is exact for any
 * optical depth.  The integrator's three stages batch-wise: the weights
 * T a in order, the light summed, then the accumulation
 *   C += sum T a L_s,  T *= prod exp(-sigma_t len). */
static int march_constant(MarchCtx *m, const MediumPoint *med, int n)
{
  ShadeInput *shi = m->shi;
  CloudAccum *acc = m->acc;
  float w[MEDIUM_BATCH], s[4];
  double T;
  uint64_t empty;
  int going;
  const int c = batch_weights(m, med, n, w, &T, &empty, &going);
  batch_light(m, med, w, c, s);
  /* one by one: packed into a vector, the sums would chain the loop on shuffles */
  acc->C[0] += s[0];
  acc->cloud[0] += s[0];
  acc->C[1] += s[1];
  acc->cloud[1] += s[1];
  acc->C[2] += s[2];
  acc->cloud[2] += s[2];
  acc->cloud[3] += s[3];
  acc->T = T;
  shi->stats.volume_samples += (uint64_t)c;
  shi->stats.empty_samples_skipped += empty;
  shi->stats.lit_samples += (uint64_t)c - empty;
  return going;
}

/* The media of every open slot at cell c mixed by density (overlapping clouds
 * sum their extinctions; colours, phases, Amb and Emit weigh by extinction);
 * returns the shadow extinction sum_i ShadDensity_i A_i. */
static float mix_at(const MarchCtx *m, const MediumPoint (*med)[MEDIUM_BATCH], int c,
                    SampleMix *mx)
{
  const CloudSlots *sl = m->sl;
  float sigma_shadow = 0.0f;
  mx->n = sl->n;
  mx->sigma_t = 0.0f;
  mx->receiver = 0;
  mx->isotropic = 1;
  for (int i = 0; i < sl->n; i++) {
    mx->m[i] = med[i][c];
    mx->sigma_t += mx->m[i].sigma;
    sigma_shadow += m->shad_ratio[i] * mx->m[i].sigma;
    if (mx->m[i].sigma > mx->m[mx->receiver].sigma) mx->receiver = i;
    if (!medium_phase_isotropic(sl->s[i].mr->ma)) mx->isotropic = 0;
  }
  if (mx->sigma_t > 0.0f) {
    for (int i = 0; i < sl->n; i++) mx->w[i] = mx->m[i].sigma / mx->sigma_t;
  }
  return sigma_shadow;
}

/* The extinction sum_slots sigma at cell c (what mix_at sums). */
static inline float mix_sigma(const MediumPoint (*med)[MEDIUM_BATCH], int nslots, int c)
{
  float s = 0.0f;
  for (int i = 0; i < nslots; i++) s += med[i][c].sigma;
  return s;
}

/* The shadow of cached lamp li at co marched, where its lookup said the map
 * cannot place it (LC_LOOKUP_MARCH): a shadow ray as sample_lighting's,
 * received by mix mx's densest medium; counted in light_cache_marched. */
static void cached_lamp_marched(MarchCtx *m, const SampleMix *mx, int li, const float co[3],
                                float r_sh[3])
{
  ShadeInput *shi = m->shi;
  const ShadowReceiver rcv = {m->sl->s[mx->receiver].mr->ma, NULL, m->sl};
  r_sh[0] = r_sh[1] = r_sh[2] = 1.0f;
  shadow_lamp(shi, &shi->re->lamps[li], &rcv, co, NULL, r_sh);
  shi->stats.light_cache_marched++;
}

/* The plan's cached lamps at co through the single medium of mix mx with
 * the octaves plan.ms, added to r_var: col sum_l sum_i ms_B[l][i] T_i, T_i
 * = S exp(-a^i tau) from the light cache's factors (cloud_ms.h). */
static void cell_light_cached_octaves(MarchCtx *m, const SampleMix *mx, const float co[3],
                                      float r_var[3])
{
  ShadeInput *shi = m->shi;
  const MsOctaves *o = m->plan.ms;
  for (int l = 0; l < m->plan.ncached; l++) {
    float tau = 0.0f, surf[3] = {1.0f, 1.0f, 1.0f}, sh[3];
    const int marched = light_cache_lookup_parts_cursor(shi->re->light_cache, m->plan.cached_lamp[l],
                                                        co, &m->cursor[l], &tau, surf) ==
                        LC_LOOKUP_MARCH;
    if (marched) cached_lamp_marched(m, mx, m->plan.cached_lamp[l], co, sh);
    for (int i = 0; i < o->n; i++) {
      float T[3];
      if (marched) ms_octave_shadow(o, i, sh, T);
      else ms_octave_shadow_parts(o, i, tau, surf, T);
      for (int k = 0; k < 3; k++) r_var[k] += mx->m[0].col[k] * m->plan.ms_B[l][i][k] * T[k];
    }
  }
  shi->stats.light_cache_lookups += (uint64_t)m->plan.ncached;
  shi->stats.ms_octave_terms += (uint64_t)m->plan.ncached * (uint64_t)(o->n - 1);
}

/* Multiple scattering PATHS at co, added to r_var: the in-scattering of the
 * radiance grid's L_ms, sum over the mix's PATHS media of
 * w_m c_m 4 pi sum_lm k_l(m) c_lm(co) Y_lm(view) (light_cache_ms_eval). */
static void cell_light_paths(MarchCtx *m, const SampleMix *mx, const float co[3], float r_var[3])
{
  ShadeInput *shi = m->shi;
  for (int i = 0; i < mx->n; i++) {
    const Material *ma = m->sl->s[i].mr->ma;
    float L[3];
    if (ma->scattering != MA_SCATTER_PATHS ||
        !light_cache_ms_eval(shi->re, shi->re->light_cache, ma, co, shi->view, L))
      continue;
    for (int k = 0; k < 3; k++) r_var[k] += mx->w[i] * mx->m[i].col[k] * L[k];
    shi->stats.ms_lookups++;
  }
}

/* The light of mix mx at the point t of the ray, split into the part that is
 * the same across the cell (the media's Amb * ambient + Emission * Emit
 * (thesis eq. 11, the fire case), the constant lamps K) into r_const and the
 * lamps' light that varies along the ray (falloff, shadows, the light
 * cache's transmittance) into r_var; both per unit weight T a. */
static void cell_light(MarchCtx *m, const SampleMix *mx, double t, float r_const[3], float r_var[3])
{
  ShadeInput *shi = m->shi;
  const RE_Render *re = shi->re;
  const float *amb = re->scene->world.ambient;
  const int single = m->plan.single && mx->n == 1;
  for (int k = 0; k < 3; k++) r_const[k] = r_var[k] = 0.0f;
  for (int i = 0; i < mx->n; i++) {
    const MediumPoint *mp = &mx->m[i];
    const float e = m->sl->s[i].mr->ma->emission * mp->emit;
    const float K[3] = {single ? m->plan.K[0] : 0.0f, single ? m->plan.K[1] : 0.0f,
                        single ? m->plan.K[2] : 0.0f};
    for (int k = 0; k < 3; k++) r_const[k] += mx->w[i] * mp->col[k] * (K[k] + mp->amb * amb[k] + e);
  }
  const float co[3] = {(float)(shi->orig[0] + t * (double)shi->view[0]),
                       (float)(shi->orig[1] + t * (double)shi->view[1]),
                       (float)(shi->orig[2] + t * (double)shi->view[2])};
  if (single && m->plan.ncached > 0 && m->plan.ms) {
    cell_light_cached_octaves(m, mx, co, r_var);
  }
  else if (single && m->plan.ncached > 0) {
    for (int i = 0; i < m->plan.ncached; i++) {
      float T[3];
      if (light_cache_lookup_cursor(re->light_cache, m->plan.cached_lamp[i], co, &m->cursor[i],
                                    T) == LC_LOOKUP_MARCH)
        cached_lamp_marched(m, mx, m->plan.cached_lamp[i], co, T);
      for (int k = 0; k < 3; k++) r_var[k] += mx->m[0].col[k] * m->plan.cached_B[i][k] * T[k];
    }
    shi->stats.light_cache_lookups += (uint64_t)m->plan.ncached;
  }
  if (m->plan.marched) {
    float L[3];
    sample_lighting(shi, m->sl, mx, co, single ? m->plan.skip : NULL, m->ms_use, L);
    for (int k = 0; k < 3; k++) r_var[k] += L[k];
  }
  if (m->plan.paths) cell_light_paths(m, mx, co, r_var);
}

/* Below this optical depth a cell's opacity comes from six terms of its
 * series, within x^6 / 5040 < 2e-10 of 1 - exp(-x) (relative; float holds
 * 6e-8): a thin medium's cell without a call to expm1 (a fifth of demo_dust's
 * march outside its textures). */
#define CLOUD_SERIES_TAU 0.1

/* Opacity a = 1 - exp(-x) and transmittance tr = exp(-x) of optical depth x
 * (thesis eqs. 2-3) with one transcendental: each from the one that keeps
 * its digits (a thin cell's opacity, a thick cell's transmittance). */
static inline void cell_opacity(double x, double *r_a, double *r_tr)
{
  if (x == 0.0) { /* an empty cell (most of a cloud's, demo_clouds): the series' value, x */
    *r_a = x;
    *r_tr = 1.0;
  }
  else if (x < CLOUD_SERIES_TAU) {
    /* 1 - exp(-x) = x - x^2/2 + x^3/6 - ...: six terms */
    const double h = 0.5 * x;
    *r_a = x * (1.0 - h * (1.0 - x * (1.0 / 3.0) *
                           (1.0 - 0.25 * x * (1.0 - 0.2 * x * (1.0 - x * (1.0 / 6.0))))));
    *r_tr = 1.0 - *r_a;
  }
  else if (x < 0.5) {
    *r_a = -expm1(-x);
    *r_tr = 1.0 - *r_a;
  }
  else {
    *r_tr = exp(-x);
    *r_a = 1.0 - *r_tr;
  }
}

/* Add cell c's light with the weight W of its varying part: T (Ls_const a + Ls_var W). */
static inline void cell_add(MarchCtx *m, const MarchCell *c, double W)
{
  CloudAccum *acc = m->acc;
  for (int i = 0; i < 3; i++) {
    const float v = (float)(c->T * ((double)c->Ls_const[i] * c->a + (double)c->Ls_var[i] * W));
    if (!isfinite(v)) { /* an infinite light (absurd settings): counted, not added */
      m->shi->stats.nonfinite_march++;
      continue;
    }
    acc->C[i] += v;
    acc->cloud[i] += v;
  }
}

/* Which of cell c's neighbours (NULL: none) its varying light has a
 * log-slope toward: bit 0 prev, bit 1 next (both lit, both with light). */
static inline int cell_sides(const MarchCell *c, const MarchCell *prev, const MarchCell *next)
{
  int have = 0;
  if (c->Ls_var_sum > 0.0f && prev && prev->lit && prev->Ls_var_sum > 0.0f && prev->t < c->t)
    have |= 1;
  if (c->Ls_var_sum > 0.0f && next && next->lit && next->Ls_var_sum > 0.0f && next->t > c->t)
    have |= 2;
  return have;
}

/* The log-slopes of cell c's varying light toward the neighbours in sides
 * (cell_sides' bits): r_k[0] toward prev, r_k[1] toward next. */
static void cell_slopes(const MarchCell *c, const MarchCell *prev, const MarchCell *next,
                        int sides, double r_k[2])
{
  if (sides & 1) r_k[0] = log((double)c->Ls_var_sum / prev->Ls_var_sum) / (c->t - prev->t);
  if (sides & 2) r_k[1] = log((double)next->Ls_var_sum / c->Ls_var_sum) / (next->t - c->t);
}

static void cell_finish(MarchCtx *m, const MarchCell *c, const MarchCell *prev,
                        const MarchCell *next);

/* Cell c again in n (odd) sub-cells of equal length, each lit at its middle
 * (the middle one's is c's own, reused), their light added with the
 * log-slopes between them (cell_finish, one level deeper): the cell's medium
 * and T are the cell's, only its light is resolved. */
static void cell_refine(MarchCtx *m, const MarchCell *c, int n)
{
  MarchCell sub[CLOUD_SUBCELLS_MAX + 1];
  const double h = (c->hi - c->lo) / n;
  double a, tr;
  cell_opacity(c->sigma_t * h, &a, &tr);
  double T = c->T;
  for (int i = 0; i < n; i++) {
    MarchCell *q = &sub[i];
    *q = *c;
    q->level = c->level + 1;
    q->lo = c->lo + i * h;
    q->hi = i == n - 1 ? c->hi : q->lo + h;
    q->T = T;
    q->x = c->x / n;
    q->a = i == n - 1 ? -expm1(-c->sigma_t * (q->hi - q->lo)) : a;
    T *= tr;
    if (2 * i + 1 == n) continue; /* c's light, at c->t */
    q->t = 0.5 * (q->lo + q->hi);
    cell_light(m, c->mix, q->t, q->Ls_const, q->Ls_var);
    q->Ls_var_sum = q->Ls_var[0] + q->Ls_var[1] + q->Ls_var[2];
    m->shi->stats.thick_subcells++;
  }
  for (int i = 0; i < n; i++)
    cell_finish(m, &sub[i], i > 0 ? &sub[i - 1] : NULL, i + 1 < n ? &sub[i + 1] : NULL);
}

/* Sub-cells a cell needs so that each spans at most CLOUD_SUBCELL_TAU of
 * optical depth x (at least 2, so each has a neighbour). */
static int subcells_for(double x)
{
  double n = ceil(x / CLOUD_SUBCELL_TAU);
  if (n < 2.0) n = 2.0;
  return n > CLOUD_SUBCELLS_MAX ? CLOUD_SUBCELLS_MAX : (int)n;
}

/* Sub-cells a refined cell is cut into for a change x of its light: odd (so
 * the middle one is lit where the cell was), at least 3. */
static int refine_subcells(double x)
{
  int n = subcells_for(x);
  if (n % 2 == 0) n++;
  return n < 3 ? 3 : n;
}

/* Whether the light of cell c, which ends the medium on one side (have: 1
 * its predecessor's light known, 2 its successor's), bends toward that
 * side: its log-slope k from the known side is checked against one more
 * light sample halfway from c's point to the open face.  Without it a
 * medium lit across the ray hides its bend: a sphere lit from the side is
 * brightest at both faces and darkest between, and the light of two cells
 * meeting in the middle is equal, slope 0 (1.9 % too dark at two or three
 * cells per chord).  A probe that finds no light is a bend. */
static int end_bends(MarchCtx *m, const MarchCell *c, int have, double k)
{
  const double tp = have == 2 ? 0.5 * (c->lo + c->t) : 0.5 * (c->t + c->hi);
  if (!(fabs(tp - c->t) > 0.0)) return 0;
  float Ls_const[3], Ls_var[3];
  cell_light(m, c->mix, tp, Ls_const, Ls_var);
  m->shi->stats.end_probes++;
  const float sp = Ls_var[0] + Ls_var[1] + Ls_var[2];
  if (!(sp > 0.0f)) return 1;
  const double kp = log((double)sp / c->Ls_var_sum) / (tp - c->t);
  return fabs(kp - k) * (c->hi - c->lo) > CLOUD_END_BEND;
}

/* Add cell c's light, now that its neighbours' is known (NULL: none):
 *   T (Ls_const a + Ls_var W)   with W = cloud_cell_weight(sigma_t, kappa, ...)
 * (cloud_cell.h), kappa the log-slope of the varying light (central where
 * both neighbours are lit).  The cell is refined (cell_refine, up to
 * CLOUD_REFINE_LEVELS) where that model fails: the light changes by more
 * than exp(CLOUD_THICK_CELL) across it, its log-slope changes by more than
 * CLOUD_BEND across it (the lit skin of a curved medium lit from the side),
 * or it ends the medium (a face, or an empty neighbour) with a slope it
 * cannot check: its light is extrapolated toward the face, where a thick
 * medium lit from that side scatters most.  At the
 * last level the slope is bounded by CLOUD_THICK_CELL, which keeps W within
 * exp(CLOUD_THICK_CELL / 2) of the midpoint rule's. */
static void cell_finish(MarchCtx *m, const MarchCell *c, const MarchCell *prev,
                        const MarchCell *next)
{
  if (!c->lit) return;
  if (!c->refinable && c->x <= CLOUD_MIDPOINT_TAU) {
    cell_add(m, c, c->a); /* CLOUD_MIDPOINT_TAU */
    return;
  }
  double k[2] = {0.0, 0.0}, kappa = 0.0;
  const int have = cell_sides(c, prev, next);
  const int weighty = c->T * c->a > CLOUD_REFINE_WEIGHT;
  const int may_refine = c->refinable && weighty && c->level < CLOUD_REFINE_LEVELS;
  /* the one-sided slopes where the slope is one of them, or where a bend
   * between them may refine the cell (else only the central one: the
   * other two logarithms of most cells skipped) */
  if (have == 3) kappa = log((double)next->Ls_var_sum / prev->Ls_var_sum) / (next->t - prev->t);
  if (have != 3 || may_refine) cell_slopes(c, prev, next, have, k);
  if (have == 1 || have == 2) kappa = k[have - 1];
  const double len = c->hi - c->lo;
  const double change = fabs(kappa) * len;
  /* an end of the medium: the slope from one side, extrapolated to the face */
  const int end = (have == 2 && !(prev && prev->lit)) || (have == 1 && !(next && next->lit));
  int bent = (have == 3 && fabs(k[1] - k[0]) * len > CLOUD_BEND) || /* read when may_refine */
             (end && change > CLOUD_BEND);
  if (may_refine && end && !bent && change <= CLOUD_THICK_CELL)
    bent = end_bends(m, c, have, k[have - 1]);
  if (may_refine && (change > CLOUD_THICK_CELL || bent)) {
    m->shi->stats.refined_cells++;
    cell_refine(m, c, refine_subcells(change));
    return;
  }
  if (change > CLOUD_THICK_CELL) kappa = (kappa > 0.0 ? CLOUD_THICK_CELL : -CLOUD_THICK_CELL) / len;
  cell_add(m, c, cloud_cell_weight(c->sigma_t, kappa, c->lo, c->hi, c->t));
}

/* Ring index after / before i (the window's three slots). */
static inline int ring_next(int i) { return i == 2 ? 0 : i + 1; }
static inline int ring_prev(int i) { return i == 0 ? 2 : i - 1; }

/* The window's waiting cell and its predecessor (NULL: none). */
static inline MarchCell *window_cur(MarchCtx *m) { return m->nwin > 0 ? &m->ring[m->cur] : NULL; }
static inline MarchCell *window_prev(MarchCtx *m)
{
  return m->nwin > 1 ? &m->ring[ring_prev(m->cur)] : NULL;
}

/* Finish the waiting cell with no successor (the medium ends or changes). */
static void march_window_end(MarchCtx *m)
{
  if (m->nwin > 0) cell_finish(m, window_cur(m), window_prev(m), NULL);
  m->nwin = 0;
}

/* One cell [lo, hi] of mix mx (sigma_t = mx->sigma_t), its light taken at t
 * (level: as MarchCell's): composited into T, its light added once its
 * successor's is known.  Returns 0 when T fell below the depth cutoff or
 * to 0. */
static int march_cell(MarchCtx *m, const SampleMix *mx, int level, int refinable, double x,
                      double lo, double hi, double t)
{
  CloudAccum *acc = m->acc;
  /* the new cell in the ring slot after cur (prev's, which it replaces);
   * weights: a = 1 - exp(-sigma_t len), T at lo (thesis eqs. 2-3) */
  const int slot = m->nwin > 0 ? ring_next(m->cur) : 0;
  MarchCell *c = &m->ring[slot];
  c->t = t;
  c->lo = lo;
  c->hi = hi;
  c->T = acc->T;
  c->sigma_t = mx->sigma_t;
  c->level = level;
  c->refinable = refinable;
  c->x = (float)x;
  c->mix = mx;
  double tr;
  cell_opacity(c->sigma_t * (hi - lo), &c->a, &tr);
  c->lit = c->a > 0.0 && c->T > 0.0;
  c->Ls_var_sum = 0.0f;
  if (c->lit) { /* light from the plan; T and the opacity sum T a at once */
    cell_light(m, mx, t, c->Ls_const, c->Ls_var);
    c->Ls_var_sum = c->Ls_var[0] + c->Ls_var[1] + c->Ls_var[2];
    acc->cloud[3] += (float)(c->T * c->a);
    acc->T *= tr;
  }
  /* accumulation: the waiting cell, now that its successor's light is known */
  if (m->nwin > 0) cell_finish(m, window_cur(m), window_prev(m), c);
  m->cur = slot;
  m->nwin = m->nwin < 2 ? m->nwin + 1 : 2;
  return acc->T > 0.0 && acc->T >= m->t_stop;
}

/* A thick (or lone) cell [lo, lo + len] of mix mx in sub-cells of optical
 * depth at most CLOUD_SUBCELL_TAU in the larger of the camera's and the
 * shadow's extinction (subcells_for), up to camera optical depth
 * CLOUD_SUBCELL_LUMP and one sub-cell for the rest, each lit at its middle:
 * the medium stays the cell's (sampled at the grid point), only its light is
 * resolved. */
static int march_thick_cell(MarchCtx *m, const SampleMix *mx, float sigma_shadow, double lo,
                            double len)
{
  ShadeInput *shi = m->shi;
  const double smax = mx->sigma_t > sigma_shadow ? mx->sigma_t : sigma_shadow;
  double len_eff = len;
  if ((double)mx->sigma_t * len > CLOUD_SUBCELL_LUMP) len_eff = CLOUD_SUBCELL_LUMP / mx->sigma_t;
  const int n = subcells_for(smax * len_eff);
  const double h = len_eff / n;
  shi->stats.thick_cells++;
  shi->stats.thick_subcells += (uint64_t)n + (len_eff < len);
  for (int i = 0; i < n; i++) {
    const double a = lo + i * h, b = i == n - 1 ? lo + len_eff : a + h;
    if (!march_cell(m, mx, 1, 1, smax * (b - a), a, b, 0.5 * (a + b))) return 0;
  }
  if (len_eff < len) {
    const double a = lo + len_eff, b = lo + len;
    if (!march_cell(m, mx, 1, 1, smax * (b - a), a, b, 0.5 * (a + b))) return 0;
  }
  return 1;
}

/* The batch's cells whose light varies along the ray (shadowed, cached or
 * local lamps, or several media), in order: thin cells lit at their grid
 * point with the light's log-slope from their neighbours, thick ones in
 * sub-cells. */
static int march_lit(MarchCtx *m, const MediumPoint (*med)[MEDIUM_BATCH], int n)
{
  ShadeInput *shi = m->shi;
  for (int c = 0; c < n; c++) {
    const MarchCell *cur = window_cur(m), *prev = window_prev(m);
    if (cur && !cur->lit && !(mix_sigma(med, m->sl->n, c) * m->len[c] > 0.0)) {
      /* an empty cell after an unlit one (most of demo_clouds' camera
       * samples): march_cell would light nothing, finish nothing and leave
       * T, and its successor reads of its predecessor only that it is
       * unlit, which the window's cur already is */
      shi->stats.volume_samples++;
      shi->stats.empty_samples_skipped++;
      continue;
    }
    /* the mix in a buffer the window's cells do not hold */
    int slot = 0;
    while ((cur && cur->mix == &m->mixes[slot]) || (prev && prev->mix == &m->mixes[slot])) slot++;
    SampleMix *mx = &m->mixes[slot];
    const float sigma_shadow = mix_at(m, med, c, mx);
    shi->stats.volume_samples++;
    const double len = m->len[c];
    const double x = (double)(mx->sigma_t > sigma_shadow ? mx->sigma_t : sigma_shadow) * len;
    if (!(mx->sigma_t * len > 0.0)) {
      shi->stats.empty_samples_skipped++; /* no medium: no lighting (thesis 6.4) */
      if (!march_cell(m, mx, 0, 0, 0.0, m->lo[c], m->lo[c] + len, m->t[c])) return 0;
      continue;
    }
    shi->stats.lit_samples++;
    /* a lone cell: neither neighbour has medium (the next batch's first cell
     * is taken to have some) */
    const int prev_lit = c > 0 ? mix_sigma(med, m->sl->n, c - 1) > 0.0f : cur && cur->lit;
    const int next_lit = c + 1 < n ? mix_sigma(med, m->sl->n, c + 1) > 0.0f : m->more;
    const int thick = x > CLOUD_THICK_CELL || (x > CLOUD_LONE_CELL && !prev_lit && !next_lit);
    const int going = thick ? march_thick_cell(m, mx, sigma_shadow, m->lo[c], len)
                            : march_cell(m, mx, 0, x > CLOUD_REFINE_TAU, x, m->lo[c],
                                         m->lo[c] + len, m->t[c]);
    if (!going) return 0;
  }
  return 1;
}

/* The batch of cells: every slot's media at all of them, then the samples in order. */
static int march_flush(MarchCtx *m)
{
  const int n = m->n;
  m->n = 0;
  MediumPoint med[CLOUD_MAX_SLOTS][MEDIUM_BATCH];
  for (int i = 0; i < m->sl->n; i++) medium_along(m->shi, &m->ray[i], m->t, n, med[i]);
  if (light_plan_constant_only(&m->plan))
    return march_constant(m, med[0], n);
  return march_lit(m, (const MediumPoint(*)[MEDIUM_BATCH])med, n);
}

/* A march context for the sub-segment whose open slots are sl's. */
static void march_begin(MarchCtx *m, ShadeInput *shi, const CloudSlots *sl, CloudAccum *acc,
                        float t_stop)
{
  const RE_Render *re = shi->re;
  m->shi = shi;
  m->sl = sl;
  m->acc = acc;
  m->t_stop = t_stop;
  m->n = 0;
  m->nwin = 0;
  m->cur = 0;
  const double o[3] = {shi->orig[0], shi->orig[1], shi->orig[2]};
  const double d[3] = {shi->view[0], shi->view[1], shi->view[2]};
  for (int i = 0; i < sl->n; i++) {
    const Material *ma = sl->s[i].mr->ma;
    medium_ray_init(re, sl->s[i].cloud, sl->s[i].mr, o, d, 0, &m->ray[i]);
    m->shad_ratio[i] = ma->density > 0.0f ? ma->shad_density / ma->density : 0.0f;
  }
  m->ms_use = NULL;
  for (int i = 0; i < sl->n; i++) {
    ms_octaves_init(sl->s[i].mr->ma, &m->ms[i]);
    if (ms_enabled(sl->s[i].mr->ma)) m->ms_use = m->ms;
  }
  m->plan.paths = 0;
  for (int i = 0; i < sl->n && re->light_cache; i++) {
    m->plan.paths |= sl->s[i].mr->ma->scattering == MA_SCATTER_PATHS &&
                     light_cache_has_ms(re->light_cache);
  }
  light_plan_make(&m->plan, shi, sl, &m->ray[0], m->ms_use);
  for (int l = 0; l < m->plan.ncached; l++) light_cache_cursor_init(&m->cursor[l]);
}

int cloud_march(ShadeInput *shi, CloudSlots *sl, double ta, double tb, float t_stop,
                CloudAccum *acc)
{
  while (sl->n > 0 && tb > ta) {
    /* the sub-segment up to the nearest slot limit has a fixed set of media */
    double tend = tb;
    int fine = 0;
    float stop = t_stop;
    for (int i = 0; i < sl->n; i++) {
      if (sl->s[i].tlimit < tend) tend = sl->s[i].tlimit;
      if (sl->s[i].mr->samp_step < sl->s[fine].mr->samp_step) fine = i;
      if (sl->s[i].mr->ma->depth_cutoff > stop) stop = sl->s[i].mr->ma->depth_cutoff;
    }
    if (tend > ta) {
      shi->stats.cloud_segments++;
      const MaterialRen *mr = sl->s[fine].mr;
      MarchCtx m;
      CloudGrid g;
      march_begin(&m, shi, sl, acc, stop);
      const double offset = cloud_grid_offset(shi, mr->ma, CLOUD_JITTER_SALT);
      cloud_grid_begin(&g, mr->samp_step, offset, ta, tend);
      int going = 1;
      while (going && (m.n = cloud_grid_next(&g, m.t, m.lo, m.len, MEDIUM_BATCH)) > 0) {
        if (shade_cancelled(shi, m.n)) return 0; /* stopped: render.c */
        m.more = g.k < g.k1;
        going = march_flush(&m);
      }
      march_window_end(&m);
      if (!going) return 0;
    }
    cloud_slots_close_at(sl, tend);
    ta = tend > ta ? tend : ta;
    if (tend >= tb) break;
  }
  return 1;
}
