/* SPDX-License-Identifier: GPL-2.0-or-later
 * BI's Image texture: an image's pixels sampled at texture coordinates.
 * Behaviour of Blender 3.4's source/blender/render/intern/texture_image.c
 * (imagewraposa with its Box filter at a zero pixel footprint, which is what
 * Texture.evaluate runs, and imagewrap's filter size) and of the 2D mapping
 * of texture_procedural.c (do_2d_mapping, Flat).  Steps, per point:
 *
 *   map      fx = (x + 1) / 2, fy = (y + 1) / 2; Repeat: times repeat_x/y,
 *            wrapped into 0..1, every odd tile mirrored with use_mirror;
 *            crop: f = crop_min + f (crop_max - crop_min)
 *   slot     (a material's texture slot) f = size (f - 0.5) + ofs + 0.5,
 *            Repeat with mirror: f - floor(f) (BI 2.79 texco_mapping, Box)
 *   flip     use_flip_axis swaps fx and fy
 *   extend   Checker tiles (odd / even, distance), Clip / Checker / Clip Cube:
 *            0 outside, Extend: f clamped to 0..1, Repeat: f wrapped
 *   filter   a box of half width 0.5 filter_size pixels (interpolation on:
 *            the bilinear weights at filter size 1), else of 1e-5 (the pixel
 *            under the point), averaged over the pixels it covers; Clip scales
 *            the result by the part of the box inside the image
 *   alpha    intensity = alpha (use_alpha, image alpha not ignored), or
 *            max(R, G, B) times it (use_calculate_alpha), else 1; invert_alpha
 *            flips alpha only; colours divided by alpha (de-premultiplied)
 *   colour   BRICONT with the RGB factors and saturation on the colour;
 *            tex_eval applies the ramp, then an SRGB image's colour is made
 *            linear (Blender converts byte images to scene linear); in a
 *            material's slot only the colour blended into Col is (BI 2.79).
 * The pixels are premultiplied RGBA (RE_scene_set_image).  Pure, thread-safe. */
#include <math.h>
#include <string.h>

#include "texture.h"
#include "texture_table.h"

/* imagewraposa's bounds on the box half width, in 0..1 texture units: the
 * lower one stands for a zero footprint ("side faces of unit-cube"), the upper
 * one keeps a box inside one repeat of the image. */
#define BOX_MIN_HALF 1e-5f
#define BOX_MAX_HALF 0.25f
/* Alpha above which the colour is de-premultiplied (imagewraposa). */
#define DEPREMUL_MIN_ALPHA 1e-4f

typedef struct Rect {
  float xmin, xmax, ymin, ymax;
} Rect;

static void pixel(const Image *ima, int x, int y, float c[4])
{
  memcpy(c, ima->pixels + 4 * ((size_t)y * (size_t)ima->width + (size_t)x), sizeof(float) * 4);
}

/* Repeat's split of a box that leaves [lo, hi] on one axis: the part outside
 * moves in by one period (hi - lo) as a box of its own (Blender's
 * clipx_rctf_swap / clipy_rctf_swap).  stack holds up to 4 boxes. */
static void rect_split(Rect *stack, int *count, int axis_y, float lo, float hi)
{
  const int n = *count;
  const float period = hi - lo;
  for (int i = 0; i < n; i++) {
    Rect *rf = &stack[i];
    float *mn = axis_y ? &rf->ymin : &rf->xmin, *mx = axis_y ? &rf->ymax : &rf->xmax;
    if (*mn < lo) {
      if (*mx < lo) {
        *mn += period;
        *mx += period;
        continue;
      }
      if (*mx > hi) *mx = hi;
      Rect nr = *rf;
      float *nmn = axis_y ? &nr.ymin : &nr.xmin, *nmx = axis_y ? &nr.ymax : &nr.xmax;
      *nmx = hi;
      *nmn = *mn + period;
      if (*nmn != *nmx) stack[(*count)++] = nr;
      *mn = lo;
    }
    else if (*mx > hi) {
      if (*mn > hi) {
        *mn -= period;
        *mx -= period;
        continue;
      }
      Rect nr = *rf;
      float *nmn = axis_y ? &nr.ymin : &nr.xmin, *nmx = axis_y ? &nr.ymax : &nr.xmax;
      *nmn = lo;
      *nmx = *mx - period;
      if (*nmn != *nmx) stack[(*count)++] = nr;
      *mx = hi;
    }
  }
}

/* Clip's cut of the box to [lo, hi] on one axis; returns the part kept
 * (Blender's clipx_rctf / clipy_rctf). */
