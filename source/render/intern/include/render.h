/* SPDX-License-Identifier: GPL-2.0-or-later
 * The render behind RE_Render: everything prepared once per frame and shared
 * read-only by the worker threads, and the image buffers.  There is no global
 * render state: every stage receives the Render (and the per-thread
 * ShadeInput of shading.h) explicitly. */
#ifndef RENDER_H
#define RENDER_H

#include <stddef.h>

#include "RE_render.h"
#include "camera.h"
#include "lamp.h"
#include "raytrace.h"
#include "scene.h"
#include "texture.h"

/* Per-material data prepared for shading. */
typedef struct MaterialRen {
  const Material *ma; /* the scene's material (or the default material) */
  TexStack *stack;    /* compiled texture slots, NULL when none is used */
  float samp_step, shad_step; /* Cloud: the march steps used (capped, clouds.h) */
} MaterialRen;

/* The passes of a render, in buffer order. */
enum { PASS_COMBINED = 0, PASS_DEPTH, PASS_CLOUD, PASS_SHADOW, PASS_TOT };

typedef struct Pass {
  const char *name;
  const char *chan; /* channel letters */
  int channels;
  float *rect;      /* width * height * channels, bottom row first */
} Pass;

struct RE_Render {
  RE_Scene *scene;
  const RenderSettings *rs;
  int width, height;
  CameraRen cam;
  RayTracer *tracer;
  MaterialRen *mats;   /* one per scene material, the default material at [totmat], then
                        * the volume objects' variants at [totmat + 1 ..] (render_volume.c) */
  int totmat;
  Material default_material;
  int totvolume;       /* volume objects given a variant */
  struct VolumeMaterial *volumes; /* their synthesised Material, MTex and Tex (totvolume) */
  int *object_mat;     /* per scene object: its variant's index in mats, or -1 (NULL: none) */
  LampRen *lamps;      /* lamps that give light (dark ones are dropped) */
  int totlamp;
  struct HaloSet *halos; /* NULL when the scene has no halos */
  struct CloudSet *clouds; /* NULL when no cloud is rendered */
  struct LightCache *light_cache; /* built by RE_render_new; NULL when off */
  int light_cache_borrowed;       /* owned by an RE_LightCacheStore, not freed with the render */
  RE_Stats light_cache_stats;     /* what building it cost, added to each frame's stats */
  /* OSA */
  int osa;              /* samples per pixel (1 when OSA is off) */
  float jit[16][2];     /* sample positions in the pixel, 0..1 */
  float filt[16][3][3]; /* weight of sample s for pixel offset (dx+1, dy+1), normalised */
  /* camera rays traced in packets (raytrace.h); the setting use_ray_packets
   * off traces them one by one, to compare */
  int use_packets;
  Pass passes[PASS_TOT];
  void *pass_mem; /* the passes' mapping (prepare_passes) */
  size_t pass_bytes;
  RE_Stats stats;
  char error[1024];
};

/* The index in re->mats of the material shading a face of object `object`
 * whose material id (RayHit.material, Object.material_ids) is `material`: a
 * volume object's variant (its grid as the first Alpha slot), else the
 * scene's material, the default one for -1. */
static inline int render_material_index(const RE_Render *re, int object, int material)
{
  if (re->object_mat && object >= 0 && re->object_mat[object] >= 0) return re->object_mat[object];
  return (material >= 0 && material < re->totmat) ? material : re->totmat;
}
static inline const MaterialRen *render_material(const RE_Render *re, int object, int material)
{
  return &re->mats[render_material_index(re, object, material)];
}

/* Seconds on a monotonic clock (render.c): the stats' times. */
double render_now_seconds(void);

#endif
