/* SPDX-License-Identifier: GPL-2.0-or-later
 * The Cloud material: cloud memory slots, the ray march between face
 * crossings and the shadow march (see clouds.h; thesis chapter 6, appendix 3).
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

#include "clouds.h"
#include "light_cache.h"
#include "qmc.h"
#include "shadow.h"

/* Salts of the per-pixel march offsets (jitter on): decorrelate camera and
 * shadow grids from each other and from the lamps' QMC offsets. */
#define CLOUD_JITTER_SALT 0x636c6f75u
#define CLOUD_SHADOW_JITTER_SALT 0x73686164u

static float clamp01(float v) { return v < 0.0f ? 0.0f : (v > 1.0f ? 1.0f : v); }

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

/* The empty-space grid of cloud co: per cell, whether the Alpha bound of its
 * material's stack over the cell is 0.  The cell's Orco box is the hull of
 * its eight corners mapped in double (the affine map takes boxes to
 * parallelepipeds whose hull those corners span), rounded outward to float,
 * as medium_at rounds the coordinates it evaluates.  Returns 0 when out of
 * memory (no grid is not an error: a cloud without texture has none). */
static int empty_grid_build(RE_Render *re, CloudObject *co)
{
  const MaterialRen *mr = object_cloud_material(re, co->object);
  if (mr->stack == NULL) return 1;
  const int n = CLOUD_EMPTY_CELLS;
  co->empty = malloc((size_t)n * n * n);
  if (!co->empty) return 0;
  co->empty_mr = mr;
  double size[3];
  for (int k = 0; k < 3; k++) {
    co->empty_org[k] = co->bmin[k];
    size[k] = ((double)co->bmax[k] - co->bmin[k]) / n;
    if (!(size[k] > 0.0)) size[k] = 1.0; /* a flat cloud: one layer of cells */
    co->empty_inv[k] = 1.0 / size[k];
  }
  for (int z = 0; z < n; z++) {
    for (int y = 0; y < n; y++) {
      for (int x = 0; x < n; x++) {
        const int ijk[3] = {x, y, z};
        double lo[3], hi[3];
        float glo[3], ghi[3], olo[3], ohi[3];
        for (int k = 0; k < 3; k++) {
          lo[k] = co->empty_org[k] + size[k] * ijk[k];
          hi[k] = co->empty_org[k] + size[k] * (ijk[k] + 1);
          glo[k] = float_down(lo[k]);
          ghi[k] = float_up(hi[k]);
        }
        double omin[3] = {INFINITY, INFINITY, INFINITY}, omax[3] = {-INFINITY, -INFINITY, -INFINITY};
        for (int corner = 0; corner < 8; corner++) {
          const double p[3] = {(corner & 1) ? hi[0] : lo[0], (corner & 2) ? hi[1] : lo[1],
                               (corner & 4) ? hi[2] : lo[2]};
          for (int i = 0; i < 3; i++) {
            const double o = co->orco[i][0] * p[0] + co->orco[i][1] * p[1] +
                             co->orco[i][2] * p[2] + co->orco[i][3];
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
        co->empty[((size_t)z * n + y) * n + x] = ahi == 0.0f;
      }
    }
  }
  return 1;
}

/* Whether world point p lies in a provably empty cell of cloud co for
 * material mr.  Points outside the grid (rounding at the bounds) are not. */
static int empty_at(const CloudObject *co, const MaterialRen *mr, const double p[3])
{
  if (co->empty == NULL || mr != co->empty_mr) return 0;
  int ijk[3];
  for (int k = 0; k < 3; k++) {
    const double u = (p[k] - co->empty_org[k]) * co->empty_inv[k];
    if (!(u >= 0.0) || u >= (double)CLOUD_EMPTY_CELLS) return 0;
    ijk[k] = (int)u;
  }
  return co->empty[((size_t)ijk[2] * CLOUD_EMPTY_CELLS + ijk[1]) * CLOUD_EMPTY_CELLS + ijk[0]];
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

/* Where orig + t dir leaves the box [bmin, bmax] (slab method; +inf when dir
 * runs parallel inside a slab). */
static double box_exit(const float bmin[3], const float bmax[3], const float orig[3],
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
  s->tlimit = box_exit(co->bmin, co->bmax, orig, dir);
}

static void slot_close(CloudSlots *sl, int i)
{
  for (int j = i + 1; j < sl->n; j++) sl->s[j - 1] = sl->s[j];
  sl->n--;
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
  float p[3];
  for (int k = 0; k < 3; k++) p[k] = shi->orig[k] + tmin * shi->view[k];
  sl->n = 0;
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

/* ------------------------------------------------------------- the medium */

/* Schlick's fit k = 1.55 g - 0.55 g^3 passes |k| = 1 for |g| > 0.94, where
 * the function stops being a distribution; any |k| < 1 keeps its mean 1. */
#define SCHLICK_K_MAX 0.999f

float cloud_phase(const Material *ma, float cos_theta)
{
  const float c = cos_theta < -1.0f ? -1.0f : (cos_theta > 1.0f ? 1.0f : cos_theta);
  const float g = ma->asymmetry;
  switch (ma->phase) {
    case MA_PHASE_RAYLEIGH: return 0.75f * (1.0f + c * c);
    case MA_PHASE_HG: {
      const float d = 1.0f + g * g - 2.0f * g * c;
      return (1.0f - g * g) / (d * sqrtf(d));
    }
    case MA_PHASE_SCHLICK: {
      float k = 1.55f * g - 0.55f * g * g * g;
      if (k > SCHLICK_K_MAX) k = SCHLICK_K_MAX;
      if (k < -SCHLICK_K_MAX) k = -SCHLICK_K_MAX;
      const float d = 1.0f - k * c;
      return (1.0f - k * k) / (d * d);
    }
    default: return 1.0f;
  }
}

/* The medium of one slot at world position p (double: Orco coordinates
 * stay precise far from the origin). */
typedef struct MediumPoint {
  float sigma;      /* extinction (Density or ShadDensity times A) */
  float col[3];     /* albedo c */
  float amb, emit;  /* Amb and Emit channels */
} MediumPoint;

/* Cells a march queues before evaluating their media together
 * (tex_stack_eval_n: SIMD across the cells, two AVX2 vectors); then it
 * composites them one by one exactly as before.  A march that stops inside a
 * batch (depth cutoff, shadow optical depth) has evaluated the rest for
 * nothing: 0.7 % more evaluations on demo_clouds, none on demo_smoke; starting
 * with batches of 4 or 8 and doubling measured no faster (docs/benchmarks.md
 * "Vectorised stack"). */
#define CLOUD_BATCH 16

/* medium_at for the n <= CLOUD_BATCH points p[c] into r[c]: the same values,
 * the points not provably empty evaluated in one tex_stack_eval_n. */
static void medium_at_n(ShadeInput *shi, const CloudSlot *s, const double (*p)[3], int n,
                        int shadow, MediumPoint *r)
{
  const Material *ma = s->mr->ma;
  const float dens = shadow ? ma->shad_density : ma->density;
  if (s->mr->stack == NULL) {
    for (int c = 0; c < n; c++) {
      r[c].sigma = dens * clamp01(ma->alpha);
      for (int k = 0; k < 3; k++) r[c].col[k] = ma->color[k];
      r[c].amb = ma->amb;
      r[c].emit = ma->emit;
    }
    return;
  }
  const CloudObject *co = &shi->re->clouds->objects[s->cloud];
  TexInput in[CLOUD_BATCH];
  TexChannels ch[CLOUD_BATCH];
  int at[CLOUD_BATCH], m = 0; /* the points evaluated, in[j] for p[at[j]] */
  for (int c = 0; c < n; c++) {
    if (empty_at(co, s->mr, p[c])) {
      /* the stack's Alpha is provably 0 here: the same zero, no evaluation */
      r[c].sigma = 0.0f;
      for (int k = 0; k < 3; k++) r[c].col[k] = 0.0f;
      r[c].amb = r[c].emit = 0.0f;
      shi->stats.samples_proven_empty++;
      continue;
    }
    for (int i = 0; i < 3; i++) {
      in[m].glob[i] = (float)p[c][i];
      in[m].orco[i] = (float)(co->orco[i][0] * p[c][0] + co->orco[i][1] * p[c][1] +
                              co->orco[i][2] * p[c][2] + co->orco[i][3]);
      in[m].normal[i] = 0.0f; /* media have no normal, UV or window position */
    }
    in[m].uv[0] = in[m].uv[1] = in[m].window[0] = in[m].window[1] = 0.0f;
    for (int k = 0; k < 3; k++) ch[m].col[k] = ma->color[k];
    ch[m].alpha = ma->alpha;
    ch[m].emit = ma->emit;
    ch[m].ref = ma->ref;
    ch[m].spec = ma->spec;
    ch[m].hard = (float)ma->hard;
    ch[m].amb = ma->amb;
    at[m++] = c;
  }
  if (m == 0) return;
  tex_stack_eval_n(s->mr->stack, in, ch, m); /* as m calls of tex_stack_eval, bit for bit */
  shi->stats.texture_evals += (uint64_t)m;
  for (int j = 0; j < m; j++) {
    MediumPoint *q = &r[at[j]];
    const float a = clamp01(ch[j].alpha);
    q->sigma = isfinite(a) ? dens * a : 0.0f;
    for (int k = 0; k < 3; k++) q->col[k] = ch[j].col[k] > 0.0f ? ch[j].col[k] : 0.0f;
    q->amb = ch[j].amb;
    q->emit = ch[j].emit > 0.0f ? ch[j].emit : 0.0f;
  }
}

static void medium_at(ShadeInput *shi, const CloudSlot *s, const double p[3], int shadow,
                      MediumPoint *r)
{
  medium_at_n(shi, s, (const double(*)[3])p, 1, shadow, r);
}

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
  shi->hit = NULL;
  shi->media = sl;
  shi->ma = sl->s[mx->receiver].mr->ma;
  shi->mr = sl->s[mx->receiver].mr;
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
        const float p = mx->w[i] * cloud_phase(sl->s[i].mr->ma, cos_t);
        for (int k = 0; k < 3; k++) pc[k] += p * mx->m[i].col[k];
      }
    }
    float sh[3] = {1.0f, 1.0f, 1.0f};
    if (shadow_enabled(shi, lr)) {
      if (light_cache_lookup(re->light_cache, li, co, sh)) shi->stats.light_cache_lookups++;
      else shadow_lamp(shi, lr, co, NULL, sh);
    }
    for (int k = 0; k < 3; k++) {
      const float lc = sh[k] * lr->col[k] + (1.0f - sh[k]) * lr->la->shadow_color[k];
      r_L[k] += e * lc * pc[k];
    }
  }
}

