/* SPDX-License-Identifier: GPL-2.0-or-later
 * RE_Render: its preparation (RE_render_new: validation, materials, lamps,
 * the tracer, OSA, clouds and halos, the light cache, passes), its freeing
 * and its accessors.  The frame's tile scheduler is render_frame.c. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <sys/mman.h>

#include "clouds.h"
#include "halo.h"
#include "light_cache.h"
#include "osa.h"
#include "props.h"
#include "render_volume.h"
#include "voxel_scene.h"
#include "task_pool.h"

#define RE_VERSION_STRING "0.1.0"

const char *RE_version(void) { return RE_VERSION_STRING; }

double render_now_seconds(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + ts.tv_nsec * 1e-9;
}

static int render_fail(RE_Render *re, const char *msg)
{
  snprintf(re->error, sizeof(re->error), "%s", msg);
  return 0;
}

/* The passes live in one anonymous mapping: zero pages until written, so a
 * pass read before any frame is 0, as calloc gave.  It is advised for huge
 * pages, where the kernel has them: the first write of each 2 MiB then
 * faults once, not 512 times (a 640 x 480 frame's 14.7 MB cleared up front
 * cost 6-8 ms of page faults on one thread, 9 % of demo_smoke's frame
 * without shadows). */
static int prepare_passes(RE_Render *re)
{
  static const struct { const char *name, *chan; } defs[PASS_TOT] = {
      {"Combined", "RGBA"}, {"Depth", "Z"}, {"Cloud", "RGBA"}, {"Shadow", "RGB"}};
  const size_t npix = (size_t)re->width * (size_t)re->height;
  size_t floats = 0;
  for (int p = 0; p < PASS_TOT; p++) floats += npix * strlen(defs[p].chan);
  re->pass_bytes = floats * sizeof(float);
  void *mem = mmap(NULL, re->pass_bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS,
                   -1, 0);
  if (mem == MAP_FAILED) return render_fail(re, "out of memory for the image buffers");
#ifdef MADV_HUGEPAGE
  madvise(mem, re->pass_bytes, MADV_HUGEPAGE); /* a hint: no huge pages is no error */
#endif
  re->pass_mem = mem;
  float *next = mem;
  for (int p = 0; p < PASS_TOT; p++) {
    Pass *pass = &re->passes[p];
    pass->name = defs[p].name;
    pass->chan = defs[p].chan;
    pass->channels = (int)strlen(defs[p].chan);
    pass->rect = next;
    next += npix * (size_t)pass->channels;
  }
  return 1;
}

struct RE_LightCacheStore {
  LightCache *lc; /* the last cache built through the store, or NULL */
};

RE_LightCacheStore *RE_light_cache_store_new(void) { return calloc(1, sizeof(RE_LightCacheStore)); }

void RE_light_cache_store_free(RE_LightCacheStore *store)
{
  if (!store) return;
  light_cache_free(store->lc);
  free(store);
}

/* The light cache of a render being prepared: the store's when its key
 * matches (nothing the cache depends on changed), else a new one (kept by
 * the store when there is one), its build polling cb.  Returns 0 when out of
 * memory or cancelled (*r_cancelled). */
static int prepare_light_cache(RE_Render *re, RE_LightCacheStore *store, const RE_Callbacks *cb,
                               int *r_cancelled)
{
  int nomem = 0;
  *r_cancelled = 0;
  if (!re->rs->use_light_cache) {
    for (int m = 0; m < re->totmat; m++) {
      const Material *ma = re->mats[m].ma;
      if (ma->type != MA_TYPE_CLOUD || ma->scattering != MA_SCATTER_PATHS) continue;
      scene_warning(re->scene, "material '%s': scattering PATHS needs the light cache "
                    "(use_light_cache): rendered with single scattering", ma->name);
      break;
    }
    return 1;
  }
  const uint64_t key = light_cache_key(re);
  if (store && store->lc && light_cache_key_of(store->lc) == key) {
    re->light_cache = store->lc;
    re->light_cache_borrowed = 1;
    re->light_cache_stats.light_cache_reused = 1;
    re->light_cache_stats.light_cache_bytes = light_cache_bytes(store->lc);
    return 1;
  }
  re->light_cache = light_cache_build(re, task_pool_threads(re->rs->threads), cb,
                                      &re->light_cache_stats, &nomem, r_cancelled);
  if (nomem || *r_cancelled) return 0;
  if (store && re->light_cache) {
    light_cache_free(store->lc);
    store->lc = re->light_cache;
    re->light_cache_borrowed = 1;
  }
  return 1;
}

