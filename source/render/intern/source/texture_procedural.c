/* SPDX-License-Identifier: GPL-2.0-or-later
 * The ten BI procedural texture types, evaluated as Blender's multitex does
 * (the type's function, then BRICONT and the colour ramp); the Image type's
 * sampling is in texture_image.c.  BI_FACTS "Textures". */
#include <math.h>

#include "texture.h"
#include "texture_table.h"

#define TWO_PI 6.28318530717958647692f

/* Wood and Marble waves. */
static float wave_sin(float a) { return 0.5f + 0.5f * sinf(a); }

static float wave_saw(float a)
{
  const float b = TWO_PI;
  const int n = tex_trunc_int(a / b); /* Blender's (int)(a / b), INT_MIN past int */
  a -= (float)n * b;
  if (a < 0.0f) a += b;
  return a / b;
}
static float wave_tri(float a)
{
  const float b = TWO_PI, rmax = 1.0f;
  return rmax - 2.0f * fabsf(floorf((a * (1.0f / b)) + 0.5f) - (a * (1.0f / b)));
}
float tex_wave(int shape, float a)
{
  switch (shape) {
    case TEX_WAVE_SAW: return wave_saw(a);
    case TEX_WAVE_TRI: return wave_tri(a);
    default: return wave_sin(a);
  }
}

int tex_eval_clouds(const Tex *tex, const float v[3], unsigned seed, TexResult *r)
{
  (void)seed; /* deterministic type */
  const float sz = tex->noise_size;
  const int d = tex->noise_depth, h = tex->noise_hard, b = tex->noise_basis;
  r->tin = tex_turbulence(sz, v[0], v[1], v[2], d, h, b);
  if (tex->cloud_type == TEX_CLOUD_COLOR) {
    /* BI_FACTS: R = tin, G at (y, x, z), B at (y, z, x) */
    r->tr = r->tin;
    r->tg = tex_turbulence(sz, v[1], v[0], v[2], d, h, b);
    r->tb = tex_turbulence(sz, v[1], v[2], v[0], d, h, b);
    float rgb[3] = {r->tr, r->tg, r->tb};
    tex_bricont_rgb(tex, rgb);
    r->tr = rgb[0], r->tg = rgb[1], r->tb = rgb[2];
    r->ta = 1.0f;
    return TEX_RESULT_RGB; /* the intensity of colour clouds gets no BRICONT (Blender) */
  }
  r->tin = tex_bricont(tex, r->tin);
  return TEX_RESULT_INT;
}

int tex_eval_blend(const Tex *tex, const float v[3], unsigned seed, TexResult *r)
{
  (void)seed; /* deterministic type */
  float x, y, t;
  if (tex->flip_axis) {
    x = v[1];
    y = v[0];
  }
  else {
    x = v[0];
    y = v[1];
  }
  switch (tex->progression) {
    case TEX_BLEND_QUAD:
      t = (1.0f + x) / 2.0f;
      t = t < 0.0f ? 0.0f : t * t;
      break;
    case TEX_BLEND_EASE:
      t = (1.0f + x) / 2.0f;
      if (t <= 0.0f) t = 0.0f;
      else if (t >= 1.0f) t = 1.0f;
      else {
        const float t2 = t * t;
        t = 3.0f * t2 - 2.0f * t2 * t;
      }
      break;
    case TEX_BLEND_DIAG: t = (2.0f + x + y) / 4.0f; break;
    case TEX_BLEND_RAD: t = atan2f(y, x) / TWO_PI + 0.5f; break;
    case TEX_BLEND_SPHERE:
    case TEX_BLEND_HALO:
      t = 1.0f - sqrtf(x * x + y * y + v[2] * v[2]);
      if (t < 0.0f) t = 0.0f;
      if (tex->progression == TEX_BLEND_HALO) t *= t;
      break;
    case TEX_BLEND_LIN:
    default: t = (1.0f + x) / 2.0f; break;
  }
  r->tin = tex_bricont(tex, t);
  return TEX_RESULT_INT;
}

