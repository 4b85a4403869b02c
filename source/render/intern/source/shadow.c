/* SPDX-License-Identifier: GPL-2.0-or-later
 * Ray-traced shadows (see shadow.h).  BI_FACTS.md, "Ray shadows":
 * N samples = N^2 rays; Constant QMC = Hammersley with a per-pixel offset;
 * Adaptive QMC = Halton (2, 3) with a per-pixel start, stopping once more
 * than a third of the rays are cast and the lit fraction is within the
 * threshold of 0 or 1; Constant Jittered for area lamps. */
#include <float.h>
#include <math.h>
#include <stddef.h>

#include "cloud_cell.h"
#include "clouds.h"
#include "medium.h"
#include "qmc.h"
#include "shadow.h"

/* A transmittance this small counts as full shadow: stop walking the ray. */
#define SHADOW_TRANS_EPS 1e-6f

/* What one shadow ray walk knows: the receiver, the ray, where the walk is. */
typedef struct ShadowWalk {
  ShadeInput *shi;
  const RE_Render *re;
  const Material *receiver; /* shading material of the receiving point */
  float orig[3], dir[3];
} ShadowWalk;

static const Material *hit_material(const RE_Render *re, const RayHit *hit)
{
  int idx = (hit->material < 0 || hit->material >= re->totmat) ? re->totmat : hit->material;
  return re->mats[idx].ma;
}

/* Whether a face crossing stops the light completely. */
static int shadow_blocks(const ShadowWalk *w, const Material *ma)
{
  if (ma->type != MA_TYPE_NORMAL) return 0; /* halo faces, cloud boundaries */
  if (!ma->traceable || !ma->cast_shadow) return 0;
  if (ma->ztransp && w->receiver->transparent_shadow) return 0;
  return 1;
}

static int shadow_opaque_fn(const RayHit *hit, void *user)
{
  const ShadowWalk *w = user;
  return shadow_blocks(w, hit_material(w->re, hit));
}

/* ------------------------------------------------------ the clouds' media */

/* Salt of the per-pixel shadow-march offsets (jitter on): decorrelates the
 * shadow grid from the camera grid (cloud_march.c) and the lamps' QMC
 * offsets. */
#define CLOUD_SHADOW_JITTER_SALT 0x73686164u

static float clamp01(float v) { return v < 0.0f ? 0.0f : (v > 1.0f ? 1.0f : v); }

typedef struct ShadowCtx {
  ShadeInput *shi;
  MediumRay ray;
  double tau; /* optical depth so far */
  int n;      /* cells of the batch (cloud_grid_next) */
  double t[MEDIUM_BATCH], lo[MEDIUM_BATCH], len[MEDIUM_BATCH];
} ShadowCtx;

/* Past this optical depth the shadow march stops: exp(-104) < 2^-150, so the
 * float transmittance it returns is 0 either way (marching on changes no
 * bit, however bright the lamp).  A smaller bound would hide light: exp(-16)
 * of a bright lamp behind a dense cloud is still a visible value. */
#define CLOUD_SHADOW_TAU_MAX 104.0

/* The batch's media at once, then their optical depths in order. */
static int shadow_flush(ShadowCtx *s)
{
  const int n = s->n;
  s->n = 0;
  MediumPoint m[MEDIUM_BATCH];
  medium_along(s->shi, &s->ray, s->t, n, m);
  for (int c = 0; c < n; c++) {
    s->shi->stats.shadow_march_samples++;
    s->tau += (double)m[c].sigma * s->len[c];
    if (!(s->tau < CLOUD_SHADOW_TAU_MAX)) return 0;
  }
  return 1;
}

/* Transmittance of cloud `cloud` (material mr) along the shadow ray
 * orig + t dir over [ta, tb] (clipped to the cloud's bounds):
 * exp(-sum ShadDensity * A(x_k) * len_k) on the ShadStep grid (thesis eqs.
 * 2-3, Beer-Lambert), multiplied into r_trans.  No work (1) when ShadDensity
 * is 0; the closed form exp(-ShadDensity * A * (tb - ta)) without samples
 * when the medium is homogeneous (no texture: A constant). */