/* One march sample: the media of every open slot at p (slot i's in med[i][c]),
 * composited over a cell of length len.  Returns 0 when the transmittance fell
 * below t_stop. */
static int march_sample(ShadeInput *shi, const CloudSlots *sl, const double p[3], double len,
                        float t_stop, CloudAccum *acc, const MediumPoint (*med)[CLOUD_BATCH],
                        int c)
{
  const RE_Render *re = shi->re;
  SampleMix mx;
  mx.n = sl->n;
  mx.sigma = 0.0f;
  mx.receiver = 0;
  mx.isotropic = 1;
  for (int i = 0; i < sl->n; i++) {
    mx.m[i] = med[i][c];
    mx.sigma += mx.m[i].sigma;
    if (mx.m[i].sigma > mx.m[mx.receiver].sigma) mx.receiver = i;
    if (sl->s[i].mr->ma->phase != MA_PHASE_ISOTROPIC) mx.isotropic = 0;
  }
  shi->stats.volume_samples++;
  /* a = 1 - exp(-sigma_t len) (thesis eq. 5, Beer-Lambert over the cell) */
  /* in double, 1 - exp(-x) keeps 7 digits down to x ~ 1e-9 (a thin medium
   * stays continuous) at the price of one exp */
  const double tr = exp(-(double)mx.sigma * len);
  const float a = (float)(1.0 - tr);
  if (!(a > 0.0f)) {
    shi->stats.empty_samples_skipped++; /* no medium: no lighting (thesis 6.4) */
    return 1;
  }
  shi->stats.lit_samples++;
  for (int i = 0; i < sl->n; i++) mx.w[i] = mx.m[i].sigma / mx.sigma;
  const float co[3] = {(float)p[0], (float)p[1], (float)p[2]};
  float L[3];
  sample_lighting(shi, sl, &mx, co, NULL, L);
  /* + Amb * ambient * c + Emission * Emit * c (thesis eq. 11, the fire case) */
  const float *amb = re->scene->world.ambient;
  for (int i = 0; i < mx.n; i++) {
    const float e = sl->s[i].mr->ma->emission * mx.m[i].emit;
    for (int k = 0; k < 3; k++) L[k] += mx.w[i] * mx.m[i].col[k] * (mx.m[i].amb * amb[k] + e);
  }
  const float ta = (float)(acc->T * a);
  for (int k = 0; k < 3; k++) {
    const float c = isfinite(L[k]) ? ta * L[k] : 0.0f;
    acc->C[k] += c;
    acc->cloud[k] += c;
  }
  acc->cloud[3] += ta;
  acc->T *= tr;
  return acc->T >= t_stop;
}

