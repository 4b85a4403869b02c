/* SPDX-License-Identifier: GPL-2.0-or-later
 * The Cloud material's preparation and its cloud memory slots (see clouds.h;
 * thesis chapter 6, appendix 3; DESIGN pipeline step 4): which objects are
 * clouds, whether their meshes are closed, their bounds, Orco map and
 * empty-space grid, and the slots a camera ray opens and closes at their
 * faces.  The march itself is cloud_march.c. */
#include <float.h>
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "clouds.h"

static const Material *hit_material(const RE_Render *re, const RayHit *h,
                                    const MaterialRen **r_mr)
{
  const int id = (h->material >= 0 && h->material < re->totmat) ? h->material : re->totmat;
  *r_mr = &re->mats[id];
  return re->mats[id].ma;
}

/* ------------------------------------------------------------ preparation */

typedef struct EdgeRec {
  uint64_t key; /* min vertex << 32 | max vertex */
  int forward;  /* the face runs min -> max */
} EdgeRec;

static int edge_cmp(const void *pa, const void *pb)
{
  const EdgeRec *a = pa, *b = pb;
  if (a->key != b->key) return a->key < b->key ? -1 : 1;
  return a->forward - b->forward;
}

/* Closed: every edge is shared by exactly two faces that run it in opposite
 * directions (a consistently wound 2-manifold).  Faces with a repeated
 * vertex have no area and are left out.  Returns -1 when out of memory. */
static int mesh_closed(const Mesh *me)
{
  EdgeRec *e = malloc(sizeof(EdgeRec) * 3 * (size_t)(me->tottri ? me->tottri : 1));
  if (!e) return -1;
  int n = 0;
  for (int f = 0; f < me->tottri; f++) {
    const int *t = &me->tris[3 * f];
    if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0]) continue;
    for (int c = 0; c < 3; c++) {
      const uint32_t a = (uint32_t)t[c], b = (uint32_t)t[(c + 1) % 3];
      e[n].forward = a < b;
      e[n].key = a < b ? ((uint64_t)a << 32 | b) : ((uint64_t)b << 32 | a);
      n++;
    }
  }
  qsort(e, (size_t)n, sizeof(EdgeRec), edge_cmp);
  int closed = n > 0;
  for (int i = 0; i < n && closed; i += 2) {
    closed = i + 1 < n && e[i].key == e[i + 1].key && e[i].forward == 0 && e[i + 1].forward == 1 &&
             (i + 2 >= n || e[i + 2].key != e[i].key);
  }
  free(e);
  return closed;
}

/* Signed volume of a mesh in object space (divergence theorem:
 * V = sum over faces of v0 . (v1 x v2) / 6): negative when the faces point inward. */
static double mesh_signed_volume(const Mesh *me)
{
  double v = 0.0;
  for (int f = 0; f < me->tottri; f++) {
    const float *a = &me->co[3 * me->tris[3 * f]], *b = &me->co[3 * me->tris[3 * f + 1]],
                *c = &me->co[3 * me->tris[3 * f + 2]];
    v += (double)a[0] * ((double)b[1] * c[2] - (double)b[2] * c[1]) +
         (double)a[1] * ((double)b[2] * c[0] - (double)b[0] * c[2]) +
         (double)a[2] * ((double)b[0] * c[1] - (double)b[1] * c[0]);
  }
  return v / 6.0;
}

static int object_uses_cloud(const RE_Render *re, const Object *ob, const Mesh *me)
{
  for (int f = 0; f < me->tottri; f++) {
    const int slot = me->mat_index[f] < RE_MAX_OBJECT_MATERIALS ? me->mat_index[f] : 0;
    const int id = ob->material_ids[slot];
    const Material *ma = re->mats[(id >= 0 && id < re->totmat) ? id : re->totmat].ma;
    if (ma->type == MA_TYPE_CLOUD) return 1;
  }
  return 0;
}

static const MaterialRen *object_cloud_material(const RE_Render *re, int object);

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

/* Whether cell (x, y, z) of cloud co's grid is provably empty.  The cell's
 * Orco box is the hull of its eight corners mapped in double (the affine map
 * takes boxes to parallelepipeds whose hull those corners span), rounded
 * outward to float, as medium_eval rounds the coordinates it evaluates. */