/* The render's materials: the scene's with their compiled texture stacks,
 * then the default one for faces without, then the volume objects' variants
 * (render_volume.c).  Returns 0 on failure (the scene error set). */
static int prepare_materials(RE_Render *re, RE_Scene *scene)
{
  re->totmat = scene->lists[RE_DATA_MATERIAL].count;
  prop_init_defaults(&prop_table_material, &re->default_material);
  strcpy(re->default_material.name, "(default)");
  re->mats = calloc((size_t)re->totmat + 1, sizeof(MaterialRen));
  if (!re->mats) {
    scene_error(scene, RE_ERROR_NOMEM, "out of memory preparing materials");
    return 0;
  }
  for (int m = 0; m < re->totmat; m++) {
    MaterialRen *mr = &re->mats[m];
    int failed = 0;
    mr->ma = &SCENE_MATERIALS(scene)[m];
    mr->stack = tex_stack_compile(scene, mr->ma, &failed);
    if (failed) return 0;
  }
  re->mats[re->totmat].ma = &re->default_material;
  return render_volumes_prepare(re, scene);
}

/* The lamps that give light.  Returns 0 when out of memory (the scene error
 * set). */
static int prepare_lamps(RE_Render *re, RE_Scene *scene)
{
  const int totlamp = scene->lists[RE_DATA_LAMP].count;
  re->lamps = calloc((size_t)totlamp + 1, sizeof(LampRen));
  if (!re->lamps) {
    scene_error(scene, RE_ERROR_NOMEM, "out of memory preparing lamps");
    return 0;
  }
  for (int l = 0; l < totlamp; l++) {
    if (lamp_prepare(re, &SCENE_LAMPS(scene)[l], &re->lamps[re->totlamp])) re->totlamp++;
  }
  return 1;
}

/* OSA's sample positions and filter weights, and whether camera rays are
 * traced in packets. */
static void prepare_sampling(RE_Render *re)
{
  const int use_osa = re->rs->osa > 0;
  re->osa = use_osa ? re->rs->osa : 1;
  osa_jitter(re->osa, re->jit);
  re->use_packets = re->rs->use_ray_packets;
  if (use_osa) osa_filter_table(re->rs->filter, re->rs->filter_size, re->osa, re->jit, re->filt);
}

/* The media and glows: clouds, then halos.  Returns 0 when out of memory
 * (the scene error set). */
static int prepare_media(RE_Render *re, RE_Scene *scene)
{
  int nomem = 0;
  re->clouds = cloud_prepare(re, &nomem);
  if (nomem) return 0;
  re->halos = halo_prepare(re, &nomem);
  if (nomem) {
    scene_error(scene, RE_ERROR_NOMEM, "out of memory preparing halos");
    return 0;
  }
  return 1;
}

/* Every stage of the render's preparation, in order, after the render's own
 * fields.  Returns 0 on failure, the scene error set (the caller frees re). */
static int prepare_stages(RE_Render *re, RE_Scene *scene, RE_LightCacheStore *store,
                          const RE_Callbacks *cb)
{
  camera_prepare(&re->cam, &scene->camera, re->rs, re->width, re->height);
  if (!prepare_materials(re, scene) || !prepare_lamps(re, scene)) return 0;
  re->tracer = ray_build(scene);
  if (!re->tracer) return 0;
  prepare_sampling(re);
  if (!prepare_media(re, scene)) return 0;

  /* the light cache: once per frame (a render is one frame), all threads,
   * or reused from the store */
  int cancelled = 0;
  if (!prepare_light_cache(re, store, cb, &cancelled)) {
    if (cancelled) scene_error(scene, RE_ERROR_CANCELLED, "render cancelled");
    else scene_error(scene, RE_ERROR_NOMEM, "%s", re->error);
    return 0;
  }

  if (!prepare_passes(re)) {
    scene_error(scene, RE_ERROR_NOMEM, "%s", re->error);
    return 0;
  }
  return 1;
}

