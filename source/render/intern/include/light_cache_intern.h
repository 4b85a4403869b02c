/* SPDX-License-Identifier: GPL-2.0-or-later
 * The light cache's internals shared by its build stages: light_cache.c (the
 * driver: the extinction grid, the lookups), light_cache_sunmap.c (the
 * suns' light-aligned maps), light_cache_local.c (the sweep for lamps at a
 * point) and light_cache_paths.c (the lookups along a segment both share).
 * The driver calls the maps and the sweep and both call the paths, never
 * back: they schedule their rows through job->run.  Not part of the render's interface. */
#ifndef LIGHT_CACHE_INTERN_H
#define LIGHT_CACHE_INTERN_H

#include <pthread.h>
#include <stddef.h>
#include <stdint.h>
#include <time.h>

#include "light_cache.h"
#include "shading.h"

/* Casters overlapping the grid whose bounds the sweeps test their segments
 * against (more: every segment traces its ray). */
#define LC_MAX_CASTER_BOXES 16
/* The local sweep follows its rays while within this many cells of the
 * grid's box: a ray moves at most one cell sideways per plane (|u|, |v| <= 1),
 * so it cannot jump the zone, and the rays a node mixes are less than a cell
 * from it.  A ray entering the zone starts with a full shadow ray toward the
 * lamp (by convexity it met nothing of the zone before).  Casters are
 * collected over the zone, so segments in it are tested against them. */
#define LC_RAY_ZONE_CELLS 2.0f

/* The radiance nodes' spherical-harmonics order at most, and the
 * coefficients per channel a node then holds, (order + 1)^2. */
#define LC_MS_ORDER_MAX 4
#define LC_MS_COEFS_MAX ((LC_MS_ORDER_MAX + 1) * (LC_MS_ORDER_MAX + 1))

/* The multiply scattered radiance grid of scattering PATHS
 * (light_cache_ms.c): its own nodes over the light cache's box (coarser:
 * the radiance is smooth), each holding the spherical-harmonics projection
 * of L_ms(x, w), the radiance arriving at x from direction w that has
 * scattered at least once in the clouds. */
typedef struct MsGrid {
  int n[3];
  float bmin[3], cell[3], inv_cell[3];
  size_t nodes;
  int order, nc;      /* SH order 1..LC_MS_ORDER_MAX, coefficients per channel (order + 1)^2 */
  float *coef;        /* per node, nc x RGB: coef[(node nc + c) 3 + k] */
  const Material *ma; /* the medium the walks scatter in (the first PATHS material); the build's, NULL after it */
  float albedo[3];    /* the walks' albedo: its colour clamped to [0, 1] (delta-Eddington scaled) */
  float majorant;     /* max of the light cache's sigma: the walks' delta tracking */
  float box_hi[3];    /* the light cache's box's far corner (lc_grid_exit's, once) */
  int walks;          /* per node */
  /* the delta-Eddington similarity of the walks (Joseph, Wiscombe &
   * Weinman 1976), Henyey-Greenstein g > 0 only: the forward fraction f,
   * the extinction's scale 1 - f a, the walks' asymmetry (g - f) / (1 - f);
   * f = 0, scale 1 and g itself otherwise (and at order 0, whose camera
   * lobe is sampled, not projected: its walks are the real medium's) */
  float de_f, de_scale, g_walk;
  const RE_Render *re; /* the render building the grid (its camera), NULL after the build */
} MsGrid;

/* A sun's light-aligned shadow store (light_cache_sunmap.c; deep shadow
 * maps, Lokovic & Veach 2000, the thesis's reference [5]): texels on a
 * plane across the light, each holding its light ray's clouds' optical
 * depth tau and surfaces' transmittance S as piecewise-linear functions of
 * the depth s along the light, nodes (s_k, tau_k, S_k) kept where a line
 * between its neighbours would miss them by more than a tolerance. */
