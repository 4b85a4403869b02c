/* SPDX-License-Identifier: GPL-2.0-or-later
 * The light cache's shadow paths (light_cache_intern.h): the lookups along a
 * segment that the suns' maps and the local sweep (light_cache_sunmap.c,
 * light_cache_local.c) share,
 * through the extinction grid, the grid's box, the surfaces and the
 * casters' bounds.  A leaf of the light cache: the driver (light_cache.c)
 * calls them, and both call these, never back. */
#include <float.h>
#include <math.h>
#include <string.h>

#include "clouds.h"
#include "light_cache_intern.h"
#include "shadow.h"

/* Trilinear sample of the one-channel sigma field at p for the build's
 * optical-depth march (lc_sigma_march): the corner weights summed (zero
 * weights skipped), the cell found by division.  Not lc_grid_sample's nested
 * interpolation: the cached tau, and so every cached picture, depend on
 * these bits. */
static float sigma_sample(const LightCache *lc, const float *f, const float p[3])
{
  int i0[3];
  float w[3];
  for (int a = 0; a < 3; a++) {
    float u = (p[a] - lc->bmin[a]) / lc->cell[a];
    if (!(u > 0.0f)) u = 0.0f;
    if (u > (float)(lc->n[a] - 1)) u = (float)(lc->n[a] - 1);
    i0[a] = (int)u;
    if (i0[a] >= lc->n[a] - 1) i0[a] = lc->n[a] - 2;
    w[a] = u - (float)i0[a];
  }
  float r = 0.0f;
  for (int corner = 0; corner < 8; corner++) {
    const int di = corner & 1, dj = (corner >> 1) & 1, dk = corner >> 2;
    const float wt = (di ? w[0] : 1.0f - w[0]) * (dj ? w[1] : 1.0f - w[1]) *
                     (dk ? w[2] : 1.0f - w[2]);
    if (wt == 0.0f) continue;
    r += wt * f[lc_node_index(lc, i0[0] + di, i0[1] + dj, i0[2] + dk)];
  }
  return r;
}

/* Optical depth from p along unit dir over [0, tend] through the sigma grid:
 * midpoint samples a cell apart (the grid holds no finer detail). */
float lc_sigma_march(const LightCache *lc, const float p[3], const float dir[3], float tend,
                     uint64_t *r_steps)
{
  float step = fminf(lc->cell[0], fminf(lc->cell[1], lc->cell[2]));
  const int n = (int)ceilf(tend / step);
  if (n <= 0) return 0.0f;
  *r_steps += (uint64_t)n;
  step = tend / (float)n;
  float tau = 0.0f;
  for (int s = 0; s < n; s++) {
    const float t = ((float)s + 0.5f) * step;
    const float q[3] = {p[0] + t * dir[0], p[1] + t * dir[1], p[2] + t * dir[2]};
    tau += sigma_sample(lc, lc->sigma, q) * step;
  }
  return tau;
}

/* Where p + t dir leaves the grid box (0 when outside). */
float lc_grid_exit(const LightCache *lc, const float p[3], const float dir[3])
{
  float t = FLT_MAX;
  for (int a = 0; a < 3; a++) {
    if (dir[a] == 0.0f) continue;
    const float hi = lc->bmin[a] + lc->cell[a] * (float)(lc->n[a] - 1);
    const float far = ((dir[a] > 0.0f ? hi : lc->bmin[a]) - p[a]) / dir[a];
    if (far < t) t = far;
  }
  return t > 0.0f ? t : 0.0f;
}

/* Surfaces between p and p + tmax dir (clouds skipped: the grid has them). */
void lc_surface_trans(ShadeInput *shi, const Job *job, const float p[3], const float dir[3],
                      float tmax, float r_t[3])
{
  r_t[0] = r_t[1] = r_t[2] = 1.0f;
  if (!job->lc->any_casters || !(tmax > 0.0f)) return;
  const ShadowReceiver rcv = {job->receiver, NULL, NULL};
  shi->shadow_skip_clouds = 1;
  shadow_ray_transmittance(shi, &rcv, p, dir, tmax, r_t);
  shi->shadow_skip_clouds = 0;
}

/* Whether the segment from p to p + h l may cross a caster (its bounds
 * overlap a caster's). */
int lc_segment_near_caster(const LightCache *lc, const float p[3], const float l[3], float h,
                           const unsigned char *boxes, int nbox)
{
  if (lc->ncaster_box < 0) return 1;
  float lo[3], hi[3];
  for (int k = 0; k < 3; k++) {
    const float q = p[k] + h * l[k];
    lo[k] = p[k] < q ? p[k] : q;
    hi[k] = p[k] < q ? q : p[k];
  }
  for (int q = 0; q < nbox; q++) {
    const int b = boxes ? boxes[q] : q;
    int overlap = 1;
    for (int k = 0; k < 3; k++)
      overlap &= lo[k] <= lc->caster_hi[b][k] && hi[k] >= lc->caster_lo[b][k];
    if (overlap) return 1;
  }
  return 0;
}

/* Where the line o + t d crosses the plane of hit h's triangle, from the
 * mesh in world space in double: the same for any camera (the tracer's
 * frame is the camera's, its t differs in the last bits).  The tracer's t
 * when the line runs along the plane.  (For d an axis e_q, n . d is n_q
 * exactly: the coverage lines' crossings as before this was shared.) */
