/* SPDX-License-Identifier: GPL-2.0-or-later
 * The light cache's light-aligned store for sun lamps (light_cache_intern.h,
 * SunMap): deep shadow maps (Lokovic & Veach, "Deep Shadow Maps", SIGGRAPH
 * 2000), the shadow-view store the thesis cites as its reference [5].
 *
 * A plane of texels across the light covers the clouds' bounds projected
 * along it (texels per axis from the projected extent: a slab seen from
 * above gets its texels across its area, one seen edge-on few).  Each
 * texel's ray runs parallel to the light through the real medium, as a
 * marched shadow ray sees it: the clouds' inside intervals from their
 * meshes, cut into ShadStep cells from where the ray enters, each cell's
 * shadow extinction ShadDensity A at its midpoint through the texture stack
 * (medium_shadow_extinction_line), so
 *   tau(s) = sum_k sigma_k |[a_k, b_k] ^ [s_in, s]|   (thesis eqs. 2-3, the
 * optical depth of Beer-Lambert's T = exp(-tau)), piecewise linear in the
 * depth s with a node at every cell end (exact for a homogeneous medium:
 * its nodes are the faces).  The surfaces' transmittance S(s) is taken at
 * the same nodes (a full surface ray toward the sun at the first, then the
 * segment between nodes where it comes near a caster, as the grid's sweep
 * does).  Nodes a line between their neighbours reproduces within
 * LC_SUNMAP_TAU_TOL (tau) and LC_SUNMAP_S_TOL (S) are dropped.
 *
 * A lookup at x: its depth s and texel coordinates from the frame, each of
 * the four texels around it evaluated at s (a binary search among its
 * nodes, linear between them), tau and S mixed bilinearly apart (as the
 * grid: T is convex in tau).
 *
 * A soft sun keeps a map per Hammersley direction (the grid's sweeps'
 * directions): its build costs the directions' count in rays, and a lookup
 * evaluates every map (docs/clouds.md, "Light cache").
 *
 * A Spot's maps are perspective (SunMap.zc > 0; lc_localmap_build): the
 * texels on a plane across its axis, each ray from the lamp's point through
 * its texel, the depth the distance from the point; everything else (the
 * ray's events and nodes, the surfaces, the simplification, the storage,
 * the lookup's four texels) is the sun's. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "clouds.h"
#include "light_cache_intern.h"
#include "medium.h"
#include "shadow.h"

/* Tolerances of the node simplification: an optical depth a line misses by
 * 1e-3 changes exp(-tau) by under 0.1 % (a display value by about 0.25 of
 * an 8-bit step); S the same in transmittance. */
#define LC_SUNMAP_TAU_TOL 1e-3f
#define LC_SUNMAP_S_TOL 1e-3f
/* A simplified span holds at most this many nodes (the test is quadratic in
 * the span; a longer one keeps a node). */
#define LC_SUNMAP_SPAN_MAX 64
/* Texels beyond the projected bounds on each side, so that a sample on the
 * bound mixes a texel outside (no clouds) as the grid's margin nodes. */
#define LC_SUNMAP_MARGIN_TEXELS 1
/* The finest texel spacing at light_cache_resolution LC_SUNMAP_REF_RES, in
 * the clouds' smallest ShadStep (it scales as 1 / resolution), and the
 * finest depth cells, LC_SUNMAP_DEPTH_DIV to a ShadStep: a cell's midpoint
 * estimates the march's jittered samples' mean better than one sample a
 * ShadStep (demo_smoke: RMSE 0.0066 at one cell a ShadStep, 0.0049 at
 * four; docs/benchmarks.md, "Light cache"). */
#define LC_SUNMAP_TEXEL_STEPS 0.5f
#define LC_SUNMAP_REF_RES 64.0f
#define LC_SUNMAP_DEPTH_DIV 4
/* A sun's maps take about this many depth cells (medium evaluations) per
 * node of a light_cache_resolution^3 grid at most: the depth cells are
 * coarsened (to one a ShadStep), then the texels widened, until they fit
 * (demo_clouds at 64: one cell a ShadStep, texels a ShadStep apart). */
#define LC_SUNMAP_CELLS_PER_NODE 32.0
/* Texels per cell of a resolution^2 grid over the projected area, at the
 * finest: the lateral blur at a cloud's side face is about a texel (the
 * two cubes of tests/test_light_cache_bias.py: +0.20 % mean bias at 1,
 * see docs/clouds.md "Bias and blur" for 2). */
#define LC_SUNMAP_AREA_DIV 2.0f
/* ... and for a lamp's perspective maps, on the plane through the clouds'
 * centre: finer, as a Spot's shafts from surfaces are the sharp edges its
 * maps blur (demo_dust at half size: RMSE 0.0085 at 2, 0.0051 at 4, 0.0046
 * at 5 with four depth cells a ShadStep, 0.0067 at 5 with two;
 * docs/benchmarks.md, "Light cache"). */
#define LC_LOCALMAP_AREA_DIV 5.0f
/* A sharp Spot's texels farther than its cone's radius on the plane plus
 * this many texels are left empty (tau 0, S 1): no lookup reads them, as a
 * point outside the cone gets no light from the Spot (lamp_spot_factor 0,
 * the lookup skipped), and one inside mixes texels within sqrt 2 texels of
 * its own point.  The square around the cone's circle is a fifth empty
 * (demo_dust: 18 % fewer depth cells). */
#define LC_LOCALMAP_CONE_MARGIN 2.0f
/* The spacing grows by this factor until the cells and the memory fit. */
#define LC_SUNMAP_GROW 1.25f
/* Clouds one texel ray tracks at most (further ones on the same ray are
 * left out: an unusual scene). */
#define LC_SUNMAP_RAY_CLOUDS 32
/* Cells evaluated in one medium_shadow_extinction_line call at most. */
#define LC_SUNMAP_CHUNK 256
/* Places an event moves on average at most in events_sort's insertion
 * sort before qsort takes over (a texel ray through one cloud needs about
 * 1.5: half a move for each end/start pair at a cell boundary, one for the
 * box's entry event crossing the whole ray). */
#define LC_SUNMAP_SORT_MOVES 4
/* The optical depth kept at most (light_cache.c's LC_TAU_MAX). */
#define LC_SUNMAP_TAU_MAX 100.0f
/* A perspective map covers directions within this tangent of its axis at
 * most (63 degrees): a texel there spans 1 + tan^2 = 5 times its width at
 * the axis along the radial direction; wider views stay in the grid. */
#define LC_LOCALMAP_MAX_TAN 2.0f

/* ------------------------------------------------------------- growable */

/* One change of the extinction rate along a texel ray. */
typedef struct Event {
  double t, drate;
} Event;

/* A texel's nodes before simplification, and its events. */
typedef struct TexelWork {
  Event *ev;
  size_t nev, cap_ev;
  double *t, *tau;
  double *S; /* 3 per node */
  size_t nn, cap_n;
} TexelWork;

/* A row's nodes kept (its texels' lists in order; S 3 per node), and
 * where rows_gather puts them. */
typedef struct SunRow {
  float *s, *tau, *S;
  size_t n, cap;
  uint32_t *count; /* per texel of the row */
  int sch;         /* the S channels its nodes need (row_channels) */
  int failed;
  size_t at;       /* its first node's index in the map (rows_gather) */
} SunRow;

/* The build's state for one map (job->sunmap). */
typedef struct SunMapBuild {
  SunMap *m;
  SunRow *rows;
  float bmin[3], bmax[3]; /* the clouds' bounds */
  float s_lo, tmax;       /* the texel rays start at depth s_lo, run tmax */
  int div;                /* depth cells per ShadStep */
  double vol;             /* the bounds' volume (a sun's cells: vol / (dx^2 h)) */
  double path;            /* a lamp's texel ray's length in the bounds at most */
  float cone_b, cone_r;   /* a sharp Spot's cone's radius on the plane; texels
                           * farther out than cone_r are left empty */
} SunMapBuild;