typedef struct SunMap {
  float l[3];          /* unit, toward the sun (this map's direction) */
  float e[2][3];       /* unit, across the light: the texels' axes */
  float C[3];          /* the frame's origin: depth s = -(x - C) . l, u_a = (x - C) . e_a */
  /* > 0: a perspective map of a lamp at the point C (a Spot; lc_localmap_build):
   * the texels on the plane zc from C along -l, texel (u_0, u_1)'s ray from C
   * toward C - zc l + u_a e_a, the depth s = |x - C| and
   * u_a = (x - C) . e_a zc / z, z = -(x - C) . l; 0: parallel (a sun) */
  float zc;
  float u0[2];         /* texel (0, 0)'s offsets along e[0], e[1] */
  float dx, inv_dx;    /* texel spacing (both axes) */
  int n[2];            /* texels per axis */
  int sch;             /* S channels per node: 0 (S = 1 everywhere), 1 (grey) or 3 */
  uint32_t *start;     /* n[0] n[1] + 1: texel (i, j)'s nodes are start[t] .. start[t + 1] - 1, t = j n[0] + i */
  /* per node: its depth s and optical depth tau side by side (st[2 k],
   * st[2 k + 1]: a lookup's search and interpolation read one cache line
   * where two arrays took two), and S (sch floats) */
  float *st, *S;
  size_t nodes;
} SunMap;

/* A cached sun's maps, one per shadow direction (a soft sun's Hammersley
 * directions), or a cached Spot's, one per shadow point, their
 * transmittances averaged by the lookup. */
typedef struct SunLamp {
  int ndir;
  SunMap *maps;
} SunLamp;

struct LightCache {
  uint64_t key; /* light_cache_key of the render it was built for */
  uint64_t bytes;
  float bmin[3], cell[3], inv_cell[3];
  int n[3];
  size_t nodes;
  float *sigma;        /* shadow extinction per node */
  /* per lamp, the shadow transmittance T = S exp(-tau) at each node, kept
   * as its two factors, interpolated apart (light_cache_lookup): */
  float **tau;         /* the clouds' optical depth; NULL when the lamp is not cached */
  float **surf;        /* the surfaces' transmittance S (RGB); NULL when 1 everywhere */
  unsigned char *grey; /* per lamp: 1 when surf holds one channel (R = G = B everywhere) */
  int totlamp;
  int any_casters;    /* a surface that casts shadows exists */
  int casters_inside; /* ... and one overlaps the zone around the grid (short segments need rays) */
  /* the world bounds of the casters that overlap that zone (ncaster_box), or
   * -1 when there are more than LC_MAX_CASTER_BOXES: a segment away from
   * them all crosses no caster, so it needs no ray */
  int ncaster_box;
  float caster_lo[LC_MAX_CASTER_BOXES][3], caster_hi[LC_MAX_CASTER_BOXES][3];
  MsGrid *ms; /* scattering PATHS' radiance grid, NULL when no material asks for it */
  SunLamp **sun; /* per lamp, its light-aligned maps; NULL when the lamp is in the grid */
  unsigned char *mapped; /* per lamp: 1 when its shadows go to maps (suns, Spots that fit) */
};

static inline size_t lc_node_index(const LightCache *lc, int i, int j, int k)
{
  return ((size_t)k * lc->n[1] + j) * lc->n[0] + i;
}

/* Index steps of the three axes in a per-node field. */
static inline void lc_strides(const LightCache *lc, size_t r_stride[3])
{
  r_stride[0] = 1;
  r_stride[1] = (size_t)lc->n[0];
  r_stride[2] = (size_t)lc->n[0] * (size_t)lc->n[1];
}

static inline void lc_node_pos(const LightCache *lc, int i, int j, int k, float r_p[3])
{
  const int ijk[3] = {i, j, k};
  for (int a = 0; a < 3; a++) r_p[a] = lc->bmin[a] + lc->cell[a] * (float)ijk[a];
}

/* The cell of p (clamped into a grid of n[] nodes from bmin, inv_cell nodes
 * per unit) and p's weights in it: the trilinear lookups' cell, of the light
 * cache's grid and of the radiance grid (light_cache_ms.c). */
