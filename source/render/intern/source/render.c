/* SPDX-License-Identifier: GPL-2.0-or-later
 * RE_Render: preparation, the tile queue and its worker threads, OSA
 * reconstruction, passes and statistics.
 *
 * Frame -> tiles -> pixels -> OSA samples (DESIGN pipeline steps 1-2).  Each
 * tile traces the samples of its pixels and of a one-pixel border around it,
 * then gathers every pixel from the samples of its 3x3 neighbourhood with the
 * filter weights; so a pixel's value depends on nothing but its position and
 * the image is bitwise identical for any tile size and thread count. */
#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <sys/mman.h>
#include <unistd.h>
#ifdef __linux__
#include <sys/resource.h>
#include <sys/syscall.h>
#endif

#include "clouds.h"
#include "halo.h"
#include "light_cache.h"
#include "osa.h"
#include "props.h"
#include "sample.h"

#define RE_VERSION_STRING "0.1.0"

/* How often the caller's thread wakes to ask the cancel callback (seconds). */
#define CANCEL_POLL_SECONDS 0.05

const char *RE_version(void) { return RE_VERSION_STRING; }

static int cpu_count(void);
static void stats_add(RE_Stats *a, const RE_Stats *b);

static double now_seconds(void)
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

/* The passes' values where nothing was rendered (no surface, no lamp, no
 * cloud), over the pixels x0 <= x < x1, y0 <= y < y1. */
static void clear_rect(RE_Render *re, int x0, int y0, int x1, int y1)
{
  for (int p = 0; p < PASS_TOT; p++) {
    const int ch = re->passes[p].channels;
    const float v = (p == PASS_DEPTH) ? SAMPLE_DEPTH_NONE : (p == PASS_SHADOW ? 1.0f : 0.0f);
    for (int y = y0; y < y1; y++) {
      float *r = &re->passes[p].rect[((size_t)y * re->width + x0) * ch];
      for (size_t i = 0; i < (size_t)(x1 - x0) * ch; i++) r[i] = v;
    }
  }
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
  if (!re->rs->use_light_cache) return 1;
  const uint64_t key = light_cache_key(re);
  if (store && store->lc && light_cache_key_of(store->lc) == key) {
    re->light_cache = store->lc;
    re->light_cache_borrowed = 1;
    re->light_cache_stats.light_cache_reused = 1;
    re->light_cache_stats.light_cache_bytes = light_cache_bytes(store->lc);
    return 1;
  }
  re->light_cache = light_cache_build(re, re->rs->threads > 0 ? re->rs->threads : cpu_count(), cb,
                                      &re->light_cache_stats, &nomem, r_cancelled);
  if (nomem || *r_cancelled) return 0;
  if (store && re->light_cache) {
    light_cache_free(store->lc);
    store->lc = re->light_cache;
    re->light_cache_borrowed = 1;
  }
  return 1;
}

