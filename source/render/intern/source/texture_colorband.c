/* SPDX-License-Identifier: GPL-2.0-or-later
 * Texture colours: BRICONT (brightness/contrast), RGB factors, saturation and
 * the colour ramp (RGB, HSV or HSL blending with Blender's four hue paths), as
 * BI's multitex applies them after the texture function. */
#include <math.h>

#include "texture.h"

/* Guard against 0/0 in the hue and saturation of black and grey. */
#define HSV_EPS 1e-20f

static void rgb_to_hsv(const float rgb[3], float r_hsv[3])
{
  float r = rgb[0], g = rgb[1], b = rgb[2], k = 0.0f, t;
  if (g < b) {
    t = g; g = b; b = t;
    k = -1.0f;
  }
  float min_gb = b;
  if (r < g) {
    t = r; r = g; g = t;
    k = -2.0f / 6.0f - k;
    min_gb = fminf(g, b);
  }
  const float chroma = r - min_gb;
  r_hsv[0] = fabsf(k + (g - b) / (6.0f * chroma + HSV_EPS));
  r_hsv[1] = chroma / (r + HSV_EPS);
  r_hsv[2] = r;
}

static inline float clamp01(float v) { return v < 0.0f ? 0.0f : (v > 1.0f ? 1.0f : v); }

static void hsv_to_rgb(const float hsv[3], float r_rgb[3])
{
  const float h = hsv[0], s = hsv[1], v = hsv[2];
  const float nr = clamp01(fabsf(h * 6.0f - 3.0f) - 1.0f);
  const float ng = clamp01(2.0f - fabsf(h * 6.0f - 2.0f));
  const float nb = clamp01(2.0f - fabsf(h * 6.0f - 4.0f));
  r_rgb[0] = ((nr - 1.0f) * s + 1.0f) * v;
  r_rgb[1] = ((ng - 1.0f) * s + 1.0f) * v;
  r_rgb[2] = ((nb - 1.0f) * s + 1.0f) * v;
}

void tex_bricont_rgb(const Tex *tex, float rgb[3])
{
  const float fac[3] = {tex->rfac, tex->gfac, tex->bfac};
  for (int i = 0; i < 3; i++) {
    rgb[i] = fac[i] * ((rgb[i] - 0.5f) * tex->contrast + tex->bright - 0.5f);
    if (tex->use_clamp && rgb[i] < 0.0f) rgb[i] = 0.0f;
  }
  if (tex->saturation != 1.0f) {
    float hsv[3];
    rgb_to_hsv(rgb, hsv);
    hsv[1] *= tex->saturation;
    hsv_to_rgb(hsv, rgb);
    if (tex->saturation > 1.0f && tex->use_clamp) {
      for (int i = 0; i < 3; i++)
        if (rgb[i] < 0.0f) rgb[i] = 0.0f;
    }
  }
}

/* RGB <-> HSL as Blender's BLI math_color (rgb_to_hsl, hsl_to_rgb): lightness
 * (max + min) / 2 capped at 1, hue in 0..1 from the largest component. */
static void rgb_to_hsl(const float rgb[3], float r_hsl[3])
{
  const float r = rgb[0], g = rgb[1], b = rgb[2];
  const float cmax = fmaxf(fmaxf(r, g), b), cmin = fminf(fminf(r, g), b);
  float h, s;
  const float l = fminf(1.0f, (cmax + cmin) / 2.0f);
  if (cmax == cmin) {
    h = s = 0.0f; /* grey */
  }
  else {
    const float d = cmax - cmin;
    s = l > 0.5f ? d / (2.0f - cmax - cmin) : d / (cmax + cmin);
    if (cmax == r) h = (g - b) / d + (g < b ? 6.0f : 0.0f);
    else if (cmax == g) h = (b - r) / d + 2.0f;
    else h = (r - g) / d + 4.0f;
  }
  r_hsl[0] = h / 6.0f;
  r_hsl[1] = s;
  r_hsl[2] = l;
}