static int grow(void **p, size_t *cap, size_t need, size_t size)
{
  if (need <= *cap) return 1;
  size_t c = *cap ? *cap : 64;
  while (c < need) c *= 2;
  void *q = realloc(*p, c * size);
  if (!q) return 0;
  *p = q;
  *cap = c;
  return 1;
}

/* grow's for three arrays of one count: a and b of elements of `size`
 * bytes, c of three of them per element (a node's t, tau and S). */
static int grow3(void **a, void **b, void **c, size_t *cap, size_t need, size_t size)
{
  const size_t cap0 = *cap;
  if (!grow(a, cap, need, size)) return 0;
  if (*cap == cap0) return 1;
  void *nb = realloc(*b, *cap * size);
  if (nb) *b = nb;
  void *nc = realloc(*c, *cap * 3 * size);
  if (nc) *c = nc;
  return nb && nc;
}

static int push_event(TexelWork *w, double t, double drate)
{
  if (!grow((void **)&w->ev, &w->cap_ev, w->nev + 1, sizeof(Event))) return 0;
  w->ev[w->nev++] = (Event){t, drate};
  return 1;
}

static int cmp_event(const void *a, const void *b)
{
  const Event *x = a, *y = b;
  if (x->t != y->t) return x->t < y->t ? -1 : 1;
  return x->drate < y->drate ? -1 : (x->drate > y->drate ? 1 : 0);
}

/* The events in cmp_event's order.  A texel ray's come nearly sorted (a
 * cloud's cells in order, an end and the next start at the same t in the
 * wrong drate order, the box's two rate-0 events last): an insertion sort
 * moves each only a few places, linear in the events, where qsort was a
 * fifth of demo_dust's Spot-map build (callgrind).  It gives up after
 * LC_SUNMAP_SORT_MOVES moves an event (several clouds' intervals
 * interleaved) and leaves the rest to qsort: the same order either way, as
 * events cmp_event calls equal are equal. */
static void events_sort(Event *ev, size_t n)
{
  size_t moves = 0;
  for (size_t i = 1; i < n; i++) {
    const Event e = ev[i];
    size_t j = i;
    for (; j > 0 && cmp_event(&ev[j - 1], &e) > 0; j--) ev[j] = ev[j - 1];
    ev[j] = e;
    moves += i - j;
    if (moves > LC_SUNMAP_SORT_MOVES * n) {
      qsort(ev, n, sizeof(Event), cmp_event);
      return;
    }
  }
}

/* ---------------------------------------------------------------- frame */

/* m->l = l and the texels' axes m->e across it. */
static void frame_axes(SunMap *m, const float l[3])
{
  int a = 0;
  for (int k = 1; k < 3; k++) {
    if (fabsf(l[k]) < fabsf(l[a])) a = k;
  }
  float ax[3] = {0.0f, 0.0f, 0.0f}, e0[3];
  ax[a] = 1.0f;
  e0[0] = l[1] * ax[2] - l[2] * ax[1];
  e0[1] = l[2] * ax[0] - l[0] * ax[2];
  e0[2] = l[0] * ax[1] - l[1] * ax[0];
  const float len = sqrtf(e0[0] * e0[0] + e0[1] * e0[1] + e0[2] * e0[2]);
  for (int k = 0; k < 3; k++) {
    m->l[k] = l[k];
    m->e[0][k] = e0[k] / len;
  }
  m->e[1][0] = l[1] * m->e[0][2] - l[2] * m->e[0][1];
  m->e[1][1] = l[2] * m->e[0][0] - l[0] * m->e[0][2];
  m->e[1][2] = l[0] * m->e[0][1] - l[1] * m->e[0][0];
}

/* m's light frame for direction l over the box bmin..bmax: the axes across
 * the light, the origin at the box's centre; r_lo / r_hi the box's
 * projected bounds (u_0, u_1, depth s). */
static void sunmap_frame(SunMap *m, const float l[3], const float bmin[3], const float bmax[3],
                         float r_lo[3], float r_hi[3])
{
  frame_axes(m, l);
  m->zc = 0.0f;
  for (int k = 0; k < 3; k++) m->C[k] = 0.5f * (bmin[k] + bmax[k]);
  for (int q = 0; q < 3; q++) {
    r_lo[q] = INFINITY;
    r_hi[q] = -INFINITY;
  }
  for (int corner = 0; corner < 8; corner++) {
    float r[3];
    for (int k = 0; k < 3; k++) r[k] = ((corner >> k) & 1 ? bmax[k] : bmin[k]) - m->C[k];
    const float p[3] = {r[0] * m->e[0][0] + r[1] * m->e[0][1] + r[2] * m->e[0][2],
                        r[0] * m->e[1][0] + r[1] * m->e[1][1] + r[2] * m->e[1][2],
                        -(r[0] * l[0] + r[1] * l[1] + r[2] * l[2])};
    for (int q = 0; q < 3; q++) {
      r_lo[q] = fminf(r_lo[q], p[q]);
      r_hi[q] = fmaxf(r_hi[q], p[q]);
    }
  }
}

/* Whether offset r from a lamp lies within LC_LOCALMAP_MAX_TAN of axis w
 * (z = r . w > 0, |r|^2 <= (1 + tan^2) z^2); its z into *r_z. */
static int within_view(const float r[3], const float w[3], float *r_z)
{
  *r_z = r[0] * w[0] + r[1] * w[1] + r[2] * w[2];
  const float d2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
  return *r_z > 0.0f && d2 <= (1.0f + LC_LOCALMAP_MAX_TAN * LC_LOCALMAP_MAX_TAN) * *r_z * *r_z;
}

/* m's perspective frame from the lamp point P over the box bmin..bmax
 * (SunMap.zc): the axis w (unit, away from P) given, else toward the box's
 * centre, the texel plane at the centre's distance; r_lo / r_hi the box's
 * corners' projected bounds (u_0, u_1, and distance 0 .. the farthest),
 * clipped to the cone |u| <= cone_tan zc when cone_tan > 0 (a Spot lights
 * nothing outside it; the cone alone bounds them when the box reaches behind
 * P).  Returns 0 when the texels would cover more than LC_LOCALMAP_MAX_TAN
 * around w. */
static int persp_frame(SunMap *m, const float P[3], const float *axis, float cone_tan,
                       const float bmin[3], const float bmax[3], float r_lo[3], float r_hi[3])
{
  float w[3], dc = 0.0f, ext = 0.0f;
  for (int k = 0; k < 3; k++) {
    w[k] = 0.5f * (bmin[k] + bmax[k]) - P[k];
    dc += w[k] * w[k];
    ext = fmaxf(ext, bmax[k] - bmin[k]);
  }
  dc = sqrtf(dc);
  if (!(dc > 0.0f) && !axis) return 0;
  for (int k = 0; k < 3; k++) w[k] = axis ? axis[k] : w[k] / dc;
  const float l[3] = {-w[0], -w[1], -w[2]};
  frame_axes(m, l);
  memcpy(m->C, P, sizeof(m->C));
  m->zc = dc > 0.0f ? dc : (ext > 0.0f ? ext : 1.0f);
  int front = 1;
  r_lo[0] = r_lo[1] = INFINITY;
  r_hi[0] = r_hi[1] = -INFINITY;
  r_lo[2] = r_hi[2] = 0.0f;
  for (int corner = 0; corner < 8; corner++) {
    float r[3], z;
    for (int k = 0; k < 3; k++) r[k] = ((corner >> k) & 1 ? bmax[k] : bmin[k]) - P[k];
    r_hi[2] = fmaxf(r_hi[2], sqrtf(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]));
    if (!within_view(r, w, &z)) {
      front = 0;
      continue;
    }
    for (int q = 0; q < 2; q++) {
      const float u = (r[0] * m->e[q][0] + r[1] * m->e[q][1] + r[2] * m->e[q][2]) * (m->zc / z);
      r_lo[q] = fminf(r_lo[q], u);
      r_hi[q] = fmaxf(r_hi[q], u);
    }
  }
  if (!(cone_tan > 0.0f && cone_tan <= LC_LOCALMAP_MAX_TAN)) return front;
  const float b = cone_tan * m->zc;
  for (int q = 0; q < 2; q++) {
    r_lo[q] = front ? fmaxf(r_lo[q], -b) : -b;
    r_hi[q] = front ? fminf(r_hi[q], b) : b;
    if (r_lo[q] > r_hi[q]) r_lo[q] = r_hi[q] = fminf(fmaxf(r_lo[q], -b), b); /* unlit */
  }
  return 1;
}