static inline void lc_cell_of(const float bmin[3], const float inv_cell[3], const int n[3],
                              const float p[3], int i0[3], float w[3])
{
  for (int a = 0; a < 3; a++) {
    float u = (p[a] - bmin[a]) * inv_cell[a];
    if (!(u > 0.0f)) u = 0.0f;
    if (u > (float)(n[a] - 1)) u = (float)(n[a] - 1);
    i0[a] = (int)u;
    if (i0[a] >= n[a] - 1) i0[a] = n[a] - 2;
    w[a] = u - (float)i0[a];
  }
}

/* The cell of p in lc's grid (lc_cell_of), for the lookups below. */
static inline void lc_grid_cell(const LightCache *lc, const float p[3], int i0[3], float w[3])
{
  lc_cell_of(lc->bmin, lc->inv_cell, lc->n, p, i0, w);
}

/* Trilinear sample of a per-node field of ch floats per node at p (clamped
 * to the grid) into r[0..ch-1]: the eight corners as nested linear
 * interpolations along x, y, then z (the march looks it up at every lit
 * sample; ch is a constant at each call, so each inlined copy loops over
 * its own channels). */
static inline void lc_grid_sample(const LightCache *lc, const float *f, int ch, const float p[3],
                               float *r)
{
  int i0[3];
  float w[3];
  lc_grid_cell(lc, p, i0, w);
  const size_t sx = (size_t)ch, sy = (size_t)ch * lc->n[0], sz = sy * (size_t)lc->n[1];
  const float *v = &f[(size_t)ch * lc_node_index(lc, i0[0], i0[1], i0[2])];
  for (int c = 0; c < ch; c++) {
    const float x00 = v[c] + w[0] * (v[sx + c] - v[c]);
    const float x10 = v[sy + c] + w[0] * (v[sy + sx + c] - v[sy + c]);
    const float x01 = v[sz + c] + w[0] * (v[sz + sx + c] - v[sz + c]);
    const float x11 = v[sz + sy + c] + w[0] * (v[sz + sy + sx + c] - v[sz + sy + c]);
    const float y0 = x00 + w[1] * (x10 - x00), y1 = x01 + w[1] * (x11 - x01);
    r[c] = y0 + w[2] * (y1 - y0);
  }
}

typedef struct Job Job;
struct Worker;
typedef void (*RowFn)(Job *job, ShadeInput *shi, int row);

/* A sweep of a lamp at a point (light_cache_local.c): one face of the cube
 * around the lamp point P, rays from P through a grid of points on the
 * face's reference plane, crossing the grid's planes along `axis` at
 * z = sign (x_axis - P_axis) > 0. */
typedef struct LocalFace {
  float P[3];
  int axis, sign;
  int plane, first;   /* the plane being crossed; whether it is the first */
  /* the casters' boxes overlapping the slab from the previous plane */
  int nslab;
  unsigned char slab[LC_MAX_CASTER_BOXES];
  int i0, i1, j0, j1;     /* the rays followed on this plane (in the zone) */
  int pi0, pi1, pj0, pj1; /* ... and on the previous one */
  int ref;            /* the reference plane (the last): rays are named where they cross it */
  float zref;         /* its z */
  float X0[2], dX[2]; /* the rays' crossings there along the two other axes: X0 + dX i */
  int nu, nv;
  float lo[3], hi[3]; /* the grid's box grown by LC_RAY_ZONE_CELLS: rays outside it are unused */
} LocalFace;

/* Runs fn(job, shi, row) for rows 0..rows-1 on `threads` workers (the
 * caller's thread when one); returns when all rows are done. */
typedef void (*JobRunFn)(Job *job, struct Worker *workers, int threads, RowFn fn, int rows);

