/* SPDX-License-Identifier: GPL-2.0-or-later
 * The camera as Blender frames it: view plane, rays, projection. */
#ifndef CAMERA_H
#define CAMERA_H

#include "render_types.h"

typedef struct CameraRen {
  int ortho;
  float viewplane[4]; /* xmin, xmax, ymin, ymax on the plane z = -1 (persp) or in units (ortho) */
  float clip_start, clip_end;
  float matrix[4][4]; /* camera to world, normalised axes */
  float imat[4][4];   /* world to camera */
  float origin[3];    /* matrix * (0, 0, 0): where perspective rays start */
  float span[2];      /* viewplane[1] - viewplane[0], viewplane[3] - viewplane[2] */
  int width, height;
} CameraRen;

/* Set up the camera for an image of width x height pixels. */
void camera_prepare(CameraRen *cam, const Camera *ca, const RenderSettings *rs, int width,
                    int height);
/* Ray through image position (px, py) in pixels, (0,0) lower left: origin
 * and unit direction, seen for r_tmin <= t <= r_tmax (the near and far clip
 * planes).  Perspective rays all start at the camera position (so their
 * origins are one exact point even far from the world origin); orthographic
 * ones on the camera plane. */
void camera_ray(const CameraRen *cam, float px, float py, float r_orig[3], float r_dir[3],
                float *r_tmin, float *r_tmax);
/* Distance along the view axis (camera -Z) of a world point. */
float camera_depth(const CameraRen *cam, const float co[3]);

#endif