static float wood_int(const Tex *tex, const float v[3])
{
  const float x = v[0], y = v[1], z = v[2];
  switch (tex->wood_type) {
    case TEX_WOOD_RINGS: return tex_wave(tex->wave, sqrtf(x * x + y * y + z * z) * 20.0f);
    case TEX_WOOD_BANDNOISE: {
      const float n = tex->turbulence * tex_noise_generic(tex->noise_size, x, y, z,
                                                          tex->noise_hard, tex->noise_basis);
      return tex_wave(tex->wave, (x + y + z) * 10.0f + n);
    }
    case TEX_WOOD_RINGNOISE: {
      const float n = tex->turbulence * tex_noise_generic(tex->noise_size, x, y, z,
                                                          tex->noise_hard, tex->noise_basis);
      return tex_wave(tex->wave, sqrtf(x * x + y * y + z * z) * 20.0f + n);
    }
    case TEX_WOOD_BANDS:
    default: return tex_wave(tex->wave, (x + y + z) * 10.0f);
  }
}

static float marble_int(const Tex *tex, const float v[3])
{
  const float n = 5.0f * (v[0] + v[1] + v[2]);
  float mi = n + tex->turbulence * tex_turbulence(tex->noise_size, v[0], v[1], v[2],
                                                  tex->noise_depth, tex->noise_hard,
                                                  tex->noise_basis);
  mi = tex_wave(tex->wave, mi);
  if (tex->marble_type == TEX_MARBLE_SHARP) mi = sqrtf(mi);
  else if (tex->marble_type == TEX_MARBLE_SHARPER) mi = sqrtf(sqrtf(mi));
  return mi;
}

/* Magic: nested sines and cosines, one more level per depth step (up to 10). */
int tex_eval_magic(const Tex *tex, const float v[3], unsigned seed, TexResult *r)
{
  (void)seed; /* deterministic type */
  const int n = tex->noise_depth;
  float turb = tex->turbulence / 5.0f;
  float x = sinf((v[0] + v[1] + v[2]) * 5.0f);
  float y = cosf((-v[0] + v[1] - v[2]) * 5.0f);
  float z = -cosf((-v[0] - v[1] + v[2]) * 5.0f);
  if (n > 0) {
    x *= turb; y *= turb; z *= turb;
    y = -cosf(x - y + z); y *= turb;
    if (n > 1) {
      x = cosf(x - y - z); x *= turb;
      if (n > 2) {
        z = sinf(-x - y - z); z *= turb;
        if (n > 3) {
          x = -cosf(-x + y - z); x *= turb;
          if (n > 4) {
            y = -sinf(-x + y + z); y *= turb;
            if (n > 5) {
              y = -cosf(-x + y + z); y *= turb;
              if (n > 6) {
                x = cosf(x + y + z); x *= turb;
                if (n > 7) {
                  z = sinf(x + y - z); z *= turb;
                  if (n > 8) {
                    x = -cosf(-x - y + z); x *= turb;
                    if (n > 9) {
                      y = -sinf(x - y + z); y *= turb;
                    }
                  }
                }
              }
            }
          }
        }
      }
    }
  }
  if (turb != 0.0f) {
    turb *= 2.0f;
    x /= turb; y /= turb; z /= turb;
  }
  float rgb[3] = {0.5f - x, 0.5f - y, 0.5f - z};
  r->tin = (1.0f / 3.0f) * (rgb[0] + rgb[1] + rgb[2]);
  tex_bricont_rgb(tex, rgb);
  r->tr = rgb[0], r->tg = rgb[1], r->tb = rgb[2];
  r->ta = 1.0f;
  return TEX_RESULT_RGB;
}

/* Stucci: the second noise sample is offset by turbulence / 200 along z. */
#define STUCCI_OFS_DIV 200.0f