static void cloud_shadow_transmittance(ShadeInput *shi, int cloud, const MaterialRen *mr,
                                       const float orig[3], const float dir[3], double ta,
                                       double tb, float r_trans[3])
{
  const Material *ma = mr->ma;
  if (!(ma->shad_density > 0.0f)) return;
  const CloudObject *co = &shi->re->clouds->objects[cloud];
  const double tlim = cloud_box_exit(co->bmin, co->bmax, orig, dir);
  if (tb > tlim) tb = tlim;
  if (!(tb > ta)) return;
  double tau;
  if (mr->stack == NULL) {
    /* homogeneous: exp(-ShadDensity * A * L) exactly, no samples needed */
    tau = (double)ma->shad_density * clamp01(ma->alpha) * (tb - ta);
  }
  else {
    ShadowCtx s;
    const double o[3] = {orig[0], orig[1], orig[2]}, d[3] = {dir[0], dir[1], dir[2]};
    s.shi = shi;
    medium_ray_init(shi->re, cloud, mr, o, d, 1, &s.ray);
    s.tau = 0.0;
    s.n = 0;
    CloudGrid g;
    cloud_grid_begin(&g, mr->shad_step, cloud_grid_offset(shi, ma, CLOUD_SHADOW_JITTER_SALT), ta,
                     tb);
    while ((s.n = cloud_grid_next(&g, s.t, s.lo, s.len, MEDIUM_BATCH)) > 0 &&
           !shade_cancelled(shi, s.n) && shadow_flush(&s)) {
    }
    tau = s.tau;
  }
  const float f = (float)exp(-tau);
  for (int k = 0; k < 3; k++) r_trans[k] *= f;
}

/* A cloud open on the shadow ray: where its medium began. */
typedef struct ShadowCloud {
  int cloud;
  const MaterialRen *mr;
  float t0;
} ShadowCloud;

/* Cloud boundaries crossed by a shadow ray: each cloud's medium is marched
 * between the crossing that opens it and the one that closes it
 * (cloud_shadow_transmittance).  Transmittances multiply, so the clouds can
 * be marched one by one in any order: overlapping clouds attenuate by the sum
 * of their optical depths, as one medium would.  A leaving crossing with no
 * open medium means the ray started inside that cloud (a cloud sample, a
 * surface or a lamp inside): its medium is marched from the ray start. */
typedef struct ShadowClouds {
  int n;
  ShadowCloud c[CLOUD_MAX_SLOTS];
} ShadowClouds;

static void shadow_cloud_cross(ShadowWalk *w, ShadowClouds *sc, const RayHit *hit,
                               float r_trans[3])
{
  const CloudSet *cs = w->re->clouds;
  const int cloud = cs->object_cloud[hit->object];
  const CloudObject *co = &cs->objects[cloud];
  int i = 0;
  while (i < sc->n && sc->c[i].cloud != cloud) i++;
  const int open = i < sc->n;
  /* open meshes toggle by parity; closed ones follow their orientation */
  const int entering = co->closed ? (hit->entering != co->flipped) : !open;
  const MaterialRen *mr = render_material(w->re, hit->object, hit->material);
  if (entering) {
    if (!open && sc->n < CLOUD_MAX_SLOTS) {
      sc->c[sc->n++] = (ShadowCloud){cloud, mr, hit->t};
    }
    return;
  }
  if (open) {
    cloud_shadow_transmittance(w->shi, cloud, sc->c[i].mr, w->orig, w->dir, sc->c[i].t0,
                               hit->t, r_trans);
    sc->c[i] = sc->c[--sc->n];
  }
  else {
    cloud_shadow_transmittance(w->shi, cloud, mr, w->orig, w->dir, 0.0, hit->t,
                               r_trans);
  }
}

/* Transmittance of one face crossing, multiplied into r_trans.  Returns 0
 * when the light is stopped. */