static float world_crossing(const RE_Render *re, const RayHit *h, const float o[3],
                            const float d[3])
{
  const Object *ob = &SCENE_OBJECTS(re->scene)[h->object];
  const Mesh *me = &SCENE_MESHES(re->scene)[ob->mesh_id];
  double v[3][3];
  for (int k = 0; k < 3; k++) {
    const float *p = &me->co[3 * me->tris[3 * h->face + k]];
    for (int i = 0; i < 3; i++)
      v[k][i] = (double)ob->matrix[i][0] * p[0] + (double)ob->matrix[i][1] * p[1] +
                (double)ob->matrix[i][2] * p[2] + (double)ob->matrix[i][3];
  }
  double e1[3], e2[3], n[3];
  for (int i = 0; i < 3; i++) {
    e1[i] = v[1][i] - v[0][i];
    e2[i] = v[2][i] - v[0][i];
  }
  n[0] = e1[1] * e2[2] - e1[2] * e2[1];
  n[1] = e1[2] * e2[0] - e1[0] * e2[2];
  n[2] = e1[0] * e2[1] - e1[1] * e2[0];
  const double nd = n[0] * (double)d[0] + n[1] * (double)d[1] + n[2] * (double)d[2];
  if (nd == 0.0) return h->t;
  double dot = 0.0;
  for (int i = 0; i < 3; i++) dot += n[i] * (v[0][i] - (double)o[i]);
  return (float)(dot / nd);
}

/* A line whose hits contradict a closed mesh (a crossing leaving it while
 * outside, or the line still inside at its end) is traced again this far
 * beside itself, relative to its length (lines shorter than 1 unit: 1e-4
 * units): the tracer can drop a crossing
 * exactly on an edge shared by two triangles facing the same way (a cube's
 * face diagonal: the light cache's lines through the face centres saw a
 * slab as empty there, a hole one cell wide along the whole line that a
 * white slab leaked 1-2 % of its light through), and a line this close
 * crosses the same faces at the same depths to 1e-4 of the line. */
#define LC_LINE_NUDGE_REL 1e-4f
/* Nudged lines tried (about the line, 120 degrees apart) before the first
 * result is kept. */
#define LC_LINE_NUDGE_TRIES 3

static int pass_any(const RayHit *h, void *user) { return 0; }

/* lc_line_intervals from the hits as they are; *r_bad when a closed mesh's
 * crossing leaves it while outside, *r_open when the line ends inside. */
static int line_intervals_of(const RE_Render *re, int c, const RayHit *hits, int nh,
                             const float o[3], const float d[3], float *iv, int *r_bad,
                             int *r_open)
{
  const CloudSet *cs = re->clouds;
  const CloudObject *co = &cs->objects[c];
  int inside = 0, n = 0;
  float t0 = 0.0f;
  *r_bad = 0;
  for (int h = 0; h < nh; h++) {
    if (!cloud_is_boundary(re, &hits[h]) || cs->object_cloud[hits[h].object] != c) continue;
    const int now = co->closed ? hits[h].entering != co->flipped : !inside;
    *r_bad |= co->closed && !now && !inside;
    if (now && !inside) t0 = world_crossing(re, &hits[h], o, d);
    if (!now && inside && n < LC_MAX_INTERVALS) {
      iv[2 * n] = t0;
      iv[2 * n + 1] = world_crossing(re, &hits[h], o, d);
      n++;
    }
    inside = now;
  }
  *r_open = inside;
  if (inside && n < LC_MAX_INTERVALS) {
    iv[2 * n] = t0;
    iv[2 * n + 1] = INFINITY;
    n++;
  }
  return n;
}

int lc_line_intervals(const RE_Render *re, int c, const RayHit *hits, int nh, const float o[3],
                      const float d[3], float tmax, float *iv)
{
  int bad, open;
  const int n = line_intervals_of(re, c, hits, nh, o, d, iv, &bad, &open);
  if (!re->clouds->objects[c].closed || !(bad || open)) return n;
  /* a frame about d (Duff et al. 2017): the nudges' directions */
  const float sg = copysignf(1.0f, d[2]), a = -1.0f / (sg + d[2]), b = d[0] * d[1] * a;
  const float e1[3] = {1.0f + sg * d[0] * d[0] * a, sg * b, -sg * d[0]};
  const float e2[3] = {b, sg + d[1] * d[1] * a, -d[1]};
  const float eps = LC_LINE_NUDGE_REL * fmaxf(tmax, 1.0f);
  RayHit h2[RAY_MAX_HITS];
  float iv2[2 * LC_MAX_INTERVALS];
  for (int k = 0; k < LC_LINE_NUDGE_TRIES; k++) {
    const float ang = 2.0943951f * (float)k, cu = cosf(ang), su = sinf(ang);
    float o2[3];
    for (int i = 0; i < 3; i++) o2[i] = o[i] + eps * (cu * e1[i] + su * e2[i]);
    const int nh2 = ray_facelist(re->tracer, o2, d, 0.0f, tmax, pass_any, NULL, h2, NULL);
    int bad2, open2;
    const int n2 = line_intervals_of(re, c, h2, nh2, o2, d, iv2, &bad2, &open2);
    if (bad2) continue;
    /* still inside at the end, as the line was: the line ends inside (kept) */
    if (!bad && open2) return n;
    memcpy(iv, iv2, sizeof(float) * 2 * (size_t)n2);
    return n2;
  }
  return n;
}