static int cell_bound_empty(const CloudObject *co, int x, int y, int z)
{
  const int ijk[3] = {x, y, z};
  double lo[3], hi[3];
  float glo[3], ghi[3], olo[3], ohi[3];
  for (int k = 0; k < 3; k++) {
    lo[k] = co->empty_org[k] + co->empty_size[k] * ijk[k];
    hi[k] = co->empty_org[k] + co->empty_size[k] * (ijk[k] + 1);
    glo[k] = float_down(lo[k]);
    ghi[k] = float_up(hi[k]);
  }
  double omin[3] = {INFINITY, INFINITY, INFINITY}, omax[3] = {-INFINITY, -INFINITY, -INFINITY};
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
  const MaterialRen *mr = co->empty_mr;
  float alo, ahi;
  tex_stack_alpha_bounds(mr->stack, olo, ohi, glo, ghi, mr->ma->alpha, &alo, &ahi);
  return ahi == 0.0f;
}

/* One thread's share of the grid: the z layers first, first + step, ... */
typedef struct GridJob {
  CloudObject *co;
  int first, step;
  int centres;            /* test each row's centres before bounding */
  uint64_t dense, proven; /* cells shown not empty by a centre, cells proven empty */
} GridJob;

/* Which cells of row (y, z) are shown not empty by their centre: Alpha > 0
 * there, as the march evaluates it (medium_eval: the material's channels
 * blended by tex_stack_eval_n, clamped; NaN is no proof).  The bound holds
 * for every point of the cell, so it cannot be 0 where one point is not;
 * such a cell needs no bound (~50 ns a centre, in one batch per row, against
 * ~1 us a bound: 3206 of demo_smoke's 4096 cells, all of demo_dust's). */
static void row_dense(const CloudObject *co, int y, int z, unsigned char *dense)
{
  const int n = CLOUD_EMPTY_CELLS;
  const TexChannels base = cloud_base_channels(co->empty_mr->ma);
  TexInput in[CLOUD_EMPTY_CELLS];
  TexChannels ch[CLOUD_EMPTY_CELLS];
  memset(in, 0, sizeof(in)); /* media have no normal, UV or window position */
  for (int x = 0; x < n; x++) {
    const int ijk[3] = {x, y, z};
    double p[3];
    for (int k = 0; k < 3; k++) {
      p[k] = co->empty_org[k] + co->empty_size[k] * (ijk[k] + 0.5);
      in[x].glob[k] = (float)p[k];
    }
    for (int i = 0; i < 3; i++)
      in[x].orco[i] = (float)(co->orco[i][0] * p[0] + co->orco[i][1] * p[1] +
                              co->orco[i][2] * p[2] + co->orco[i][3]);
    ch[x] = base;
  }
  tex_stack_eval_n(co->empty_mr->stack, in, ch, n);
  for (int x = 0; x < n; x++) dense[x] = ch[x].alpha > 0.0f; /* after clamping too */
}

static void *grid_layers(void *arg)
{
  GridJob *j = arg;
  const int n = CLOUD_EMPTY_CELLS;
  unsigned char dense[CLOUD_EMPTY_CELLS] = {0};
  for (int z = j->first; z < n; z += j->step) {
    for (int y = 0; y < n; y++) {
      if (j->centres) row_dense(j->co, y, z, dense);
      for (int x = 0; x < n; x++) {
        const int e = dense[x] ? 0 : cell_bound_empty(j->co, x, y, z);
        j->co->empty[((size_t)z * n + y) * n + x] = (unsigned char)e;
        j->dense += dense[x];
        j->proven += (uint64_t)e;
      }
    }
  }
  return NULL;
}

static int all_transparent(const RayHit *h, void *user) { return 0; }

/* Whether some empty cell of co's grid has its centre inside co's mesh, so
 * that a march can sample it.  Empty cells outside the mesh (a cylinder's
 * bounding-box corners, where its Blend sphere is 0) skip nothing, and a grid
 * of only those would cost every sample a look-up for nothing (demo_smoke
 * without shadows: 11 % of its frame).  The centres are classified by parity
 * along one ray per row of cells, 256 rays for the 16^3 grid. */
