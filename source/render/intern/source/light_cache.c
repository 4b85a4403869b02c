/* SPDX-License-Identifier: GPL-2.0-or-later
 * The light cache (see light_cache.h). */
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "clouds.h"
#include "light_cache_intern.h"
#include "medium.h"
#include "qmc.h"
#include "shadow.h"
#include "task_pool.h"
#include "voxel_scene.h"

/* Clouds the cache's containment rows track; further ones (an unusual
 * scene) are left out of the cached extinction. */
#define LC_MAX_CLOUDS 256
/* A soft lamp's grid averages at most this many Hammersley directions: the
 * trilinear lookup already blurs the penumbra over a cell, and each
 * direction costs a full sweep. */
#define LC_MAX_DIRECTIONS 16
/* Widening of the casters' bounds, relative to their size and position: far
 * above the float rounding of the segment's end points. */
#define LC_CASTER_BOX_MARGIN 1e-4f
/* The optical depth kept at most: exp(-LC_TAU_MAX) is far below any visible
 * light (and below float's smallest normal, 1.2e-38 = exp(-87)), and a
 * finite value interpolates without NaN. */
#define LC_TAU_MAX 100.0f
/* Resolution is lowered by this factor until the grids fit the memory bound. */
#define LC_SHRINK 0.8f

/* The smallest grid: two nodes per axis bound a trilinear cell. */
#define LC_MIN_NODES 2
/* Nodes stand this fraction of a cell outside the clouds' bounds, so samples
 * on the boundary interpolate between nodes on both sides. */
#define LC_MARGIN_CELLS 0.5f
/* ---------------------------------------------------------- parallel rows */

/* The rows of one lc_job_run, as the task pool runs them. */
typedef struct JobRun {
  Job *job;
  Worker *workers;
} JobRun;

/* Task `row` on thread `thread`: that thread's worker runs it. */
static void job_worker(void *user, int thread, int row)
{
  const JobRun *run = user;
  run->job->fn(run->job, &run->workers[thread].shi, row);
}

/* The caller's thread after each of its rows: whether cb asked to stop. */
static int job_poll(void *user)
{
  Job *job = ((const JobRun *)user)->job;
  lc_job_poll(job);
  return lc_job_stopped(job);
}

/* Run job->fn over rows 0..rows-1 on the workers' threads (the caller's
 * thread when only one), by the task pool; nothing once the job stopped. */
void lc_job_run(Job *job, Worker *workers, int threads, RowFn fn, int rows)
{
  job->fn = fn;
  job->rows = rows;
  if (lc_job_stopped(job)) return;
  for (int t = 0; t < threads; t++) workers[t].job = job;
  job->caller = &workers[0];
  JobRun run = {job, workers};
  TaskPool pool = task_pool_init(rows, threads, job_worker, &run);
  pool.caller_works = 1;
  if (job->cb && job->cb->cancel) pool.poll = job_poll;
  task_pool_run(&pool);
}

/* ----------------------------------------------------------- the medium */

static int pass_all(const RayHit *h, void *user) { return 0; }

/* Nodes evaluated in one medium_shadow_extinction_line call at most. */
#define LC_ROW_CHUNK 256

/* The clouds' extinction at the nodes is that of the medium averaged over
 * the node's cell along the axis where it is partly inside, not its value
 * at the node: a face of a cloud lies anywhere between two nodes, and the
 * interpolation between a node inside (sigma) and one outside (0) puts the
 * face midway between them, a shift of up to half a cell along the light
 * (a dense cube beside another cloud, whose bounds placed the grid: 4 %
 * too dark on average at resolution 64, 17 % at worst).  With the node's
 * value scaled by its coverage, the interpolated extinction keeps the
 * optical depth across the face.  Per cloud c (they are summed):
 *   w = the inside fraction of [x - cell / 2, x + cell / 2] along each
 *       axis, from the crossings of lines of nodes along X, Y and Z;
 *   cov = min over the axes for a node inside, max for one outside (the
 *       axis across the face: a node near an axis-aligned face is fully
 *       in or out along the other two);
 *   sigma += cov ShadDensity A(x), A evaluated at the node even outside.
 * The passes work on the nodes of the cloud's bounds (job->cov, job->in). */

/* Line `row` of the cloud's nodes along axis job->line_axis: each node's
 * inside fraction along the line, into job->cov (the X pass, which also sets
 * job->in) or merged with it (the Y and Z passes). */
static void coverage_line(Job *job, ShadeInput *shi, int row)
{
  const RE_Render *re = job->re;
  LightCache *lc = job->lc;
  const int q = job->line_axis, r = (q + 1) % 3, t = (q + 2) % 3;
  const int *lo = job->box_lo, *hi = job->box_hi;
  const int nr = hi[r] - lo[r] + 1;
  int ijk[3];
  ijk[q] = lo[q];
  ijk[r] = lo[r] + row % nr;
  ijk[t] = lo[t] + row / nr;
  float start[3];
  lc_node_pos(lc, ijk[0], ijk[1], ijk[2], start);
  const float cell = lc->cell[q];
  start[q] -= cell; /* a cell before the first node: outside the cloud's bounds */
  float dir[3] = {0.0f, 0.0f, 0.0f};
  dir[q] = 1.0f;
  const int count = hi[q] - lo[q] + 1;
  const float tmax = cell * (float)(count + 1);
  RayHit hits[RAY_MAX_HITS];
  const int nh = ray_facelist(re->tracer, start, dir, 0.0f, tmax, pass_all, NULL, hits, NULL);
  float iv[2 * LC_MAX_INTERVALS];
  const int niv = lc_line_intervals(re, job->cloud, hits, nh, start, dir, tmax, iv);
  size_t st[3];
  lc_strides(lc, st);
  const size_t node0 = lc_node_index(lc, ijk[0], ijk[1], ijk[2]);
  for (int n = 0; n < count; n++) {
    const float tn = cell * (float)(n + 1);
    int inside = 0;
    float len = 0.0f;
    for (int v = 0; v < niv; v++) {
      inside |= iv[2 * v] <= tn && tn < iv[2 * v + 1];
      const float a = fmaxf(iv[2 * v], tn - 0.5f * cell), b = fminf(iv[2 * v + 1], tn + 0.5f * cell);
      if (b > a) len += b - a;
    }
    const float w = fminf(1.0f, len / cell);
    const size_t node = node0 + (size_t)n * st[q];
    if (q == 0) {
      job->in[node] = (unsigned char)inside;
      job->cov[node] = w;
    }
    else {
      job->cov[node] = job->in[node] ? fminf(job->cov[node], w) : fmaxf(job->cov[node], w);
    }
  }
}