int tex_eval_stucci(const Tex *tex, const float v[3], unsigned seed, TexResult *r)
{
  (void)seed; /* deterministic type */
  const float sz = tex->noise_size;
  const int h = tex->noise_hard, b = tex->noise_basis;
  const float b2 = tex_noise_generic(sz, v[0], v[1], v[2], h, b);
  float ofs = tex->turbulence / STUCCI_OFS_DIV; /* divided, as Blender: not * (1 / 200) */
  if (tex->stucci_type != TEX_STUCCI_PLASTIC) ofs *= (b2 * b2);
  float tin = tex_noise_generic(sz, v[0], v[1], v[2] + ofs, h, b);
  if (tex->stucci_type == TEX_STUCCI_WALLOUT) tin = 1.0f - tin;
  if (tin < 0.0f) tin = 0.0f;
  r->tin = tin; /* Blender's Stucci has no BRICONT (measured: intensity/contrast ignored) */
  return TEX_RESULT_INT;
}

/* Noise: BI draws a 32-bit random number per call and multiplies depth+1
 * two-bit groups from the top: tin = prod(bits) / 3^(depth+1).  Here the
 * random number is a hash of the point and the seed (reproducible renders). */
static unsigned hash_point(const float v[3], unsigned seed)
{
  unsigned h = seed * 0x9E3779B9u + 0x7F4A7C15u;
  for (int i = 0; i < 3; i++) {
    union { float f; unsigned u; } c = {v[i]};
    h ^= c.u + 0x9E3779B9u + (h << 6) + (h >> 2);
    h *= 0x85EBCA6Bu;
    h ^= h >> 13;
  }
  h *= 0xC2B2AE35u;
  h ^= h >> 16;
  return h;
}

int tex_eval_noise(const Tex *tex, const float v[3], unsigned seed, TexResult *r)
{
  const unsigned ran = hash_point(v, seed) >> 1; /* 31 bits, as BI's rand */
  int shift = 29, loop = tex->noise_depth;
  float div = 3.0f;
  int val = (int)((ran >> shift) & 3u);
  while (loop-- && shift >= 2) {
    shift -= 2;
    val *= (int)((ran >> shift) & 3u);
    div *= 3.0f;
  }
  r->tin = tex_bricont(tex, (float)val / div);
  return TEX_RESULT_INT;
}

int tex_eval_musgrave(const Tex *tex, const float v[3], unsigned seed, TexResult *r)
{
  (void)seed; /* deterministic type */
  const float s = 1.0f / tex->noise_size;
  const float x = v[0] * s, y = v[1] * s, z = v[2] * s;
  const float H = tex->mg_H, lac = tex->mg_lacunarity, oct = tex->mg_octaves;
  const int b = tex->noise_basis;
  float t;
  switch (tex->mg_type) {
    case TEX_MG_RIDGED:
      t = tex_mg_ridged_multi_fractal(x, y, z, H, lac, oct, tex->mg_offset, tex->mg_gain, b);
      break;
    case TEX_MG_HYBRID:
      t = tex_mg_hybrid_multi_fractal(x, y, z, H, lac, oct, tex->mg_offset, tex->mg_gain, b);
      break;
    case TEX_MG_FBM: t = tex_mg_fbm(x, y, z, H, lac, oct, b); break;
    case TEX_MG_HETERO: t = tex_mg_hetero_terrain(x, y, z, H, lac, oct, tex->mg_offset, b); break;
    case TEX_MG_MULTI:
    default: t = tex_mg_multi_fractal(x, y, z, H, lac, oct, b); break;
  }
  r->tin = tex_bricont(tex, tex->ns_outscale * t);
  return TEX_RESULT_INT;
}

/* Colour modes with outlines: F2 - F1 times 10, saturated at 1. */
#define VORONOI_OUTLINE_GAIN 10.0f