int lc_localmap_fits(const float (*pts)[3], int npts, const float *axis, float cone_tan,
                     const float bmin[3], const float bmax[3])
{
  for (int s = 0; s < npts; s++) {
    SunMap m;
    float lo[3], hi[3];
    if (!persp_frame(&m, pts[s], axis, cone_tan, bmin, bmax, lo, hi)) return 0;
  }
  return npts > 0;
}

/* The texels of spacing dx over the projected bounds lo..hi. */
static void sunmap_texels(SunMap *m, const float lo[3], const float hi[3], float dx)
{
  m->dx = dx;
  m->inv_dx = 1.0f / dx;
  for (int q = 0; q < 2; q++) {
    m->n[q] = (int)ceilf((hi[q] - lo[q]) / dx) + 1 + 2 * LC_SUNMAP_MARGIN_TEXELS;
    m->u0[q] = 0.5f * (lo[q] + hi[q]) - 0.5f * dx * (float)(m->n[q] - 1);
  }
}

/* The depth cells of a map of spacing dx over a box of volume vol, cells
 * h long: every texel ray's cells through the box (vol / (dx^2 h)). */
static double sunmap_cells(double vol, float dx, double h)
{
  return vol / ((double)dx * dx * h);
}

/* The memory a map of spacing dx over the box takes at most, before its
 * nodes are simplified: its cells and two nodes a texel more, in bytes. */
static double sunmap_estimate(const SunMap *m, double cells, int casters)
{
  const double texels = (double)m->n[0] * (double)m->n[1];
  const double nodes = cells + 2.0 * texels;
  return texels * sizeof(uint32_t) + nodes * sizeof(float) * (2.0 + (casters ? 3.0 : 0.0));
}

/* -------------------------------------------------------------- the ray */

static int pass_all(const RayHit *h, void *user) { return 0; }

/* The distinct clouds whose boundaries the hits cross, into cl (at most
 * LC_SUNMAP_RAY_CLOUDS); returns their count. */
static int ray_clouds(const RE_Render *re, const RayHit *hits, int nh, int *cl)
{
  int n = 0;
  for (int h = 0; h < nh; h++) {
    if (!cloud_is_boundary(re, &hits[h])) continue;
    const int c = re->clouds->object_cloud[hits[h].object];
    int seen = 0;
    for (int k = 0; k < n && !seen; k++) seen = cl[k] == c;
    if (!seen && n < LC_SUNMAP_RAY_CLOUDS) cl[n++] = c;
  }
  return n;
}

/* A cell's end a + h, at most tb (fmin of finite values, inline: the
 * library call was 2 % of a Spot-map build). */
static inline double cell_end(double a, double h, double tb)
{
  return a + h < tb ? a + h : tb;
}

/* The extinction along o + t d over [ta, tb] of cloud c as events: ShadStep
 * cells from ta, each at its midpoint's extinction (a homogeneous medium:
 * one cell).  0 when out of memory. */
static int interval_events(ShadeInput *shi, TexelWork *w, int c, const float o[3],
                           const float d[3], double ta, double tb, int div)
{
  const MaterialRen *mr = cloud_material(shi->re, c);
  if (!(mr->ma->shad_density > 0.0f) || !(tb > ta)) return 1;
  const double h = mr->stack ? (double)mr->shad_step / div : tb - ta;
  const double od[3] = {o[0], o[1], o[2]}, dd[3] = {d[0], d[1], d[2]};
  const long cells = (long)ceil((tb - ta) / h);
  double t[LC_SUNMAP_CHUNK];
  float sig[LC_SUNMAP_CHUNK];
  for (long k0 = 0; k0 < cells; k0 += LC_SUNMAP_CHUNK) {
    const int n = cells - k0 < LC_SUNMAP_CHUNK ? (int)(cells - k0) : LC_SUNMAP_CHUNK;
    for (int k = 0; k < n; k++) {
      const double a = ta + (double)(k0 + k) * h, b = cell_end(a, h, tb);
      t[k] = 0.5 * (a + b);
    }
    medium_shadow_extinction_line(shi, c, mr, od, dd, t, n, sig);
    for (int k = 0; k < n; k++) {
      const double a = ta + (double)(k0 + k) * h, b = cell_end(a, h, tb);
      if (!push_event(w, a, sig[k]) || !push_event(w, b, -(double)sig[k])) return 0;
    }
  }
  return 1;
}

/* The events of the texel ray o + t d, t in [0, tmax]: every cloud's
 * intervals, and rate-0 events where the ray enters and leaves the clouds'
 * box when surfaces cast shadows (the texel then has S even off the
 * clouds).  0 when out of memory. */
static int ray_events(ShadeInput *shi, const Job *job, const SunMapBuild *b, TexelWork *w,
                      const float o[3], const float d[3])
{
  const RE_Render *re = job->re;
  RayHit hits[RAY_MAX_HITS];
  const int nh = ray_facelist(re->tracer, o, d, 0.0f, b->tmax, pass_all, NULL, hits, NULL);
  int cl[LC_SUNMAP_RAY_CLOUDS];
  const int ncl = ray_clouds(re, hits, nh, cl);
  float iv[2 * LC_MAX_INTERVALS];
  for (int k = 0; k < ncl; k++) {
    const int niv = lc_line_intervals(re, cl[k], hits, nh, o, d, b->tmax, iv);
    for (int q = 0; q < niv; q++) {
      const double ta = fmax(0.0, iv[2 * q]), tb = fmin((double)b->tmax, iv[2 * q + 1]);
      if (!interval_events(shi, w, cl[k], o, d, ta, tb, b->div)) return 0;
    }
  }
  if (w->nev == 0 || !job->lc->any_casters) return 1;
  double t0 = 0.0, t1 = b->tmax; /* the box's slab crossings */
  for (int a = 0; a < 3; a++) {
    if (d[a] == 0.0f) continue;
    const double ta = (b->bmin[a] - o[a]) / (double)d[a], tb = (b->bmax[a] - o[a]) / (double)d[a];
    t0 = fmax(t0, fmin(ta, tb));
    t1 = fmin(t1, fmax(ta, tb));
  }
  if (t1 > t0) return push_event(w, t0, 0.0) && push_event(w, t1, 0.0);
  return 1;
}

/* Node (t, tau) appended to w's nodes.  0 when out of memory. */
static inline int node_push(TexelWork *w, double t, double tau)
{
  if (!grow3((void **)&w->t, (void **)&w->tau, (void **)&w->S, &w->cap_n, w->nn + 1,
             sizeof(double)))
    return 0;
  w->t[w->nn] = t;
  w->tau[w->nn] = tau;
  w->nn++;
  return 1;
}