RE_Render *RE_render_new(RE_Scene *scene, const RE_RenderOptions *opt)
{
  const double t0 = render_now_seconds();
  static const RE_RenderOptions defaults = {0};
  if (!opt) opt = &defaults;
  RE_LightCacheStore *store = opt->store;
  const RE_Callbacks *cb = opt->callbacks;
  if (!scene) return NULL;
  if (RE_scene_validate(scene) != RE_OK) return NULL;
  RE_Render *re = calloc(1, sizeof(*re));
  if (!re) {
    scene_error(scene, RE_ERROR_NOMEM, "out of memory preparing the render");
    return NULL;
  }
  re->scene = scene;
  re->rs = &scene->settings;
  re->width = scene->settings.resolution_x * scene->settings.percentage / 100;
  re->height = scene->settings.resolution_y * scene->settings.percentage / 100;
  if (!prepare_stages(re, scene, store, cb)) {
    RE_render_free(re);
    return NULL;
  }
  re->stats.time_prepare = render_now_seconds() - t0;
  re->stats.samples_estimated = re->clouds ? (uint64_t)fmin(re->clouds->samples_estimated, 1e19) : 0;
  voxel_scene_usage(scene, &re->stats.voxel_grids, &re->stats.voxel_bytes);
  return re;
}

void RE_render_free(RE_Render *re)
{
  if (!re) return;
  ray_free(re->tracer);
  halo_free(re->halos);
  cloud_free(re->clouds);
  if (!re->light_cache_borrowed) light_cache_free(re->light_cache);
  if (re->mats) {
    for (int m = 0; m < re->totmat; m++) tex_stack_free(re->mats[m].stack);
  }
  render_volumes_free(re);
  free(re->mats);
  free(re->lamps);
  if (re->pass_mem) munmap(re->pass_mem, re->pass_bytes);
  free(re);
}

int RE_render_width(const RE_Render *re) { return re->width; }
int RE_render_height(const RE_Render *re) { return re->height; }
int RE_render_pass_count(const RE_Render *re) { return PASS_TOT; }
const char *RE_render_pass_name(const RE_Render *re, int i)
{
  return (i >= 0 && i < PASS_TOT) ? re->passes[i].name : NULL;
}
const char *RE_render_pass_channels(const RE_Render *re, int i)
{
  return (i >= 0 && i < PASS_TOT) ? re->passes[i].chan : NULL;
}
const float *RE_render_pass(const RE_Render *re, const char *name, int *r_channels)
{
  for (int p = 0; p < PASS_TOT; p++) {
    if (name && strcmp(re->passes[p].name, name) == 0) {
      if (r_channels) *r_channels = re->passes[p].channels;
      return re->passes[p].rect;
    }
  }
  return NULL;
}
void RE_render_stats(const RE_Render *re, RE_Stats *r_stats) { *r_stats = re->stats; }
const char *RE_render_error(const RE_Render *re) { return re ? re->error : ""; }

void RE_render_world_to_camera_view(const RE_Render *re, const float co[3], float r_co[3])
{
  const CameraRen *cam = &re->cam;
  float l[3];
  mat4_mul_point(l, cam->imat, co);
  const float z = -l[2];
  float x = l[0], y = l[1];
  if (!cam->ortho) {
    /* project onto the plane z = -1 where the view plane is given */
    x = (z != 0.0f) ? x / z : 0.0f;
    y = (z != 0.0f) ? y / z : 0.0f;
  }
  r_co[0] = (x - cam->viewplane[0]) / (cam->viewplane[1] - cam->viewplane[0]);
  r_co[1] = (y - cam->viewplane[2]) / (cam->viewplane[3] - cam->viewplane[2]);
  r_co[2] = z;
}

int RE_render_ms_radiance(const RE_Render *re, const float co[3], float *r_coef)
{
  return re ? light_cache_ms_coefs(re->light_cache, co, r_coef) : 0;
}

int RE_render_light_cache_lookup(const RE_Render *re, int lamp, const float co[3],
                                 float r_shadow[3])
{
  return re ? light_cache_lookup(re->light_cache, lamp, co, r_shadow) : 0;
}

void RE_render_camera_ray(const RE_Render *re, float px, float py, float r_orig[3],
                          float r_dir[3])
{
  float tmin, tmax;
  camera_ray(&re->cam, px, py, r_orig, r_dir, &tmin, &tmax);
  /* the documented origin: where the ray enters the view, on the near plane */
  for (int k = 0; k < 3; k++) r_orig[k] += tmin * r_dir[k];
}