static float rect_clip(Rect *rf, int axis_y, float lo, float hi)
{
  float *mn = axis_y ? &rf->ymin : &rf->xmin, *mx = axis_y ? &rf->ymax : &rf->xmax;
  const float size = *mx - *mn;
  if (*mn < lo) *mn = lo;
  if (*mx > hi) *mx = hi;
  if (*mn > *mx) {
    *mn = *mx;
    return 0.0f;
  }
  return size != 0.0f ? (*mx - *mn) / size : 1.0f;
}

/* Average of the pixels under box rf (pixel units, inside the image), each
 * weighted by the part of it covered (Blender's boxsampleclip). */
static void box_average(const Image *ima, const Rect *rf, float out[4])
{
  int startx = (int)floorf(rf->xmin), endx = (int)floorf(rf->xmax);
  int starty = (int)floorf(rf->ymin), endy = (int)floorf(rf->ymax);
  if (startx < 0) startx = 0;
  if (starty < 0) starty = 0;
  if (endx >= ima->width) endx = ima->width - 1;
  if (endy >= ima->height) endy = ima->height - 1;
  if (starty == endy && startx == endx) {
    pixel(ima, startx, starty, out);
    return;
  }
  float div = 0.0f, c[4];
  out[0] = out[1] = out[2] = out[3] = 0.0f;
  for (int y = starty; y <= endy; y++) {
    float wy = 1.0f;
    if (starty != endy) {
      if (y == starty) wy = 1.0f - (rf->ymin - (float)y);
      if (y == endy) wy = rf->ymax - (float)y;
    }
    for (int x = startx; x <= endx; x++) {
      float w = wy;
      if (startx != endx) {
        if (x == startx) w *= 1.0f - (rf->xmin - (float)x);
        if (x == endx) w *= rf->xmax - (float)x;
      }
      pixel(ima, x, y, c);
      for (int k = 0; k < 4; k++) out[k] += c[k] * w;
      div += w;
    }
  }
  if (div != 0.0f) {
    const float inv = 1.0f / div;
    for (int k = 0; k < 4; k++) out[k] *= inv;
  }
  else out[0] = out[1] = out[2] = out[3] = 0.0f;
}

/* The box [minx, maxx] x [miny, maxy] (0..1 units) sampled with Repeat's
 * wrap, Extend's clamp, or Clip's cut (Blender's boxsample). */
static void box_sample(const Image *ima, float minx, float miny, float maxx, float maxy,
                       int talpha, int repeat, int extend, float out[4])
{
  const float w = (float)ima->width, h = (float)ima->height;
  Rect stack[4];
  int count = 1;
  stack[0] = (Rect){minx * w, maxx * w, miny * h, maxy * h};
  Rect *rf = &stack[0];
  float alphaclip = 1.0f;
  for (int axis = 0; axis < 2; axis++) {
    const float side = axis ? h : w;
    if (extend) {
      float *mn = axis ? &rf->ymin : &rf->xmin, *mx = axis ? &rf->ymax : &rf->xmax;
      *mn = fminf(fmaxf(*mn, 0.0f), side - 1.0f);
      *mx = fminf(fmaxf(*mx, 0.0f), side - 1.0f);
    }
    else if (repeat) rect_split(stack, &count, axis, 0.0f, side);
    else {
      alphaclip *= rect_clip(rf, axis, 0.0f, side);
      if (alphaclip <= 0.0f) {
        out[0] = out[1] = out[2] = out[3] = 0.0f;
        return;
      }
    }
  }
  if (count > 1) {
    float tot = 0.0f, c[4];
    out[0] = out[1] = out[2] = out[3] = 0.0f;
    for (int i = 0; i < count; i++) {
      box_average(ima, &stack[i], c);
      const float area = (stack[i].xmax - stack[i].xmin) * (stack[i].ymax - stack[i].ymin);
      tot += area;
      for (int k = 0; k < 3; k++) out[k] += area * c[k];
      if (talpha) out[3] += area * c[3];
    }
    if (tot != 0.0f) {
      for (int k = 0; k < 3; k++) out[k] /= tot;
      if (talpha) out[3] /= tot;
    }
  }
  else box_average(ima, rf, out);
  if (!talpha) out[3] = 1.0f;
  if (alphaclip != 1.0f) {
    for (int k = 0; k < 4; k++) out[k] *= alphaclip;
  }
}

/* do_2d_mapping's Repeat on one axis: f times rep, wrapped into 0..1 as
 * Blender does (f - int(f) above 1, f + 1 - int(f) below 0), odd tiles mirrored. */
