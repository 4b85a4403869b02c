/* SPDX-License-Identifier: GPL-2.0-or-later
 * RE_render_frame: the tile scheduler.  The frame is cut into tiles and
 * bands, run on the task pool's threads (task_pool.h) while the caller's
 * thread reports finished tiles and progress and asks to cancel; OSA
 * reconstruction and the statistics of the frame.  The render it runs is
 * prepared by render.c.
 *
 * Frame -> tiles -> pixels -> OSA samples (DESIGN pipeline steps 1-2).  Each
 * tile traces the samples of its pixels and of a one-pixel border around it,
 * then gathers every pixel from the samples of its 3x3 neighbourhood with the
 * filter weights; so a pixel's value depends on nothing but its position and
 * the image is bitwise identical for any tile size and thread count. */
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "clouds.h"
#include "sample.h"
#include "task_pool.h"

/* How often the caller's thread wakes to ask the cancel callback (seconds). */
#define CANCEL_POLL_SECONDS 0.05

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
  int *done;         /* finished tile indices, in order of completion */
  int totdone;       /* written by workers */
  int reported;      /* read by the caller */
  int failed;
  int cancelled;     /* the caller's cb asked to cancel */
  _Atomic uint64_t work_done; /* samples marched, by SHADE_CANCEL_POLL_SAMPLES */
  float progress;             /* last fraction reported (caller's thread) */
  pthread_mutex_t lock;       /* guards done, totdone, reported, failed, bands_left */
  const RE_Callbacks *cb;
  struct Worker *workers;     /* one per thread of the pool */
  TaskPool pool;              /* runs the bands; its cancel is every worker's shi.cancel */
} TileQueue;

