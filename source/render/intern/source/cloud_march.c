/* SPDX-License-Identifier: GPL-2.0-or-later
 * The Cloud material's ray march and shadow march (see clouds.h; thesis
 * chapter 6.2-6.4, appendix 3; DESIGN pipeline steps 5 and 6): the media of
 * the open cloud slots sampled on a grid fixed along the ray, lit by the
 * lamps through their shadows, composited front to back; and the optical
 * depth of a cloud along a shadow ray.
 *
 * Radiometric convention.  With isotropic phase, no ambient, a black world
 * and sun lamps, a sample of length len at transmittance T adds
 *   T (1 - exp(-sigma_t len)) c E T_sun,
 * the exact integral over the cell of T(s) sigma_t c E T_sun when the
 * lighting is constant across it; so RGB / 4 pi is the single-scattering
 * solution of the transfer equation (thesis eq. 10) with extinction sigma_t,
 * albedo c, sun irradiance E and the normalised phase function p / 4 pi.
 * Alpha is 1 - T. */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "cloud_cell.h"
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
  float sigma;
  float w[CLOUD_MAX_SLOTS];
  MediumPoint m[CLOUD_MAX_SLOTS];
  int receiver; /* the slot whose material receives the shadows: the densest */
  int isotropic;
} SampleMix;

/* Light arriving at the sample point co and scattered toward the viewer,
 * per unit albedo mix: sum_lamps E * falloff * spot * T_shadow * sum_i w_i c_i p_i. */