static void hsl_to_rgb(const float hsl[3], float r_rgb[3])
{
  const float h = hsl[0], s = hsl[1], l = hsl[2];
  const float nr = clamp01(fabsf(h * 6.0f - 3.0f) - 1.0f);
  const float ng = clamp01(2.0f - fabsf(h * 6.0f - 2.0f));
  const float nb = clamp01(2.0f - fabsf(h * 6.0f - 4.0f));
  const float chroma = (1.0f - fabsf(2.0f * l - 1.0f)) * s;
  r_rgb[0] = (nr - 0.5f) * chroma + l;
  r_rgb[1] = (ng - 0.5f) * chroma + l;
  r_rgb[2] = (nb - 0.5f) * chroma + l;
}

/* Hue 1 is hue 0. */
static inline float hue_wrap(float h) { return h < 1.0f ? h : h - 1.0f; }

/* The hue between h1 (weight mfac) and h2 (weight fac) along the path `mode`
 * (RAMP_HUE_*), as Blender's colour band: Near takes the shorter way round the
 * circle, Far the longer (a full turn for equal hues), CW / CCW go up / down
 * from h1 (one hue lifted by a turn, the result wrapped). */
static float hue_interp(int mode, float mfac, float fac, float h1, float h2)
{
  h1 = hue_wrap(h1);
  h2 = hue_wrap(h2);
  int lift = 0; /* 1: h1 + 1, 2: h2 + 1 */
  switch (mode) {
    case RAMP_HUE_FAR:
      if (h1 == h2) lift = 1;
      else if (h1 < h2 && h2 - h1 < 0.5f) lift = 1;
      else if (h1 > h2 && h2 - h1 > -0.5f) lift = 2;
      break;
    case RAMP_HUE_CCW:
      if (h1 > h2) lift = 2;
      break;
    case RAMP_HUE_CW:
      if (h1 < h2) lift = 1;
      break;
    case RAMP_HUE_NEAR:
    default:
      if (h1 < h2 && h2 - h1 > 0.5f) lift = 1;
      else if (h1 > h2 && h2 - h1 < -0.5f) lift = 2;
      break;
  }
  if (lift == 1) return hue_wrap(mfac * (h1 + 1.0f) + fac * h2);
  if (lift == 2) return hue_wrap(mfac * h1 + fac * (h2 + 1.0f));
  return mfac * h1 + fac * h2;
}

/* One ramp element. */
typedef struct RampKey {
  float pos, col[4];
} RampKey;

/* Weights of the four keys around a segment for parameter t (0 at the right key,
 * 1 at the left one: the order BI walks them).  Cardinal tension 0.71 and the
 * uniform cubic B-spline, as Blender's key_curve_position_weights. */
#define CARDINAL_TENSION 0.71f

static void curve_weights(float t, int bspline, float w[4])
{
  const float t2 = t * t, t3 = t2 * t;
  if (!bspline) {
    const float fc = CARDINAL_TENSION;
    w[0] = -fc * t3 + 2.0f * fc * t2 - fc * t;
    w[1] = (2.0f - fc) * t3 + (fc - 3.0f) * t2 + 1.0f;
    w[2] = (fc - 2.0f) * t3 + (3.0f - 2.0f * fc) * t2 + fc * t;
    w[3] = fc * t3 - fc * t2;
  }
  else {
    w[0] = -0.16666666f * t3 + 0.5f * t2 - 0.5f * t + 0.16666666f;
    w[1] = 0.5f * t3 - t2 + 0.66666666f;
    w[2] = -0.5f * t3 + 0.5f * t2 + 0.5f * t + 0.16666666f;
    w[3] = 0.16666666f * t3;
  }
}

/* tex's ramp keys into keys, sorted by position (a stable insertion sort:
 * Blender keeps them sorted); Blender's default ramp, transparent black at
 * 0 to opaque white at 1, when it has none.  Returns their count. */
static int ramp_keys(const Tex *tex, RampKey keys[TEX_MAX_RAMP])
{
  int tot = tex->ramp_count;
  if (tex->ramp_color_count / 4 < tot) tot = tex->ramp_color_count / 4;
  if (tot <= 0) {
    keys[0] = (RampKey){0.0f, {0.0f, 0.0f, 0.0f, 0.0f}};
    keys[1] = (RampKey){1.0f, {1.0f, 1.0f, 1.0f, 1.0f}};
    return 2;
  }
  for (int i = 0; i < tot; i++) {
    RampKey k = {tex->ramp_pos[i], {tex->ramp_col[4 * i], tex->ramp_col[4 * i + 1],
                                    tex->ramp_col[4 * i + 2], tex->ramp_col[4 * i + 3]}};
    int j = i;
    while (j > 0 && keys[j - 1].pos > k.pos) {
      keys[j] = keys[j - 1];
      j--;
    }
    keys[j] = k;
  }
  return tot;
}