/* The events summed into nodes (t, tau): a node at every distinct t, tau
 * accumulated in double between them.  0 when out of memory. */
static int events_to_nodes(TexelWork *w)
{
  int sorted = 1; /* one cloud's cells come in order */
  for (size_t e = 1; e < w->nev && sorted; e++) sorted = w->ev[e - 1].t <= w->ev[e].t;
  if (!sorted) events_sort(w->ev, w->nev);
  w->nn = 0;
  double rate = 0.0, tau = 0.0;
  for (size_t e = 0; e < w->nev;) {
    const double t = w->ev[e].t;
    if (w->nn > 0) {
      const double t0 = w->t[w->nn - 1], tau0 = tau;
      tau += rate * (t - t0);
      /* the segment reaches the clamp inside: a node where it does, so that
       * the clamp does not spread the rise over the segment (a homogeneous
       * cloud's one cell a line at Density 1e8: tau 100 across the cloud
       * where it is 100 within 1e-6 of the face) */
      if (tau0 < (double)LC_SUNMAP_TAU_MAX && tau > (double)LC_SUNMAP_TAU_MAX) {
        const double tc = t0 + ((double)LC_SUNMAP_TAU_MAX - tau0) / rate;
        if (tc > t0 && tc < t && !node_push(w, tc, (double)LC_SUNMAP_TAU_MAX)) return 0;
      }
    }
    for (; e < w->nev && w->ev[e].t == t; e++) rate += w->ev[e].drate;
    if (!node_push(w, t, tau < (double)LC_SUNMAP_TAU_MAX ? tau : (double)LC_SUNMAP_TAU_MAX))
      return 0;
  }
  return 1;
}

/* The spans [t0, t1] of the line o + t d inside the casters' boxes it
 * crosses (lc->caster_lo / hi, already padded), into span; returns their
 * count, -1 when the cache keeps no boxes (a segment then always needs its
 * ray).  A segment of the line between two nodes crosses a caster only if
 * it overlaps one of these spans: the exact form of
 * lc_segment_near_caster's test of the segment's bounds, and per texel ray
 * a slab test a box instead of a bounds test a box at every node (a tenth
 * of demo_dust's Spot-map build, callgrind). */
static int caster_spans(const LightCache *lc, const float o[3], const float d[3],
                        double (*span)[2])
{
  if (lc->ncaster_box < 0) return -1;
  int n = 0;
  for (int q = 0; q < lc->ncaster_box; q++) {
    double t0 = -INFINITY, t1 = INFINITY;
    for (int a = 0; a < 3 && t0 <= t1; a++) {
      const double lo = lc->caster_lo[q][a], hi = lc->caster_hi[q][a];
      if (d[a] == 0.0f) {
        if (o[a] < lo || o[a] > hi) t0 = INFINITY;
        continue;
      }
      const double ta = (lo - o[a]) / (double)d[a], tb = (hi - o[a]) / (double)d[a];
      t0 = fmax(t0, ta < tb ? ta : tb);
      t1 = fmin(t1, ta < tb ? tb : ta);
    }
    if (t0 <= t1) {
      span[n][0] = t0;
      span[n][1] = t1;
      n++;
    }
  }
  return n;
}

/* Whether [ta, tb] overlaps one of the n spans (n < 0: always). */
static int spans_overlap(const double (*span)[2], int n, double ta, double tb)
{
  if (n < 0) return 1;
  for (int q = 0; q < n; q++) {
    if (ta <= span[q][1] && tb >= span[q][0]) return 1;
  }
  return 0;
}

/* The surfaces' transmittance at the nodes of the ray o + t d: a full
 * surface ray toward the light from the first (to the sun, or to a lamp's
 * point o), then the segment from each node back to the one before where it
 * crosses a caster's box (caster_spans). */
static void nodes_surfaces(ShadeInput *shi, const Job *job, const SunMap *m, TexelWork *w,
                           const float o[3], const float d[3])
{
  const LightCache *lc = job->lc;
  const float ld[3] = {-d[0], -d[1], -d[2]}; /* toward the light */
  double span[LC_MAX_CASTER_BOXES][2];
  const int nspan = lc->any_casters && lc->casters_inside ? caster_spans(lc, o, d, span) : 0;
  for (size_t k = 0; k < w->nn; k++) {
    double *S = &w->S[3 * k];
    S[0] = S[1] = S[2] = 1.0;
    if (!lc->any_casters) continue;
    const float tk = (float)w->t[k];
    const float p[3] = {o[0] + tk * d[0], o[1] + tk * d[1], o[2] + tk * d[2]};
    if (k == 0) {
      float s0[3];
      const float tmax = m->zc > 0.0f ? tk * (1.0f - SHADOW_BIAS_REL) : SHADOW_SUN_TMAX;
      lc_surface_trans(shi, job, p, ld, tmax, s0);
      for (int c = 0; c < 3; c++) S[c] = s0[c];
      continue;
    }
    const float h = (float)(w->t[k] - w->t[k - 1]);
    for (int c = 0; c < 3; c++) S[c] = S[c - 3];
    if (lc->casters_inside && spans_overlap((const double(*)[2])span, nspan, w->t[k - 1], w->t[k])) {
      float st[3];
      lc_surface_trans(shi, job, p, ld, h, st);
      for (int c = 0; c < 3; c++) S[c] *= st[c];
    }
  }
}

/* The slopes from anchor node a that keep node i within tol of the line in
 * channel v (stride st), narrowed into [*lo, *hi]. */
static void slope_window(const double *t, const double *v, size_t st, size_t a, size_t i,
                         double tol, double *lo, double *hi)
{
  const double dt = t[i] - t[a];
  if (!(dt > 0.0)) return;
  const double dv = v[i * st] - v[a * st];
  /* fmax / fmin of values never NaN, inline (the libm calls: 1 % of
   * demo_clouds' frame at quarter size, callgrind) */
  const double l = (dv - tol) / dt, h = (dv + tol) / dt;
  *lo = l > *lo ? l : *lo;
  *hi = h < *hi ? h : *hi;
}

/* Whether the slope from node a to node e lies in [lo, hi]. */
static int slope_in(const double *t, const double *v, size_t st, size_t a, size_t e, double lo,
                    double hi)
{
  const double dt = t[e] - t[a];
  if (!(dt > 0.0)) return 1;
  const double k = (v[e * st] - v[a * st]) / dt;
  return k >= lo && k <= hi;
}
/* Node k of w appended to row r. */
static int row_push(SunRow *r, const TexelWork *w, size_t k, float s_lo)
{
  if (!grow3((void **)&r->s, (void **)&r->tau, (void **)&r->S, &r->cap, r->n + 1, sizeof(float)))
    return 0;
  r->s[r->n] = s_lo + (float)w->t[k];
  r->tau[r->n] = (float)w->tau[k];
  for (int c = 0; c < 3; c++) r->S[3 * r->n + c] = (float)w->S[3 * k + c];
  r->n++;
  return 1;
}

/* The end of the longest span from anchor a whose inner nodes lie within
 * the tolerances of the line from a to its end (tau, and S's channels when
 * surfaces shadow): each inner node narrows the window of slopes the line
 * may take, so the test is linear in the span. */