static void sample_lighting(ShadeInput *shi, const CloudSlots *sl, const SampleMix *mx,
                            const float co[3], const unsigned char *skip, float r_L[3])
{
  const RE_Render *re = shi->re;
  float cmix[3] = {0.0f, 0.0f, 0.0f};
  for (int i = 0; i < mx->n; i++) {
    for (int k = 0; k < 3; k++) cmix[k] += mx->w[i] * mx->m[i].col[k];
  }
  r_L[0] = r_L[1] = r_L[2] = 0.0f;
  /* the densest medium receives the shadows; its rays start inside every open one */
  const ShadowReceiver rcv = {sl->s[mx->receiver].mr->ma, NULL, sl};
  shi->ma = rcv.ma; /* shadow_enabled's receiver */
  for (int li = 0; li < re->totlamp; li++) {
    if (skip && skip[li]) continue;
    const LampRen *lr = &re->lamps[li];
    float lv[3], dist;
    float e = lamp_visibility(lr, co, lv, &dist);
    if (e <= 0.0f) continue;
    if (lr->type == LA_AREA) e *= lamp_area_energy(lr, co, lv);
    if (e <= 0.0f) continue;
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
    if (shadow_enabled(shi, lr)) {
      if (light_cache_lookup(re->light_cache, li, co, sh)) shi->stats.light_cache_lookups++;
      else shadow_lamp(shi, lr, &rcv, co, NULL, sh);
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
 * (most of a ray's cells, deep behind the front, in a dense medium).  At
 * 0.05 demo_smoke's refinement cost 10 % more light evaluations for
 * differences below its images' noise; at 0.1, 4 %, and the closed-form
 * tests keep their 1 % (at 0.2 the side-lit sphere misses it). */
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
  double sigma;     /* sigma_t */
  float Lc[3];      /* light constant across the cell: Amb, Emit, constant lamps */
  float Lv[3];      /* light that varies along the ray, at t */
  float s;          /* Lv[0] + Lv[1] + Lv[2] */
  int lit;          /* a > 0 at T > 0: the light was taken */
  int level;        /* 0 a grid cell, 1 and more: sub-cells (thick or refined) */
  int refinable;    /* its grid cell's optical depth reaches CLOUD_REFINE_TAU */
  float x;          /* its optical depth max(sigma_t, sigma_shadow) len */
  const SampleMix *mix; /* its media (the grid cell's) */
} MarchCell;

typedef struct MarchCtx {
  ShadeInput *shi;
  const CloudSlots *sl;
  CloudAccum *acc;
  float t_stop;
  int n; /* cells of the batch: positions t, starts lo, lengths len (cloud_grid_next) */
  double t[MEDIUM_BATCH], lo[MEDIUM_BATCH], len[MEDIUM_BATCH];
  int more; /* the grid has cells after this batch */
  /* a single medium: the constant lamps' light K per unit albedo (constant_lamps),
   * whether any lamp varies along the ray */
  int use_const, varying;
  float K[3];
  int ncached; /* lamps whose shadows the light cache holds, their index and factor */
  int cached_lamp[CLOUD_CACHED_LAMPS];
  float cached_B[CLOUD_CACHED_LAMPS][3];
  /* a single medium whose colour, Amb and Emit do not vary (no texture, or
   * textures to Alpha only), no varying lamp: the light per unit weight T a,
   * the same at every sample (0 where not finite) */
  int uniform;
  float Lu[3];
  /* ShadDensity / Density of each slot: the shadow extinction of its medium */
  float shad_ratio[CLOUD_MAX_SLOTS];
  unsigned char skip[CLOUD_CONST_LAMPS];
  /* the lit march's last two cells: prev, and cur waiting for its successor;
   * their media in two of three mixes (the third takes the next cell's) */
  int nwin;
  MarchCell prev, cur;
  SampleMix mixes[3];
  MediumRay ray[CLOUD_MAX_SLOTS]; /* the open slots' media along the ray */
} MarchCtx;

/* Lamps whose light is the same at every sample of a ray through one medium:
 * Sun and Hemi lamps (no falloff, one direction) that cast no shadow ray
 * toward its material.  Their light, times the phase toward this ray's
 * viewer, is summed once into m->K (per unit albedo); m->skip marks them.
 * Sun and Hemi lamps whose shadows the light cache holds (at most
 * CLOUD_CACHED_LAMPS) vary only by their cached transmittance T:
 *   ph (T col + (1 - T) shadow_color) = ph shadow_color + T ph (col - shadow_color),
 * the first term goes into K, the second's factor into m->cached_B. */
static void constant_lamps(MarchCtx *m, const CloudSlot *s)
{
  ShadeInput *shi = m->shi;
  const RE_Render *re = shi->re;
  m->K[0] = m->K[1] = m->K[2] = 0.0f;
  m->ncached = 0;
  shi->ma = s->mr->ma;
  for (int li = 0; li < re->totlamp; li++) {
    const LampRen *lr = &re->lamps[li];
    const int directional = lr->type == LA_SUN || lr->type == LA_HEMI;
    const int shadowed = shadow_enabled(shi, lr);
    const int cached = directional && shadowed && m->ncached < CLOUD_CACHED_LAMPS &&
                       light_cache_has(re->light_cache, li);
    m->skip[li] = (directional && !shadowed) || cached;
    if (!m->skip[li]) continue;
    /* light travels along vec; the viewer is along -view */
    const float cos_t = -(lr->vec[0] * shi->view[0] + lr->vec[1] * shi->view[1] +
                          lr->vec[2] * shi->view[2]);
    const float ph = medium_phase(s->mr->ma, cos_t);
    if (!cached) {
      for (int k = 0; k < 3; k++) m->K[k] += ph * lr->col[k];
      continue;
    }
    const float *sc = lr->la->shadow_color;
    for (int k = 0; k < 3; k++) {
      m->K[k] += ph * sc[k];
      m->cached_B[m->ncached][k] = ph * (lr->col[k] - sc[k]);
    }
    m->cached_lamp[m->ncached++] = li;
  }
}

/* The samples of a single medium whose light does not vary along the ray
 * (no shadowed, cached or local lamp: uniform, or K and the medium's own
 * channels): the light is constant across every cell, so T a L is exact
 * for any optical depth.  First each sample's weight T a in order (the one
 * dependency from sample to sample), then the light summed without a branch:
 * loops the compiler keeps in registers. */
static int march_constant(MarchCtx *m, const MediumPoint *med, int n)
{
  ShadeInput *shi = m->shi;
  const RE_Render *re = shi->re;
  const float *amb = re->scene->world.ambient;
  const float emission = m->sl->s[0].mr->ma->emission;
  CloudAccum *acc = m->acc;
  /* a = 1 - exp(-sigma_t len) (thesis eqs. 2-3, Beer-Lambert over the cell); in
   * double, 1 - exp(-x) keeps 7 digits down to x ~ 1e-9 (a thin medium stays
   * continuous) */
  double tr[MEDIUM_BATCH];
  for (int c = 0; c < n; c++) tr[c] = (double)med[c].sigma * m->len[c];
  math_exp_neg_n(tr, tr, n);
  double T = acc->T;
  float w[MEDIUM_BATCH];
  uint64_t empty = 0;
  int going = 1, c = 0;
  for (; c < n && going; c++) {
    const float a = (float)(1.0 - tr[c]);
    if (!(a > 0.0f)) {
      w[c] = 0.0f; /* no medium: no lighting (thesis 6.4) */
      empty++;
      continue;
    }
    w[c] = (float)(T * a);
    T *= tr[c];
    going = T > 0.0 && T >= m->t_stop; /* T = 0: nothing behind can add light */
  }
  const float k0 = m->K[0], k1 = m->K[1], k2 = m->K[2], a0 = amb[0], a1 = amb[1], a2 = amb[2];
  float s0 = 0.0f, s1 = 0.0f, s2 = 0.0f, s3 = 0.0f;
  for (int j = 0; j < c; j++) s3 += w[j];
  if (m->uniform) {
    /* the light per unit weight is the same at every sample */
    s0 = m->Lu[0] * s3;
    s1 = m->Lu[1] * s3;
    s2 = m->Lu[2] * s3;
  }
  else {
    for (int j = 0; j < c; j++) {
      const MediumPoint *mp = &med[j];
      const float e = emission * mp->emit;
      s0 += w[j] * (mp->col[0] * (k0 + mp->amb * a0 + e));
      s1 += w[j] * (mp->col[1] * (k1 + mp->amb * a1 + e));
      s2 += w[j] * (mp->col[2] * (k2 + mp->amb * a2 + e));
    }
  }
  if (!isfinite(s0) || !isfinite(s1) || !isfinite(s2)) {
    /* an infinite light somewhere (absurd settings): the samples whose light
     * is finite */
    s0 = s1 = s2 = 0.0f;
    for (int j = 0; j < c; j++) {
      const MediumPoint *mp = &med[j];
      const float e = emission * mp->emit;
      const float l[3] = {mp->col[0] * (k0 + mp->amb * a0 + e),
                          mp->col[1] * (k1 + mp->amb * a1 + e),
                          mp->col[2] * (k2 + mp->amb * a2 + e)};
      if (!(w[j] > 0.0f)) continue;
      s0 += isfinite(l[0]) ? w[j] * l[0] : 0.0f;
      s1 += isfinite(l[1]) ? w[j] * l[1] : 0.0f;
      s2 += isfinite(l[2]) ? w[j] * l[2] : 0.0f;
      shi->stats.nonfinite_march += !isfinite(l[0]) + !isfinite(l[1]) + !isfinite(l[2]);
    }
  }
  /* one by one: packed into a vector, the sums would chain the loop on shuffles */
  acc->C[0] += s0;
  acc->cloud[0] += s0;
  acc->C[1] += s1;
  acc->cloud[1] += s1;
  acc->C[2] += s2;
  acc->cloud[2] += s2;
  acc->cloud[3] += s3;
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
  float sigma_sh = 0.0f;
  mx->n = sl->n;
  mx->sigma = 0.0f;
  mx->receiver = 0;
  mx->isotropic = 1;
  for (int i = 0; i < sl->n; i++) {
    mx->m[i] = med[i][c];
    mx->sigma += mx->m[i].sigma;
    sigma_sh += m->shad_ratio[i] * mx->m[i].sigma;
    if (mx->m[i].sigma > mx->m[mx->receiver].sigma) mx->receiver = i;
    if (!medium_phase_isotropic(sl->s[i].mr->ma)) mx->isotropic = 0;
  }
  if (mx->sigma > 0.0f) {
    for (int i = 0; i < sl->n; i++) mx->w[i] = mx->m[i].sigma / mx->sigma;
  }
  return sigma_sh;
}

/* The extinction sum_slots sigma at cell c (what mix_at sums). */
static inline float mix_sigma(const MediumPoint (*med)[MEDIUM_BATCH], int nslots, int c)
{
  float s = 0.0f;
  for (int i = 0; i < nslots; i++) s += med[i][c].sigma;
  return s;
}

/* The light of mix mx at the point t of the ray, split into the part that is
 * the same across the cell (the media's Amb * ambient + Emission * Emit
 * (thesis eq. 11, the fire case), the constant lamps K) into r_Lc and the
 * lamps' light that varies along the ray (falloff, shadows, the light
 * cache's transmittance) into r_Lv; both per unit weight T a. */
static void cell_light(MarchCtx *m, const SampleMix *mx, double t, float r_Lc[3], float r_Lv[3])
{
  ShadeInput *shi = m->shi;
  const RE_Render *re = shi->re;
  const float *amb = re->scene->world.ambient;
  const int single = m->use_const && mx->n == 1;
  for (int k = 0; k < 3; k++) r_Lc[k] = r_Lv[k] = 0.0f;
  for (int i = 0; i < mx->n; i++) {
    const MediumPoint *mp = &mx->m[i];
    const float e = m->sl->s[i].mr->ma->emission * mp->emit;
    const float K[3] = {single ? m->K[0] : 0.0f, single ? m->K[1] : 0.0f,
                        single ? m->K[2] : 0.0f};
    for (int k = 0; k < 3; k++) r_Lc[k] += mx->w[i] * mp->col[k] * (K[k] + mp->amb * amb[k] + e);
  }
  const float co[3] = {(float)(shi->orig[0] + t * (double)shi->view[0]),
                       (float)(shi->orig[1] + t * (double)shi->view[1]),
                       (float)(shi->orig[2] + t * (double)shi->view[2])};
  if (single && m->ncached > 0) {
    for (int i = 0; i < m->ncached; i++) {
      float T[3];
      light_cache_lookup(re->light_cache, m->cached_lamp[i], co, T);
      for (int k = 0; k < 3; k++) r_Lv[k] += mx->m[0].col[k] * m->cached_B[i][k] * T[k];
    }
    shi->stats.light_cache_lookups += (uint64_t)m->ncached;
  }
  if (m->varying) {
    float L[3];
    sample_lighting(shi, m->sl, mx, co, single ? m->skip : NULL, L);
    for (int k = 0; k < 3; k++) r_Lv[k] += L[k];
  }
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
  if (x < CLOUD_SERIES_TAU) {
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

/* Add cell c's light with the weight W of its varying part: T (Lc a + Lv W). */
static inline void cell_add(MarchCtx *m, const MarchCell *c, double W)
{
  CloudAccum *acc = m->acc;
  for (int i = 0; i < 3; i++) {
    const float v = (float)(c->T * ((double)c->Lc[i] * c->a + (double)c->Lv[i] * W));
    if (!isfinite(v)) { /* an infinite light (absurd settings): counted, not added */
      m->shi->stats.nonfinite_march++;
      continue;
    }
    acc->C[i] += v;
    acc->cloud[i] += v;
  }
}

/* The log-slopes of cell c's varying light toward its lit neighbours (NULL:
 * none): r_k[0] toward prev, r_k[1] toward next; returns which exist (bit 0,
 * bit 1). */
static int cell_slopes(const MarchCell *c, const MarchCell *prev, const MarchCell *next,
                       double r_k[2])
{
  int have = 0;
  if (c->s > 0.0f && prev && prev->lit && prev->s > 0.0f && prev->t < c->t) {
    r_k[0] = log((double)c->s / prev->s) / (c->t - prev->t);
    have |= 1;
  }
  if (c->s > 0.0f && next && next->lit && next->s > 0.0f && next->t > c->t) {
    r_k[1] = log((double)next->s / c->s) / (next->t - c->t);
    have |= 2;
  }
  return have;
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
  cell_opacity(c->sigma * h, &a, &tr);
  double T = c->T;
  for (int i = 0; i < n; i++) {
    MarchCell *q = &sub[i];
    *q = *c;
    q->level = c->level + 1;
    q->lo = c->lo + i * h;
    q->hi = i == n - 1 ? c->hi : q->lo + h;
    q->T = T;
    q->x = c->x / n;
    q->a = i == n - 1 ? -expm1(-c->sigma * (q->hi - q->lo)) : a;
    T *= tr;
    if (2 * i + 1 == n) continue; /* c's light, at c->t */
    q->t = 0.5 * (q->lo + q->hi);
    cell_light(m, c->mix, q->t, q->Lc, q->Lv);
    q->s = q->Lv[0] + q->Lv[1] + q->Lv[2];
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
  float Lc[3], Lv[3];
  cell_light(m, c->mix, tp, Lc, Lv);
  m->shi->stats.end_probes++;
  const float sp = Lv[0] + Lv[1] + Lv[2];
  if (!(sp > 0.0f)) return 1;
  const double kp = log((double)sp / c->s) / (tp - c->t);
  return fabs(kp - k) * (c->hi - c->lo) > CLOUD_END_BEND;
}

/* Add cell c's light, now that its neighbours' is known (NULL: none):
 *   T (Lc a + Lv W)   with W = cloud_cell_weight(sigma_t, kappa, ...)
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
  const int have = cell_slopes(c, prev, next, k);
  if (have == 3) kappa = log((double)next->s / prev->s) / (next->t - prev->t);
  else if (have) kappa = k[have - 1];
  const double len = c->hi - c->lo;
  const double change = fabs(kappa) * len;
  /* an end of the medium: the slope from one side, extrapolated to the face */
  const int end = (have == 2 && !(prev && prev->lit)) || (have == 1 && !(next && next->lit));
  const int weighty = c->T * c->a > CLOUD_REFINE_WEIGHT;
  const int may_refine = c->refinable && weighty && c->level < CLOUD_REFINE_LEVELS;
  int bent = (have == 3 && fabs(k[1] - k[0]) * len > CLOUD_BEND) ||
             (end && change > CLOUD_BEND);
  if (may_refine && end && !bent && change <= CLOUD_THICK_CELL)
    bent = end_bends(m, c, have, k[have - 1]);
  if (may_refine && (change > CLOUD_THICK_CELL || bent)) {
    m->shi->stats.refined_cells++;
    cell_refine(m, c, refine_subcells(change));
    return;
  }
  if (change > CLOUD_THICK_CELL) kappa = (kappa > 0.0 ? CLOUD_THICK_CELL : -CLOUD_THICK_CELL) / len;
  cell_add(m, c, cloud_cell_weight(c->sigma, kappa, c->lo, c->hi, c->t));
}

/* Finish the waiting cell with no successor (the medium ends or changes). */
static void march_window_end(MarchCtx *m)
{
  if (m->nwin == 2) cell_finish(m, &m->cur, &m->prev, NULL);
  else if (m->nwin == 1) cell_finish(m, &m->cur, NULL, NULL);
  m->nwin = 0;
}

/* One cell [lo, hi] of mix mx (sigma_t = mx->sigma), its light taken at t
 * (level: as MarchCell's): composited into T, its light added once its
 * successor's is known.  Returns 0 when T fell below the depth cutoff or
 * to 0. */
static int march_cell(MarchCtx *m, const SampleMix *mx, int level, int refinable, double x,
                      double lo, double hi, double t)
{
  CloudAccum *acc = m->acc;
  MarchCell c;
  c.t = t;
  c.lo = lo;
  c.hi = hi;
  c.T = acc->T;
  c.sigma = mx->sigma;
  c.level = level;
  c.refinable = refinable;
  c.x = (float)x;
  c.mix = mx;
  double tr;
  cell_opacity(c.sigma * (hi - lo), &c.a, &tr);
  c.lit = c.a > 0.0 && c.T > 0.0;
  c.s = 0.0f;
  if (c.lit) {
    cell_light(m, mx, t, c.Lc, c.Lv);
    c.s = c.Lv[0] + c.Lv[1] + c.Lv[2];
    acc->cloud[3] += (float)(c.T * c.a);
    acc->T *= tr;
  }
  if (m->nwin == 2) cell_finish(m, &m->cur, &m->prev, &c);
  else if (m->nwin == 1) cell_finish(m, &m->cur, NULL, &c);
  if (m->nwin > 0) m->prev = m->cur;
  m->cur = c;
  m->nwin = m->nwin < 2 ? m->nwin + 1 : 2;
  return acc->T > 0.0 && acc->T >= m->t_stop;
}

/* A thick (or lone) cell [lo, lo + len] of mix mx in sub-cells of optical
 * depth at most CLOUD_SUBCELL_TAU in the larger of the camera's and the
 * shadow's extinction (subcells_for), up to camera optical depth
 * CLOUD_SUBCELL_LUMP and one sub-cell for the rest, each lit at its middle:
 * the medium stays the cell's (sampled at the grid point), only its light is
 * resolved. */
static int march_thick_cell(MarchCtx *m, const SampleMix *mx, float sigma_sh, double lo,
                            double len)
{
  ShadeInput *shi = m->shi;
  const double smax = mx->sigma > sigma_sh ? mx->sigma : sigma_sh;
  double len_eff = len;
  if ((double)mx->sigma * len > CLOUD_SUBCELL_LUMP) len_eff = CLOUD_SUBCELL_LUMP / mx->sigma;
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
    /* the mix in a buffer the window's cells do not hold */
    int slot = 0;
    while ((m->nwin > 0 && m->cur.mix == &m->mixes[slot]) ||
           (m->nwin > 1 && m->prev.mix == &m->mixes[slot]))
      slot++;
    SampleMix *mx = &m->mixes[slot];
    const float sigma_sh = mix_at(m, med, c, mx);
    shi->stats.volume_samples++;
    const double len = m->len[c];
    const double x = (double)(mx->sigma > sigma_sh ? mx->sigma : sigma_sh) * len;
    if (!(mx->sigma * len > 0.0)) {
      shi->stats.empty_samples_skipped++; /* no medium: no lighting (thesis 6.4) */
      if (!march_cell(m, mx, 0, 0, 0.0, m->lo[c], m->lo[c] + len, m->t[c])) return 0;
      continue;
    }
    shi->stats.lit_samples++;
    /* a lone cell: neither neighbour has medium (the next batch's first cell
     * is taken to have some) */
    const int prev_lit = c > 0 ? mix_sigma(med, m->sl->n, c - 1) > 0.0f : m->nwin > 0 && m->cur.lit;
    const int next_lit = c + 1 < n ? mix_sigma(med, m->sl->n, c + 1) > 0.0f : m->more;
    const int thick = x > CLOUD_THICK_CELL || (x > CLOUD_LONE_CELL && !prev_lit && !next_lit);
    const int going = thick ? march_thick_cell(m, mx, sigma_sh, m->lo[c], len)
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
  if (m->sl->n == 1 && m->use_const && !m->varying && m->ncached == 0)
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
  const double o[3] = {shi->orig[0], shi->orig[1], shi->orig[2]};
  const double d[3] = {shi->view[0], shi->view[1], shi->view[2]};
  for (int i = 0; i < sl->n; i++) {
    const Material *ma = sl->s[i].mr->ma;
    medium_ray_init(re, sl->s[i].cloud, sl->s[i].mr, o, d, 0, &m->ray[i]);
    m->shad_ratio[i] = ma->density > 0.0f ? ma->shad_density / ma->density : 0.0f;
  }
  m->use_const = sl->n == 1 && re->totlamp <= CLOUD_CONST_LAMPS;
  m->varying = re->totlamp > 0;
  m->K[0] = m->K[1] = m->K[2] = 0.0f;
  m->ncached = 0;
  if (m->use_const) {
    constant_lamps(m, &sl->s[0]);
    m->varying = 0;
    for (int li = 0; li < re->totlamp; li++) m->varying |= !m->skip[li];
  }
  const MediumRay *r = &m->ray[0];
  m->uniform = m->use_const && !m->varying && m->ncached == 0 &&
               (r->stack == NULL || !r->maps_other);
  if (m->uniform) {
    const MediumPoint *u = r->stack ? &r->fixed : &r->flat;
    const float *amb = re->scene->world.ambient;
    const float e = sl->s[0].mr->ma->emission * u->emit;
    for (int k = 0; k < 3; k++) {
      const float l = u->col[k] * (m->K[k] + u->amb * amb[k] + e);
      m->Lu[k] = isfinite(l) ? l : 0.0f;
      shi->stats.nonfinite_march += !isfinite(l);
    }
  }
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
      cloud_grid_begin(&g, mr->samp_step, cloud_grid_offset(shi, mr->ma, CLOUD_JITTER_SALT), ta, tend);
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