static int empty_cell_inside(const RE_Render *re, const CloudObject *co)
{
  const int n = CLOUD_EMPTY_CELLS;
  const double x0 = co->empty_org[0] - co->empty_size[0]; /* a cell before the grid */
  const float dir[3] = {1.0f, 0.0f, 0.0f};
  RayHit hits[RAY_MAX_HITS];
  for (int z = 0; z < n; z++) {
    for (int y = 0; y < n; y++) {
      int row_empty = 0;
      for (int x = 0; x < n && !row_empty; x++)
        row_empty = co->empty[((size_t)z * n + y) * n + x];
      if (!row_empty) continue;
      const float orig[3] = {(float)x0, (float)(co->empty_org[1] + co->empty_size[1] * (y + 0.5)),
                             (float)(co->empty_org[2] + co->empty_size[2] * (z + 0.5))};
      const float tmax = (float)(co->empty_size[0] * (n + 2));
      const int nh = ray_facelist(re->tracer, orig, dir, 0.0f, tmax, all_transparent, NULL, hits,
                                  NULL);
      int h = 0, inside = 0;
      for (int x = 0; x < n; x++) {
        /* the centre's distance along the row from the ray's origin */
        const double tc = co->empty_size[0] * (x + 1.5);
        for (; h < nh && hits[h].t < tc; h++) inside ^= hits[h].object == co->object;
        if (inside && co->empty[((size_t)z * n + y) * n + x]) return 1;
      }
    }
  }
  return 0;
}

/* Threads that settle a grid's layers: bounding all 16^3 cells would be 4 ms
 * (~1 us each), half that on two cores; more would idle on 16 layers. */
#define GRID_THREADS_MAX 16

/* The empty-space grid of cloud co, every cell settled (dense at its centre,
 * or bounded), on the render's threads.  BI_CLOUDS_GRID_CENTRES=off in the
 * environment bounds every cell, for comparison (the same grid).  A grid
 * without an empty cell inside the mesh is dropped, so the march looks
 * nothing up (demo_clouds, demo_dust: their noise textures reach 0 nowhere
 * over a whole cell; demo_smoke: only outside its cylinder).
 * Returns 0 when out of memory (no grid is not an error: a cloud without
 * texture has none). */
static int empty_grid_build(RE_Render *re, CloudObject *co)
{
  const MaterialRen *mr = object_cloud_material(re, co->object);
  if (mr->stack == NULL) return 1;
  const int n = CLOUD_EMPTY_CELLS;
  co->empty = malloc((size_t)n * n * n);
  if (!co->empty) return 0;
  co->empty_mr = mr;
  for (int k = 0; k < 3; k++) {
    co->empty_org[k] = co->bmin[k];
    co->empty_size[k] = ((double)co->bmax[k] - co->bmin[k]) / n;
    if (!(co->empty_size[k] > 0.0)) co->empty_size[k] = 1.0; /* a flat cloud: one layer */
    co->empty_inv[k] = 1.0 / co->empty_size[k];
  }
  long threads = re->rs->threads > 0 ? re->rs->threads : sysconf(_SC_NPROCESSORS_ONLN);
  if (threads < 1) threads = 1;
  if (threads > GRID_THREADS_MAX) threads = GRID_THREADS_MAX;
  const int centres = re->rs->use_grid_centres;
  GridJob jobs[GRID_THREADS_MAX];
  pthread_t tid[GRID_THREADS_MAX];
  int helpers = 0; /* threads 1..helpers started; this one is thread 0 */
  while (helpers + 1 < threads) {
    const int t = helpers + 1;
    jobs[t] = (GridJob){co, t, (int)threads, centres, 0, 0};
    if (pthread_create(&tid[t], NULL, grid_layers, &jobs[t]) != 0) break;
    helpers = t;
  }
  const int all = helpers + 1 == threads;
  uint64_t dense = 0, proven = 0;
  if (all) {
    jobs[0] = (GridJob){co, 0, (int)threads, centres, 0, 0};
    grid_layers(&jobs[0]);
    dense = jobs[0].dense, proven = jobs[0].proven;
  }
  for (int t = 1; t <= helpers; t++) {
    pthread_join(tid[t], NULL);
    dense += jobs[t].dense, proven += jobs[t].proven;
  }
  if (!all) {
    /* a thread did not start: the whole grid on this one, after the others */
    jobs[0] = (GridJob){co, 0, 1, centres, 0, 0};
    grid_layers(&jobs[0]);
    dense = jobs[0].dense, proven = jobs[0].proven;
  }
  co->cells_dense = dense;
  co->cells_proven = proven;
  co->cells_bounded = (uint64_t)n * n * n - dense;
  if (!proven || !empty_cell_inside(re, co)) {
    free(co->empty);
    co->empty = NULL;
  }
  return 1;
}