/* Row `row` (along X) of the cloud's nodes: sigma += cov ShadDensity A at
 * the nodes it covers, each run of them evaluated as a line. */
static void coverage_sigma_row(Job *job, ShadeInput *shi, int row)
{
  const RE_Render *re = job->re;
  LightCache *lc = job->lc;
  const int c = job->cloud;
  const int *lo = job->box_lo, *hi = job->box_hi;
  const int j = lo[1] + row % (hi[1] - lo[1] + 1), k = lo[2] + row / (hi[1] - lo[1] + 1);
  float start[3];
  lc_node_pos(lc, 0, j, k, start);
  const double o[3] = {start[0], start[1], start[2]}, d[3] = {lc->cell[0], 0.0, 0.0};
  const size_t row0 = lc_node_index(lc, 0, j, k);
  const float *cov = &job->cov[row0];
  float *sigma = &lc->sigma[row0];
  const MaterialRen *mr = cloud_material(re, c);
  double t[LC_ROW_CHUNK];
  float s[LC_ROW_CHUNK];
  int run = 0, run0 = 0;
  for (int i = lo[0]; i <= hi[0] + 1; i++) {
    if (i <= hi[0] && cov[i] > 0.0f) {
      if (run == 0) run0 = i;
      t[run++] = (double)(i - run0);
      if (run < LC_ROW_CHUNK) continue;
    }
    if (run > 0) {
      const double org[3] = {o[0] + (double)run0 * d[0], o[1], o[2]};
      medium_shadow_extinction_line(shi, c, mr, org, d, t, run, s);
      for (int r = 0; r < run; r++) sigma[run0 + r] += cov[run0 + r] * s[r];
      run = 0;
    }
  }
}



/* ------------------------------------------------------------------ build */
/* A lamp's grid is worth building when it casts shadows that some Cloud
 * material receives. */
static const Material *cloud_receiver(const RE_Render *re)
{
  for (int m = 0; m <= re->totmat; m++) {
    const Material *ma = re->mats[m].ma;
    if (ma->type == MA_TYPE_CLOUD && ma->receive_shadow) return ma;
  }
  return NULL;
}

/* World bounds of clouds c0..c1-1 from their meshes in double precision (not
 * from the tracer, whose origin is the camera: the grid must not move with
 * it). */
