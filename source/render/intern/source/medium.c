/* SPDX-License-Identifier: GPL-2.0-or-later
 * The medium inside a cloud (see medium.h): the texture stack's extinction,
 * albedo, Amb and Emit at points of a line, the empty-space grid that skips
 * its provably empty cells, its majorant over a box, and the phase
 * functions. */
#include <math.h>
#include <string.h>

#include "medium.h"

static float clamp01(float v) { return v < 0.0f ? 0.0f : (v > 1.0f ? 1.0f : v); }

/* The medium a point's stacked channels give: extinction Density (or
 * ShadDensity) times A clamped to [0, 1], a NaN A giving none; colour and
 * Emit at least 0. */
static inline void medium_point_from(const TexChannels *ch, float dens, MediumPoint *q)
{
  const float a = clamp01(ch->alpha);
  q->sigma = isfinite(a) ? dens * a : 0.0f;
  for (int k = 0; k < 3; k++) q->col[k] = ch->col[k] > 0.0f ? ch->col[k] : 0.0f;
  q->amb = ch->amb;
  q->emit = ch->emit > 0.0f ? ch->emit : 0.0f;
}

/* Media have no normal, UV or window position: zero in a batch's inputs
 * when the stack reads them (medium_eval writes Orco and Global only). */
static void clear_surface_inputs(const TexStack *stack, TexInput *in)
{
  if (!(tex_stack_flags(stack) & (TEX_NEEDS_NORMAL | TEX_NEEDS_UV | TEX_NEEDS_WINDOW))) return;
  for (int c = 0; c < MEDIUM_BATCH; c++) {
    for (int k = 0; k < 3; k++) in[c].normal[k] = 0.0f;
    in[c].uv[0] = in[c].uv[1] = in[c].window[0] = in[c].window[1] = 0.0f;
  }
}

void medium_ray_init(const RE_Render *re, int cloud, const MaterialRen *mr, const double o[3],
                     const double d[3], int shadow, MediumRay *r)
{
  const Material *ma = mr->ma;
  const CloudObject *co = &re->clouds->objects[cloud];
  r->stack = mr->stack;
  r->kind = r->stack ? MEDIUM_TEXTURE_STACK : MEDIUM_HOMOGENEOUS;
  r->dens = shadow ? ma->shad_density : ma->density;
  r->flat.sigma = r->dens * clamp01(ma->alpha);
  for (int k = 0; k < 3; k++) r->flat.col[k] = ma->color[k];
  r->flat.amb = ma->amb;
  r->flat.emit = ma->emit;
  if (r->kind == MEDIUM_HOMOGENEOUS) return;
  r->empty = (co->empty != NULL && co->empty_mr == mr) ? co->empty : NULL;
  r->co = co;
  r->glob = (tex_stack_flags(r->stack) & TEX_NEEDS_GLOB) != 0;
  for (int i = 0; i < 3; i++) {
    r->o[i] = o[i];
    r->d[i] = d[i];
    r->orco0[i] = co->orco[i][0] * o[0] + co->orco[i][1] * o[1] + co->orco[i][2] * o[2] +
                  co->orco[i][3];
    r->orcod[i] = co->orco[i][0] * d[0] + co->orco[i][1] * d[1] + co->orco[i][2] * d[2];
    r->cell0[i] = (o[i] - co->empty_org[i]) * co->empty_inv[i];
    r->celld[i] = d[i] * co->empty_inv[i];
    r->cellt[i] = r->celld[i] != 0.0 ? 1.0 / r->celld[i] : 0.0;
  }
  r->ch0 = cloud_base_channels(ma);
  r->maps_other = (tex_stack_flags(r->stack) & (TEX_MAPS_COL | TEX_MAPS_EMIT | TEX_MAPS_AMB)) != 0;
  medium_point_from(&r->ch0, r->dens, &r->fixed);
  r->cell_start = INFINITY;
  r->cell_end = -INFINITY;
  r->cell_empty = 0;
  clear_surface_inputs(r->stack, r->in);
}

/* Margin, in cells, by which medium_empty_at ends a cell early: far more than
 * the rounding of cell0 + t celld in double (~1e-16 of its terms, which reach
 * 1e7 cells for a camera 1e6 units from a small cloud), so a point before the
 * shortened end is in the cell by the point-wise test too. */
#define MEDIUM_CELL_MARGIN 1e-9

/* Whether the point at t lies in a provably empty cell (Alpha bound 0).
 * Points outside the grid (rounding at the bounds) are not.  The points of a
 * march come in increasing t: the cell of one is kept from it (cell_start)
 * until the ray leaves it (cell_end), so most points cost two comparisons. */