static size_t span_end(const TexelWork *w, const double *S, int sch, size_t a)
{
  double lo[4] = {-INFINITY, -INFINITY, -INFINITY, -INFINITY};
  double hi[4] = {INFINITY, INFINITY, INFINITY, INFINITY};
  size_t e = a + 1;
  for (; e + 1 < w->nn && e + 1 - a <= LC_SUNMAP_SPAN_MAX; e++) {
    /* node e becomes inner: its window, then whether e + 1 may end the span */
    slope_window(w->t, w->tau, 1, a, e, LC_SUNMAP_TAU_TOL, &lo[0], &hi[0]);
    int fits = slope_in(w->t, w->tau, 1, a, e + 1, lo[0], hi[0]);
    for (int c = 0; c < sch; c++) {
      slope_window(w->t, S + c, 3, a, e, LC_SUNMAP_S_TOL, &lo[1 + c], &hi[1 + c]);
      fits &= slope_in(w->t, S + c, 3, a, e + 1, lo[1 + c], hi[1 + c]);
    }
    if (!fits) break;
  }
  return e;
}

/* w's nodes simplified into row r (the first and last kept, and each node
 * a longer line would miss); returns the count kept, -1 when out of
 * memory.  S (3 per node, double) is w's S, sch 0 when it is 1 at all. */
static long simplify_into(SunRow *r, const TexelWork *w, const double *S, int sch, float s_lo)
{
  if (w->nn == 0) return 0;
  long kept = 0;
  size_t a = 0;
  if (!row_push(r, w, 0, s_lo)) return -1;
  kept++;
  while (a + 1 < w->nn) {
    const size_t e = span_end(w, S, sch, a);
    if (!row_push(r, w, e, s_lo)) return -1;
    kept++;
    a = e;
  }
  return kept;
}

/* Texel (u, v)'s ray o + t d of map b->m (d unit): a sun's along -l from
 * depth s_lo, a lamp's from its point through the texel's point on the
 * plane zc away. */
static void texel_ray(const SunMapBuild *b, float u, float v, float o[3], float d[3])
{
  const SunMap *m = b->m;
  if (m->zc > 0.0f) {
    float len = 0.0f;
    for (int k = 0; k < 3; k++) {
      o[k] = m->C[k];
      d[k] = -m->zc * m->l[k] + u * m->e[0][k] + v * m->e[1][k];
      len += d[k] * d[k];
    }
    len = sqrtf(len);
    for (int k = 0; k < 3; k++) d[k] /= len;
    return;
  }
  for (int k = 0; k < 3; k++) {
    o[k] = m->C[k] + u * m->e[0][k] + v * m->e[1][k] - b->s_lo * m->l[k];
    d[k] = -m->l[k];
  }
}

/* The S channels row r's nodes need: 0 when S = 1 at all, 1 when grey, 3
 * (a map needs the most any row needs). */
static int row_channels(const SunRow *r)
{
  int ch = 0;
  for (size_t k = 0; k < r->n; k++) {
    const float *S = &r->S[3 * k];
    if (S[0] != S[1] || S[0] != S[2]) return 3;
    if (S[0] != 1.0f) ch = 1;
  }
  return ch;
}

/* Row j of the current map's texels: each texel's ray built, simplified and
 * appended to the row's nodes. */
static void sunmap_row(Job *job, ShadeInput *shi, int j)
{
  const SunMapBuild *b = job->sunmap;
  const SunMap *m = b->m;
  /* the row is built in a copy and stored at the end: the rows lie side by
   * side, and the two threads' rows j and j + 1 shared a cache line that
   * every node's push wrote (3 % of demo_clouds' build, tools/pair_times) */
  SunRow row = b->rows[j], *r = &row;
  TexelWork w;
  memset(&w, 0, sizeof(w));
  const float v = m->u0[1] + m->dx * (float)j;
  for (int i = 0; i < m->n[0] && !r->failed; i++) {
    const float u = m->u0[0] + m->dx * (float)i;
    if (b->cone_r > 0.0f && u * u + v * v > b->cone_r * b->cone_r) {
      r->count[i] = 0; /* outside a sharp Spot's cone: never read */
      continue;
    }
    float o[3], d[3];
    texel_ray(b, u, v, o, d);
    w.nev = 0;
    w.nn = 0;
    if (!ray_events(shi, job, b, &w, o, d) || !events_to_nodes(&w)) {
      r->failed = 1;
      break;
    }
    nodes_surfaces(shi, job, m, &w, o, d);
    shi->stats.light_cache_steps += w.nn;
    const long kept = simplify_into(r, &w, w.S, job->lc->any_casters ? 3 : 0, b->s_lo);
    if (kept < 0) r->failed = 1;
    else r->count[i] = (uint32_t)kept;
  }
  r->sch = row_channels(r);
  b->rows[j] = row;
  free(w.ev);
  free(w.t);
  free(w.tau);
  free(w.S);
}

/* ---------------------------------------------------------------- build */

/* Row j's nodes into the current map's arrays from its offset (a task of
 * rows_gather), its row buffers freed. */
static void gather_row(Job *job, ShadeInput *shi, int j)
{
  const SunMapBuild *b = job->sunmap;
  SunMap *m = b->m;
  SunRow *r = &b->rows[j];
  const size_t at = r->at;
  for (size_t k = 0; k < r->n; k++) {
    m->st[2 * (at + k)] = r->s[k];
    m->st[2 * (at + k) + 1] = r->tau[k];
  }
  for (size_t k = 0; k < r->n && m->sch; k++) {
    for (int c = 0; c < m->sch; c++) m->S[(at + k) * (size_t)m->sch + c] = r->S[3 * k + c];
  }
  size_t node = at, t = (size_t)j * (size_t)m->n[0];
  for (int i = 0; i < m->n[0]; i++, t++) {
    m->start[t] = (uint32_t)node;
    node += r->count[i];
  }
  free(r->s);
  free(r->tau);
  free(r->S);
  r->s = r->tau = r->S = NULL;
}

/* The rows' nodes gathered into map b->m's arrays, in row order, the rows
 * copied on the workers (gather_row: a serial copy was 6 % of demo_clouds'
 * build).  0 when out of memory (or more nodes than the texel table
 * indexes); when the job stops meanwhile, the map is left part filled for
 * the caller to free. */
static int rows_gather(Job *job, Worker *workers, int threads, SunMapBuild *b)
{
  SunMap *m = b->m;
  SunRow *rows = b->rows;
  const size_t texels = (size_t)m->n[0] * (size_t)m->n[1];
  size_t total = 0;
  m->sch = 0;
  for (int j = 0; j < m->n[1]; j++) {
    rows[j].at = total;
    total += rows[j].n;
    if (rows[j].sch > m->sch) m->sch = rows[j].sch;
  }
  if (total >= UINT32_MAX) return 0;
  m->nodes = total;
  m->start = malloc((texels + 1) * sizeof(uint32_t));
  m->st = malloc((total + 1) * 2 * sizeof(float)); /* s, tau interleaved */
  m->S = m->sch ? malloc((total + 1) * (size_t)m->sch * sizeof(float)) : NULL;
  if (!m->start || !m->st || (m->sch && !m->S)) return 0;
  job->run(job, workers, threads, gather_row, m->n[1]); /* nothing once stopped */
  m->start[texels] = (uint32_t)total;
  return 1;
}

static void rows_free(SunRow *rows, int n)
{
  for (int j = 0; j < n && rows; j++) {
    free(rows[j].s);
    free(rows[j].tau);
    free(rows[j].S);
    free(rows[j].count);
  }
  free(rows);
}

/* Map m's texel rays by job->run, gathered.  0 when out of memory. */
static int sunmap_fill(Job *job, Worker *workers, int threads, SunMapBuild *b)
{
  SunMap *m = b->m;
  b->rows = calloc((size_t)m->n[1], sizeof(SunRow));
  int ok = b->rows != NULL;
  for (int j = 0; ok && j < m->n[1]; j++) {
    b->rows[j].count = calloc((size_t)m->n[0], sizeof(uint32_t));
    ok = b->rows[j].count != NULL;
  }
  if (ok) {
    job->sunmap = b;
    job->run(job, workers, threads, sunmap_row, m->n[1]);
    for (int j = 0; j < m->n[1]; j++) ok &= !b->rows[j].failed;
    if (ok && !lc_job_stopped(job)) ok = rows_gather(job, workers, threads, b);
    job->sunmap = NULL;
  }
  rows_free(b->rows, m->n[1]);
  b->rows = NULL;
  return ok;
}

