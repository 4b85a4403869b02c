/* SPDX-License-Identifier: GPL-2.0-or-later
 * The camera's view of the clouds at prepare (see clouds_estimate.h): the
 * start test behind CloudSet.camera_outside and the frame's sample
 * estimate. */
#include <math.h>

#include "clouds_estimate.h"

/* Pixels beyond the image a camera sample may lie: OSA's one-pixel filter
 * border plus its jitter inside the pixel. */
#define CAMERA_BORDER_PIXELS 2
/* Slack, relative to the distances involved, for the float rounding of a
 * ray's start (orig + tmin view: ~1e-7 relative). */
#define CAMERA_START_REL_EPS 1e-4

/* Whether no camera ray can start inside a cloud's bounds.  A perspective
 * ray starts at the camera's origin plus tmin = clip_start |(x, y, -1)|
 * along its unit direction (camera_ray), (x, y) on the view plane, so within
 * r = clip_start |(x, y, -1)|max of the origin; a cloud box farther than r
 * holds no start, and cloud_slots_begin has nothing to test (every camera
 * sample asked it: the shadowless demo_smoke's workers ran 1011 M
 * instructions with the test, 995 M without).  Orthographic rays start all
 * over the view plane: not decided here. */
int cloud_camera_starts_outside(const RE_Render *re, const CloudSet *cs)
{
  const CameraRen *cam = &re->cam;
  if (cam->ortho || cam->width <= 0 || cam->height <= 0) return 0;
  const double pw = fabs((double)cam->span[0]) / cam->width;
  const double ph = fabs((double)cam->span[1]) / cam->height;
  const double x = fmax(fabs((double)cam->viewplane[0]), fabs((double)cam->viewplane[1])) +
                   CAMERA_BORDER_PIXELS * pw;
  const double y = fmax(fabs((double)cam->viewplane[2]), fabs((double)cam->viewplane[3])) +
                   CAMERA_BORDER_PIXELS * ph;
  const double r = fabs((double)cam->clip_start) * sqrt(x * x + y * y + 1.0);
  if (!isfinite(r)) return 0;
  for (int c = 0; c < cs->totcloud; c++) {
    const CloudObject *co = &cs->objects[c];
    double d2 = 0.0, scale = r;
    for (int k = 0; k < 3; k++) {
      const double o = cam->origin[k], lo = co->bmin[k], hi = co->bmax[k];
      const double e = o < lo ? lo - o : (o > hi ? o - hi : 0.0);
      d2 += e * e;
      scale += fabs(o) + fabs(lo) + fabs(hi);
    }
    if (!(sqrt(d2) > r + CAMERA_START_REL_EPS * scale)) return 0;
  }
  return 1;
}

/* Camera samples whose rays may cross the box [bmin, bmax]: the pixels of
 * the box's projection (all of them when a corner lies behind the near
 * plane) times the OSA samples. */
static double camera_samples_through(const RE_Render *re, const float bmin[3],
                                     const float bmax[3])
{
  const CameraRen *cam = &re->cam;
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  int whole = 0;
  for (int i = 0; i < 8 && !whole; i++) {
    const float c[3] = {i & 1 ? bmax[0] : bmin[0], i & 2 ? bmax[1] : bmin[1],
                        i & 4 ? bmax[2] : bmin[2]};
    float l[3];
    mat4_mul_point(l, cam->imat, c);
    double x = l[0], y = l[1];
    const double z = -l[2];
    if (!cam->ortho) {
      if (!(z > cam->clip_start)) whole = 1;
      x /= z;
      y /= z;
    }
    x = (x - cam->viewplane[0]) / cam->span[0];
    y = (y - cam->viewplane[2]) / cam->span[1];
    x0 = fmin(x0, x), x1 = fmax(x1, x), y0 = fmin(y0, y), y1 = fmax(y1, y);
  }
  double fx = 1.0, fy = 1.0;
  if (!whole) {
    fx = fmax(0.0, fmin(x1, 1.0) - fmax(x0, 0.0));
    fy = fmax(0.0, fmin(y1, 1.0) - fmax(y0, 0.0));
  }
  return ceil(fx * re->width) * ceil(fy * re->height) * re->osa;
}

/* Mean chord of a box: 4 V / S, the mean length of the lines crossing a
 * convex body (Cauchy's formula); a flat box's rays still take one sample. */
static double box_mean_chord(const float bmin[3], const float bmax[3])
{
  const double a = bmax[0] - bmin[0], b = bmax[1] - bmin[1], c = bmax[2] - bmin[2];
  const double S = 2.0 * (a * b + b * c + c * a);
  return S > 0.0 ? 4.0 * a * b * c / S : 0.0;
}

/* An estimate of the samples a frame marches in cloud co (material mr):
 * every camera sample through its box marches the box's mean chord at
 * SampStep (early stops and empty space lower the real count; a box seen
 * face on has longer chords: 0.8-1.2 of the counts in test_cancel.py's
 * scenes); each of those
 * samples marches the chord at ShadStep on every shadow ray of every lamp
 * whose shadows it takes (none with the light cache or a homogeneous
 * medium, whose shadow is a closed form).  Warns above CLOUD_WARN_SAMPLES. */
double cloud_estimate(RE_Render *re, const CloudObject *co, const MaterialRen *mr)
{
  const Material *ma = mr->ma;
  const double chord = box_mean_chord(co->bmin, co->bmax);
  const double vol = camera_samples_through(re, co->bmin, co->bmax) *
                     fmax(1.0, chord / mr->samp_step);
  double rays = 0.0;
  if (re->rs->use_shadows && !re->rs->use_light_cache && ma->shad_density > 0.0f && mr->stack) {
    for (int l = 0; l < re->totlamp; l++) {
      const LampRen *lr = &re->lamps[l];
      if (lr->shadow) rays += lr->soft ? (double)lr->samp_x * lr->samp_y : 1.0;
    }
  }
  const double shad = vol * rays * fmax(1.0, chord / mr->shad_step);
  if (vol + shad > CLOUD_WARN_SAMPLES) {
    scene_warning(re->scene,
                  "material '%s' on object '%s': about %.2g samples to march (%.2g at SampStep "
                  "%g, %.2g on %g shadow rays each at ShadStep %g): the render will be slow; a "
                  "wider step or the light cache makes it faster",
                  ma->name, SCENE_OBJECTS(re->scene)[co->object].name, vol + shad, vol,
                  (double)mr->samp_step, shad, rays, (double)mr->shad_step);
  }
  return vol + shad;
}