static float repeat_axis(float f, int rep, int mirror)
{
  if (rep <= 1) return f;
  f *= (float)rep;
  const float orig = f;
  if (f > 1.0f) f -= (float)(int)f;
  else if (f < 0.0f) f += (float)(1 - (int)f);
  if (mirror && ((int)floorf(orig) & 1)) f = 1.0f - f;
  return f;
}

/* Coordinates of the image (0..1 over it) for texture coordinates co: the
 * map and slot steps of the header. */
static void image_map(const Tex *tex, const float co[3], float *r_fx, float *r_fy)
{
  float fx = (co[0] + 1.0f) / 2.0f, fy = (co[1] + 1.0f) / 2.0f;
  if (tex->extension == TEX_EXT_REPEAT) {
    fx = repeat_axis(fx, tex->repeat_x, tex->mirror_x);
    fy = repeat_axis(fy, tex->repeat_y, tex->mirror_y);
  }
  if (tex->crop_min_x != 0.0f || tex->crop_max_x != 1.0f)
    fx = tex->crop_min_x + fx * (tex->crop_max_x - tex->crop_min_x);
  if (tex->crop_min_y != 0.0f || tex->crop_max_y != 1.0f)
    fy = tex->crop_min_y + fy * (tex->crop_max_y - tex->crop_min_y);
  if (tex->ima_slot) {
    fx = tex->ima_size[0] * (fx - 0.5f) + tex->ima_ofs[0] + 0.5f;
    fy = tex->ima_size[1] * (fy - 0.5f) + tex->ima_ofs[1] + 0.5f;
    if (tex->extension == TEX_EXT_REPEAT && tex->mirror_x) fx -= floorf(fx);
    if (tex->extension == TEX_EXT_REPEAT && tex->mirror_y) fy -= floorf(fy);
  }
  *r_fx = fx;
  *r_fy = fy;
}

/* Checker tiles (imagewraposa): 0 when the tile at (fx, fy) is not drawn,
 * else 1 with fx, fy made local to the tile and scaled by the distance. */
static int checker(const Tex *tex, float *fx, float *fy, float *minx, float *miny)
{
  const int xs = (int)floorf(*fx), ys = (int)floorf(*fy);
  const int odd = tex->checker_odd, even = tex->checker_even;
  if (odd && even) {
    *fx -= (float)xs;
    *fy -= (float)ys;
  }
  else if (!odd && !even) return 0;
  else {
    const int xs1 = (int)floorf(*fx - *minx), ys1 = (int)floorf(*fy - *miny);
    const int xs2 = (int)floorf(*fx + *minx), ys2 = (int)floorf(*fy + *miny);
    if (xs1 == xs2 && ys1 == ys2) {
      if (!odd && !((xs + ys) & 1)) return 0;
      if (!even && ((xs + ys) & 1)) return 0;
      *fx -= (float)xs;
      *fy -= (float)ys;
    }
    else { /* the box crosses a tile edge: the drawn tile's side */
      if (odd) {
        *fx -= (float)(((xs1 + ys) & 1) ? xs2 : xs1);
        *fy -= (float)(((ys1 + xs) & 1) ? ys2 : ys1);
      }
      if (even) {
        *fx -= (float)(((xs1 + ys) & 1) ? xs1 : xs2);
        *fy -= (float)(((ys1 + xs) & 1) ? ys1 : ys2);
      }
    }
  }
  if (tex->checker_distance < 1.0f) {
    const float g = 1.0f - tex->checker_distance;
    *fx = (*fx - 0.5f) / g + 0.5f;
    *fy = (*fy - 0.5f) / g + 0.5f;
    *minx /= g;
    *miny /= g;
  }
  return 1;
}