/* Whether a cloud's medium is textured (else each interval is one cell). */
static int clouds_textured(const RE_Render *re)
{
  for (int c = 0; c < re->clouds->totcloud; c++) {
    if (cloud_material(re, c)->stack) return 1;
  }
  return 0;
}

/* The clouds' smallest ShadStep (the texel spacing's unit). */
static float clouds_shad_step(const RE_Render *re)
{
  float h = INFINITY;
  for (int c = 0; c < re->clouds->totcloud; c++) h = fminf(h, cloud_material(re, c)->shad_step);
  return isfinite(h) && h > 0.0f ? h : 1.0f;
}

/* The length of a lamp's texel rays (map b->m as laid out) inside the
 * clouds' bounds, summed over the texels a sharp Spot's cone keeps
 * (sunmap_row): their depth cells are this over the cell's length.  The
 * bound of the whole box (the bounds' volume, or every texel's longest
 * path) overcounts a cone that leaves out part of the box (demo_dust: 1.8
 * times). */
static double persp_path(const SunMapBuild *b)
{
  const SunMap *m = b->m;
  double sum = 0.0;
  for (int j = 0; j < m->n[1]; j++) {
    const float v = m->u0[1] + m->dx * (float)j;
    for (int i = 0; i < m->n[0]; i++) {
      const float u = m->u0[0] + m->dx * (float)i;
      if (b->cone_r > 0.0f && u * u + v * v > b->cone_r * b->cone_r) continue;
      float o[3], d[3];
      texel_ray(b, u, v, o, d);
      double t0 = 0.0, t1 = INFINITY;
      for (int a = 0; a < 3; a++) {
        if (d[a] == 0.0f) {
          if (o[a] < b->bmin[a] || o[a] > b->bmax[a]) t1 = -1.0;
          continue;
        }
        const double ta = (b->bmin[a] - o[a]) / (double)d[a], tb = (b->bmax[a] - o[a]) / (double)d[a];
        t0 = fmax(t0, ta < tb ? ta : tb);
        t1 = fmin(t1, ta < tb ? tb : ta);
      }
      if (t1 > t0) sum += t1 - t0;
    }
  }
  return sum;
}

/* The texels and depth cells of map b->m over the projected bounds lo..hi:
 * from the finest (spacing dx0, LC_SUNMAP_DEPTH_DIV cells a ShadStep h)
 * coarsened until the ndir maps' cells fit budget cells and their memory
 * avail_bytes.  Returns the spacing. */
static float sunmap_layout(SunMapBuild *b, const float lo[3], const float hi[3], float dx0,
                           float h, int ndir, double budget, double avail_bytes, int casters,
                           int textured, int *r_mem_limited)
{
  float dx = dx0;
  *r_mem_limited = 0;
  b->div = LC_SUNMAP_DEPTH_DIV;
  for (;;) {
    sunmap_texels(b->m, lo, hi, dx);
    if (b->cone_b > 0.0f) b->cone_r = b->cone_b + LC_LOCALMAP_CONE_MARGIN * dx;
    const double texels = (double)b->m->n[0] * (double)b->m->n[1];
    /* homogeneous clouds: a cell per interval; a lamp's rays as a sun's
     * (their spacing dx at the bounds' centre, closer before it, wider
     * after), at most each its whole path through the bounds */
    const double hc = (double)h / b->div;
    double cells = textured ? sunmap_cells(b->vol, dx, hc) : 4.0 * texels;
    if (textured && b->m->zc > 0.0f) cells = fmin(cells, persp_path(b) / hc + texels);
    const int fits_mem = sunmap_estimate(b->m, cells, casters) * ndir <= avail_bytes;
    if (cells * ndir <= budget && fits_mem) break;
    if (fits_mem && b->div > 1) b->div /= 2;
    else dx *= LC_SUNMAP_GROW;
    *r_mem_limited |= !fits_mem;
  }
  b->s_lo = b->m->zc > 0.0f ? 0.0f : lo[2] - dx; /* a lamp's rays: from its point */
  b->tmax = hi[2] - lo[2] + 2.0f * dx;
  return dx;
}

/* Whether the memory bound made map b's layout (spacing dx) coarser than
 * the cells' budget alone would: sunmap_layout's search again, on copies,
 * without the bound.  The bound is tested at every step of the search, and
 * fails on the first steps of a big map whose budget then coarsens it as far
 * (demo_clouds: the same 443 x 650 texels at 512 MB as without a bound, and
 * a warning that said they were widened). */
static int layout_mem_widened(const SunMapBuild *b, const float lo[3], const float hi[3],
                              float dx0, float h, int ndir, double budget, int casters,
                              int textured, float dx)
{
  SunMapBuild free_b = *b;
  SunMap free_m = *b->m;
  free_b.m = &free_m;
  int limited;
  const float dx_free = sunmap_layout(&free_b, lo, hi, dx0, h, ndir, budget, INFINITY, casters,
                                      textured, &limited);
  return dx > dx_free;
}

/* The maps of one lamp: a sun's directions v[0..n-1] (parallel), or a
 * lamp's points (perspective, with its axis and cone as persp_frame's). */
typedef struct MapSet {
  const float (*v)[3];
  int n, persp;
  const float *axis;
  float cone_tan;
} MapSet;

/* Map s of set's frame over b's bounds (sunmap_frame or persp_frame). */
static int map_frame(SunMapBuild *b, const MapSet *set, int s, float lo[3], float hi[3])
{
  if (!set->persp) {
    sunmap_frame(b->m, set->v[s], b->bmin, b->bmax, lo, hi);
    return 1;
  }
  return persp_frame(b->m, set->v[s], set->axis, set->cone_tan, b->bmin, b->bmax, lo, hi);
}

/* job->lc->sun[job->lamp]: set's maps over the clouds' bounds, each laid
 * out (sunmap_layout) and filled.  0 when out of memory. */