static inline int medium_empty_at(MediumRay *r, double t)
{
  if (t < r->cell_end && t >= r->cell_start) return r->cell_empty;
  int ijk[3];
  double end = INFINITY;
  for (int k = 0; k < 3; k++) {
    const double u = r->cell0[k] + t * r->celld[k];
    if (!(u >= 0.0) || u >= (double)CLOUD_EMPTY_CELLS) {
      r->cell_end = -INFINITY; /* outside: every point is looked up */
      return r->cell_empty = 0;
    }
    ijk[k] = (int)u;
    if (r->celld[k] != 0.0) {
      /* where u leaves [ijk, ijk + 1], less the margin */
      const double m = MEDIUM_CELL_MARGIN * (1.0 + fabs(r->cell0[k]) + fabs(t * r->celld[k]));
      const double edge = r->celld[k] > 0.0 ? ijk[k] + 1.0 - m : ijk[k] + m;
      /* times the reciprocal: 2 ulp of te, far inside the margin */
      const double te = (edge - r->cell0[k]) * r->cellt[k];
      if (te < end) end = te;
    }
  }
  r->cell_start = t;
  r->cell_end = end;
  return r->cell_empty = cloud_cell_empty(r->co, ijk[0], ijk[1], ijk[2]);
}

/* The stack at the m points t[at[j]] (at[j] < MEDIUM_LINE_BATCH), their
 * inputs in in[j], their media into out[at[j]]: one tex_stack_eval_n. */
static void medium_eval(ShadeInput *shi, MediumRay *r, TexInput *in, const double *t,
                        const int *at, int m, MediumPoint *out)
{
  TexChannels ch[MEDIUM_LINE_BATCH];
  for (int j = 0; j < m; j++) {
    const double tc = t[at[j]];
    in[j].orco[0] = (float)(r->orco0[0] + tc * r->orcod[0]);
    in[j].orco[1] = (float)(r->orco0[1] + tc * r->orcod[1]);
    in[j].orco[2] = (float)(r->orco0[2] + tc * r->orcod[2]);
    ch[j] = r->ch0;
  }
  if (r->glob) {
    for (int j = 0; j < m; j++) {
      const double tc = t[at[j]];
      for (int k = 0; k < 3; k++) in[j].glob[k] = (float)(r->o[k] + tc * r->d[k]);
    }
  }
  tex_stack_eval_n(r->stack, in, ch, m); /* as m calls of tex_stack_eval, bit for bit */
  shi->stats.texture_evals += (uint64_t)m;
  for (int j = 0; j < m; j++) shi->stats.nonfinite_march += !isfinite(ch[j].alpha);
  if (r->maps_other) {
    for (int j = 0; j < m; j++) medium_point_from(&ch[j], r->dens, &out[at[j]]);
    return;
  }
  /* only Alpha varies: the rest is the material's, as medium_point_from sets it */
  for (int j = 0; j < m; j++) {
    MediumPoint *q = &out[at[j]];
    const float a = clamp01(ch[j].alpha);
    *q = r->fixed;
    q->sigma = isfinite(a) ? r->dens * a : 0.0f;
  }
}

/* medium_along with the stack's inputs in `in` (n <= MEDIUM_LINE_BATCH). */
static void along_into(ShadeInput *shi, MediumRay *r, TexInput *in, const double *t, int n,
                       MediumPoint *out)
{
  if (r->kind == MEDIUM_HOMOGENEOUS) {
    for (int c = 0; c < n; c++) out[c] = r->flat;
    return;
  }
  int at[MEDIUM_LINE_BATCH], m = 0; /* the points evaluated, in[j] for t[at[j]] */
  if (r->empty == NULL) {
    for (int c = 0; c < n; c++) at[c] = c;
    medium_eval(shi, r, in, t, at, n, out);
    return;
  }
  uint64_t empty = 0;
  for (int c = 0; c < n; c++) {
    if (medium_empty_at(r, t[c])) {
      /* the stack's Alpha is provably 0 here: the same zero, no evaluation */
      out[c] = (MediumPoint){0.0f, {0.0f, 0.0f, 0.0f}, 0.0f, 0.0f};
      empty++;
      continue;
    }
    at[m++] = c;
  }
  shi->stats.samples_proven_empty += empty;
  shi->stats.empty_grid_lookups += (uint64_t)n;
  if (m > 0) medium_eval(shi, r, in, t, at, m, out);
}

void medium_along(ShadeInput *shi, MediumRay *r, const double *t, int n, MediumPoint *out)
{
  along_into(shi, r, r->in, t, n, out);
}

void medium_shadow_extinction_line(ShadeInput *shi, int cloud, const MaterialRen *mr,
                                   const double o[3], const double d[3], const double *t, int n,
                                   float *r_sigma)
{
  MediumRay r;
  MediumPoint m[MEDIUM_LINE_BATCH];
  TexInput in[MEDIUM_LINE_BATCH]; /* the line's own, r.in unused */
  memset(in, 0, sizeof(TexInput) * (size_t)(n < MEDIUM_LINE_BATCH ? n : MEDIUM_LINE_BATCH));
  medium_ray_init(shi->re, cloud, mr, o, d, 1, &r);
  for (int b = 0; b < n; b += MEDIUM_LINE_BATCH) {
    const int k = n - b < MEDIUM_LINE_BATCH ? n - b : MEDIUM_LINE_BATCH;
    along_into(shi, &r, in, t + b, k, m);
    for (int i = 0; i < k; i++) r_sigma[b + i] = m[i].sigma;
  }
}