static void clouds_bounds(const RE_Render *re, int c0, int c1, float r_min[3], float r_max[3])
{
  double mn[3] = {INFINITY, INFINITY, INFINITY}, mx[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (int c = c0; c < c1; c++) {
    const Object *ob = &SCENE_OBJECTS(re->scene)[re->clouds->objects[c].object];
    const Mesh *me = &SCENE_MESHES(re->scene)[ob->mesh_id];
    for (int v = 0; v < me->totvert; v++) {
      const float *p = &me->co[3 * v];
      for (int i = 0; i < 3; i++) {
        const double w = (double)ob->matrix[i][0] * p[0] + (double)ob->matrix[i][1] * p[1] +
                         (double)ob->matrix[i][2] * p[2] + (double)ob->matrix[i][3];
        if (w < mn[i]) mn[i] = w;
        if (w > mx[i]) mx[i] = w;
      }
    }
  }
  for (int i = 0; i < 3; i++) {
    r_min[i] = (float)mn[i];
    r_max[i] = (float)mx[i];
  }
}

/* Whether any traced surface casts shadows, and whether one overlaps box. */
static void find_casters(const RE_Render *re, LightCache *lc, const float bmin[3],
                         const float bmax[3], int *r_any, int *r_inside)
{
  *r_any = *r_inside = 0;
  lc->ncaster_box = 0;
  const int totob = re->scene->lists[RE_DATA_OBJECT].count;
  for (int o = 0; o < totob; o++) {
    const Object *ob = &SCENE_OBJECTS(re->scene)[o];
    if (ob->mesh_id < 0 || (re->clouds->object_cloud[o] >= 0)) continue;
    const Mesh *me = &SCENE_MESHES(re->scene)[ob->mesh_id];
    int casts = 0;
    for (int f = 0; f < me->tottri && !casts; f++) {
      const int slot = me->mat_index[f] < RE_MAX_OBJECT_MATERIALS ? me->mat_index[f] : 0;
      const int id = ob->material_ids[slot];
      const Material *ma = re->mats[(id >= 0 && id < re->totmat) ? id : re->totmat].ma;
      casts = ma->type == MA_TYPE_NORMAL && ma->traceable && ma->cast_shadow;
    }
    float lo[3], hi[3];
    if (!casts || !ray_object_bounds(re->tracer, o, lo, hi)) continue;
    *r_any = 1;
    int overlap = 1;
    for (int k = 0; k < 3; k++) overlap &= lo[k] <= bmax[k] && hi[k] >= bmin[k];
    if (!overlap) continue;
    *r_inside = 1;
    if (lc->ncaster_box < 0) continue;
    if (lc->ncaster_box == LC_MAX_CASTER_BOXES) {
      lc->ncaster_box = -1;
      continue;
    }
    for (int k = 0; k < 3; k++) {
      const float m = LC_CASTER_BOX_MARGIN * (1.0f + (hi[k] - lo[k]) + fabsf(lo[k]) + fabsf(hi[k]));
      lc->caster_lo[lc->ncaster_box][k] = lo[k] - m;
      lc->caster_hi[lc->ncaster_box][k] = hi[k] + m;
    }
    lc->ncaster_box++;
  }
}

void light_cache_free(LightCache *lc)
{
  if (!lc) return;
  for (int l = 0; l < lc->totlamp; l++) {
    if (lc->tau) free(lc->tau[l]);
    if (lc->surf) free(lc->surf[l]);
    if (lc->sun) lc_sunmap_free(lc->sun[l]);
  }
  free(lc->sun);
  free(lc->mapped);
  free(lc->tau);
  free(lc->surf);
  free(lc->grey);
  free(lc->sigma);
  if (lc->ms) free(lc->ms->coef);
  free(lc->ms);
  free(lc);
}

/* a += a build worker's counters b: those the render sums over its threads
 * (SUM in RE_STATS_COUNTERS, as render.c's stats_add), and the build's cell
 * steps, one value for the render (ONCE) but summed over the build's
 * workers. */
static void stats_add_build(RE_Stats *a, const RE_Stats *b)
{
#define BUILD_ADD_SUM(name) a->name += b->name;
#define BUILD_ADD_ONCE(name)
#define BUILD_ADD(name, merge, doc) BUILD_ADD_##merge(name)
  RE_STATS_COUNTERS(BUILD_ADD)
#undef BUILD_ADD
#undef BUILD_ADD_ONCE
#undef BUILD_ADD_SUM
  a->light_cache_steps += b->light_cache_steps;
}

/* When every node of the RGB field *f has R = G = B (clouds and opaque
 * surfaces shadow grey; only coloured TraShadow surfaces tint), keep one
 * channel: *f becomes n floats (packed in place, the block shrunk) and 1 is
 * returned. */
static int keep_grey(float **f, size_t n)
{
  float *v = *f;
  for (size_t i = 0; i < n; i++) {
    if (v[3 * i] != v[3 * i + 1] || v[3 * i] != v[3 * i + 2]) return 0;
  }
  for (size_t i = 0; i < n; i++) v[i] = v[3 * i];
  float *shrunk = realloc(v, (n > 0 ? n : 1) * sizeof(float));
  if (shrunk) *f = shrunk; /* else the larger block still holds the n floats */
  return 1;
}

/* The node range of cloud c's bounds, grown by a node (the coverage lines
 * start outside it); 0 when it misses the grid. */
static int cloud_node_box(const RE_Render *re, const LightCache *lc, int c, int lo[3], int hi[3])
{
  float mn[3], mx[3];
  clouds_bounds(re, c, c + 1, mn, mx);
  for (int a = 0; a < 3; a++) {
    const float u0 = floorf((mn[a] - lc->bmin[a]) * lc->inv_cell[a]) - 1.0f;
    const float u1 = ceilf((mx[a] - lc->bmin[a]) * lc->inv_cell[a]) + 1.0f;
    lo[a] = (int)fmaxf(u0, 0.0f);
    hi[a] = (int)fminf(u1, (float)(lc->n[a] - 1));
    if (!(u1 >= 0.0f && u0 <= (float)(lc->n[a] - 1)) || lo[a] > hi[a]) return 0;
  }
  return 1;
}

/* lc->sigma: each cloud's coverage passes along X, Y, Z over its nodes,
 * then its extinction (see coverage_line).  0 when out of memory. */
static int build_sigma(Job *job, Worker *workers, int threads)
{
  const RE_Render *re = job->re;
  LightCache *lc = job->lc;
  memset(lc->sigma, 0, sizeof(float) * lc->nodes);
  job->cov = malloc(sizeof(float) * lc->nodes);
  job->in = malloc(lc->nodes);
  if (!job->cov || !job->in) {
    free(job->cov);
    free(job->in);
    job->cov = NULL;
    job->in = NULL;
    return 0;
  }
  const int maxc = re->clouds->totcloud < LC_MAX_CLOUDS ? re->clouds->totcloud : LC_MAX_CLOUDS;
  for (int c = 0; c < maxc && !lc_job_stopped(job); c++) {
    if (!cloud_node_box(re, lc, c, job->box_lo, job->box_hi)) continue;
    job->cloud = c;
    int len[3];
    for (int a = 0; a < 3; a++) len[a] = job->box_hi[a] - job->box_lo[a] + 1;
    for (int q = 0; q < 3 && !lc_job_stopped(job); q++) {
      job->line_axis = q;
      lc_job_run(job, workers, threads, coverage_line, len[(q + 1) % 3] * len[(q + 2) % 3]);
    }
    if (!lc_job_stopped(job)) lc_job_run(job, workers, threads, coverage_sigma_row, len[1] * len[2]);
  }
  free(job->cov);
  free(job->in);
  job->cov = NULL;
  job->in = NULL;
  return 1;
}

/* Lamp l's sums over directions, T (RGB) in lc->surf[l] and K = exp(-tau)
 * in lc->tau[l], as the two factors the lookup interpolates: the optical
 * depth -ln K and the surfaces' part S = T / K (T = S K at the nodes; S = 1
 * everywhere frees it; one channel when grey).  A node of K = 0 (beyond
 * float range) keeps tau = LC_TAU_MAX and S = 0. */
static void split_factors(LightCache *lc, int l)
{
  float *k = lc->tau[l], *t = lc->surf[l];
  int ones = 1;
  for (size_t i = 0; i < lc->nodes; i++) {
    for (int c = 0; c < 3; c++) {
      ones &= t[3 * i + c] == k[i];
      t[3 * i + c] = k[i] > 0.0f ? fminf(1.0f, t[3 * i + c] / k[i]) : 0.0f;
    }
    k[i] = k[i] > 0.0f ? fminf(-logf(k[i]), LC_TAU_MAX) : LC_TAU_MAX;
  }
  if (ones) {
    free(lc->surf[l]);
    lc->surf[l] = NULL;
    return;
  }
  lc->grey[l] = keep_grey(&lc->surf[l], lc->nodes);
}

/* The shadow-casting lamps' count when the cache is worth building for re
 * (on, clouds, raytraced shadows, a Cloud material receiving them: *r_receiver),
 * else 0. */
static int cached_lamps(const RE_Render *re, const Material **r_receiver)
{
  const RenderSettings *rs = re->rs;
  if (!rs->use_light_cache || re->clouds == NULL || !rs->use_shadows || !rs->use_raytrace)
    return 0;
  *r_receiver = cloud_receiver(re);
  if (*r_receiver == NULL) return 0;
  int ncached = 0;
  for (int l = 0; l < re->totlamp; l++) ncached += re->lamps[l].shadow;
  return ncached;
}

/* lc's nodes for resolution res over the box bmin..bmax of largest extent
 * ext: about res^3 nodes whatever the box's shape (a 160 x 160 x 6 layer
 * gets cells as fine as a cube of its volume would, not 64 nodes along 160
 * units), axes thinner than ext / res counting as that; cubic cells, the
 * grid centred on the box with LC_MARGIN_CELLS beyond it. */
static void grid_place(LightCache *lc, const float bmin[3], const float bmax[3], float ext,
                       float res)
{
  double vol = 1.0;
  for (int a = 0; a < 3; a++) vol *= fmax((double)bmax[a] - bmin[a], (double)ext / (res - 1.0f));
  const float cell = (float)(cbrt(vol) / (res - 1.0f));
  size_t nodes = 1;
  for (int a = 0; a < 3; a++) {
    int n = (int)ceilf((bmax[a] - bmin[a]) / cell + 2.0f * LC_MARGIN_CELLS) + 1;
    if (n < LC_MIN_NODES) n = LC_MIN_NODES;
    lc->n[a] = n;
    lc->cell[a] = cell;
    lc->inv_cell[a] = 1.0f / cell;
    lc->bmin[a] = 0.5f * (bmin[a] + bmax[a]) - 0.5f * cell * (float)(n - 1);
    nodes *= (size_t)n;
  }
  lc->nodes = nodes;
}

/* The memory the build of lc's grid takes at most: the grids (sigma, and
 * RGB S + tau per lamp in the grid, ncached of them, until a grey one is
 * shrunk), and the largest working memory of a stage (the extinction's
 * coverage, a lamp's rays). */
static double grid_build_bytes(const RE_Render *re, const LightCache *lc, int ncached)
{
  double work = (double)lc->nodes * (sizeof(float) + 1.0); /* the extinction's coverage passes */
  for (int l = 0; l < re->totlamp; l++) {
    const LampRen *lr = &re->lamps[l];
    if (!lr->shadow || lc->mapped[l]) continue; /* suns, Spots: their maps (lamp_maps) */
    work = fmax(work, (double)lc_local_sweep_bytes(lc, lr->co));
  }
  return (double)lc->nodes * sizeof(float) * (1.0 + 4.0 * ncached) + work;
}

/* The lamps re caches in the grid: those with shadows but the mapped ones
 * (lc->mapped: their maps, light_cache_sunmap.c). */
static int grid_lamps(const RE_Render *re, const LightCache *lc)
{
  int n = 0;
  for (int l = 0; l < re->totlamp; l++) n += re->lamps[l].shadow && !lc->mapped[l];
  return n;
}

/* The lamps re caches in maps. */
static int map_lamps(const RE_Render *re, const LightCache *lc)
{
  int n = 0;
  for (int l = 0; l < re->totlamp; l++) n += re->lamps[l].shadow && lc->mapped[l];
  return n;
}

/* lc's grid over the clouds' box at rs->light_cache_resolution, lowered by
 * LC_SHRINK (with a warning) until grid_build_bytes fits
 * rs->light_cache_max_mb (ncached: the lamps in the grid). */
static void grid_layout(RE_Render *re, LightCache *lc, int ncached)
{
  const RenderSettings *rs = re->rs;
  float bmin[3], bmax[3];
  clouds_bounds(re, 0, re->clouds->totcloud, bmin, bmax);
  float ext = 0.0f;
  for (int a = 0; a < 3; a++) ext = fmaxf(ext, bmax[a] - bmin[a]);
  if (!(ext > 0.0f) || !isfinite(ext)) ext = 1.0f;
  const double limit = (double)rs->light_cache_max_mb * 1024.0 * 1024.0;
  float res = (float)rs->light_cache_resolution;
  /* no lamp in the grid and no walks: only the suns' maps serve, the grid is
   * the smallest (its extinction is not built) */
  if (ncached == 0 && lc_ms_material(re) == NULL) res = (float)LC_MIN_NODES + 1.0f;
  for (;;) {
    grid_place(lc, bmin, bmax, ext, res);
    if (grid_build_bytes(re, lc, ncached) <= limit || res <= (float)LC_MIN_NODES + 1.0f) break;
    res = fmaxf((float)LC_MIN_NODES + 1.0f, floorf(res * LC_SHRINK));
  }
  if (res < (float)rs->light_cache_resolution && (ncached > 0 || lc_ms_material(re))) {
    scene_warning(re->scene,
                  "light cache: resolution lowered from %d to %d to stay within "
                  "light_cache_max_mb %g",
                  rs->light_cache_resolution, (int)res, (double)rs->light_cache_max_mb);
  }
}

/* lc's per-lamp tables and sigma (the lamps' grids come later, per lamp),
 * and the casters around the grid: those overlapping the zone
 * LC_RAY_ZONE_CELLS around it, where the sweeps follow rays.  0 when out of
 * memory. */
static int grid_alloc(const RE_Render *re, LightCache *lc)
{
  const size_t nl = (size_t)re->totlamp > 0 ? (size_t)re->totlamp : 1;
  lc->totlamp = re->totlamp;
  lc->sigma = malloc(sizeof(float) * lc->nodes);
  lc->tau = calloc(nl, sizeof(float *));
  lc->surf = calloc(nl, sizeof(float *));
  lc->grey = calloc(nl, 1);
  lc->sun = calloc(nl, sizeof(SunLamp *));
  if (!lc->sigma || !lc->tau || !lc->surf || !lc->grey || !lc->sun) return 0;
  float zone_lo[3], zone_hi[3];
  for (int a = 0; a < 3; a++) {
    zone_lo[a] = lc->bmin[a] - LC_RAY_ZONE_CELLS * lc->cell[a];
    zone_hi[a] = lc->bmin[a] + lc->cell[a] * ((float)(lc->n[a] - 1) + LC_RAY_ZONE_CELLS);
  }
  find_casters(re, lc, zone_lo, zone_hi, &lc->any_casters, &lc->casters_inside);
  return 1;
}

/* Lamp lr's shadow directions into samples (at most LC_MAX_DIRECTIONS):
 * the centre for a sharp lamp, Constant QMC (Hammersley) points for a soft
 * one; returns their count. */
static int lamp_directions(const LampRen *lr, float (*samples)[2])
{
  int total = lr->soft ? lamp_shadow_samples(lr) : 1;
  if (total > LC_MAX_DIRECTIONS) total = LC_MAX_DIRECTIONS;
  for (int s = 0; s < total; s++) {
    if (total == 1) samples[s][0] = samples[s][1] = 0.5f;
    else qmc_hammersley((uint32_t)s, (uint32_t)total, samples[s]);
  }
  return total;
}

/* Sweeps of the lamp at a point job->lr into job->accum / accum_k, one per
 * direction of samples[0..total-1], each weighted 1 / total, from its
 * sample point (a soft lamp's disc faces the grid's centre).  0 when out of
 * memory. */
static int lamp_sweeps(Job *job, Worker *workers, int threads, float (*samples)[2], int total)
{
  const LampRen *lr = job->lr;
  const LightCache *lc = job->lc;
  int failed = 0;
  job->weight = 1.0f / (float)total;
  float centre[3];
  for (int k = 0; k < 3; k++) centre[k] = lc->bmin[k] + 0.5f * lc->cell[k] * (float)(lc->n[k] - 1);
  for (int s = 0; s < total && !failed && !lc_job_stopped(job); s++) {
    float dir[3];
    const float dist = lamp_shadow_target(lr, centre, samples[s], dir);
    for (int k = 0; k < 3; k++) job->face.P[k] = lr->soft ? centre[k] + dist * dir[k] : lr->co[k];
    failed = !lc_local_sweep(job, workers, threads);
  }
  return !failed;
}

/* Spot lr's shadow points into pts (at most LC_MAX_DIRECTIONS: its centre,
 * or a soft one's Hammersley points on the disc facing the clouds' centre
 * c, as lamp_sweeps's), and the maps' axis and cone: a sharp Spot's own
 * (*r_axis = lr->vec, the tangent of its half angle, a square one's corner
 * sqrt 2 wider), none for a soft one (each point looks at c).  Returns the
 * points' count. */
static int spot_points(const LampRen *lr, const float c[3], float (*pts)[3],
                       const float **r_axis, float *r_cone_tan)
{
  float samples[LC_MAX_DIRECTIONS][2];
  const int total = lamp_directions(lr, samples);
  for (int s = 0; s < total; s++) {
    float dir[3];
    const float dist = lamp_shadow_target(lr, c, samples[s], dir);
    for (int k = 0; k < 3; k++) pts[s][k] = lr->soft ? c[k] + dist * dir[k] : lr->co[k];
  }
  *r_axis = lr->soft ? NULL : lr->vec;
  *r_cone_tan = 0.0f;
  if (!lr->soft && lr->spotsi > 0.0f) {
    const float t = sqrtf(fmaxf(0.0f, 1.0f - lr->spotsi * lr->spotsi)) / lr->spotsi;
    *r_cone_tan = lr->la->spot_square ? t * (float)M_SQRT2 : t;
  }
  return total;
}

/* lc->mapped: the lamps whose shadows go to light-aligned maps: suns, and
 * Spots whose maps cover the clouds' bounds (lc_localmap_fits; others, and
 * Lamp and Area lamps, the grid's sweep).  0 when out of memory. */
static int mark_mapped(const RE_Render *re, LightCache *lc)
{
  lc->mapped = calloc((size_t)re->totlamp > 0 ? (size_t)re->totlamp : 1, 1);
  if (!lc->mapped) return 0;
  float bmin[3], bmax[3], c[3], pts[LC_MAX_DIRECTIONS][3];
  clouds_bounds(re, 0, re->clouds->totcloud, bmin, bmax);
  for (int k = 0; k < 3; k++) c[k] = 0.5f * (bmin[k] + bmax[k]);
  for (int l = 0; l < re->totlamp; l++) {
    const LampRen *lr = &re->lamps[l];
    if (!lr->shadow || (lr->type != LA_SUN && lr->type != LA_SPOT)) continue;
    const float *axis;
    float cone_tan;
    const int n = lr->type == LA_SPOT ? spot_points(lr, c, pts, &axis, &cone_tan) : 0;
    lc->mapped[l] = lr->type == LA_SUN ||
                    lc_localmap_fits((const float(*)[3])pts, n, axis, cone_tan, bmin, bmax);
  }
  return 1;
}

/* Spot l's perspective maps (lc->sun[l], light_cache_sunmap.c), one per
 * shadow point (spot_points), over the clouds' bounds in avail_bytes.  0
 * when out of memory. */
static int lamp_spot_maps(Job *job, Worker *workers, int threads, int l, double avail_bytes)
{
  const RE_Render *re = job->re;
  job->lamp = l;
  job->lr = &re->lamps[l];
  float bmin[3], bmax[3], c[3], pts[LC_MAX_DIRECTIONS][3];
  clouds_bounds(re, 0, re->clouds->totcloud, bmin, bmax);
  for (int k = 0; k < 3; k++) c[k] = 0.5f * (bmin[k] + bmax[k]);
  const float *axis;
  float cone_tan;
  const int n = spot_points(job->lr, c, pts, &axis, &cone_tan);
  return lc_localmap_build(job, workers, threads, (const float(*)[3])pts, n, axis, cone_tan, bmin,
                           bmax, avail_bytes);
}

/* Sun l's light-aligned maps (lc->sun[l], light_cache_sunmap.c), one per
 * shadow direction, over the clouds' bounds in avail_bytes.  0 when out of
 * memory. */
static int lamp_sun_maps(Job *job, Worker *workers, int threads, int l, float (*samples)[2],
                         double avail_bytes)
{
  const RE_Render *re = job->re;
  const LampRen *lr = &re->lamps[l];
  job->lamp = l;
  job->lr = lr;
  const int total = lamp_directions(lr, samples);
  float dirs[LC_MAX_DIRECTIONS][3];
  for (int s = 0; s < total; s++) {
    const float far[3] = {0.0f, 0.0f, 0.0f};
    lamp_shadow_target(lr, far, samples[s], dirs[s]);
  }
  float bmin[3], bmax[3];
  clouds_bounds(re, 0, re->clouds->totcloud, bmin, bmax);
  return lc_sunmap_build(job, workers, threads, (const float(*)[3])dirs, total, bmin, bmax,
                         avail_bytes);
}

/* Lamp l's grid (lc->tau[l], lc->surf[l]): its sweeps summed, then split
 * into the factors the lookup interpolates.  0 when out of memory. */
static int lamp_grid(Job *job, Worker *workers, int threads, int l, float (*samples)[2])
{
  LightCache *lc = job->lc;
  const LampRen *lr = &job->re->lamps[l];
  lc->surf[l] = calloc(3 * lc->nodes, sizeof(float));
  lc->tau[l] = calloc(lc->nodes, sizeof(float));
  if (!lc->surf[l] || !lc->tau[l]) return 0;
  job->lamp = l;
  job->lr = lr;
  job->accum = lc->surf[l];
  job->accum_k = lc->tau[l];
  const int total = lamp_directions(lr, samples);
  if (!lamp_sweeps(job, workers, threads, samples, total)) return 0;
  if (!lc_job_stopped(job)) split_factors(lc, l);
  return 1;
}

/* The memory of the grids kept (sigma, each cached lamp's tau and S). */
static uint64_t grid_kept_bytes(const LightCache *lc)
{
  size_t channels = 1; /* sigma */
  uint64_t sun = 0;
  for (int l = 0; l < lc->totlamp; l++) {
    channels += lc->tau[l] ? 1 : 0;
    channels += lc->surf[l] ? (lc->grey[l] ? 1 : 3) : 0;
    if (lc->sun[l]) sun += lc_sunmap_bytes(lc->sun[l]);
  }
  uint64_t ms = 0;
  if (lc->ms) ms = (uint64_t)lc->ms->nodes * (uint64_t)lc->ms->nc * 3u * sizeof(float);
  return (uint64_t)(lc->nodes * sizeof(float) * channels) + ms + sun;
}

/* lc->sigma, then the grid of every shadow-casting lamp, on `threads`
 * workers shading as receiver, then the radiance grid of multiple
 * scattering PATHS when a material asks for it (light_cache_ms.c, in what
 * light_cache_max_mb leaves); the workers' counters added to r_stats.
 * 0 when out of memory; job->stop set when cb cancelled. */
static int grid_fill(RE_Render *re, LightCache *lc, Job *job, int threads,
                     const Material *receiver, RE_Stats *r_stats)
{
  Worker *workers = calloc((size_t)threads, sizeof(Worker));
  float(*samples)[2] = malloc(sizeof(float[2]) * LC_MAX_DIRECTIONS);
  if (!workers || !samples) {
    free(workers);
    free(samples);
    return 0;
  }
  for (int t = 0; t < threads; t++) {
    workers[t].shi.re = re;
    workers[t].shi.ma = receiver;
  }
  const Material *ms = lc_ms_material(re);
  const int ngrid = grid_lamps(re, lc);
  /* the extinction grid serves the lamps in the grid and the walks only */
  memset(lc->sigma, 0, sizeof(float) * lc->nodes);
  int failed = (ngrid > 0 || ms) && !build_sigma(job, workers, threads);
  const double limit = (double)re->rs->light_cache_max_mb * 1024.0 * 1024.0;
  const double map_bytes = (limit - grid_build_bytes(re, lc, ngrid)) /
                           (double)(map_lamps(re, lc) > 0 ? map_lamps(re, lc) : 1);
  for (int l = 0; l < re->totlamp && !failed && !lc_job_stopped(job); l++) {
    if (!re->lamps[l].shadow) continue;
    if (!lc->mapped[l]) failed = !lamp_grid(job, workers, threads, l, samples);
    else if (re->lamps[l].type == LA_SUN)
      failed = !lamp_sun_maps(job, workers, threads, l, samples, map_bytes);
    else failed = !lamp_spot_maps(job, workers, threads, l, map_bytes);
  }
  if (ms && !failed && !lc_job_stopped(job)) {
    failed = !lc_ms_build(job, workers, threads, ms, limit - (double)grid_kept_bytes(lc));
  }
  for (int t = 0; t < threads; t++) stats_add_build(r_stats, &workers[t].shi.stats);
  free(workers);
  free(samples);
  return !failed;
}

/* Whether a cloud is one the cache cannot stand for, warned (naming the
 * object, or the material and field) when so: then there is no cache and
 * the shadows are marched.
 * - An open mesh: the maps' lines pair its crossings as a closed mesh's
 *   (lc_line_intervals), the shadow rays by parity (hard case open_mesh:
 *   RMSE 0.098 against marching, a bright wedge);
 * - a ShadStep of a textured cloud at least its bounds' extent: the shadow
 *   march takes one sample of the medium a cloud (at its segment's middle),
 *   the maps one a texel line (at the line's), so the two estimates differ
 *   (hard case huge_step: RMSE 0.011), and marching costs as little. */
static int cache_declined(const RE_Render *re)
{
  const CloudSet *cs = re->clouds;
  for (int c = 0; cs && c < cs->totcloud; c++) {
    const CloudObject *co = &cs->objects[c];
    const char *name = SCENE_OBJECTS(re->scene)[co->object].name;
    if (!co->closed) {
      scene_warning(re->scene, "object '%s': the light cache is not used, as its Cloud mesh is "
                    "not closed: shadows are marched", name);
      return 1;
    }
    const MaterialRen *mr = cloud_material(re, c);
    float ext = 0.0f;
    for (int a = 0; a < 3; a++) ext = fmaxf(ext, co->bmax[a] - co->bmin[a]);
    if (mr->stack && mr->shad_step >= ext) {
      scene_warning(re->scene, "material '%s': the light cache is not used, as shad_step %g "
                    "spans the whole of object '%s' (one shadow sample a cloud): shadows are "
                    "marched", mr->ma->name, (double)mr->shad_step, name);
      return 1;
    }
  }
  return 0;
}

LightCache *light_cache_build(RE_Render *re, int threads, const RE_Callbacks *cb,
                              RE_Stats *r_stats, int *r_failed, int *r_cancelled)
{
  *r_failed = 0;
  *r_cancelled = 0;
  const Material *receiver = NULL;
  const int ncached = cached_lamps(re, &receiver);
  if (ncached == 0 || cache_declined(re)) return NULL;
  LightCache *lc = calloc(1, sizeof(*lc));
  if (!lc) goto nomem;
  if (!mark_mapped(re, lc)) goto nomem;
  grid_layout(re, lc, grid_lamps(re, lc));
  if (!grid_alloc(re, lc)) goto nomem;
  if (threads < 1) threads = 1;
  if (threads > 64) threads = 64;
  Job job;
  memset(&job, 0, sizeof(job));
  job.re = re;
  job.lc = lc;
  job.run = lc_job_run;
  job.receiver = receiver;
  job.cb = cb;
  pthread_mutex_init(&job.lock, NULL);
  const int filled = grid_fill(re, lc, &job, threads, receiver, r_stats);
  pthread_mutex_destroy(&job.lock);
  if (!filled) goto nomem;
  if (lc_job_stopped(&job)) {
    light_cache_free(lc);
    *r_cancelled = 1;
    return NULL;
  }
  lc->key = light_cache_key(re);
  lc->bytes = grid_kept_bytes(lc);
  r_stats->light_cache_nodes += lc->nodes;
  for (int l = 0; l < lc->totlamp; l++) {
    for (int s = 0; lc->sun[l] && s < lc->sun[l]->ndir; s++) {
      const SunMap *m = &lc->sun[l]->maps[s];
      r_stats->light_cache_texels += (uint64_t)m->n[0] * (uint64_t)m->n[1];
      r_stats->light_cache_texel_nodes += m->nodes;
    }
  }
  r_stats->light_cache_bytes += lc->bytes;
  return lc;

nomem:
  light_cache_free(lc);
  snprintf(re->error, sizeof(re->error), "out of memory building the light cache");
  *r_failed = 1;
  return NULL;
}

int light_cache_has(const LightCache *lc, int lamp)
{
  return lc != NULL && lamp >= 0 && lamp < lc->totlamp &&
         (lc->tau[lamp] != NULL || lc->sun[lamp] != NULL);
}

int light_cache_lookup(const LightCache *lc, int lamp, const float co[3], float r_shadow[3])
{
  return light_cache_lookup_cursor(lc, lamp, co, NULL, r_shadow);
}

int light_cache_lookup_cursor(const LightCache *lc, int lamp, const float co[3],
                              LightCacheCursor *cur, float r_shadow[3])
{
  if (!light_cache_has(lc, lamp)) return 0;
  float tau, grey;
  if (lc->sun[lamp]) {
    const int res = lc_sunmap_lookup_cursor(lc->sun[lamp], co, cur, &tau, r_shadow);
    const float k = expf(-tau);
    for (int c = 0; c < 3; c++) r_shadow[c] *= k;
    return res;
  }
  lc_grid_sample(lc, lc->tau[lamp], 1, co, &tau);
  const float k = expf(-tau);
  if (lc->surf[lamp] == NULL) {
    r_shadow[0] = r_shadow[1] = r_shadow[2] = k;
  }
  else if (lc->grey[lamp]) {
    /* the same operations on the same values as the RGB path: the same bits */
    lc_grid_sample(lc, lc->surf[lamp], 1, co, &grey);
    r_shadow[0] = r_shadow[1] = r_shadow[2] = k * grey;
  }
  else {
    lc_grid_sample(lc, lc->surf[lamp], 3, co, r_shadow);
    for (int c = 0; c < 3; c++) r_shadow[c] *= k;
  }
  return 1;
}

int light_cache_lookup_parts(const LightCache *lc, int lamp, const float co[3], float *r_tau,
                             float r_surf[3])
{
  return light_cache_lookup_parts_cursor(lc, lamp, co, NULL, r_tau, r_surf);
}

int light_cache_lookup_parts_cursor(const LightCache *lc, int lamp, const float co[3],
                                    LightCacheCursor *cur, float *r_tau, float r_surf[3])
{
  if (!light_cache_has(lc, lamp)) return 0;
  if (lc->sun[lamp]) return lc_sunmap_lookup_cursor(lc->sun[lamp], co, cur, r_tau, r_surf);
  lc_grid_sample(lc, lc->tau[lamp], 1, co, r_tau);
  if (lc->surf[lamp] == NULL) {
    r_surf[0] = r_surf[1] = r_surf[2] = 1.0f;
  }
  else if (lc->grey[lamp]) {
    lc_grid_sample(lc, lc->surf[lamp], 1, co, r_surf);
    r_surf[1] = r_surf[2] = r_surf[0];
  }
  else {
    lc_grid_sample(lc, lc->surf[lamp], 3, co, r_surf);
  }
  return 1;
}

/* FNV-1a, 64 bits: offset basis and prime of the published definition. */
#define FNV_OFFSET 14695981039346656037ull
#define FNV_PRIME 1099511628211ull

static uint64_t fnv(uint64_t h, const void *data, size_t len)
{
  const unsigned char *p = data;
  for (size_t i = 0; i < len; i++) h = (h ^ p[i]) * FNV_PRIME;
  return h;
}

uint64_t light_cache_key(const RE_Render *re)
{
  const RE_Scene *sc = re->scene;
  const RenderSettings *rs = re->rs;
  uint64_t h = FNV_OFFSET;
  const int set[9] = {rs->use_light_cache, rs->light_cache_resolution, rs->use_shadows,
                      rs->use_raytrace, rs->use_clouds, 0, rs->ms_resolution, rs->ms_walks,
                      rs->ms_order};
  h = fnv(h, set, sizeof(set));
  h = fnv(h, &rs->light_cache_max_mb, sizeof(float));
  if (rs->ms_order == 0) { /* PATHS' order 0 holds the camera's lobe: the view's own */
    h = fnv(h, &re->cam.ortho, sizeof(int));
    h = fnv(h, re->cam.matrix, sizeof(float) * 16);
  }
  /* whole datablocks (zero-initialised, so padding hashes the same) */
  static const RE_DataType plain[] = {RE_DATA_TEXTURE, RE_DATA_MATERIAL, RE_DATA_LAMP};
  static const size_t sizes[] = {sizeof(Tex), sizeof(Material), sizeof(Lamp)};
  for (int t = 0; t < 3; t++) {
    const int n = sc->lists[plain[t]].count;
    h = fnv(h, &n, sizeof(n));
    h = fnv(h, sc->lists[plain[t]].items, (size_t)n * sizes[t]);
  }
  /* objects that can matter: those with a mesh, and those a texture slot
   * maps through (an Empty moving its texture); not other Empties */
  const int nob = sc->lists[RE_DATA_OBJECT].count;
  for (int o = 0; o < nob; o++) {
    const Object *ob = &SCENE_OBJECTS(sc)[o];
    int used = ob->mesh_id >= 0;
    for (int m = 0; m < sc->lists[RE_DATA_MATERIAL].count && !used; m++) {
      for (int t = 0; t < RE_MAX_MTEX && !used; t++) {
        used = SCENE_MATERIALS(sc)[m].mtex[t].object_id == o;
      }
    }
    if (used) h = fnv(h, ob, sizeof(Object));
  }
  const int nme = sc->lists[RE_DATA_MESH].count;
  for (int m = 0; m < nme; m++) {
    const Mesh *me = &SCENE_MESHES(sc)[m];
    h = fnv(h, me->name, sizeof(me->name));
    h = fnv(h, &me->auto_texspace, sizeof(int));
    h = fnv(h, me->texspace_location, sizeof(float) * 6);
    h = fnv(h, &me->totvert, sizeof(int) * 2);
    if (me->co) h = fnv(h, me->co, sizeof(float) * 3 * (size_t)me->totvert);
    if (me->tris) h = fnv(h, me->tris, sizeof(int) * 3 * (size_t)me->tottri);
    if (me->mat_index) h = fnv(h, me->mat_index, sizeof(int) * (size_t)me->tottri);
  }
  const int nim = sc->lists[RE_DATA_IMAGE].count; /* the pixels Image textures sample */
  for (int i = 0; i < nim; i++) {
    const Image *im = &SCENE_IMAGES(sc)[i];
    h = fnv(h, im->name, sizeof(im->name));
    h = fnv(h, &im->colorspace, sizeof(int) * 4); /* colorspace, use_alpha, width, height */
    if (im->pixels) h = fnv(h, im->pixels, sizeof(float) * 4 * (size_t)im->width * (size_t)im->height);
  }
  if (sc->lists[RE_DATA_VOXEL].count > 0) { /* the grids Voxel Data and volume objects sample */
    const uint64_t v = voxel_scene_digest(sc);
    h = fnv(h, &v, sizeof(v));
  }
  return h;
}

uint64_t light_cache_key_of(const LightCache *lc) { return lc->key; }
uint64_t light_cache_bytes(const LightCache *lc) { return lc->bytes; }