uint64_t cloud_cells_bounded(const CloudSet *cs)
{
  uint64_t n = 0;
  for (int c = 0; cs && c < cs->totcloud; c++) n += cs->objects[c].cells_bounded;
  return n;
}

uint64_t cloud_cells_dense(const CloudSet *cs)
{
  uint64_t n = 0;
  for (int c = 0; cs && c < cs->totcloud; c++) n += cs->objects[c].cells_dense;
  return n;
}

uint64_t cloud_cells_proven(const CloudSet *cs)
{
  uint64_t n = 0;
  for (int c = 0; cs && c < cs->totcloud; c++) n += cs->objects[c].cells_proven;
  return n;
}

/* Widen a step so a segment across a cloud of extent `diag` takes at most
 * CLOUD_MAX_SEGMENT_SAMPLES samples. */
static float capped_step(RE_Scene *sc, const Material *ma, const char *field, float step,
                         float diag)
{
  const float min_step = diag / (float)CLOUD_MAX_SEGMENT_SAMPLES;
  if (step >= min_step) return step;
  scene_warning(sc,
                "material '%s': %s %g is below 1/%d of the cloud's extent (%g); using %g",
                ma->name, field, (double)step, CLOUD_MAX_SEGMENT_SAMPLES, (double)diag,
                (double)min_step);
  return min_step;
}

/* Pixels beyond the image a camera sample may lie: OSA's one-pixel filter
 * border plus its jitter inside the pixel. */
#define CAMERA_BORDER_PIXELS 2
/* Slack, relative to the distances involved, for the float rounding of a
 * ray's start (orig + tmin view: ~1e-7 relative). */
#define CAMERA_START_REL_EPS 1e-4

/* Whether no camera ray can start inside a cloud's bounds.  A perspective
 * ray starts at the camera's origin plus tmin = clip_start |(x, y, -1)|
 * along its unit direction (camera_ray), (x, y) on the view plane, so within
 * r = clip_start |(x, y, -1)|max of the origin; a cloud box farther than r
 * holds no start, and cloud_slots_begin has nothing to test (every camera
 * sample asked it: the shadowless demo_smoke's workers ran 1011 M
 * instructions with the test, 995 M without).  Orthographic rays start all
 * over the view plane: not decided here. */
static int camera_starts_outside(const RE_Render *re, const CloudSet *cs)
{
  const CameraRen *cam = &re->cam;
  if (cam->ortho || cam->width <= 0 || cam->height <= 0) return 0;
  const double pw = fabs((double)cam->span[0]) / cam->width;
  const double ph = fabs((double)cam->span[1]) / cam->height;
  const double x = fmax(fabs((double)cam->viewplane[0]), fabs((double)cam->viewplane[1])) +
                   CAMERA_BORDER_PIXELS * pw;
  const double y = fmax(fabs((double)cam->viewplane[2]), fabs((double)cam->viewplane[3])) +
                   CAMERA_BORDER_PIXELS * ph;
  const double r = fabs((double)cam->clip_start) * sqrt(x * x + y * y + 1.0);
  if (!isfinite(r)) return 0;
  for (int c = 0; c < cs->totcloud; c++) {
    const CloudObject *co = &cs->objects[c];
    double d2 = 0.0, scale = r;
    for (int k = 0; k < 3; k++) {
      const double o = cam->origin[k], lo = co->bmin[k], hi = co->bmax[k];
      const double e = o < lo ? lo - o : (o > hi ? o - hi : 0.0);
      d2 += e * e;
      scale += fabs(o) + fabs(lo) + fabs(hi);
    }
    if (!(sqrt(d2) > r + CAMERA_START_REL_EPS * scale)) return 0;
  }
  return 1;
}

/* Camera samples whose rays may cross the box [bmin, bmax]: the pixels of
 * the box's projection (all of them when a corner lies behind the near
 * plane) times the OSA samples. */