static int maps_build(Job *job, Worker *workers, int threads, const MapSet *set,
                      const float bmin[3], const float bmax[3], double avail_bytes)
{
  RE_Render *re = job->re;
  const int ndir = set->n;
  SunLamp *sl = calloc(1, sizeof(SunLamp));
  if (!sl) return 0;
  job->lc->sun[job->lamp] = sl;
  sl->maps = calloc((size_t)ndir, sizeof(SunMap));
  if (!sl->maps) return 0;
  sl->ndir = ndir;
  const float h = clouds_shad_step(re);
  const float res = (float)(re->rs->light_cache_resolution > 2 ? re->rs->light_cache_resolution : 2);
  const float dx0 = h * LC_SUNMAP_TEXEL_STEPS * LC_SUNMAP_REF_RES / res;
  const double budget = LC_SUNMAP_CELLS_PER_NODE * (double)res * res * res;
  double vol = 1.0, diag = 0.0;
  for (int a = 0; a < 3; a++) {
    vol *= fmax((double)bmax[a] - bmin[a], (double)h);
    diag += ((double)bmax[a] - bmin[a]) * ((double)bmax[a] - bmin[a]);
  }
  for (int s = 0; s < ndir && !lc_job_stopped(job); s++) {
    SunMapBuild b;
    memset(&b, 0, sizeof(b));
    b.m = &sl->maps[s];
    memcpy(b.bmin, bmin, sizeof(b.bmin));
    memcpy(b.bmax, bmax, sizeof(b.bmax));
    float lo[3], hi[3];
    if (!map_frame(&b, set, s, lo, hi)) return 0; /* lc_localmap_fits said it would */
    b.vol = vol;
    if (set->persp && set->axis && set->cone_tan > 0.0f && set->cone_tan <= LC_LOCALMAP_MAX_TAN)
      b.cone_b = set->cone_tan * b.m->zc;
    b.path = fmin(sqrt(diag), (double)hi[2]) + (double)h;
    int mem_limited;
    /* no coarser than LC_SUNMAP_AREA_DIV texels to a cell of a grid of
     * resolution^2 cells over the projected area */
    const float dxa = sqrtf(fmaxf((hi[0] - lo[0]) * (hi[1] - lo[1]), 1e-12f)) /
                      ((res - 1.0f) * (set->persp ? LC_LOCALMAP_AREA_DIV : LC_SUNMAP_AREA_DIV));
    const float dx = sunmap_layout(&b, lo, hi, fminf(dx0, dxa), h, ndir, budget, avail_bytes,
                                   job->lc->any_casters, clouds_textured(re), &mem_limited);
    if (s == 0 && mem_limited && layout_mem_widened(&b, lo, hi, fminf(dx0, dxa), h, ndir, budget,
                                                     job->lc->any_casters, clouds_textured(re),
                                                     dx)) {
      scene_warning(re->scene,
                    "light cache: %s texels widened to %g to stay within light_cache_max_mb %g",
                    set->persp ? "lamp" : "sun", (double)dx, (double)re->rs->light_cache_max_mb);
    }
    if (!sunmap_fill(job, workers, threads, &b)) return 0;
  }
  return 1;
}

int lc_sunmap_build(Job *job, Worker *workers, int threads, const float (*dirs)[3], int ndir,
                    const float bmin[3], const float bmax[3], double avail_bytes)
{
  const MapSet set = {dirs, ndir, 0, NULL, 0.0f};
  return maps_build(job, workers, threads, &set, bmin, bmax, avail_bytes);
}

int lc_localmap_build(Job *job, Worker *workers, int threads, const float (*pts)[3], int npts,
                      const float *axis, float cone_tan, const float bmin[3],
                      const float bmax[3], double avail_bytes)
{
  const MapSet set = {pts, npts, 1, axis, cone_tan};
  return maps_build(job, workers, threads, &set, bmin, bmax, avail_bytes);
}

uint64_t lc_sunmap_bytes(const SunLamp *sl)
{
  uint64_t bytes = 0;
  for (int s = 0; s < sl->ndir; s++) {
    const SunMap *m = &sl->maps[s];
    bytes += ((uint64_t)m->n[0] * (uint64_t)m->n[1] + 1u) * sizeof(uint32_t);
    bytes += (uint64_t)m->nodes * sizeof(float) * (2u + (uint64_t)m->sch);
  }
  return bytes;
}

void lc_sunmap_free(SunLamp *sl)
{
  if (!sl) return;
  for (int s = 0; s < sl->ndir && sl->maps; s++) {
    free(sl->maps[s].start);
    free(sl->maps[s].st);
    free(sl->maps[s].S);
  }
  free(sl->maps);
  free(sl);
}

/* --------------------------------------------------------------- lookup */

/* Node k's depth and optical depth in m's interleaved nodes (SunMap.st). */
static inline float node_s(const float *st, uint32_t k) { return st[2 * (size_t)k]; }
static inline float node_tau(const float *st, uint32_t k) { return st[2 * (size_t)k + 1]; }

/* The node k of texel nodes b .. e - 1 (of st, their depths non-decreasing)
 * whose segment holds depth s, s_k <= s < s_k+1, given s_b < s < s_e-1:
 * one k satisfies it (the last node at or before s), so every search finds
 * the same, and the lookup's value does not depend on how.  From hint (a
 * guess: outside b .. e - 2, none) the search gallops toward s, 1, 2, 4 ...
 * nodes (a camera ray's next sample lies within a node or two of the last:
 * a sample's depth moves by at most SampStep, the nodes lie a ShadStep or
 * more apart), then bisects the bracket it found. */
static inline uint32_t node_search(const float *st, uint32_t b, uint32_t e, float s,
                                   uint32_t hint)
{
  uint32_t lo = b, hi = e - 1; /* s_lo <= s < s_hi (s_b < s at first) */
  if (hint >= lo && hint < hi) {
    if (node_s(st, hint) <= s) {
      lo = hint;
      for (uint32_t d = 1; hi - lo > d; d *= 2) {
        if (!(node_s(st, lo + d) <= s)) {
          hi = lo + d;
          break;
        }
        lo += d;
      }
    }
    else { /* hint > b, as s_b < s */
      hi = hint;
      for (uint32_t d = 1; hi - lo > d; d *= 2) {
        if (node_s(st, hi - d) <= s) {
          lo = hi - d;
          break;
        }
        hi -= d;
      }
    }
  }
  while (hi - lo > 1) {
    const uint32_t mid = (lo + hi) / 2;
    if (node_s(st, mid) <= s) lo = mid;
    else hi = mid;
  }
  return lo;
}

/* Texel [b, e) of m at depth s between nodes k and k1 (k1 = k + 1, or k
 * where f = 0) at fraction f: tau, and S (sch channels: m->sch, a constant
 * where the caller is specialised) into S. */
static inline float texel_mix(const SunMap *m, int sch, uint32_t k, float f, float *S)
{
  const uint32_t k1 = f > 0.0f ? k + 1 : k;
  for (int c = 0; c < sch; c++) {
    const float *v = &m->S[(size_t)k * sch + c], *w = &m->S[(size_t)k1 * sch + c];
    S[c] = *v + f * (*w - *v);
  }
  return node_tau(m->st, k) + f * (node_tau(m->st, k1) - node_tau(m->st, k));
}

/* Texel t of m at depth s: tau, and S (sch channels, as texel_mix's) into
 * S.  h (NULL: none) remembers texel t's node range and node (light_cache.h,
 * LightCacheTexelHint): read when it holds t, rewritten for t; when it
 * holds another, the search starts at the node as far into t's list as nb's
 * (a neighbouring texel's, just looked up) is into its own. */
static inline float texel_eval(const SunMap *m, int sch, size_t t, float s, float *S,
                               LightCacheTexelHint *h, const LightCacheTexelHint *nb)
{
  const float *st = m->st;
  uint32_t b, e, hint = UINT32_MAX;
  if (h && h->t == (uint32_t)t) {
    /* s strictly inside the segment of the node h holds (b <= k < e - 1):
     * then s_b < s < s_e-1, and k is node_search's node; the usual case */
    const uint32_t k = h->k;
    if (k + 1 < h->e && node_s(st, k) < s && s < node_s(st, k + 1))
      return texel_mix(m, sch, k, (s - node_s(st, k)) / (node_s(st, k + 1) - node_s(st, k)), S);
    b = h->b;
    e = h->e;
    hint = k;
  }
  else {
    b = m->start[t];
    e = m->start[t + 1];
    if (nb && nb->t != UINT32_MAX) hint = b + (nb->k - nb->b);
  }
  uint32_t k;
  float f;
  if (b == e) {
    if (h) *h = (LightCacheTexelHint){(uint32_t)t, b, e, b};
    for (int c = 0; c < sch; c++) S[c] = 1.0f;
    return 0.0f;
  }
  if (!(s > node_s(st, b))) {
    k = b;
    f = 0.0f;
  }
  else if (!(s < node_s(st, e - 1))) {
    k = e - 1;
    f = 0.0f;
  }
  else {
    k = node_search(st, b, e, s, hint);
    f = (s - node_s(st, k)) / (node_s(st, k + 1) - node_s(st, k));
  }
  if (h) *h = (LightCacheTexelHint){(uint32_t)t, b, e, k};
  return texel_mix(m, sch, k, f, S);
}