/* Offset of the march grid in its cells: 0.5 (the thesis), or per pixel. */
static double grid_offset(const ShadeInput *shi, const Material *ma, uint32_t salt)
{
  if (!ma->jitter) return 0.5;
  float ofs[2];
  qmc_pixel_offset(shi->px, shi->py, shi->sample, salt, ofs);
  return ofs[0];
}

/* Visit the cells of the grid t_k = (k + offset) h that overlap [ta, tb]:
 * calls fn with the sample position (the grid point, or the middle of the
 * overlap when the grid point lies outside it) and the overlap length.  The
 * grid is fixed along the ray, so crossings never shift it.  Stops when fn
 * returns 0 and returns 0 then. */
typedef int (*CellFn)(void *user, double t, double len);

static inline int grid_cells(double h, double offset, double ta, double tb, CellFn fn,
                             void *user)
{
  if (!(tb > ta) || !(h > 0.0)) return 1;
  const double k0 = floor(ta / h), k1 = ceil(tb / h);
  for (double k = k0; k < k1; k += 1.0) {
    const double c0 = k * h, c1 = (k + 1.0) * h;
    const double lo = c0 > ta ? c0 : ta, hi = c1 < tb ? c1 : tb;
    if (!(hi > lo)) continue;
    double t = (k + offset) * h;
    if (t < lo || t > hi) t = 0.5 * (lo + hi);
    if (!fn(user, t, hi - lo)) return 0;
  }
  return 1;
}