static double camera_samples_through(const RE_Render *re, const float bmin[3],
                                     const float bmax[3])
{
  const CameraRen *cam = &re->cam;
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  int whole = 0;
  for (int i = 0; i < 8 && !whole; i++) {
    const float c[3] = {i & 1 ? bmax[0] : bmin[0], i & 2 ? bmax[1] : bmin[1],
                        i & 4 ? bmax[2] : bmin[2]};
    float l[3];
    mat4_mul_point(l, cam->imat, c);
    double x = l[0], y = l[1];
    const double z = -l[2];
    if (!cam->ortho) {
      if (!(z > cam->clip_start)) whole = 1;
      x /= z;
      y /= z;
    }
    x = (x - cam->viewplane[0]) / cam->span[0];
    y = (y - cam->viewplane[2]) / cam->span[1];
    x0 = fmin(x0, x), x1 = fmax(x1, x), y0 = fmin(y0, y), y1 = fmax(y1, y);
  }
  double fx = 1.0, fy = 1.0;
  if (!whole) {
    fx = fmax(0.0, fmin(x1, 1.0) - fmax(x0, 0.0));
    fy = fmax(0.0, fmin(y1, 1.0) - fmax(y0, 0.0));
  }
  return ceil(fx * re->width) * ceil(fy * re->height) * re->osa;
}

/* Mean chord of a box: 4 V / S, the mean length of the lines crossing a
 * convex body (Cauchy's formula); a flat box's rays still take one sample. */
static double box_mean_chord(const float bmin[3], const float bmax[3])
{
  const double a = bmax[0] - bmin[0], b = bmax[1] - bmin[1], c = bmax[2] - bmin[2];
  const double S = 2.0 * (a * b + b * c + c * a);
  return S > 0.0 ? 4.0 * a * b * c / S : 0.0;
}

/* An estimate of the samples a frame marches in cloud co (material mr):
 * every camera sample through its box marches the box's mean chord at
 * SampStep (early stops and empty space lower the real count; a box seen
 * face on has longer chords: 0.8-1.2 of the counts in test_cancel.py's
 * scenes); each of those
 * samples marches the chord at ShadStep on every shadow ray of every lamp
 * whose shadows it takes (none with the light cache or a homogeneous
 * medium, whose shadow is a closed form).  Warns above CLOUD_WARN_SAMPLES. */
static double cloud_estimate(RE_Render *re, const CloudObject *co, const MaterialRen *mr)
{
  const Material *ma = mr->ma;
  const double chord = box_mean_chord(co->bmin, co->bmax);
  const double vol = camera_samples_through(re, co->bmin, co->bmax) *
                     fmax(1.0, chord / mr->samp_step);
  double rays = 0.0;
  if (re->rs->use_shadows && !re->rs->use_light_cache && ma->shad_density > 0.0f && mr->stack) {
    for (int l = 0; l < re->totlamp; l++) {
      const LampRen *lr = &re->lamps[l];
      if (lr->shadow) rays += lr->soft ? (double)lr->samp_x * lr->samp_y : 1.0;
    }
  }
  const double shad = vol * rays * fmax(1.0, chord / mr->shad_step);
  if (vol + shad > CLOUD_WARN_SAMPLES) {
    scene_warning(re->scene,
                  "material '%s' on object '%s': about %.2g samples to march (%.2g at SampStep "
                  "%g, %.2g on %g shadow rays each at ShadStep %g): the render will be slow; a "
                  "wider step or the light cache makes it faster",
                  ma->name, SCENE_OBJECTS(re->scene)[co->object].name, vol + shad, vol,
                  (double)mr->samp_step, shad, rays, (double)mr->shad_step);
  }
  return vol + shad;
}