struct Job {
  RE_Render *re;
  LightCache *lc;
  JobRunFn run; /* the driver's row scheduler (lc_job_run), handed to the sweeps */
  RowFn fn;
  int rows;
  int next;
  pthread_mutex_t lock;
  /* the work item */
  int lamp;
  const LampRen *lr;
  const Material *receiver;
  /* sweeps: the rays' records (local: the previous and current plane; sun:
   * cur, updated in place) */
  float *prev, *cur;
  float *accum;      /* the lamp's grid T (RGB), summed over directions */
  float *accum_k;    /* ... and its clouds' part exp(-tau) */
  /* the extinction grid's passes over one cloud's nodes (light_cache.c) */
  int cloud, line_axis;
  int box_lo[3], box_hi[3]; /* the cloud's node range */
  float *cov;               /* per node: its coverage by the cloud */
  unsigned char *in;        /* per node: inside the cloud */
  float weight;      /* 1 / directions */
  LocalFace face; /* local sweep */
  struct SunMapBuild *sunmap; /* a sun's map being built (light_cache_sunmap.c) */
  /* cancelling (light_cache_build's cb): polled by the caller's worker, which
   * sets stop; every worker takes no row once stop is set, and the sweeps
   * return at the next slice */
  const RE_Callbacks *cb;
  const struct Worker *caller;
  double next_poll;
  int stop; /* read and written with __atomic */
};

typedef struct Worker {
  Job *job;
  ShadeInput shi;
} Worker;

/* Whether the build was asked to stop (the job's cb). */
static inline int lc_job_stopped(const Job *job)
{
  return __atomic_load_n(&job->stop, __ATOMIC_RELAXED);
}

/* The caller's thread asks cb whether to stop this often at most: a row
 * takes well under a millisecond, a Python callback (Blender's test_break)
 * about a microsecond. */
#define LC_CANCEL_POLL_SECONDS 0.02

/* The caller's thread only: ask the job's cancel callback, at most every
 * LC_CANCEL_POLL_SECONDS, and set the stop request if it says stop (the
 * driver's rows, light_cache.c, and a long row's own checks,
 * light_cache_ms.c; nothing without a callback).  Inline here so that both
 * call it and neither calls the other (tests/test_layers.py). */