RE_Render *RE_render_new(RE_Scene *scene, const RE_RenderOptions *opt)
{
  const double t0 = now_seconds();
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
  camera_prepare(&re->cam, &scene->camera, re->rs, re->width, re->height);

  /* materials: the scene's, then the default one for faces without */
  re->totmat = scene->lists[RE_DATA_MATERIAL].count;
  prop_init_defaults(&prop_table_material, &re->default_material);
  strcpy(re->default_material.name, "(default)");
  re->mats = calloc((size_t)re->totmat + 1, sizeof(MaterialRen));
  if (!re->mats) {
    scene_error(scene, RE_ERROR_NOMEM, "out of memory preparing materials");
    RE_render_free(re);
    return NULL;
  }
  for (int m = 0; m < re->totmat; m++) {
    MaterialRen *mr = &re->mats[m];
    int failed = 0;
    mr->ma = &SCENE_MATERIALS(scene)[m];
    mr->stack = tex_stack_compile(scene, mr->ma, &failed);
    if (failed) {
      RE_render_free(re);
      return NULL;
    }
  }
  re->mats[re->totmat].ma = &re->default_material;

  const int totlamp = scene->lists[RE_DATA_LAMP].count;
  re->lamps = calloc((size_t)totlamp + 1, sizeof(LampRen));
  if (!re->lamps) {
    scene_error(scene, RE_ERROR_NOMEM, "out of memory preparing lamps");
    RE_render_free(re);
    return NULL;
  }
  for (int l = 0; l < totlamp; l++) {
    if (lamp_prepare(re, &SCENE_LAMPS(scene)[l], &re->lamps[re->totlamp])) re->totlamp++;
  }

  re->tracer = ray_build(scene);
  if (!re->tracer) {
    RE_render_free(re);
    return NULL;
  }

  const int use_osa = re->rs->osa > 0;
  re->osa = use_osa ? re->rs->osa : 1;
  osa_jitter(re->osa, re->jit);
  re->use_packets = re->rs->use_ray_packets;
  if (use_osa) osa_filter_table(re->rs->filter, re->rs->filter_size, re->osa, re->jit, re->filt);

  int nomem = 0;
  re->clouds = cloud_prepare(re, &nomem);
  if (nomem) {
    RE_render_free(re);
    return NULL;
  }
  re->halos = halo_prepare(re, &nomem);
  if (nomem) {
    scene_error(scene, RE_ERROR_NOMEM, "out of memory preparing halos");
    RE_render_free(re);
    return NULL;
  }

  /* the light cache: once per frame (a render is one frame), all threads,
   * or reused from the store */
  int cancelled = 0;
  if (!prepare_light_cache(re, store, cb, &cancelled)) {
    if (cancelled) scene_error(scene, RE_ERROR_CANCELLED, "render cancelled");
    else scene_error(scene, RE_ERROR_NOMEM, "%s", re->error);
    RE_render_free(re);
    return NULL;
  }

  if (!prepare_passes(re)) {
    scene_error(scene, RE_ERROR_NOMEM, "%s", re->error);
    RE_render_free(re);
    return NULL;
  }
  re->stats.time_prepare = now_seconds() - t0;
  re->stats.samples_estimated = re->clouds ? (uint64_t)fmin(re->clouds->samples_estimated, 1e19) : 0;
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

/* ---- tiles and threads ---- */

/* Camera samples per side of the square block traced as one packet. */
#define PACKET_SIDE 4

typedef struct Tile {
  int x, y, w, h;
  int bands_left; /* bands not yet rendered (under lock) */
} Tile;

/* Rows y0 <= y < y1 of a tile: what a worker takes from the queue.  Tiles
 * without OSA are cut into bands, so a frame of few tiles (a preview at 25 %:
 * 6 tiles of 64 x 64) still keeps every thread busy, and the last piece of a
 * frame is a band, not a tile; tiles with OSA filter over a border of samples
 * around them and stay whole. */
typedef struct Band {
  int tile, y0, y1;
} Band;

/* Rows per band: a multiple of the packets' PACKET_SIDE, so a band's packets
 * are its tile's 4 x 4 blocks; a 64-row tile makes 8 bands. */
#define BAND_ROWS 8

typedef struct TileQueue {
  RE_Render *re;
  Tile *tiles;
  int tottile;
  Band *bands;
  int totband;
  int next;          /* next band to take (under lock) */
  int *done;         /* finished tile indices, in order of completion */
  int totdone;       /* written by workers */
  int reported;      /* read by the caller */
  volatile int cancel;
  int failed;
  _Atomic uint64_t work_done; /* samples marched, by SHADE_CANCEL_POLL_SAMPLES */
  float progress;             /* last fraction reported (caller's thread) */
  pthread_mutex_t lock;
  pthread_cond_t cond;
} TileQueue;

/* One worker thread: the queue it serves and its own shading input. */
typedef struct Worker {
  TileQueue *q;
  ShadeInput shi;
  SampleBatch batch; /* its camera samples traced as packets */
} Worker;

static int max_tile_pixels(const RE_Render *re)
{
  const int tw = re->rs->tile_x < re->width ? re->rs->tile_x : re->width;
  const int th = re->rs->tile_y < re->height ? re->rs->tile_y : re->height;
  return (tw + 2) * (th + 2);
}

/* v if finite, else `empty` with the replacement counted. */
static inline float finite_or(float v, float empty, uint64_t *count)
{
  if (isfinite(v)) return v;
  ++*count;
  return empty;
}

/* Write one finished pixel from its SAMPLE_* floats; no NaN or Inf may
 * leave the renderer.  A value that is not finite (a bug upstream) is stored
 * as its pass's empty value and counted in shi's nonfinite_replaced, so the
 * guard hides nothing: the stats line shows it and RE_render_frame warns. */
static void store_pixel(RE_Render *re, ShadeInput *shi, int x, int y, const float *v)
{
  uint64_t *bad = &shi->stats.nonfinite_replaced;
  const size_t i = (size_t)y * re->width + x;
  float *c = &re->passes[PASS_COMBINED].rect[4 * i];
  for (int k = 0; k < 4; k++) c[k] = finite_or(v[SAMPLE_COMBINED + k], 0.0f, bad);
  if (re->rs->alpha_mode == ALPHA_KEY && c[3] > 0.0f) {
    for (int k = 0; k < 3; k++) c[k] = finite_or(c[k] / c[3], 0.0f, bad); /* a tiny alpha may overflow */
  }
  float *cl = &re->passes[PASS_CLOUD].rect[4 * i];
  for (int k = 0; k < 4; k++) cl[k] = finite_or(v[SAMPLE_CLOUD + k], 0.0f, bad);
  float *sh = &re->passes[PASS_SHADOW].rect[3 * i];
  for (int k = 0; k < 3; k++) sh[k] = finite_or(v[SAMPLE_SHADOW + k], 1.0f, bad);
  re->passes[PASS_DEPTH].rect[i] = finite_or(v[SAMPLE_DEPTH], SAMPLE_DEPTH_NONE, bad);
}

/* The pixels of rows y0 <= y < y1 of a tile without OSA, one sample each at
 * the pixel centre, in blocks of PACKET_SIDE x PACKET_SIDE (a packet of
 * neighbouring rays), or one by one when packets are off.  `buf` holds a
 * block's samples. */
static void render_tile_centres(TileQueue *q, ShadeInput *shi, const Tile *t, int y0, int y1,
                                float *buf, SampleBatch *b)
{
  RE_Render *re = q->re;
  if (!re->use_packets) {
    for (int y = y0; y < y1 && !q->cancel; y++) {
      for (int x = t->x; x < t->x + t->w && !q->cancel; x++) {
        shi->px = x;
        shi->py = y;
        shi->sample = 0;
        sample_shade(shi, x + 0.5f, y + 0.5f, buf);
        store_pixel(re, shi, x, y, buf);
      }
    }
    return;
  }
  for (int by = y0; by < y1 && !q->cancel; by += PACKET_SIDE) {
    /* cancel asked before each packet: a packet of dense cloud may take
     * milliseconds, a row of them a large part of a second on a busy machine */
    for (int x0 = t->x; x0 < t->x + t->w && !q->cancel; x0 += PACKET_SIDE) {
      for (int y = by; y < by + PACKET_SIDE && y < y1; y++) {
        for (int x = x0; x < x0 + PACKET_SIDE && x < t->x + t->w; x++) {
          const int i = b->n++;
          b->fx[i] = x + 0.5f;
          b->fy[i] = y + 0.5f;
          b->px[i] = x;
          b->py[i] = y;
          b->sample[i] = 0;
          b->out[i] = &buf[SAMPLE_FLOATS * (size_t)i];
        }
      }
      const int n = b->n;
      sample_shade_batch(shi, b);
      for (int i = 0; i < n; i++) {
        store_pixel(re, shi, b->px[i], b->py[i], &buf[SAMPLE_FLOATS * (size_t)i]);
      }
    }
  }
}

/* Render band d of its tile (with OSA: the whole tile).  `buf` holds
 * (w+2)*(h+2)*osa samples of SAMPLE_FLOATS. */
static void render_band(TileQueue *q, ShadeInput *shi, const Band *d, float *buf, SampleBatch *b)
{
  RE_Render *re = q->re;
  const Tile *t = &q->tiles[d->tile];
  const int osa = re->osa;
  if (re->rs->osa == 0) {
    render_tile_centres(q, shi, t, d->y0, d->y1, buf, b);
    return;
  }
  /* samples of the tile and its one-pixel border, in packets of consecutive
   * samples (the OSA samples of neighbouring pixels) */
  const int bw = t->w + 2;
  for (int by = 0; by < t->h + 2 && !q->cancel; by++) {
    for (int bx = 0; bx < bw && !q->cancel; bx++) {
      const int x = t->x + bx - 1, y = t->y + by - 1;
      for (int s = 0; s < osa; s++) {
        float *o = &buf[SAMPLE_FLOATS * ((size_t)(by * bw + bx) * osa + s)];
        if (!re->use_packets) {
          shi->px = x;
          shi->py = y;
          shi->sample = s;
          sample_shade(shi, x + re->jit[s][0], y + re->jit[s][1], o);
          continue;
        }
        const int i = b->n++;
        b->fx[i] = x + re->jit[s][0];
        b->fy[i] = y + re->jit[s][1];
        b->px[i] = x;
        b->py[i] = y;
        b->sample[i] = s;
        b->out[i] = o;
        if (b->n == RAY_PACKET) sample_shade_batch(shi, b);
      }
    }
  }
  if (b->n > 0) sample_shade_batch(shi, b);
  if (q->cancel) return;
  for (int y = 0; y < t->h; y++) {
    for (int x = 0; x < t->w; x++) {
      float acc[SAMPLE_FLOATS] = {0};
      float depth = SAMPLE_DEPTH_NONE;
      /* gather from the 3x3 neighbourhood: the sample of the pixel at
       * offset (ox, oy) from this one is weighted for offset (-ox, -oy) */
      for (int oy = -1; oy <= 1; oy++) {
        for (int ox = -1; ox <= 1; ox++) {
          const float *src =
              &buf[SAMPLE_FLOATS * ((size_t)((y + 1 + oy) * bw + (x + 1 + ox)) * osa)];
          for (int s = 0; s < osa; s++) {
            const float w = re->filt[s][1 - oy][1 - ox];
            const float *v = &src[SAMPLE_FLOATS * s];
            for (int k = 0; k < SAMPLE_DEPTH; k++) acc[k] += w * v[k];
            if (ox == 0 && oy == 0 && v[SAMPLE_DEPTH] < depth) depth = v[SAMPLE_DEPTH];
          }
        }
      }
      acc[SAMPLE_DEPTH] = depth;
      store_pixel(re, shi, t->x + x, t->y + y, acc);
    }
  }
}

/* Every pixel of a finished tile is stored (render_tile); the tiles a
 * cancel or a failure left are cleared, so no pass keeps an earlier frame's
 * or uninitialised values. */
static void clear_tiles_not_done(RE_Render *re, const TileQueue *q)
{
  unsigned char *done = calloc((size_t)q->tottile, 1);
  if (!done) {
    clear_rect(re, 0, 0, re->width, re->height); /* and the finished tiles with them */
    return;
  }
  for (int i = 0; i < q->totdone; i++) done[q->done[i]] = 1;
  for (int i = 0; i < q->tottile; i++) {
    const Tile *t = &q->tiles[i];
    if (!done[i]) clear_rect(re, t->x, t->y, t->x + t->w, t->y + t->h);
  }
  free(done);
}

/* Make the calling thread `nice` steps nicer (a lower priority): Linux
 * keeps a nice value per thread, so this leaves the caller's thread and the
 * rest of the process as they were.  Elsewhere, or if refused, nothing. */
static void lower_thread_priority(int nice)
{
#ifdef __linux__
  if (nice <= 0) return;
  const id_t tid = (id_t)syscall(SYS_gettid);
  errno = 0;
  const int now = getpriority(PRIO_PROCESS, tid);
  if (errno == 0) setpriority(PRIO_PROCESS, tid, now + nice);
#else
  (void)nice;
#endif
}

static void *worker(void *arg)
{
  Worker *wk = arg;
  TileQueue *q = wk->q;
  lower_thread_priority(q->re->rs->thread_nice);
  ShadeInput *shi = &wk->shi;
  float *buf = malloc(sizeof(float) * SAMPLE_FLOATS * (size_t)max_tile_pixels(q->re) *
                      (size_t)q->re->osa);
  if (!buf) {
    pthread_mutex_lock(&q->lock);
    q->failed = 1;
    q->cancel = 1;
    pthread_cond_signal(&q->cond);
    pthread_mutex_unlock(&q->lock);
    return NULL;
  }
  for (;;) {
    pthread_mutex_lock(&q->lock);
    const int i = (q->cancel || q->next >= q->totband) ? -1 : q->next++;
    pthread_mutex_unlock(&q->lock);
    if (i < 0) break;
    const Band *d = &q->bands[i];
    render_band(q, shi, d, buf, &wk->batch);
    pthread_mutex_lock(&q->lock);
    /* a tile is done with its last band (a cancelled band may be partial) */
    if (!q->cancel && --q->tiles[d->tile].bands_left == 0) q->done[q->totdone++] = d->tile;
    pthread_cond_signal(&q->cond);
    pthread_mutex_unlock(&q->lock);
  }
  free(buf);
  return NULL;
}

static int cpu_count(void)
{
  const long n = sysconf(_SC_NPROCESSORS_ONLN);
  return n > 0 ? (int)n : 1;
}

/* a += b over the counters merged by SUM (RE_STATS_COUNTERS); the ONCE
 * ones are set by RE_render_frame itself. */
static void stats_add(RE_Stats *a, const RE_Stats *b)
{
#define STATS_ADD_SUM(name) a->name += b->name;
#define STATS_ADD_ONCE(name)
#define STATS_ADD(name, merge, doc) STATS_ADD_##merge(name)
  RE_STATS_COUNTERS(STATS_ADD)
#undef STATS_ADD
#undef STATS_ADD_ONCE
#undef STATS_ADD_SUM
}

/* Samples' share of the frame's fraction before the last tile: the
 * estimate is only an estimate, the tiles say when the frame is done. */
#define PROGRESS_SAMPLES_MAX 0.99f
/* Report the marched samples' fraction of the estimate when it has grown
 * (on the caller's thread, at most once per CANCEL_POLL_SECONDS). */
static void report_work(TileQueue *q, const RE_Callbacks *cb)
{
  const double est = (double)q->re->stats.samples_estimated;
  if (!(est > 0.0) || !cb || !cb->progress) return;
  const double done = (double)atomic_load_explicit(&q->work_done, memory_order_relaxed);
  const float f = (float)fmin(done / est, PROGRESS_SAMPLES_MAX);
  if (f > q->progress) {
    q->progress = f;
    cb->progress(cb->user, f);
  }
}

/* Report newly finished tiles to the caller (on the caller's thread). */
static void report_tiles(TileQueue *q, const RE_Callbacks *cb)
{
  for (;;) {
    pthread_mutex_lock(&q->lock);
    const int i = q->reported < q->totdone ? q->done[q->reported++] : -1;
    const int reported = q->reported;
    pthread_mutex_unlock(&q->lock);
    if (i < 0) break;
    const Tile *t = &q->tiles[i];
    if (cb && cb->tile_done) cb->tile_done(cb->user, t->x, t->y, t->w, t->h);
    const float f = (float)reported / (float)q->tottile;
    if (f > q->progress) q->progress = f;
    if (cb && cb->progress) cb->progress(cb->user, q->progress);
  }
}

static void queue_free(TileQueue *q)
{
  free(q->tiles);
  free(q->done);
  free(q->bands);
}

/* Out of memory before any thread started: nothing rendered, the passes cleared. */
static RE_StatusCode start_failed(RE_Render *re, TileQueue *q, Worker *workers, pthread_t *tids)
{
  queue_free(q);
  free(workers);
  free(tids);
  clear_rect(re, 0, 0, re->width, re->height);
  snprintf(re->error, sizeof(re->error), "out of memory starting the render");
  return RE_ERROR_NOMEM;
}

RE_StatusCode RE_render_frame(RE_Render *re, const RE_Callbacks *cb)
{
  const double t0 = now_seconds();
  const RE_Stats keep = re->stats;
  memset(&re->stats, 0, sizeof(re->stats));
  re->stats.time_prepare = keep.time_prepare;
  re->stats.samples_estimated = keep.samples_estimated;
  re->error[0] = '\0';

  TileQueue q;
  memset(&q, 0, sizeof(q));
  atomic_init(&q.work_done, 0);
  q.re = re;
  const int tw = re->rs->tile_x, th = re->rs->tile_y;
  const int nx = (re->width + tw - 1) / tw, ny = (re->height + th - 1) / th;
  q.tottile = nx * ny;
  q.tiles = malloc(sizeof(Tile) * (size_t)q.tottile);
  q.done = malloc(sizeof(int) * (size_t)q.tottile);
  const int th_max = th < re->height ? th : re->height; /* the tallest tile */
  const int band_rows = re->rs->osa == 0 ? BAND_ROWS : th_max; /* OSA tiles stay whole */
  const int bands_per_tile = (th_max + band_rows - 1) / band_rows;
  q.bands = malloc(sizeof(Band) * (size_t)q.tottile * (size_t)bands_per_tile);
  int threads = re->rs->threads > 0 ? re->rs->threads : cpu_count();
  /* what building the light cache cost (RE_render_new) */
  stats_add(&re->stats, &re->light_cache_stats);
  re->stats.light_cache_nodes = re->light_cache_stats.light_cache_nodes;
  re->stats.light_cache_bytes = re->light_cache_stats.light_cache_bytes;
  re->stats.light_cache_reused = re->light_cache_stats.light_cache_reused;
  re->stats.light_cache_steps = re->light_cache_stats.light_cache_steps;
  if (!q.tiles || !q.done || !q.bands) return start_failed(re, &q, NULL, NULL);
  /* tiles row by row from the bottom, as Blender fills the image */
  for (int j = 0; j < ny; j++) {
    for (int i = 0; i < nx; i++) {
      Tile *t = &q.tiles[j * nx + i];
      t->x = i * tw;
      t->y = j * th;
      t->w = (t->x + tw <= re->width) ? tw : re->width - t->x;
      t->h = (t->y + th <= re->height) ? th : re->height - t->y;
      t->bands_left = 0;
      for (int y0 = t->y; y0 < t->y + t->h; y0 += band_rows) {
        const int y1 = y0 + band_rows < t->y + t->h ? y0 + band_rows : t->y + t->h;
        q.bands[q.totband++] = (Band){j * nx + i, y0, y1};
        t->bands_left++;
      }
    }
  }
  if (threads > q.totband) threads = q.totband;
  Worker *workers = calloc((size_t)threads, sizeof(Worker));
  pthread_t *tids = calloc((size_t)threads, sizeof(pthread_t));
  if (!workers || !tids) return start_failed(re, &q, workers, tids);
  pthread_mutex_init(&q.lock, NULL);
  pthread_cond_init(&q.cond, NULL);
  int started = 0;
  for (int i = 0; i < threads; i++) {
    workers[i].q = &q;
    workers[i].shi.re = re;
    workers[i].shi.cancel = &q.cancel; /* polled inside the marches too */
    workers[i].shi.cancel_countdown = SHADE_CANCEL_POLL_SAMPLES;
    workers[i].shi.work_done = &q.work_done;
    if (pthread_create(&tids[i], NULL, worker, &workers[i]) == 0) started++;
    else break;
  }
  if (started == 0) {
    q.failed = 1;
  }

  /* The caller's thread: report tiles, ask to cancel, until all are done. */
  int cancelled = 0;
  for (;;) {
    report_tiles(&q, cb);
    report_work(&q, cb);
    if (!cancelled && cb && cb->cancel && cb->cancel(cb->user)) {
      cancelled = 1;
      q.cancel = 1;
    }
    pthread_mutex_lock(&q.lock);
    const int finished = q.totdone >= q.tottile || q.cancel || q.failed;
    if (!finished) {
      struct timespec ts;
      clock_gettime(CLOCK_REALTIME, &ts);
      ts.tv_nsec += (long)(CANCEL_POLL_SECONDS * 1e9);
      if (ts.tv_nsec >= 1000000000L) {
        ts.tv_sec++;
        ts.tv_nsec -= 1000000000L;
      }
      pthread_cond_timedwait(&q.cond, &q.lock, &ts);
    }
    pthread_mutex_unlock(&q.lock);
    if (finished) break;
  }
  for (int i = 0; i < started; i++) pthread_join(tids[i], NULL);
  report_tiles(&q, cb);

  for (int i = 0; i < started; i++) stats_add(&re->stats, &workers[i].shi.stats);
  re->stats.empty_cells_bounded = cloud_cells_bounded(re->clouds);
  re->stats.empty_cells_dense = cloud_cells_dense(re->clouds);
  re->stats.empty_cells_proven = cloud_cells_proven(re->clouds);
  re->stats.threads = started;
  re->stats.tiles = q.totdone;
  if (re->stats.nonfinite_replaced > 0)
    scene_warning(re->scene,
                  "%llu pass values came out NaN or Inf and were stored as the pass's empty value "
                  "(0; Shadow 1; Depth 1e10): a renderer bug, please report it with the scene",
                  (unsigned long long)re->stats.nonfinite_replaced);
  if (re->stats.nonfinite_march > 0)
    scene_warning(re->scene,
                  "%llu values of the clouds' march (a texture's Alpha, a sample's light) came "
                  "out NaN or Inf and were taken as 0: check the lamps' energies and the "
                  "textures' settings",
                  (unsigned long long)re->stats.nonfinite_march);
  clear_tiles_not_done(re, &q);
  re->stats.time_render = now_seconds() - t0;
  const int failed = q.failed;
  pthread_mutex_destroy(&q.lock);
  pthread_cond_destroy(&q.cond);
  queue_free(&q);
  free(workers);
  free(tids);
  if (failed) {
    snprintf(re->error, sizeof(re->error), "could not start the render threads or allocate tiles");
    return RE_ERROR_NOMEM;
  }
  if (cancelled) {
    snprintf(re->error, sizeof(re->error), "render cancelled");
    return RE_ERROR_CANCELLED;
  }
  return RE_OK;
}