int tex_eval_voronoi(const Tex *tex, const float v[3], unsigned seed, TexResult *r)
{
  (void)seed; /* deterministic type */
  const float s = 1.0f / tex->noise_size;
  float da[4], pa[12];
  const float aw[4] = {fabsf(tex->vn_w[0]), fabsf(tex->vn_w[1]), fabsf(tex->vn_w[2]),
                       fabsf(tex->vn_w[3])};
  float sc = aw[0] + aw[1] + aw[2] + aw[3];
  if (sc != 0.0f) sc = tex->ns_outscale / sc;
  tex_voronoi(v[0] * s, v[1] * s, v[2] * s, tex->vn_metric, tex->vn_mexp, da, pa);
  r->tin = sc * fabsf(tex->vn_w[0] * da[0] + tex->vn_w[1] * da[1] + tex->vn_w[2] * da[2] +
                      tex->vn_w[3] * da[3]);
  if (tex->vn_coltype == VOR_COL_INTENSITY) {
    r->tin = tex_bricont(tex, r->tin);
    return TEX_RESULT_INT;
  }
  float rgb[3] = {0.0f, 0.0f, 0.0f}, ca[3];
  for (int k = 0; k < 4; k++) {
    tex_cell_noise_v3(pa[3 * k], pa[3 * k + 1], pa[3 * k + 2], ca);
    for (int i = 0; i < 3; i++) rgb[i] += aw[k] * ca[i];
  }
  float t1 = sc;
  if (tex->vn_coltype >= VOR_COL_OUTLINE) {
    t1 = (da[1] - da[0]) * VORONOI_OUTLINE_GAIN;
    if (t1 > 1.0f) t1 = 1.0f;
    t1 *= (tex->vn_coltype == VOR_COL_OUTLINE_INTENSITY) ? r->tin : sc;
  }
  for (int i = 0; i < 3; i++) rgb[i] *= t1;
  tex_bricont_rgb(tex, rgb);
  r->tr = rgb[0], r->tg = rgb[1], r->tb = rgb[2];
  r->ta = 1.0f;
  return TEX_RESULT_RGB; /* colour modes: BRICONT on the colour only (Blender) */
}

int tex_eval_distnoise(const Tex *tex, const float v[3], unsigned seed, TexResult *r)
{
  (void)seed; /* deterministic type */
  const float s = 1.0f / tex->noise_size;
  const float t = tex_mg_distorted(v[0] * s, v[1] * s, v[2] * s, tex->dist_amount,
                                   tex->dist_basis, tex->noise_basis);
  r->tin = tex_bricont(tex, t);
  return TEX_RESULT_INT;
}

int tex_eval_wood(const Tex *tex, const float v[3], unsigned seed, TexResult *r)
{
  (void)seed; /* deterministic type */
  r->tin = tex_bricont(tex, wood_int(tex, v));
  return TEX_RESULT_INT;
}

int tex_eval_marble(const Tex *tex, const float v[3], unsigned seed, TexResult *r)
{
  (void)seed; /* deterministic type */
  r->tin = tex_bricont(tex, marble_int(tex, v));
  return TEX_RESULT_INT;
}

int tex_eval(const Tex *tex, const float co[3], unsigned seed, TexResult *r)
{
  r->tin = r->tr = r->tg = r->tb = 0.0f;
  r->ta = 1.0f;
  const TexTypeDef *def = tex_type_def(tex->type);
  if (!def || !def->eval) return TEX_RESULT_INT; /* NONE, or a type out of range: 0 */
  int rgb = def->eval(tex, co, seed, r);
  if (tex->use_ramp) {
    float c[4];
    if (tex_colorband_eval(tex, r->tin, c)) {
      r->tr = c[0], r->tg = c[1], r->tb = c[2], r->ta = c[3];
      rgb = TEX_RESULT_RGB;
    }
  }
  if ((def->flags & TEX_TYPE_IMAGE_COLOR) && !tex->ima_slot) { /* slots: only the colour blended into Col */
    float c[3] = {r->tr, r->tg, r->tb};
    tex_image_rgb_to_linear(tex, c);
    r->tr = c[0], r->tg = c[1], r->tb = c[2];
  }
  return rgb;
}
