/* SPDX-License-Identifier: GPL-2.0-or-later
 * Image textures in the stack's batch and bound code (run in release and under
 * AddressSanitizer + UBSan): for stacks of an Image slot (every extension,
 * interpolation on and off, repeat with mirror, checker, crop, flip; Orco,
 * Global and Object coordinates; a Clouds slot after it) at random points,
 *   - every channel is finite,
 *   - tex_stack_eval_n (the batch: AVX2 kernels for the procedural slot, the
 *     image point by point) equals tex_stack_eval bit for bit,
 *   - tex_stack_alpha_bounds over a box holds the Alpha of every point in it
 *     and is never empty (lo <= hi),
 *   - a slot naming an image without pixels gives 0 and a warning. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "RE_scene.h"
#include "texture.h"

static int failures = 0, checks = 0;

static void expect(int cond, const char *what)
{
  checks++;
  if (!cond) {
    failures++;
    printf("FAIL %s\n", what);
  }
}

static unsigned rng = 12345u;
static float frand(float lo, float hi)
{
  rng = rng * 1664525u + 1013904223u;
  return lo + (hi - lo) * (float)(rng >> 8) / 16777216.0f;
}

static const char *const EXT[] = {"EXTEND", "CLIP", "CLIP_CUBE", "REPEAT", "CHECKER"};
static const char *const TEXCO[] = {"ORCO", "GLOBAL", "OBJECT"};

#define NPT 256

static void one_stack(int ext, int interp, int variant, int texco)
{
  RE_Scene *sc = RE_scene_new();
  const int im = RE_scene_add(sc, RE_DATA_IMAGE, "Img");
  enum { W = 5, H = 3 };
  float px[W * H * 4];
  for (int i = 0; i < W * H * 4; i++) px[i] = frand(0.0f, 1.0f);
  RE_scene_set_image(sc, im, W, H, 4, px, 0);
  const int t = RE_scene_add(sc, RE_DATA_TEXTURE, "T");
  RE_scene_set_string(sc, RE_DATA_TEXTURE, t, "type", "IMAGE");
  RE_scene_set_string(sc, RE_DATA_TEXTURE, t, "image", "Img");
  RE_scene_set_string(sc, RE_DATA_TEXTURE, t, "extension", EXT[ext]);
  RE_scene_set_string(sc, RE_DATA_TEXTURE, t, "filter_type", "BOX");
  RE_scene_set_float(sc, RE_DATA_TEXTURE, t, "use_interpolation", interp);
  if (variant & 1) {
    RE_scene_set_float(sc, RE_DATA_TEXTURE, t, "repeat_x", 3);
    RE_scene_set_float(sc, RE_DATA_TEXTURE, t, "use_mirror_x", 1);
    RE_scene_set_float(sc, RE_DATA_TEXTURE, t, "use_checker_even", 1);
  }
  if (variant & 2) {
    RE_scene_set_float(sc, RE_DATA_TEXTURE, t, "crop_min_y", -0.5);
    RE_scene_set_string(sc, RE_DATA_TEXTURE, t, "use_flip_axis", "VERTICAL");
    RE_scene_set_float(sc, RE_DATA_TEXTURE, t, "invert_alpha", 1);
  }
  const int c = RE_scene_add(sc, RE_DATA_TEXTURE, "C");
  RE_scene_set_string(sc, RE_DATA_TEXTURE, c, "type", "CLOUDS");
  const int ob = RE_scene_add(sc, RE_DATA_OBJECT, "Empty");
  const float m[16] = {0.5f, 0.2f, 0, 0.3f, 0, 1.5f, 0, -0.2f, 0.1f, 0, 2, 0, 0, 0, 0, 1};
  RE_scene_set_floatv(sc, RE_DATA_OBJECT, ob, "matrix", m, 16);
  const int ma = RE_scene_add(sc, RE_DATA_MATERIAL, "M");
  const int s0 = ma * RE_MAX_MTEX, s1 = s0 + 1;
  RE_scene_set_string(sc, RE_DATA_MTEX, s0, "texture", "T");
  RE_scene_set_string(sc, RE_DATA_MTEX, s0, "texture_coords", TEXCO[texco]);
  RE_scene_set_string(sc, RE_DATA_MTEX, s0, "object", "Empty");
  RE_scene_set_float(sc, RE_DATA_MTEX, s0, "map_alpha", 1);
  const float size[3] = {1.5f, -0.7f, 1.0f}, ofs[3] = {0.2f, 0.1f, 0.0f};
  RE_scene_set_floatv(sc, RE_DATA_MTEX, s0, "scale", size, 3);
  RE_scene_set_floatv(sc, RE_DATA_MTEX, s0, "offset", ofs, 3);
  RE_scene_set_string(sc, RE_DATA_MTEX, s1, "texture", "C");
  RE_scene_set_float(sc, RE_DATA_MTEX, s1, "map_alpha", 1);
  RE_scene_set_float(sc, RE_DATA_MTEX, s1, "map_color", 0);
  RE_scene_set_string(sc, RE_DATA_MTEX, s1, "blend_type", "MULTIPLY");
  if (RE_scene_validate(sc) != RE_OK) {
    printf("FAIL validate: %s\n", RE_scene_error(sc));
    failures++;
    RE_scene_free(sc);
    return;
  }
  int failed;
  TexStack *st = tex_stack_compile(sc, scene_data(sc, RE_DATA_MATERIAL, ma), &failed);
  expect(st && tex_stack_len(st) == 2, "both slots kept");
  static TexInput in[NPT];
  static TexChannels one[NPT], batch[NPT];
  float bmin[3], bmax[3];
  for (int k = 0; k < 3; k++) {
    bmin[k] = frand(-3.0f, 1.0f);
    bmax[k] = bmin[k] + frand(0.0f, 3.0f);
  }
  memset(in, 0, sizeof(in));
  for (int i = 0; i < NPT; i++) {
    for (int k = 0; k < 3; k++) {
      in[i].orco[k] = in[i].glob[k] = frand(bmin[k], bmax[k]);
    }
    const TexChannels ch0 = {{0.8f, 0.8f, 0.8f}, 1.0f, 0.0f, 0.8f, 0.5f, 50.0f, 0.5f};
    one[i] = batch[i] = ch0;
    tex_stack_eval(st, &in[i], &one[i]);
  }
  tex_stack_eval_n(st, in, batch, NPT);
  float lo, hi;
  tex_stack_alpha_bounds(st, bmin, bmax, bmin, bmax, 1.0f, &lo, &hi);
  char what[160];
  snprintf(what, sizeof(what), "ext %s interp %d variant %d texco %s: bounds %g .. %g not empty",
           EXT[ext], interp, variant, TEXCO[texco], lo, hi);
  expect(lo <= hi, what);
  int finite = 1, same = 1, inside = 1;
  for (int i = 0; i < NPT; i++) {
    const float *a = one[i].col, *b = batch[i].col;
    for (int k = 0; k < 3; k++) finite &= isfinite(a[k]);
    finite &= isfinite(one[i].alpha);
    same &= memcmp(a, b, sizeof(float) * 3) == 0 && one[i].alpha == batch[i].alpha;
    inside &= one[i].alpha >= lo && one[i].alpha <= hi;
  }
  snprintf(what, sizeof(what), "ext %s interp %d variant %d texco %s: finite", EXT[ext], interp,
           variant, TEXCO[texco]);
  expect(finite, what);
  snprintf(what, sizeof(what), "ext %s interp %d variant %d texco %s: batch == scalar", EXT[ext],
           interp, variant, TEXCO[texco]);
  expect(same, what);
  snprintf(what, sizeof(what), "ext %s interp %d variant %d texco %s: alpha inside its bound",
           EXT[ext], interp, variant, TEXCO[texco]);
  expect(inside, what);
  tex_stack_free(st);
  RE_scene_free(sc);
}

static void no_pixels(void)
{
  RE_Scene *sc = RE_scene_new();
  RE_scene_add(sc, RE_DATA_IMAGE, "Empty");
  const int t = RE_scene_add(sc, RE_DATA_TEXTURE, "T");
  RE_scene_set_string(sc, RE_DATA_TEXTURE, t, "type", "IMAGE");
  RE_scene_set_string(sc, RE_DATA_TEXTURE, t, "image", "Empty");
  const int ma = RE_scene_add(sc, RE_DATA_MATERIAL, "M");
  RE_scene_set_string(sc, RE_DATA_MTEX, ma * RE_MAX_MTEX, "texture", "T");
  expect(RE_scene_validate(sc) == RE_OK, "an image without pixels validates");
  int failed;
  TexStack *st = tex_stack_compile(sc, scene_data(sc, RE_DATA_MATERIAL, ma), &failed);
  TexInput in;
  memset(&in, 0, sizeof(in));
  TexChannels ch = {{0.3f, 0.4f, 0.5f}, 1.0f, 0, 0, 0, 50, 0};
  tex_stack_eval(st, &in, &ch);
  expect(ch.col[0] == 0.3f && ch.col[2] == 0.5f, "no pixels: the colour factor is 0");
  int warned = 0;
  for (int i = 0; i < RE_scene_warning_count(sc); i++)
    warned |= strstr(RE_scene_warning(sc, i), "texture 'T' (IMAGE): field 'image'") != NULL;
  expect(warned, "no pixels: a warning naming texture and field");
  /* a name that is no image: validation names the texture and the field */
  RE_scene_set_string(sc, RE_DATA_TEXTURE, t, "image", "Nope");
  expect(RE_scene_validate(sc) == RE_ERROR_SCENE &&
             strstr(RE_scene_error(sc), "texture 'T': field 'image' names 'Nope'"),
         "a missing image is an error naming texture and field");
  tex_stack_free(st);
  RE_scene_free(sc);
}

int main(void)
{
  for (int ext = 0; ext < 5; ext++)
    for (int interp = 0; interp < 2; interp++)
      for (int variant = 0; variant < 4; variant++)
        for (int texco = 0; texco < 3; texco++) one_stack(ext, interp, variant, texco);
  no_pixels();
  printf("%d passed, %d failed\n", checks - failures, failures);
  return failures != 0;
}