static int shadow_hit_transmittance(ShadowWalk *w, ShadowClouds *sc, const RayHit *hit,
                                    float r_trans[3])
{
  const Material *ma = hit_material(w->re, hit);
  if (ma->type == MA_TYPE_CLOUD) {
    if (!w->shi->shadow_skip_clouds && cloud_is_boundary(w->re, hit))
      shadow_cloud_cross(w, sc, hit, r_trans);
  }
  else if (ma->type == MA_TYPE_NORMAL && ma->traceable && ma->cast_shadow) {
    if (!(ma->ztransp && w->receiver->transparent_shadow)) {
      r_trans[0] = r_trans[1] = r_trans[2] = 0.0f;
      return 0;
    }
    /* TraShadow through a ZTransp surface: (1 - alpha) * colour.
     * (TEXTURE HOOK: textured alpha/colour of the shadowing surface would be
     * evaluated here; the material values are used.) */
    float f = 1.0f - ma->alpha;
    for (int k = 0; k < 3; k++) r_trans[k] *= f * ma->color[k];
  }
  return (r_trans[0] > SHADOW_TRANS_EPS || r_trans[1] > SHADOW_TRANS_EPS ||
          r_trans[2] > SHADOW_TRANS_EPS);
}

int shadow_enabled(const RE_Render *re, const Material *ma, const LampRen *lr)
{
  return re->rs->use_shadows && re->rs->use_raytrace && re->tracer != NULL && lr->shadow &&
         ma != NULL && ma->receive_shadow;
}

/* shadow_ray_transmittance for receiver rcv (its material and media). */
static int ray_transmittance(ShadeInput *shi, const ShadowReceiver *rcv, const float orig[3],
                             const float dir[3], float tmax, float r_trans[3])
{
  ShadowWalk w = {shi, shi->re, rcv->ma, {orig[0], orig[1], orig[2]},
                  {dir[0], dir[1], dir[2]}};
  const struct CloudSlots *media = rcv->media;
  RayHit hits[RAY_MAX_HITS];
  int overflow = 0;
  shi->stats.shadow_rays++;
  int n = ray_facelist(shi->re->tracer, orig, dir, 0.0f, tmax, shadow_opaque_fn, &w, hits,
                       &overflow);
  /* media the ray starts in (a cloud sample, a surface inside clouds) */
  ShadowClouds sc;
  sc.n = 0;
  if (media != NULL && shi->re->clouds != NULL && !shi->shadow_skip_clouds) {
    for (int i = 0; i < media->n && sc.n < CLOUD_MAX_SLOTS; i++) {
      sc.c[sc.n++] = (ShadowCloud){media->s[i].cloud, media->s[i].mr, 0.0f};
    }
  }
  for (int i = 0; i < n; i++) {
    if (!shadow_hit_transmittance(&w, &sc, &hits[i], r_trans)) return 0;
  }
  /* media still open reach the end of the ray (a lamp inside a cloud) */
  for (int i = 0; i < sc.n; i++) {
    cloud_shadow_transmittance(shi, sc.c[i].cloud, sc.c[i].mr, orig, dir, sc.c[i].t0, tmax,
                               r_trans);
  }
  return (r_trans[0] > SHADOW_TRANS_EPS || r_trans[1] > SHADOW_TRANS_EPS ||
          r_trans[2] > SHADOW_TRANS_EPS);
}

int shadow_ray_transmittance(ShadeInput *shi, const ShadowReceiver *rcv, const float orig[3],
                             const float dir[3], float tmax, float r_trans[3])
{
  return ray_transmittance(shi, rcv, orig, dir, tmax, r_trans);
}

static float max_abs3(const float v[3])
{
  float m = fabsf(v[0]);
  if (fabsf(v[1]) > m) m = fabsf(v[1]);
  if (fabsf(v[2]) > m) m = fabsf(v[2]);
  return m;
}

/* Coordinate magnitude the position co was computed from: co itself, the
 * vertices of its triangle (barycentric interpolation errors scale with
 * them) and the camera distance (if co came from orig + t dir). */