typedef struct MarchCtx {
  ShadeInput *shi;
  const CloudSlots *sl;
  CloudAccum *acc;
  float t_stop;
  int n; /* cells queued */
  double t[CLOUD_BATCH], len[CLOUD_BATCH];
} MarchCtx;

/* Lamps whose light is the same at every sample of a ray through one medium:
 * Sun and Hemi lamps (no falloff, one direction) that cast no shadow ray
 * toward its material.  Their light, times the phase toward this ray's
 * viewer, is summed once into r_K (per unit albedo); r_skip marks them. */
static void constant_lamps(ShadeInput *shi, const CloudSlot *s, unsigned char *r_skip,
                           float r_K[3])
{
  const RE_Render *re = shi->re;
  r_K[0] = r_K[1] = r_K[2] = 0.0f;
  shi->ma = s->mr->ma;
  for (int li = 0; li < re->totlamp; li++) {
    const LampRen *lr = &re->lamps[li];
    r_skip[li] = (lr->type == LA_SUN || lr->type == LA_HEMI) && !shadow_enabled(shi, lr);
    if (!r_skip[li]) continue;
    /* light travels along vec; the viewer is along -view */
    const float cos_t = -(lr->vec[0] * shi->view[0] + lr->vec[1] * shi->view[1] +
                          lr->vec[2] * shi->view[2]);
    const float ph = cloud_phase(s->mr->ma, cos_t);
    for (int k = 0; k < 3; k++) r_K[k] += ph * lr->col[k];
  }
}

