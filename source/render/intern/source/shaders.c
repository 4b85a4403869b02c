/* SPDX-License-Identifier: GPL-2.0-or-later
 * BI's diffuse and specular shaders (see shaders.h; formulas: BI_FACTS.md,
 * "Materials").  Pure functions, no state. */
#include <math.h>

#include "shaders.h"

/* Smallest cosine the Ward and Blinn shaders use where BI raised a
 * non-positive dot product (keeps the divisions finite). */
#define SHADE_WARD_MIN_DOT 0.001f
#define SHADE_BLINN_MIN_DOT 0.01f
/* Smallest Ward rms slope (BI): below it the lobe is a delta. */
#define SHADE_WARD_MIN_RMS 0.001f
/* Oren-Nayar: BI scales the smaller angle so tan() stays finite at grazing light. */
#define SHADE_ON_TAN_SCALE 0.95f

static float dot3(const float a[3], const float b[3])
{
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* acos clamped to its domain. */
static float safe_acos(float x)
{
  if (x <= -1.0f) return (float)M_PI;
  if (x >= 1.0f) return 0.0f;
  return acosf(x);
}

/* h = normalize(l + v); returns n.h (0 vector when l = -v gives n.h 0). */
static float half_dot(const float n[3], const float l[3], const float v[3], float r_h[3])
{
  r_h[0] = l[0] + v[0];
  r_h[1] = l[1] + v[1];
  r_h[2] = l[2] + v[2];
  float len = sqrtf(dot3(r_h, r_h));
  if (len <= 0.0f) {
    r_h[0] = r_h[1] = r_h[2] = 0.0f;
    return 0.0f;
  }
  r_h[0] /= len;
  r_h[1] /= len;
  r_h[2] /= len;
  return dot3(n, r_h);
}

/* Toon ramp shared by the diffuse and specular Toon shaders. */
static float toon_ramp(float ang, float size, float smooth)
{
  if (ang < size) return 1.0f;
  if (ang >= size + smooth || smooth == 0.0f) return 0.0f;
  return 1.0f - (ang - size) / smooth;
}

float shade_diffuse_lambert(float nl)
{
  return nl > 0.0f ? nl : 0.0f;
}

float shade_diffuse_orennayar(const float n[3], const float l[3], const float v[3],
                              float roughness)
{
  float nl = dot3(n, l);
  if (nl <= 0.0f) return 0.0f;
  float nv = dot3(n, v);
  if (nv < 0.0f) nv = 0.0f;
  float lit_a = safe_acos(nl), view_a = safe_acos(nv);
  /* cos of the azimuth difference: light and view projected on the tangent plane */
  float lb[3], vb[3];
  for (int k = 0; k < 3; k++) {
    lb[k] = l[k] - nl * n[k];
    vb[k] = v[k] - nv * n[k];
  }
  float ll = sqrtf(dot3(lb, lb)), vl = sqrtf(dot3(vb, vb));
  float t = 0.0f;
  if (ll > 0.0f && vl > 0.0f) {
    t = dot3(lb, vb) / (ll * vl);
    if (t < 0.0f) t = 0.0f;
  }
  float a = lit_a > view_a ? lit_a : view_a;
  float b = lit_a > view_a ? view_a : lit_a;
  float s2 = roughness * roughness;
  float A = 1.0f - 0.5f * s2 / (s2 + 0.33f);
  float B = 0.45f * s2 / (s2 + 0.09f);
  b *= SHADE_ON_TAN_SCALE;
  return nl * (A + B * t * sinf(a) * tanf(b));
}

float shade_diffuse_toon(const float n[3], const float l[3], float size, float smooth)
{
  return toon_ramp(safe_acos(dot3(n, l)), size, smooth);
}

float shade_diffuse_minnaert(const float n[3], const float l[3], const float v[3],
                             float darkness)
{
  float nl = dot3(n, l);
  if (nl <= 0.0f) return 0.0f;
  float nv = dot3(n, v);
  if (nv < 0.0f) nv = 0.0f;
  if (darkness <= 1.0f) {
    float b = nv * nl;
    if (b < 0.1f) b = 0.1f; /* BI: keeps the negative power finite */
    return nl * powf(b, darkness - 1.0f);
  }
  return nl * powf(1.001f - nv, darkness - 1.0f);
}

float shade_diffuse_fresnel(const float n[3], const float l[3], float power, float fac)
{
  if (power == 0.0f) return 1.0f;
  float t = 1.0f - fabsf(dot3(l, n));
  float r = fac + (1.0f - fac) * powf(t, power);
  return r < 0.0f ? 0.0f : (r > 1.0f ? 1.0f : r);
}

float shade_spec_phong(const float n[3], const float l[3], const float v[3], float hard)
{
  float h[3];
  float nh = half_dot(n, l, v, h);
  return nh > 0.0f ? powf(nh, hard) : 0.0f;
}

float shade_spec_cooktorr(const float n[3], const float l[3], const float v[3], float hard)
{
  float h[3];
  float nh = half_dot(n, l, v, h);
  if (nh <= 0.0f) return 0.0f;
  float nv = dot3(n, v);
  if (nv < 0.0f) nv = 0.0f;
  return powf(nh, hard) / (0.1f + nv);
}

float shade_spec_blinn(const float n[3], const float l[3], const float v[3], float ior,
                       float hard)
{
  if (ior < 1.0f || hard <= 0.0f) return 0.0f;
  /* hardness to the lobe width: 50 maps to about 0.14 (BI) */
  float s = hard < 100.0f ? sqrtf(1.0f / hard) : 10.0f / hard;
  float h[3];
  float nh = half_dot(n, l, v, h);
  if (nh <= 0.0f) return 0.0f;
  float nl = dot3(n, l);
  if (nl <= 0.0f) return 0.0f;
  float nv = dot3(n, v);
  if (nv <= 0.0f) nv = SHADE_BLINN_MIN_DOT;
  float vh = dot3(v, h);
  if (vh <= 0.0f) vh = SHADE_BLINN_MIN_DOT;
  /* geometric attenuation */
  float g = 1.0f, b = 2.0f * nh * nv / vh, c = 2.0f * nh * nl / vh;
  if (b < g) g = b;
  if (c < g) g = c;
  /* Fresnel of a dielectric with index ior (Cook-Torrance form) */
  float p = sqrtf(ior * ior + vh * vh - 1.0f);
  float fa = (p - vh) / (p + vh);
  float fb = (vh * (p + vh) - 1.0f) / (vh * (p - vh) + 1.0f);
  float f = fa * fa * (1.0f + fb * fb);
  float ang = safe_acos(nh);
  float i = f * g * expf(-(ang * ang) / (2.0f * s * s));
  return i > 0.0f ? i : 0.0f;
}

float shade_spec_toon(const float n[3], const float l[3], const float v[3], float size,
                      float smooth)
{
  float h[3];
  float nh = half_dot(n, l, v, h);
  return toon_ramp(safe_acos(nh), size, smooth);
}

float shade_spec_wardiso(const float n[3], const float l[3], const float v[3], float rms)
{
  float h[3];
  float nh = half_dot(n, l, v, h);
  if (nh <= 0.0f) nh = SHADE_WARD_MIN_DOT;
  float nv = dot3(n, v);
  if (nv <= 0.0f) nv = SHADE_WARD_MIN_DOT;
  float nl = dot3(n, l);
  if (nl <= 0.0f) nl = SHADE_WARD_MIN_DOT;
  float a = rms < SHADE_WARD_MIN_RMS ? SHADE_WARD_MIN_RMS : rms;
  float tn = tanf(safe_acos(nh));
  return nl * expf(-(tn * tn) / (a * a)) / (4.0f * (float)M_PI * a * a * sqrtf(nv * nl));
}