static float shadow_bias(const ShadeInput *shi, const RayHit *hit, const float co[3])
{
  float m = max_abs3(co);
  if (hit != NULL) {
    if (hit->t > m) m = hit->t;
    const RE_Scene *sc = shi->re->scene;
    const Object *ob = scene_data(sc, RE_DATA_OBJECT, hit->object);
    const Mesh *me = ob ? scene_data(sc, RE_DATA_MESH, ob->mesh_id) : NULL;
    if (me && hit->face >= 0 && hit->face < me->tottri) {
      for (int c = 0; c < 3; c++) {
        float w[3];
        mat4_mul_point(w, ob->matrix, &me->co[3 * me->tris[3 * hit->face + c]]);
        float a = max_abs3(w);
        if (a > m) m = a;
      }
    }
  }
  return SHADOW_BIAS_REL * m + FLT_MIN;
}

/* One shadow ray toward the lamp sample s from co; adds its RGB light to r_sum. */
static void shadow_sample(ShadeInput *shi, const LampRen *lr, const ShadowReceiver *rcv,
                          const float co[3], const float ng[3], float bias, const float s[2],
                          float r_sum[3])
{
  float dir[3], orig[3];
  float dist = lamp_shadow_target(lr, co, s, dir);
  float off = 0.0f;
  if (ng != NULL) {
    float d = ng[0] * dir[0] + ng[1] * dir[1] + ng[2] * dir[2];
    off = d >= 0.0f ? bias : -bias;
  }
  for (int k = 0; k < 3; k++) orig[k] = co[k] + (ng ? off * ng[k] : 0.0f);
  float tmax;
  if (dist >= FLT_MAX) {
    tmax = SHADOW_SUN_TMAX;
  }
  else {
    /* stop short of the lamp by its own coordinate precision */
    tmax = dist - SHADOW_BIAS_REL * (max_abs3(lr->co) + dist) - (ng ? bias : 0.0f);
    if (tmax <= 0.0f) {
      r_sum[0] += 1.0f;
      r_sum[1] += 1.0f;
      r_sum[2] += 1.0f;
      return;
    }
  }
  float t[3] = {1.0f, 1.0f, 1.0f};
  ray_transmittance(shi, rcv, orig, dir, tmax, t);
  for (int k = 0; k < 3; k++) r_sum[k] += t[k];
}

void shadow_lamp(ShadeInput *shi, const LampRen *lr, const ShadowReceiver *rcv, const float co[3],
                 const float ng[3], float r_shadow[3])
{
  r_shadow[0] = r_shadow[1] = r_shadow[2] = 1.0f;
  if (!shadow_enabled(shi->re, rcv->ma, lr)) return;
  float bias = ng ? shadow_bias(shi, rcv->hit, co) : 0.0f;
  float sum[3] = {0.0f, 0.0f, 0.0f};
  int total = lamp_shadow_samples(lr), cast = 0;
  if (total <= 1 || !lr->soft) {
    const float s[2] = {0.5f, 0.5f};
    shadow_sample(shi, lr, rcv, co, ng, bias, s, sum);
    cast = 1;
  }
  else {
    float ofs[2];
    qmc_pixel_offset(shi->px, shi->py, shi->sample, lr->seed, ofs);
    for (int i = 0; i < total; i++) {
      float s[2], q[2];
      switch (lr->method) {
        case LA_SAMP_ADAPTIVE_QMC:
          qmc_halton((uint32_t)i, q);
          qmc_rotate(q, ofs, s);
          break;
        case LA_SAMP_CONSTANT_JITTERED:
          qmc_jittered((uint32_t)i, (uint32_t)lr->samp_x, (uint32_t)lr->samp_y, lr->seed, s);
          break;
        default:
          qmc_hammersley((uint32_t)i, (uint32_t)total, q);
          qmc_rotate(q, ofs, s);
          break;
      }
      shadow_sample(shi, lr, rcv, co, ng, bias, s, sum);
      cast++;
      /* Adaptive QMC: stop once more than a third of the rays are cast and
       * the lit fraction is within the threshold of 0 or 1 (BI) */
      if (lr->method == LA_SAMP_ADAPTIVE_QMC && total > SHADOW_ADAPT_MIN_TOTAL &&
          3 * cast > total) {
        float lit = (sum[0] + sum[1] + sum[2]) / (3.0f * (float)cast);
        if (lit < lr->threshold || lit > 1.0f - lr->threshold) break;
      }
    }
  }
  for (int k = 0; k < 3; k++) r_shadow[k] = sum[k] / (float)cast;
}