/* The colour at fac between the right key k1 (fac 0) and the left key k2
 * (fac 1), after Ease's smoothstep 3 f^2 - 2 f^3: linear in RGB, or in HSV /
 * HSL with the hue interpolated by tex's hue mode (Blender's colour band). */
static void ramp_blend(const Tex *tex, int ip, const RampKey *k1, const RampKey *k2, float fac,
                       float r_rgba[4])
{
  const int mode = tex->ramp_color_mode;
  if (ip == RAMP_EASE) {
    const float f2 = fac * fac;
    fac = 3.0f * f2 - 2.0f * f2 * fac;
  }
  const float mfac = 1.0f - fac;
  if (mode == RAMP_HSV || mode == RAMP_HSL) {
    float c1[3], c2[3], c[3];
    if (mode == RAMP_HSV) rgb_to_hsv(k1->col, c1), rgb_to_hsv(k2->col, c2);
    else rgb_to_hsl(k1->col, c1), rgb_to_hsl(k2->col, c2);
    c[0] = hue_interp(tex->ramp_hue_interp, mfac, fac, c1[0], c2[0]);
    c[1] = mfac * c1[1] + fac * c2[1];
    c[2] = mfac * c1[2] + fac * c2[2];
    r_rgba[3] = mfac * k1->col[3] + fac * k2->col[3];
    if (mode == RAMP_HSV) hsv_to_rgb(c, r_rgba);
    else hsl_to_rgb(c, r_rgba);
    return;
  }
  for (int i = 0; i < 4; i++) r_rgba[i] = mfac * k1->col[i] + fac * k2->col[i];
}

int tex_colorband_eval(const Tex *tex, float in, float r_rgba[4])
{
  RampKey keys[TEX_MAX_RAMP];
  const int tot = ramp_keys(tex, keys);
  /* HSV and HSL blend linearly whatever the interpolation (Blender's colour band) */
  const int ip = tex->ramp_color_mode == RAMP_RGB ? tex->ramp_interp : RAMP_LINEAR;
  const int spline = (ip == RAMP_BSPLINE || ip == RAMP_CARDINAL);
  if (tot == 1 || (in <= keys[0].pos && !spline)) {
    for (int i = 0; i < 4; i++) r_rgba[i] = keys[0].col[i];
    return 1;
  }
  int a = 0;
  while (a < tot && keys[a].pos <= in) a++; /* first key right of `in` */
  RampKey edge;
  const RampKey *k1, *k2; /* k1: right key, k2: left key */
  if (a == tot) {
    k2 = &keys[tot - 1];
    edge = *k2;
    edge.pos = 1.0f;
    k1 = &edge;
  }
  else if (a == 0) {
    k1 = &keys[0];
    edge = *k1;
    edge.pos = 0.0f;
    k2 = &edge;
  }
  else {
    k1 = &keys[a];
    k2 = &keys[a - 1];
  }
  if ((a == tot && !spline) || ip == RAMP_CONSTANT) {
    for (int i = 0; i < 4; i++) r_rgba[i] = k2->col[i];
    return 1;
  }
  float fac;
  if (k2->pos != k1->pos) fac = (in - k1->pos) / (k2->pos - k1->pos);
  else fac = (a != tot) ? 0.0f : 1.0f;
  if (spline) {
    const RampKey *k0 = (a >= tot - 1) ? k1 : &keys[a + 1];
    const RampKey *k3 = (a < 2) ? k2 : &keys[a - 2];
    float w[4];
    fac = clamp01(fac);
    curve_weights(fac, ip == RAMP_BSPLINE, w);
    for (int i = 0; i < 4; i++)
      r_rgba[i] = clamp01(w[3] * k3->col[i] + w[2] * k2->col[i] + w[1] * k1->col[i] +
                          w[0] * k0->col[i]);
    return 1;
  }
  ramp_blend(tex, ip, k1, k2, fac, r_rgba);
  return 1;
}