int tex_image_eval(const Tex *tex, const float co[3], TexResult *r)
{
  r->tin = r->tr = r->tg = r->tb = r->ta = 0.0f;
  const Image *ima = tex->ima;
  if (!ima || !ima->pixels) return TEX_RESULT_RGB;
  float fx, fy;
  image_map(tex, co, &fx, &fy);
  if (tex->flip_axis) {
    const float t = fx;
    fx = fy;
    fy = t;
  }
  const int talpha = tex->use_alpha && ima->use_alpha && !tex->use_calc_alpha;
  /* zero footprint: the box is its smallest unless the minimum filter size asks more */
  float minx = 0.0f, miny = 0.0f;
  if (tex->use_filter_size_min) {
    const int side = ima->width < ima->height ? ima->width : ima->height;
    minx = miny = (0.5f * tex->filter_size) / (float)side;
  }
  minx = minx > BOX_MAX_HALF ? BOX_MAX_HALF : (minx < BOX_MIN_HALF ? BOX_MIN_HALF : minx);
  miny = miny > BOX_MAX_HALF ? BOX_MAX_HALF : (miny < BOX_MIN_HALF ? BOX_MIN_HALF : miny);
  int repeat = tex->extension == TEX_EXT_REPEAT, extend = tex->extension == TEX_EXT_EXTEND;
  if (repeat && (tex->mirror_x || tex->mirror_y)) repeat = 0, extend = 1; /* as Blender */
  if (tex->extension == TEX_EXT_CHECKER && !checker(tex, &fx, &fy, &minx, &miny))
    return TEX_RESULT_RGB;
  if (tex->extension == TEX_EXT_CLIP || tex->extension == TEX_EXT_CHECKER ||
      tex->extension == TEX_EXT_CLIP_CUBE) {
    if (fx + minx < 0.0f || fy + miny < 0.0f || fx - minx > 1.0f || fy - miny > 1.0f)
      return TEX_RESULT_RGB;
    if (tex->extension == TEX_EXT_CLIP_CUBE && (co[2] < -1.0f || co[2] > 1.0f))
      return TEX_RESULT_RGB;
  }
  else if (extend) {
    fx = fx > 1.0f ? 1.0f : (fx < 0.0f ? 0.0f : fx);
    fy = fy > 1.0f ? 1.0f : (fy < 0.0f ? 0.0f : fy);
  }
  else {
    if (fx > 1.0f) fx -= (float)(int)fx;
    else if (fx < 0.0f) fx += (float)(1 - (int)fx);
    if (fy > 1.0f) fy -= (float)(int)fy;
    else if (fy < 0.0f) fy += (float)(1 - (int)fy);
  }
  if (tex->use_interpolation) { /* at least filter_size pixels wide (imagewrap) */
    const float hx = (0.5f * tex->filter_size) / (float)ima->width;
    const float hy = (0.5f * tex->filter_size) / (float)ima->height;
    if (minx < hx) minx = hx;
    if (miny < hy) miny = hy;
  }
  float c[4];
  box_sample(ima, fx - minx, fy - miny, fx + minx, fy + miny, talpha, repeat, extend, c);
  if (tex->use_calc_alpha) c[3] = c[3] * fmaxf(fmaxf(c[0], c[1]), c[2]);
  r->tin = c[3];
  if (tex->invert_alpha) c[3] = 1.0f - c[3];
  if (c[3] != 1.0f && c[3] > DEPREMUL_MIN_ALPHA && !tex->use_calc_alpha) {
    const float inv = 1.0f / c[3];
    c[0] *= inv, c[1] *= inv, c[2] *= inv;
  }
  tex_bricont_rgb(tex, c);
  r->tr = c[0], r->tg = c[1], r->tb = c[2], r->ta = c[3];
  return TEX_RESULT_RGB;
}

/* Blender 3.4 converts sRGB through its OCIO configuration's look-up table
 * (datafiles/colormanagement/luts/srgb.spi1d), whose domain is -0.125 .. 4.875:
 * values beyond it take the value at its end (measured: 40.46 above). */
#define SRGB_LUT_MIN -0.125f
#define SRGB_LUT_MAX 4.875f

/* The sRGB transfer function's inverse (IEC 61966-2-1): the published
 * constants 0.04045, 12.92, 0.055, 1.055 and 2.4. */
static float srgb_to_linear(float c)
{
  c = c < SRGB_LUT_MIN ? SRGB_LUT_MIN : (c > SRGB_LUT_MAX ? SRGB_LUT_MAX : c);
  if (c < 0.04045f) return c * (1.0f / 12.92f);
  return powf((c + 0.055f) * (1.0f / 1.055f), 2.4f);
}

void tex_image_rgb_to_linear(const Tex *tex, float rgb[3])
{
  if (!tex->ima || tex->ima->colorspace != IMA_CS_SRGB) return;
  for (int k = 0; k < 3; k++) rgb[k] = srgb_to_linear(rgb[k]);
}

const Image *tex_image_find(const RE_Scene *scene, const Tex *tex)
{
  if (!tex->image[0]) return NULL;
  const int id = RE_scene_find(scene, RE_DATA_IMAGE, tex->image);
  const Image *ima = id >= 0 ? scene_data(scene, RE_DATA_IMAGE, id) : NULL;
  return ima && ima->pixels ? ima : NULL;
}

int tex_eval_image(const Tex *tex, const float co[3], unsigned seed, TexResult *r)
{
  (void)seed; /* deterministic type */
  return tex_image_eval(tex, co, r);
}
