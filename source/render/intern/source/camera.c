/* SPDX-License-Identifier: GPL-2.0-or-later
 * Camera: Blender's view plane from lens, sensor and fit, shift, clipping and
 * pixel aspect, so the frame is exactly the one Blender draws. */
#include <math.h>
#include <string.h>

#include "camera.h"
#include "scene.h"

static void normalize3(float v[3])
{
  float l = sqrtf(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  if (l > 0.0f) {
    v[0] /= l;
    v[1] /= l;
    v[2] /= l;
  }
}

void camera_prepare(CameraRen *cam, const Camera *ca, const RenderSettings *rs, int width,
                    int height)
{
  memset(cam, 0, sizeof(*cam));
  cam->ortho = ca->type == CAM_ORTHO;
  cam->width = width;
  cam->height = height;
  cam->clip_start = ca->clip_start;
  cam->clip_end = ca->clip_end;

  /* The camera matrix without scale (Blender uses matrix_world.normalized()). */
  memcpy(cam->matrix, ca->matrix, sizeof(cam->matrix));
  for (int c = 0; c < 3; c++) {
    float axis[3] = {cam->matrix[0][c], cam->matrix[1][c], cam->matrix[2][c]};
    normalize3(axis);
    for (int r = 0; r < 3; r++) cam->matrix[r][c] = axis[r];
  }
  if (!mat4_invert(cam->imat, cam->matrix)) memset(cam->imat, 0, sizeof(cam->imat));

  /* Sensor fit: AUTO fits the sensor width to the longer side (in aspect-
   * corrected pixels); HORIZONTAL / VERTICAL use sensor width / height. */
  const float xasp = rs->pixel_aspect_x, yasp = rs->pixel_aspect_y;
  int fit = ca->sensor_fit;
  float sensor = ca->sensor_width;
  if (fit == SENSOR_FIT_AUTO) {
    fit = (xasp * width >= yasp * height) ? SENSOR_FIT_HORIZONTAL : SENSOR_FIT_VERTICAL;
  }
  else if (fit == SENSOR_FIT_VERTICAL) {
    sensor = ca->sensor_height;
  }
  const float ycor = yasp / xasp;
  /* Size of a pixel on the plane z = -1 (perspective) or in units (ortho). */
  float pixsize = cam->ortho ? ca->ortho_scale : sensor / ca->lens;
  const float viewfac = (fit == SENSOR_FIT_HORIZONTAL) ? (float)width : ycor * (float)height;
  pixsize /= viewfac;
  const float dx = ca->shift_x * viewfac, dy = ca->shift_y * viewfac;
  cam->viewplane[0] = (-0.5f * width + dx) * pixsize;
  cam->viewplane[1] = (0.5f * width + dx) * pixsize;
  cam->viewplane[2] = (-0.5f * ycor * height + dy) * pixsize;
  cam->viewplane[3] = (0.5f * ycor * height + dy) * pixsize;
  /* what every ray would compute alike, once (the same operations, so the same bits) */
  const float zero[3] = {0.0f, 0.0f, 0.0f};
  mat4_mul_point(cam->origin, cam->matrix, zero);
  cam->span[0] = cam->viewplane[1] - cam->viewplane[0];
  cam->span[1] = cam->viewplane[3] - cam->viewplane[2];
}

void camera_ray(const CameraRen *cam, float px, float py, float r_orig[3], float r_dir[3],
                float *r_tmin, float *r_tmax)
{
  const float x = cam->viewplane[0] + cam->span[0] * px / cam->width;
  const float y = cam->viewplane[2] + cam->span[1] * py / cam->height;
  float o[3], d[3];
  if (cam->ortho) {
    const float lo[3] = {x, y, 0.0f}, ld[3] = {0.0f, 0.0f, -1.0f};
    mat4_mul_point(o, cam->matrix, lo);
    mat4_mul_dir(d, cam->matrix, ld);
    normalize3(d);
    *r_tmin = cam->clip_start;
    *r_tmax = cam->clip_end;
  }
  else {
    float ld[3] = {x, y, -1.0f};
    const float len = sqrtf(x * x + y * y + 1.0f);
    /* from the near clip plane to the far one */
    memcpy(o, cam->origin, sizeof(o));
    mat4_mul_dir(d, cam->matrix, ld);
    normalize3(d);
    *r_tmin = cam->clip_start * len;
    *r_tmax = cam->clip_end * len;
  }
  memcpy(r_orig, o, sizeof(o));
  memcpy(r_dir, d, sizeof(d));
}

float camera_depth(const CameraRen *cam, const float co[3])
{
  float l[3];
  mat4_mul_point(l, cam->imat, co);
  return -l[2];
}