/* The slots of cursor cur for the quad of texel (i0, j0) of map m
 * (light_cache.h, LC_CURSOR_TEXELS), into h[0..3] in the quad's order; all
 * NULL without a cursor or where m's texels outnumber the hints' index. */
static inline void cursor_slots(const SunMap *m, LightCacheCursor *cur, int i0, int j0,
                                LightCacheTexelHint *h[4])
{
  if (!cur || (uint64_t)m->n[0] * (uint64_t)m->n[1] >= UINT32_MAX) {
    h[0] = h[1] = h[2] = h[3] = NULL;
    return;
  }
  if (cur->map != m) { /* another map's (or none yet): forgotten */
    cur->map = m;
    for (int q = 0; q < LC_CURSOR_TEXELS; q++) cur->tex[q].t = UINT32_MAX;
  }
  const int r0 = (j0 & 1) * 4, r1 = ((j0 + 1) & 1) * 4;
  h[0] = &cur->tex[r0 + (i0 & 3)];
  h[1] = &cur->tex[r0 + ((i0 + 1) & 3)];
  h[2] = &cur->tex[r1 + (i0 & 3)];
  h[3] = &cur->tex[r1 + ((i0 + 1) & 3)];
}

/* A lookup's four texels whose transmittances exp(-tau) differ by this
 * much or more do not place the medium between them: a face where the
 * optical depth rises by more than the interpolation can follow within a
 * texel (Density 1e8: the whole rise within 1e-6 of the face, the texels
 * 0.05 apart; the interpolated tau darkened the lit face to black, RMSE 0.37
 * against marching on the hard case extreme_density).  Such a lookup asks
 * for its shadow ray to be marched: 0.02 % of demo_clouds' lookups at
 * SampStep 0.1 (95 % of extreme_density's); at 0.25 it would be 4 %. */
#define LC_SPREAD_T 0.5f
/* Just under and just over ln 2 = -ln(1 - LC_SPREAD_T) = -ln LC_SPREAD_T:
 * below the first optical depth difference across the quad the
 * transmittances differ by less than 1 - exp(-d) < LC_SPREAD_T, above the
 * second smallest optical depth by less than exp(-lo) < LC_SPREAD_T; no
 * exponentials needed then. */
#define LC_SPREAD_TAU 0.6931f
#define LC_SPREAD_TAU_LO 0.6932f

/* Whether the texels' optical depths tau[0..3] differ by LC_SPREAD_T or
 * more in transmittance. */
static inline int quad_spread(const float tau[4])
{
  float lo = tau[0], hi = tau[0];
  for (int k = 1; k < 4; k++) {
    lo = tau[k] < lo ? tau[k] : lo;
    hi = tau[k] > hi ? tau[k] : hi;
  }
  if (!(hi - lo >= LC_SPREAD_TAU) || !(lo <= LC_SPREAD_TAU_LO)) return 0;
  return expf(-lo) - expf(-hi) >= LC_SPREAD_T;
}

/* Map m at x: tau, and S (RGB) bilinear across the four texels around x;
 * the depth searches from cursor cur's texels (NULL: none).  Returns 1, or
 * LC_LOOKUP_MARCH where the texels disagree (quad_spread). */
static int map_lookup(const SunMap *m, const float x[3], LightCacheCursor *cur, float *r_tau,
                      float r_S[3])
{
  const float r[3] = {x[0] - m->C[0], x[1] - m->C[1], x[2] - m->C[2]};
  float s = -(r[0] * m->l[0] + r[1] * m->l[1] + r[2] * m->l[2]), sc = 1.0f;
  if (m->zc > 0.0f) { /* a lamp's: the distance, offsets projected onto the plane */
    sc = s > 0.0f ? m->zc / s : 1e30f; /* behind the lamp: an edge texel */
    s = sqrtf(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
  }
  int i0[2];
  float w[2];
  for (int q = 0; q < 2; q++) {
    float u = ((r[0] * m->e[q][0] + r[1] * m->e[q][1] + r[2] * m->e[q][2]) * sc - m->u0[q]) *
              m->inv_dx;
    if (!(u > 0.0f)) u = 0.0f;
    if (u > (float)(m->n[q] - 1)) u = (float)(m->n[q] - 1);
    i0[q] = (int)u;
    if (i0[q] >= m->n[q] - 1) i0[q] = m->n[q] - 2;
    w[q] = u - (float)i0[q];
  }
  const size_t t0 = (size_t)i0[1] * (size_t)m->n[0] + (size_t)i0[0];
  const size_t t[4] = {t0, t0 + 1, t0 + (size_t)m->n[0], t0 + (size_t)m->n[0] + 1};
  LightCacheTexelHint *h[4];
  cursor_slots(m, cur, i0[0], i0[1], h);
  float tau[4], S[4][3];
  /* each texel's neighbour in the quad (its hint as texel_eval takes it):
   * the first's from the last lookup, the others' from this one; without
   * S (no surfaces cast shadows: the demos' clouds) a loop of its own */
  static const int nb[4] = {1, 0, 0, 1};
  if (m->sch == 0) {
    for (int k = 0; k < 4; k++) tau[k] = texel_eval(m, 0, t[k], s, S[k], h[k], h[nb[k]]);
  }
  else {
    for (int k = 0; k < 4; k++) tau[k] = texel_eval(m, m->sch, t[k], s, S[k], h[k], h[nb[k]]);
  }
  const float a = tau[0] + w[0] * (tau[1] - tau[0]), b = tau[2] + w[0] * (tau[3] - tau[2]);
  *r_tau = a + w[1] * (b - a);
  for (int c = 0; c < m->sch; c++) {
    const float p = S[0][c] + w[0] * (S[1][c] - S[0][c]), q = S[2][c] + w[0] * (S[3][c] - S[2][c]);
    r_S[c] = p + w[1] * (q - p);
  }
  if (m->sch == 0) r_S[0] = 1.0f;
  if (m->sch < 3) r_S[1] = r_S[2] = r_S[0];
  return quad_spread(tau) ? LC_LOOKUP_MARCH : 1;
}

int lc_sunmap_lookup(const SunLamp *sl, const float co[3], float *r_tau, float r_S[3])
{
  return lc_sunmap_lookup_cursor(sl, co, NULL, r_tau, r_S);
}

int lc_sunmap_lookup_cursor(const SunLamp *sl, const float co[3], LightCacheCursor *cur,
                            float *r_tau, float r_S[3])
{
  if (sl->ndir == 1) return map_lookup(&sl->maps[0], co, cur, r_tau, r_S);
  int res = 1;
  /* the directions' transmittances averaged, then split as the grid's
   * sums are (light_cache.c, split_factors) */
  double K = 0.0, T[3] = {0.0, 0.0, 0.0};
  for (int s = 0; s < sl->ndir; s++) {
    float tau, S[3];
    if (map_lookup(&sl->maps[s], co, NULL, &tau, S) != 1) res = LC_LOOKUP_MARCH;
    const double k = exp(-(double)tau);
    K += k;
    for (int c = 0; c < 3; c++) T[c] += k * S[c];
  }
  K /= sl->ndir;
  *r_tau = K > 0.0 ? fminf((float)-log(K), LC_SUNMAP_TAU_MAX) : LC_SUNMAP_TAU_MAX;
  for (int c = 0; c < 3; c++) r_S[c] = K > 0.0 ? fminf(1.0f, (float)(T[c] / sl->ndir / K)) : 0.0f;
  return res;
}