CloudSet *cloud_prepare(RE_Render *re, int *r_failed)
{
  RE_Scene *sc = re->scene;
  *r_failed = 0;
  for (int m = 0; m <= re->totmat; m++) {
    re->mats[m].samp_step = re->mats[m].ma->samp_step;
    re->mats[m].shad_step = re->mats[m].ma->shad_step;
  }
  if (!re->rs->use_clouds || re->tracer == NULL) return NULL;
  const int totob = sc->lists[RE_DATA_OBJECT].count;
  CloudSet *cs = calloc(1, sizeof(*cs));
  if (cs) cs->object_cloud = malloc(sizeof(int) * (size_t)(totob ? totob : 1));
  if (cs) cs->objects = calloc((size_t)(totob ? totob : 1), sizeof(CloudObject));
  if (!cs || !cs->object_cloud || !cs->objects) goto nomem;

  /* the largest extent of a cloud each material bounds, for the step cap */
  float *diag = calloc((size_t)re->totmat + 1, sizeof(float));
  if (!diag) goto nomem;
  const Object *obs = SCENE_OBJECTS(sc);
  for (int o = 0; o < totob; o++) {
    const Object *ob = &obs[o];
    cs->object_cloud[o] = -1;
    if (ob->mesh_id < 0) continue;
    const Mesh *me = &SCENE_MESHES(sc)[ob->mesh_id];
    CloudObject co;
    memset(&co, 0, sizeof(co));
    if (!object_uses_cloud(re, ob, me) || !ray_object_bounds(re->tracer, o, co.bmin, co.bmax))
      continue;
    co.object = o;
    const int closed = mesh_closed(me);
    if (closed < 0) {
      free(diag);
      goto nomem;
    }
    co.closed = closed;
    co.flipped = closed && mesh_signed_volume(me) < 0.0;
    if (!closed) {
      scene_warning(sc,
                    "object '%s': its Cloud mesh '%s' is not closed (or not consistently "
                    "wound); its medium is bounded by crossing parity and its bounding box",
                    ob->name, me->name);
    }
    tex_mesh_texspace(me, co.texloc, co.texsize);
    for (int i = 0; i < 3; i++) {
      for (int j = 0; j < 4; j++) {
        const double loc = j == 3 ? co.texloc[i] : 0.0;
        co.orco[i][j] = ((double)ob->imat[i][j] - loc) / co.texsize[i];
      }
    }
    float d2 = 0.0f;
    for (int k = 0; k < 3; k++) d2 += (co.bmax[k] - co.bmin[k]) * (co.bmax[k] - co.bmin[k]);
    for (int f = 0; f < me->tottri; f++) {
      const int slot = me->mat_index[f] < RE_MAX_OBJECT_MATERIALS ? me->mat_index[f] : 0;
      const int id = ob->material_ids[slot];
      const int m = (id >= 0 && id < re->totmat) ? id : re->totmat;
      if (sqrtf(d2) > diag[m]) diag[m] = sqrtf(d2);
    }
    cs->object_cloud[o] = cs->totcloud;
    cs->objects[cs->totcloud++] = co;
  }
  for (int m = 0; m <= re->totmat; m++) {
    const Material *ma = re->mats[m].ma;
    if (ma->type != MA_TYPE_CLOUD || diag[m] <= 0.0f) continue;
    re->mats[m].samp_step = capped_step(sc, ma, "samp_step", ma->samp_step, diag[m]);
    re->mats[m].shad_step = capped_step(sc, ma, "shad_step", ma->shad_step, diag[m]);
  }
  free(diag);
  if (cs->totcloud == 0) {
    cloud_free(cs);
    return NULL;
  }
  if (re->rs->use_empty_skip) {
    for (int c = 0; c < cs->totcloud; c++) {
      if (!empty_grid_build(re, &cs->objects[c])) goto nomem;
    }
  }
  cs->camera_outside = camera_starts_outside(re, cs);
  for (int c = 0; c < cs->totcloud; c++) {
    const CloudObject *co = &cs->objects[c];
    cs->samples_estimated += cloud_estimate(re, co, object_cloud_material(re, co->object));
  }
  if (cs->totcloud > CLOUD_MAX_SLOTS) {
    scene_warning(sc, "%d cloud objects: where more than %d overlap on a ray, the further "
                  "ones are not marched", cs->totcloud, CLOUD_MAX_SLOTS);
  }
  return cs;

nomem:
  cloud_free(cs);
  scene_error(sc, RE_ERROR_NOMEM, "out of memory preparing clouds");
  *r_failed = 1;
  return NULL;
}

void cloud_free(CloudSet *cs)
{
  if (!cs) return;
  if (cs->objects) {
    for (int c = 0; c < cs->totcloud; c++) free(cs->objects[c].empty);
  }
  free(cs->objects);
  free(cs->object_cloud);
  free(cs);
}

int cloud_is_boundary(const RE_Render *re, const RayHit *h)
{
  if (re->clouds == NULL || h->object < 0) return 0;
  const MaterialRen *mr;
  return hit_material(re, h, &mr)->type == MA_TYPE_CLOUD &&
         re->clouds->object_cloud[h->object] >= 0;
}

/* ------------------------------------------------------------------ slots */

double cloud_box_exit(const float bmin[3], const float bmax[3], const float orig[3],
                      const float dir[3])
{
  double t = INFINITY;
  for (int k = 0; k < 3; k++) {
    if (dir[k] == 0.0f) continue;
    const double far = ((dir[k] > 0.0f ? bmax[k] : bmin[k]) - (double)orig[k]) / dir[k];
    if (far < t) t = far;
  }
  return t > 0.0 ? t : 0.0;
}