/* Lamps a constant_lamps mask can hold (more: no lamp is taken as constant). */
#define CLOUD_CONST_LAMPS 64

/* The samples of march_flush through a single medium: the same compositing
 * as march_sample, with the constant lamps' light summed once per batch and
 * the counters kept in locals. */
static int march_single(MarchCtx *m, const double (*p)[3], const MediumPoint *med, int n)
{
  ShadeInput *shi = m->shi;
  const RE_Render *re = shi->re;
  const CloudSlot *s = &m->sl->s[0];
  unsigned char skip[CLOUD_CONST_LAMPS];
  float K[3] = {0.0f, 0.0f, 0.0f};
  const int use_const = re->totlamp <= CLOUD_CONST_LAMPS;
  int varying = re->totlamp > 0;
  if (use_const) {
    constant_lamps(shi, s, skip, K);
    varying = 0;
    for (int li = 0; li < re->totlamp; li++) varying |= !skip[li];
  }
  const float *amb = re->scene->world.ambient;
  const float emission = s->mr->ma->emission;
  CloudAccum *acc = m->acc;
  uint64_t empty = 0, lit = 0;
  int going = 1, c = 0;
  for (; c < n && going; c++) {
    const MediumPoint *mp = &med[c];
    /* a = 1 - exp(-sigma_t len) (thesis eq. 5), as march_sample */
    const double tr = exp(-(double)mp->sigma * m->len[c]);
    const float a = (float)(1.0 - tr);
    if (!(a > 0.0f)) {
      empty++;
      continue;
    }
    lit++;
    float L[3];
    const float e = emission * mp->emit;
    for (int k = 0; k < 3; k++) L[k] = mp->col[k] * (K[k] + mp->amb * amb[k] + e);
    if (varying) {
      SampleMix mx;
      mx.n = 1;
      mx.sigma = mp->sigma;
      mx.w[0] = 1.0f;
      mx.m[0] = *mp;
      mx.receiver = 0;
      mx.isotropic = s->mr->ma->phase == MA_PHASE_ISOTROPIC;
      const float co[3] = {(float)p[c][0], (float)p[c][1], (float)p[c][2]};
      float Lv[3];
      sample_lighting(shi, m->sl, &mx, co, use_const ? skip : NULL, Lv);
      for (int k = 0; k < 3; k++) L[k] += Lv[k];
    }
    const float ta = (float)(acc->T * a);
    for (int k = 0; k < 3; k++) {
      const float v = isfinite(L[k]) ? ta * L[k] : 0.0f;
      acc->C[k] += v;
      acc->cloud[k] += v;
    }
    acc->cloud[3] += ta;
    acc->T *= tr;
    going = acc->T >= m->t_stop;
  }
  shi->stats.volume_samples += (uint64_t)c;
  shi->stats.empty_samples_skipped += empty;
  shi->stats.lit_samples += lit;
  return going;
}

/* The queued cells: every slot's media at all of them, then the samples in order. */
static int march_flush(MarchCtx *m)
{
  const int n = m->n;
  m->n = 0;
  const float *o = m->shi->orig, *d = m->shi->view;
  double p[CLOUD_BATCH][3];
  MediumPoint med[CLOUD_MAX_SLOTS][CLOUD_BATCH];
  for (int c = 0; c < n; c++) {
    for (int k = 0; k < 3; k++) p[c][k] = o[k] + m->t[c] * d[k];
  }
  for (int i = 0; i < m->sl->n; i++) medium_at_n(m->shi, &m->sl->s[i], p, n, 0, med[i]);
  if (m->sl->n == 1) return march_single(m, p, med[0], n);
  for (int c = 0; c < n; c++) {
    if (!march_sample(m->shi, m->sl, p[c], m->len[c], m->t_stop, m->acc,
                      (const MediumPoint(*)[CLOUD_BATCH])med, c))
      return 0;
  }
  return 1;
}