/* One worker thread: its own shading input and sample buffer. */
typedef struct Worker {
  ShadeInput shi;
  SampleBatch batch; /* its camera samples traced as packets */
  float *buf;        /* (w+2)*(h+2)*osa samples of SAMPLE_FLOATS, allocated by its thread */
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
    for (int y = y0; y < y1 && !q->pool.cancel; y++) {
      for (int x = t->x; x < t->x + t->w && !q->pool.cancel; x++) {
        shi->px = x;
        shi->py = y;
        shi->sample = 0;
        sample_shade(shi, x + 0.5f, y + 0.5f, buf);
        store_pixel(re, shi, x, y, buf);
      }
    }
    return;
  }
  for (int by = y0; by < y1 && !q->pool.cancel; by += PACKET_SIDE) {
    /* cancel asked before each packet: a packet of dense cloud may take
     * milliseconds, a row of them a large part of a second on a busy machine */
    for (int x0 = t->x; x0 < t->x + t->w && !q->pool.cancel; x0 += PACKET_SIDE) {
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
  for (int by = 0; by < t->h + 2 && !q->pool.cancel; by++) {
    for (int bx = 0; bx < bw && !q->pool.cancel; bx++) {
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
  if (q->pool.cancel) return;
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
 * or uninitialised values (unless the caller said it reads only the
 * finished tiles: RenderSettings.clear_unfinished 0). */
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

/* Band i on thread `thread` (a task of the pool): rendered into the
 * thread's buffer, and its tile counted done with its last band. */
static void band_task(void *user, int thread, int i)
{
  TileQueue *q = user;
  Worker *wk = &q->workers[thread];
  if (!wk->buf) {
    wk->buf = malloc(sizeof(float) * SAMPLE_FLOATS * (size_t)max_tile_pixels(q->re) *
                     (size_t)q->re->osa);
  }
  if (!wk->buf) {
    pthread_mutex_lock(&q->lock);
    q->failed = 1;
    pthread_mutex_unlock(&q->lock);
    task_pool_cancel(&q->pool);
    return;
  }
  const Band *d = &q->bands[i];
  render_band(q, &wk->shi, d, wk->buf, &wk->batch);
  pthread_mutex_lock(&q->lock);
  /* a tile is done with its last band (a cancelled band may be partial) */
  if (!q->pool.cancel && --q->tiles[d->tile].bands_left == 0) q->done[q->totdone++] = d->tile;
  pthread_mutex_unlock(&q->lock);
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

/* The caller's thread while the bands run (the pool's poll): report
 * tiles and progress, and ask cb whether to cancel. */
static int frame_poll(void *user)
{
  TileQueue *q = user;
  report_tiles(q, q->cb);
  report_work(q, q->cb);
  if (!q->cancelled && q->cb && q->cb->cancel && q->cb->cancel(q->cb->user)) {
    q->cancelled = 1;
    return 1;
  }
  return 0;
}

static void queue_free(TileQueue *q)
{
  free(q->tiles);
  free(q->done);
  free(q->bands);
  if (q->workers) {
    for (int i = 0; i < q->pool.threads; i++) free(q->workers[i].buf);
  }
  free(q->workers);
}

/* The tiles of the frame, row by row from the bottom as Blender fills the
 * image, cut into bands (tiles with OSA stay whole), and a worker per
 * thread.  Returns 0 when out of memory. */
static int queue_build(TileQueue *q, RE_Render *re)
{
  const int tw = re->rs->tile_x, th = re->rs->tile_y;
  const int nx = (re->width + tw - 1) / tw, ny = (re->height + th - 1) / th;
  q->tottile = nx * ny;
  q->tiles = malloc(sizeof(Tile) * (size_t)q->tottile);
  q->done = malloc(sizeof(int) * (size_t)q->tottile);
  const int th_max = th < re->height ? th : re->height; /* the tallest tile */
  const int band_rows = re->rs->osa == 0 ? BAND_ROWS : th_max; /* OSA tiles stay whole */
  const int bands_per_tile = (th_max + band_rows - 1) / band_rows;
  q->bands = malloc(sizeof(Band) * (size_t)q->tottile * (size_t)bands_per_tile);
  if (!q->tiles || !q->done || !q->bands) return 0;
  for (int j = 0; j < ny; j++) {
    for (int i = 0; i < nx; i++) {
      Tile *t = &q->tiles[j * nx + i];
      t->x = i * tw;
      t->y = j * th;
      t->w = (t->x + tw <= re->width) ? tw : re->width - t->x;
      t->h = (t->y + th <= re->height) ? th : re->height - t->y;
      t->bands_left = 0;
      for (int y0 = t->y; y0 < t->y + t->h; y0 += band_rows) {
        const int y1 = y0 + band_rows < t->y + t->h ? y0 + band_rows : t->y + t->h;
        q->bands[q->totband++] = (Band){j * nx + i, y0, y1};
        t->bands_left++;
      }
    }
  }
  int threads = task_pool_threads(re->rs->threads);
  if (threads > q->totband) threads = q->totband;
  q->pool = task_pool_init(q->totband, threads, band_task, q);
  q->workers = calloc((size_t)(threads > 0 ? threads : 1), sizeof(Worker));
  if (!q->workers) return 0;
  for (int i = 0; i < threads; i++) {
    Worker *wk = &q->workers[i];
    wk->shi.re = re;
    wk->shi.cancel = &q->pool.cancel; /* polled inside the marches too */
    wk->shi.cancel_countdown = SHADE_CANCEL_POLL_SAMPLES;
    wk->shi.work_done = &q->work_done;
  }
  return 1;
}

/* A frame's stats start from what preparing the render cost: its time, its
 * estimate, the voxel grids it samples and what building the light cache
 * cost (RE_render_new). */
static void frame_stats_begin(RE_Render *re)
{
  const RE_Stats keep = re->stats;
  memset(&re->stats, 0, sizeof(re->stats));
  re->stats.time_prepare = keep.time_prepare;
  re->stats.samples_estimated = keep.samples_estimated;
  re->stats.voxel_grids = keep.voxel_grids;
  re->stats.voxel_bytes = keep.voxel_bytes;
  stats_add(&re->stats, &re->light_cache_stats);
  re->stats.light_cache_nodes = re->light_cache_stats.light_cache_nodes;
  re->stats.light_cache_bytes = re->light_cache_stats.light_cache_bytes;
  re->stats.light_cache_texels = re->light_cache_stats.light_cache_texels;
  re->stats.light_cache_texel_nodes = re->light_cache_stats.light_cache_texel_nodes;
  re->stats.light_cache_reused = re->light_cache_stats.light_cache_reused;
  re->stats.light_cache_steps = re->light_cache_stats.light_cache_steps;
}

/* The workers' counters summed into the frame's, and the warnings they call
 * for. */
static void frame_stats_end(RE_Render *re, const TileQueue *q, int started)
{
  for (int i = 0; i < started; i++) stats_add(&re->stats, &q->workers[i].shi.stats);
  re->stats.empty_cells_bounded = cloud_cells_bounded(re->clouds);
  re->stats.empty_cells_dense = cloud_cells_dense(re->clouds);
  re->stats.empty_cells_proven = cloud_cells_proven(re->clouds);
  re->stats.threads = started;
  re->stats.tiles = q->totdone;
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
}

RE_StatusCode RE_render_frame(RE_Render *re, const RE_Callbacks *cb)
{
  const double t0 = render_now_seconds();
  frame_stats_begin(re);
  re->error[0] = '\0';

  TileQueue q;
  memset(&q, 0, sizeof(q));
  atomic_init(&q.work_done, 0);
  q.re = re;
  q.cb = cb;
  if (!queue_build(&q, re)) {
    /* out of memory before any thread started: nothing rendered, the passes cleared */
    queue_free(&q);
    clear_rect(re, 0, 0, re->width, re->height);
    snprintf(re->error, sizeof(re->error), "out of memory starting the render");
    return RE_ERROR_NOMEM;
  }
  pthread_mutex_init(&q.lock, NULL);
  q.pool.nice = re->rs->thread_nice; /* the caller (a UI) keeps the CPU it needs */
  q.pool.poll = frame_poll;
  q.pool.poll_seconds = CANCEL_POLL_SECONDS;
  const int started = task_pool_run(&q.pool);
  if (started == 0) q.failed = 1;
  report_tiles(&q, cb);

  frame_stats_end(re, &q, started);
  /* clearing is a full-frame write when Esc came early: 0.1-0.15 s for
   * 1920 x 1080 on the loaded machine, all of Esc to Blender's job end but
   * the workers' stop (docs/benchmarks.md, "Esc: where the time goes") */
  if (re->rs->clear_unfinished) clear_tiles_not_done(re, &q);
  re->stats.time_render = render_now_seconds() - t0;
  const int failed = q.failed, cancelled = q.cancelled;
  pthread_mutex_destroy(&q.lock);
  queue_free(&q);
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