static int slot_find(const CloudSlots *sl, int cloud)
{
  for (int i = 0; i < sl->n; i++) {
    if (sl->s[i].cloud == cloud) return i;
  }
  return -1;
}

static void slot_open(const RE_Render *re, CloudSlots *sl, int cloud, const MaterialRen *mr,
                      double t0, const float orig[3], const float dir[3])
{
  if (sl->n == CLOUD_MAX_SLOTS) return;
  const CloudObject *co = &re->clouds->objects[cloud];
  CloudSlot *s = &sl->s[sl->n++];
  s->cloud = cloud;
  s->mr = mr;
  s->t0 = t0;
  s->tlimit = cloud_box_exit(co->bmin, co->bmax, orig, dir);
}

static void slot_close(CloudSlots *sl, int i)
{
  for (int j = i + 1; j < sl->n; j++) sl->s[j - 1] = sl->s[j];
  sl->n--;
}

void cloud_slots_close_at(CloudSlots *sl, double t)
{
  for (int i = sl->n - 1; i >= 0; i--) {
    if (sl->s[i].tlimit <= t) slot_close(sl, i);
  }
}

static int inside_box(const CloudObject *co, const float p[3])
{
  for (int k = 0; k < 3; k++) {
    if (p[k] < co->bmin[k] || p[k] > co->bmax[k]) return 0;
  }
  return 1;
}

/* The Cloud material an object's medium takes when the ray starts inside
 * it: the material of its first Cloud face. */
static const MaterialRen *object_cloud_material(const RE_Render *re, int object)
{
  const Object *ob = &SCENE_OBJECTS(re->scene)[object];
  const Mesh *me = &SCENE_MESHES(re->scene)[ob->mesh_id];
  for (int f = 0; f < me->tottri; f++) {
    const int slot = me->mat_index[f] < RE_MAX_OBJECT_MATERIALS ? me->mat_index[f] : 0;
    const int id = ob->material_ids[slot];
    const MaterialRen *mr = &re->mats[(id >= 0 && id < re->totmat) ? id : re->totmat];
    if (mr->ma->type == MA_TYPE_CLOUD) return mr;
  }
  return &re->mats[re->totmat];
}

void cloud_slots_begin(ShadeInput *shi, CloudSlots *sl, float tmin)
{
  const RE_Render *re = shi->re;
  const CloudSet *cs = re->clouds;
  sl->n = 0;
  if (cs->camera_outside) return; /* no ray of this camera starts in a cloud's bounds */
  float p[3];
  for (int k = 0; k < 3; k++) p[k] = shi->orig[k] + tmin * shi->view[k];
  for (int c = 0; c < cs->totcloud; c++) {
    const CloudObject *co = &cs->objects[c];
    /* the bounds test first: the inside test traces a ray */
    if (!co->closed || !inside_box(co, p)) continue;
    if (ray_point_inside(re->tracer, p, co->object)) {
      slot_open(re, sl, c, object_cloud_material(re, co->object), tmin, shi->orig, shi->view);
    }
  }
}

void cloud_slots_cross(ShadeInput *shi, CloudSlots *sl, const RayHit *h)
{
  const RE_Render *re = shi->re;
  const int cloud = re->clouds->object_cloud[h->object];
  const CloudObject *co = &re->clouds->objects[cloud];
  const int i = slot_find(sl, cloud);
  if (!co->closed) {
    /* parity: each crossing of an open mesh toggles its medium */
    if (i >= 0) slot_close(sl, i);
    else {
      const MaterialRen *mr;
      hit_material(re, h, &mr);
      slot_open(re, sl, cloud, mr, h->t, shi->orig, shi->view);
    }
    return;
  }
  const int entering = h->entering != co->flipped;
  if (entering && i < 0) {
    const MaterialRen *mr;
    hit_material(re, h, &mr);
    slot_open(re, sl, cloud, mr, h->t, shi->orig, shi->view);
  }
  else if (!entering && i >= 0) {
    slot_close(sl, i);
  }
  /* entering an open slot or leaving a closed one cannot happen on a closed
   * mesh but by rounding at a grazing crossing: the crossing is ignored */
}

const MaterialRen *cloud_material(const RE_Render *re, int cloud)
{
  return object_cloud_material(re, re->clouds->objects[cloud].object);
}