static int march_cell(void *user, double t, double len)
{
  MarchCtx *m = user;
  m->t[m->n] = t;
  m->len[m->n++] = len;
  return m->n < CLOUD_BATCH ? 1 : march_flush(m);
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
      MarchCtx m = {shi, sl, acc, stop, 0, {0}, {0}};
      if (!grid_cells(mr->samp_step, grid_offset(shi, mr->ma, CLOUD_JITTER_SALT), ta, tend,
                      march_cell, &m) ||
          !march_flush(&m))
        return 0;
    }
    for (int i = sl->n - 1; i >= 0; i--) {
      if (sl->s[i].tlimit <= tend) slot_close(sl, i);
    }
    ta = tend > ta ? tend : ta;
    if (tend >= tb) break;
  }
  return 1;
}

/* ---------------------------------------------------------------- shadows */

typedef struct ShadowCtx {
  ShadeInput *shi;
  CloudSlot slot;
  const float *orig, *dir;
  double tau; /* optical depth so far */
  int n;      /* cells queued (as MarchCtx) */
  double t[CLOUD_BATCH], len[CLOUD_BATCH];
} ShadowCtx;

/* Transmittance below this is no light at all: the march stops
 * (exp(-16) ~ 1e-7, under half a step of a 16-bit channel). */
#define CLOUD_SHADOW_TAU_MAX 16.0

/* The queued cells' media at once, then their optical depths in order. */
static int shadow_flush(ShadowCtx *s)
{
  const int n = s->n;
  s->n = 0;
  double p[CLOUD_BATCH][3];
  MediumPoint m[CLOUD_BATCH];
  for (int c = 0; c < n; c++) {
    for (int k = 0; k < 3; k++) p[c][k] = s->orig[k] + s->t[c] * s->dir[k];
  }
  medium_at_n(s->shi, &s->slot, p, n, 1, m);
  for (int c = 0; c < n; c++) {
    s->shi->stats.shadow_march_samples++;
    s->tau += (double)m[c].sigma * s->len[c];
    if (!(s->tau < CLOUD_SHADOW_TAU_MAX)) return 0;
  }
  return 1;
}

static int shadow_cell(void *user, double t, double len)
{
  ShadowCtx *s = user;
  s->t[s->n] = t;
  s->len[s->n++] = len;
  return s->n < CLOUD_BATCH ? 1 : shadow_flush(s);
}

void cloud_shadow_transmittance(ShadeInput *shi, int cloud, const MaterialRen *mr,
                                const float orig[3], const float dir[3], double ta, double tb,
                                float r_trans[3])
{
  const Material *ma = mr->ma;
  if (!(ma->shad_density > 0.0f)) return;
  const CloudObject *co = &shi->re->clouds->objects[cloud];
  const double tlim = box_exit(co->bmin, co->bmax, orig, dir);
  if (tb > tlim) tb = tlim;
  if (!(tb > ta)) return;
  double tau;
  if (mr->stack == NULL) {
    /* homogeneous: exp(-ShadDensity * A * L) exactly, no samples needed */
    tau = (double)ma->shad_density * clamp01(ma->alpha) * (tb - ta);
  }
  else {
    ShadowCtx s = {shi, {cloud, mr, ta, tlim}, orig, dir, 0.0, 0, {0}, {0}};
    if (grid_cells(mr->shad_step, grid_offset(shi, ma, CLOUD_SHADOW_JITTER_SALT), ta, tb,
                   shadow_cell, &s))
      shadow_flush(&s);
    tau = s.tau;
  }
  const float f = (float)exp(-tau);
  for (int k = 0; k < 3; k++) r_trans[k] *= f;
}

float cloud_shadow_extinction(ShadeInput *shi, int cloud, const MaterialRen *mr,
                              const double p[3])
{
  const CloudSlot s = {cloud, mr, 0.0, INFINITY};
  MediumPoint m;
  medium_at(shi, &s, p, 1, &m);
  return m.sigma;
}

const MaterialRen *cloud_material(const RE_Render *re, int cloud)
{
  return object_cloud_material(re, re->clouds->objects[cloud].object);
}
