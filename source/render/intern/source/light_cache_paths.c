/* SPDX-License-Identifier: GPL-2.0-or-later
 * The light cache's shadow paths (light_cache_intern.h): the lookups along a
 * segment that the suns' maps and the local sweep (light_cache_sunmap.c,
 * light_cache_local.c) share,
 * through the extinction grid, the grid's box, the surfaces and the
 * casters' bounds.  A leaf of the light cache: the driver (light_cache.c)
 * calls them, and both call these, never back. */
#include <float.h>
#include <math.h>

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

int lc_line_intervals(const RE_Render *re, int c, const RayHit *hits, int nh, const float o[3],
                      const float d[3], float *iv)
{
  const CloudSet *cs = re->clouds;
  const CloudObject *co = &cs->objects[c];
  int inside = 0, n = 0;
  float t0 = 0.0f;
  for (int h = 0; h < nh; h++) {
    if (!cloud_is_boundary(re, &hits[h]) || cs->object_cloud[hits[h].object] != c) continue;
    const int now = co->closed ? hits[h].entering != co->flipped : !inside;
    if (now && !inside) t0 = world_crossing(re, &hits[h], o, d);
    if (!now && inside && n < LC_MAX_INTERVALS) {
      iv[2 * n] = t0;
      iv[2 * n + 1] = world_crossing(re, &hits[h], o, d);
      n++;
    }
    inside = now;
  }
  if (inside && n < LC_MAX_INTERVALS) {
    iv[2 * n] = t0;
    iv[2 * n + 1] = INFINITY;
    n++;
  }
  return n;
}