static inline void lc_job_poll(Job *job)
{
  if (!job->cb || !job->cb->cancel) return;
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  const double t = (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
  if (t < job->next_poll) return;
  job->next_poll = t + LC_CANCEL_POLL_SECONDS;
  if (job->cb->cancel(job->cb->user)) __atomic_store_n(&job->stop, 1, __ATOMIC_RELAXED);
}

/* The driver's JobRunFn (light_cache.c), set as job->run. */
void lc_job_run(Job *job, Worker *workers, int threads, RowFn fn, int rows);

/* light_cache_paths.c: */
/* Optical depth from p along unit dir over [0, tend] through the sigma grid;
 * its lookups are added to *r_steps. */
float lc_sigma_march(const LightCache *lc, const float p[3], const float dir[3], float tend,
                     uint64_t *r_steps);
/* Where p + t dir leaves the grid box (0 when outside). */
float lc_grid_exit(const LightCache *lc, const float p[3], const float dir[3]);
/* Transmittance of the surfaces between p and p + tmax dir (clouds skipped). */
void lc_surface_trans(ShadeInput *shi, const Job *job, const float p[3], const float dir[3],
                      float tmax, float r_t[3]);
/* Inside intervals of one cloud along a line kept at most (a hit opens or
 * closes one). */
#define LC_MAX_INTERVALS (RAY_MAX_HITS / 2 + 1)
/* The inside intervals [iv[2q], iv[2q+1]) of cloud c along the line
 * o + t d (d unit), t in [0, tmax], whose start is outside it, from the
 * line's hits over that range (orientation for closed meshes, parity for
 * open ones), the crossings computed from the meshes in world space
 * (camera-independent); returns their count (at most LC_MAX_INTERVALS; the
 * last may end at INFINITY).  Hits contradicting a closed mesh (a crossing
 * dropped on a shared edge) are replaced by those of a line nudged beside
 * it (LC_LINE_NUDGE_REL). */
int lc_line_intervals(const RE_Render *re, int c, const RayHit *hits, int nh, const float o[3],
                      const float d[3], float tmax, float *iv);
/* Whether the segment p .. p + h l may cross a caster (bounds overlap):
 * of the casters' boxes listed in boxes[0..nbox-1], or of all when boxes is
 * NULL; always when the cache keeps no boxes (too many casters). */
int lc_segment_near_caster(const LightCache *lc, const float p[3], const float l[3], float h,
                           const unsigned char *boxes, int nbox);

/* The sweep, called by the driver (it schedules rows by job->run): */
/* Add job->weight times the transmittance from the point job->face.P to
 * every node of job->accum, its clouds' part to job->accum_k
 * (light_cache_local.c): a sweep per face of the
 * cube around P, each ray from P accumulating the extinction of the planes
 * it crosses; nodes interpolate the four rays around them on their plane.
 * Returns 0 when out of memory (job->accum partly summed). */
int lc_local_sweep(Job *job, Worker *workers, int threads);
/* The working memory lc_local_sweep takes for a lamp at P (its slices). */
size_t lc_local_sweep_bytes(const LightCache *lc, const float P[3]);

/* light_cache_sunmap.c: */
/* Build job->lc->sun[job->lamp] for the sun job->lr, one map per direction
 * of dirs[0..ndir-1] (unit, toward the sun), texels over the clouds' bounds
 * bmin..bmax projected across each, in at most avail_bytes (the spacing
 * grown, with a warning, until the estimate fits); rows by job->run.
 * Returns 0 when out of memory; the maps are incomplete when cancelled. */
int lc_sunmap_build(Job *job, Worker *workers, int threads, const float (*dirs)[3], int ndir,
                    const float bmin[3], const float bmax[3], double avail_bytes);
/* Whether perspective maps from the points pts[0..npts-1] cover the clouds'
 * bounds bmin..bmax (or, with cone_tan > 0, the part of them inside the
 * cone |u| <= cone_tan around the unit axis, toward the clouds; axis NULL:
 * each point's own axis toward the bounds' centre) within
 * LC_LOCALMAP_MAX_TAN of their axis: else the lamp stays in the grid. */
int lc_localmap_fits(const float (*pts)[3], int npts, const float *axis, float cone_tan,
                     const float bmin[3], const float bmax[3]);
/* lc_sunmap_build for the lamp at a point job->lr (a Spot): one perspective
 * map per point of pts[0..npts-1] (the lamp's shadow points), its axis and
 * cone as lc_localmap_fits's (which must hold), into job->lc->sun[job->lamp]. */
int lc_localmap_build(Job *job, Worker *workers, int threads, const float (*pts)[3], int npts,
                      const float *axis, float cone_tan, const float bmin[3],
                      const float bmax[3], double avail_bytes);
/* The clouds' optical depth and surfaces' transmittance (RGB) at co from
 * sun lamp sl's maps: each map's tau bilinear across its texels (each
 * texel's tau linear in depth between its nodes), S likewise; with several
 * maps, tau = -ln mean exp(-tau_m) and S = mean S_m exp(-tau_m) / exp(-tau). */
int lc_sunmap_lookup(const SunLamp *sl, const float co[3], float *r_tau, float r_S[3]);
/* lc_sunmap_lookup with cursor cur (NULL: none; light_cache.h): the same bits,
 * the depth searches started from the texels cur remembers (a single map's).
 * Both return 1, or LC_LOOKUP_MARCH (light_cache.h) where a map's four
 * texels around co disagree by LC_SPREAD_T or more in transmittance (the
 * outputs are the interpolated values all the same). */
int lc_sunmap_lookup_cursor(const SunLamp *sl, const float co[3], LightCacheCursor *cur,
                            float *r_tau, float r_S[3]);
/* The bytes of sl's maps (texel table and nodes). */
uint64_t lc_sunmap_bytes(const SunLamp *sl);
void lc_sunmap_free(SunLamp *sl);

/* light_cache_ms.c: */
/* The Cloud material whose medium multiple scattering PATHS walks in (the
 * first receiving Cloud material with scattering PATHS), NULL for none. */
const Material *lc_ms_material(const RE_Render *re);
/* Build job->lc->ms for material ma: its grid at rs->ms_resolution (lowered,
 * with a warning, until its coefficients fit avail_bytes), then
 * rs->ms_walks random walks from every node near the medium, by job->run
 * (cancelled with the job: lc->ms is then incomplete, the cache dropped).
 * The walks' counters go to the workers' stats.  Returns 0 when out of
 * memory. */
int lc_ms_build(Job *job, Worker *workers, int threads, const Material *ma, double avail_bytes);

#endif