/* ------------------------------------------------------------ majorant */

/* Round a double down / up to a float that is not past it. */
static float float_down(double v)
{
  const float f = (float)v;
  return (double)f > v ? nextafterf(f, -INFINITY) : f;
}
static float float_up(double v)
{
  const float f = (float)v;
  return (double)f < v ? nextafterf(f, INFINITY) : f;
}

float medium_alpha_bound(const CloudObject *co, const MaterialRen *mr, const double lo[3],
                         const double hi[3])
{
  float glo[3], ghi[3], olo[3], ohi[3];
  double omin[3] = {INFINITY, INFINITY, INFINITY}, omax[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (int k = 0; k < 3; k++) {
    glo[k] = float_down(lo[k]);
    ghi[k] = float_up(hi[k]);
  }
  /* the box's Orco hull: the affine map takes it to a parallelepiped whose
   * hull its eight corners span */
  for (int corner = 0; corner < 8; corner++) {
    const double p[3] = {(corner & 1) ? hi[0] : lo[0], (corner & 2) ? hi[1] : lo[1],
                         (corner & 4) ? hi[2] : lo[2]};
    for (int i = 0; i < 3; i++) {
      const double o = co->orco[i][0] * p[0] + co->orco[i][1] * p[1] + co->orco[i][2] * p[2] +
                       co->orco[i][3];
      if (o < omin[i]) omin[i] = o;
      if (o > omax[i]) omax[i] = o;
    }
  }
  for (int i = 0; i < 3; i++) {
    olo[i] = float_down(omin[i]);
    ohi[i] = float_up(omax[i]);
  }
  float alo, ahi;
  tex_stack_alpha_bounds(mr->stack, olo, ohi, glo, ghi, mr->ma->alpha, &alo, &ahi);
  return ahi;
}

float medium_majorant(const CloudObject *co, const MaterialRen *mr, int shadow,
                      const double lo[3], const double hi[3])
{
  const Material *ma = mr->ma;
  const float dens = shadow ? ma->shad_density : ma->density;
  return dens * medium_alpha_bound(co, mr, lo, hi);
}

/* ------------------------------------------------------- phase functions */

/* Schlick's fit k = 1.55 g - 0.55 g^3 passes |k| = 1 for |g| > 0.94, where
 * the function stops being a distribution; any |k| < 1 keeps its mean 1. */
#define SCHLICK_K_MAX 0.999f

static float phase_isotropic(float g, float c) { return 1.0f; }

/* Rayleigh: 3/4 (1 + cos^2) */
static float phase_rayleigh(float g, float c) { return 0.75f * (1.0f + c * c); }

/* Henyey-Greenstein: (1 - g^2) / (1 + g^2 - 2 g cos)^1.5 */
static float phase_hg(float g, float c)
{
  const float d = 1.0f + g * g - 2.0f * g * c;
  return (1.0f - g * g) / (d * sqrtf(d));
}

/* Schlick: (1 - k^2) / (1 - k cos)^2, k = 1.55 g - 0.55 g^3 */
static float phase_schlick(float g, float c)
{
  float k = 1.55f * g - 0.55f * g * g * g;
  if (k > SCHLICK_K_MAX) k = SCHLICK_K_MAX;
  if (k < -SCHLICK_K_MAX) k = -SCHLICK_K_MAX;
  const float d = 1.0f - k * c;
  return (1.0f - k * k) / (d * d);
}

/* One row per phase function (docs/design.md "Adding a phase function"):
 * its value for asymmetry g at cos_theta c in [-1, 1], mean 1 over the
 * sphere, and whether it is 1 everywhere. */
typedef struct MediumPhaseDef {
  float (*eval)(float g, float c);
  int isotropic;
} MediumPhaseDef;

static const MediumPhaseDef medium_phases[] = {
    [MA_PHASE_ISOTROPIC] = {phase_isotropic, 1},
    [MA_PHASE_RAYLEIGH] = {phase_rayleigh, 0},
    [MA_PHASE_HG] = {phase_hg, 0},
    [MA_PHASE_SCHLICK] = {phase_schlick, 0},
};
_Static_assert(sizeof(medium_phases) / sizeof(medium_phases[0]) == MA_PHASE_COUNT,
               "one medium_phases row per MA_PHASE_*");

static const MediumPhaseDef *phase_def(const Material *ma)
{
  const int p = ma->phase >= 0 && ma->phase < MA_PHASE_COUNT ? ma->phase : MA_PHASE_ISOTROPIC;
  return &medium_phases[p];
}

float medium_phase(const Material *ma, float cos_theta)
{
  const float c = cos_theta < -1.0f ? -1.0f : (cos_theta > 1.0f ? 1.0f : cos_theta);
  return phase_def(ma)->eval(ma->asymmetry, c);
}

float medium_phase_g(const Material *ma, float g, float cos_theta)
{
  const float c = cos_theta < -1.0f ? -1.0f : (cos_theta > 1.0f ? 1.0f : cos_theta);
  return phase_def(ma)->eval(g, c);
}

int medium_phase_isotropic(const Material *ma) { return phase_def(ma)->isotropic; }
