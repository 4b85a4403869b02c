/* SPDX-License-Identifier: GPL-2.0-or-later
 * Lamps prepared for shading (see lamp.h).  Formulas: BI_FACTS.md, "Lamps
 * and shadows". */
#include <float.h>
#include <math.h>
#include <string.h>

#include "lamp.h"
#include "render.h"

/* Smallest area-lamp button size used in the energy normalisation D^2/(x y):
 * a zero-size area lamp would otherwise divide by zero. */
#define LAMP_MIN_AREA_SIZE 1e-6f
/* Distances below this count as "at the lamp": no direction can be formed. */
#define LAMP_MIN_DIST 1e-12f

static float dot3(const float a[3], const float b[3])
{
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static float normalize3(float v[3])
{
  float l = sqrtf(dot3(v, v));
  if (l > 0.0f) {
    v[0] /= l;
    v[1] /= l;
    v[2] /= l;
  }
  return l;
}

static void cross3(float r[3], const float a[3], const float b[3])
{
  r[0] = a[1] * b[2] - a[2] * b[1];
  r[1] = a[2] * b[0] - a[0] * b[2];
  r[2] = a[0] * b[1] - a[1] * b[0];
}

/* FNV-1a of the lamp name: a per-lamp seed that does not depend on the lamp order. */
static uint32_t name_hash(const char *s)
{
  uint32_t h = 2166136261u;
  for (; *s; s++) {
    h ^= (unsigned char)*s;
    h *= 16777619u;
  }
  return h;
}

int lamp_prepare(RE_Render *re, const Lamp *la, LampRen *r_lr)
{
  (void)re;
  LampRen *lr = r_lr;
  memset(lr, 0, sizeof(*lr));
  lr->la = la;
  lr->type = la->type;
  float sx = 1.0f, sy = 1.0f;
  for (int k = 0; k < 3; k++) {
    lr->co[k] = la->matrix[k][3];
    lr->xaxis[k] = la->matrix[k][0];
    lr->yaxis[k] = la->matrix[k][1];
    lr->vec[k] = -la->matrix[k][2];
  }
  sx = normalize3(lr->xaxis);
  sy = normalize3(lr->yaxis);
  if (normalize3(lr->vec) == 0.0f) {
    lr->vec[2] = -1.0f; /* degenerate matrix: shine down */
  }
  float sign = la->negative ? -1.0f : 1.0f;
  for (int k = 0; k < 3; k++) lr->col[k] = sign * la->color[k] * la->energy;
  lr->dist = la->distance;

  /* spot: BI 2.5 spotsi = cos(size / 2), spotbl = (1 - spotsi) * blend */
  lr->spotsi = cosf(0.5f * la->spot_size);
  lr->spotbl = (1.0f - lr->spotsi) * la->spot_blend;

  /* area rectangle, centred on the lamp, in its local XY plane */
  float bx = la->area_size;
  float by = la->area_shape == LA_AREA_RECT ? la->area_size_y : la->area_size;
  lr->area_sx = bx * sx;
  lr->area_sy = by * sy;
  for (int c = 0; c < 4; c++) {
    float fx = (c == 0 || c == 3) ? -0.5f : 0.5f;
    float fy = (c < 2) ? -0.5f : 0.5f;
    for (int k = 0; k < 3; k++) {
      lr->area_corner[c][k] = lr->co[k] + fx * lr->area_sx * lr->xaxis[k] +
                              fy * lr->area_sy * lr->yaxis[k];
    }
  }
  float barea = bx * by;
  if (barea < LAMP_MIN_AREA_SIZE) barea = LAMP_MIN_AREA_SIZE;
  lr->areasize = lr->dist * lr->dist / barea;

  /* shadows: Hemi lamps cast none (BI) */
  lr->shadow = la->shadow && la->type != LA_HEMI;
  lr->threshold = la->threshold;
  lr->seed = name_hash(la->name);
  if (la->type == LA_AREA) {
    lr->samp_x = la->samples;
    lr->samp_y = la->area_shape == LA_AREA_RECT ? la->samples_y : la->samples;
    lr->soft = lr->samp_x * lr->samp_y > 1 && (lr->area_sx > 0.0f || lr->area_sy > 0.0f);
    lr->method = la->sample_method;
  }
  else {
    lr->samp_x = lr->samp_y = la->samples;
    lr->soft_radius = 0.5f * la->soft;
    lr->soft = la->samples > 1 && lr->soft_radius > 0.0f;
    lr->method = la->sample_method == LA_SAMP_CONSTANT_JITTERED ? LA_SAMP_CONSTANT_QMC
                                                                : la->sample_method;
  }
  if (!lr->soft) lr->samp_x = lr->samp_y = 1;

  return (la->energy != 0.0f) &&
         (la->color[0] != 0.0f || la->color[1] != 0.0f || la->color[2] != 0.0f);
}

float lamp_falloff(const LampRen *lr, float d)
{
  const Lamp *la = lr->la;
  float D = lr->dist, f = 1.0f;
  switch (la->falloff) {
    case LA_FALLOFF_CONSTANT: f = 1.0f; break;
    case LA_FALLOFF_INVLINEAR: f = D / (D + d); break;
    case LA_FALLOFF_INVSQUARE: f = D / (D + d * d); break;
    case LA_FALLOFF_LINQUAD:
      f = D / (D + la->linear * d);
      f *= D * D / (D * D + la->quadratic * d * d);
      break;
  }
  if (la->sphere) {
    float t = D - d;
    f = t > 0.0f ? f * t / D : 0.0f;
  }
  return f;
}

float lamp_spot_factor(const LampRen *lr, const float dir[3])
{
  float inpr;
  if (lr->la->spot_square) {
    float z = dot3(dir, lr->vec);
    if (z <= 0.0f) return 0.0f;
    float x = fabsf(dot3(dir, lr->xaxis) / z), y = fabsf(dot3(dir, lr->yaxis) / z);
    float m = x > y ? x : y;
    inpr = 1.0f / sqrtf(1.0f + m * m);
  }
  else {
    inpr = dot3(dir, lr->vec);
  }
  if (inpr <= lr->spotsi) return 0.0f;
  float t = inpr - lr->spotsi;
  if (lr->spotbl != 0.0f && t < lr->spotbl) {
    float i = t / lr->spotbl;
    inpr *= i * i * (3.0f - 2.0f * i); /* smoothstep */
  }
  return inpr;
}

float lamp_visibility(const LampRen *lr, const float co[3], float r_lv[3], float *r_dist)
{
  if (lr->type == LA_SUN || lr->type == LA_HEMI) {
    for (int k = 0; k < 3; k++) r_lv[k] = -lr->vec[k];
    *r_dist = FLT_MAX;
    return 1.0f;
  }
  for (int k = 0; k < 3; k++) r_lv[k] = lr->co[k] - co[k];
  float d = normalize3(r_lv);
  *r_dist = d;
  if (d < LAMP_MIN_DIST) {
    for (int k = 0; k < 3; k++) r_lv[k] = -lr->vec[k];
    return lr->type == LA_AREA ? 0.0f : 1.0f;
  }
  if (lr->type == LA_AREA) {
    /* single sided: lights only the half space it faces */
    return dot3(r_lv, lr->vec) < 0.0f ? 1.0f : 0.0f;
  }
  float vis = lamp_falloff(lr, d);
  if (lr->type == LA_SPOT && vis > 0.0f) {
    float dir[3] = {-r_lv[0], -r_lv[1], -r_lv[2]};
    vis *= lamp_spot_factor(lr, dir);
  }
  return vis;
}

float lamp_area_energy(const LampRen *lr, const float co[3], const float n[3])
{
  float d[3] = {co[0] - lr->co[0], co[1] - lr->co[1], co[2] - lr->co[2]};
  if (dot3(d, lr->vec) <= 0.0f) return 0.0f; /* behind the lamp */
  float g[4][3];
  for (int c = 0; c < 4; c++) {
    for (int k = 0; k < 3; k++) g[c][k] = lr->area_corner[c][k] - co[k];
    if (normalize3(g[c]) == 0.0f) return 0.0f;
  }
  /* Lambert's polygon formula: sum over edges of the angle they subtend
   * times n . (unit normal of the plane through co and the edge). */
  float sum = 0.0f;
  for (int c = 0; c < 4; c++) {
    const float *a = g[c], *b = g[(c + 1) & 3];
    float cr[3];
    cross3(cr, a, b);
    float len = sqrtf(dot3(cr, cr));
    if (len <= 0.0f) continue;
    float ang = atan2f(len, dot3(a, b));
    sum += ang * dot3(n, cr) / len;
  }
  /* the corners run clockwise seen from the lit side (-Z), which makes the
   * sum positive for a lamp in front of the surface.  Like BI, a rectangle
   * partly below the point's horizon is not clipped. */
  float ff = sum / (2.0f * (float)M_PI);
  if (ff <= 0.0f) return 0.0f;
  return (float)M_PI * ff * lr->areasize;
}

int lamp_shadow_samples(const LampRen *lr)
{
  return lr->samp_x * lr->samp_y;
}

/* Two unit vectors perpendicular to unit d. */
static void ortho_basis(const float d[3], float r_u[3], float r_v[3])
{
  const float a[3] = {0.0f, 0.0f, 1.0f}, b[3] = {1.0f, 0.0f, 0.0f};
  cross3(r_u, fabsf(d[2]) < 0.9f ? a : b, d);
  normalize3(r_u);
  cross3(r_v, d, r_u);
}

float lamp_shadow_target(const LampRen *lr, const float co[3], const float s[2],
                         float r_dir[3])
{
  float p[3];
  if (lr->type == LA_SUN || lr->type == LA_HEMI) {
    for (int k = 0; k < 3; k++) r_dir[k] = -lr->vec[k];
    if (lr->soft) {
      float u[3], v[3];
      ortho_basis(r_dir, u, v);
      float r = lr->soft_radius * sqrtf(s[0]), phi = 2.0f * (float)M_PI * s[1];
      float cu = r * cosf(phi), cv = r * sinf(phi);
      for (int k = 0; k < 3; k++) r_dir[k] += cu * u[k] + cv * v[k];
      normalize3(r_dir);
    }
    return FLT_MAX;
  }
  if (!lr->soft) {
    for (int k = 0; k < 3; k++) p[k] = lr->co[k];
  }
  else if (lr->type == LA_AREA) {
    float fx = (s[0] - 0.5f) * lr->area_sx, fy = (s[1] - 0.5f) * lr->area_sy;
    for (int k = 0; k < 3; k++) p[k] = lr->co[k] + fx * lr->xaxis[k] + fy * lr->yaxis[k];
  }
  else {
    /* disc of radius soft/2 facing co (uniform in area: r = R sqrt(s0)) */
    float d[3] = {lr->co[0] - co[0], lr->co[1] - co[1], lr->co[2] - co[2]};
    if (normalize3(d) == 0.0f) d[2] = 1.0f;
    float u[3], v[3];
    ortho_basis(d, u, v);
    float r = lr->soft_radius * sqrtf(s[0]), phi = 2.0f * (float)M_PI * s[1];
    float cu = r * cosf(phi), cv = r * sinf(phi);
    for (int k = 0; k < 3; k++) p[k] = lr->co[k] + cu * u[k] + cv * v[k];
  }
  for (int k = 0; k < 3; k++) r_dir[k] = p[k] - co[k];
  float dist = normalize3(r_dir);
  if (dist == 0.0f) {
    for (int k = 0; k < 3; k++) r_dir[k] = -lr->vec[k];
  }
  return dist;
}
