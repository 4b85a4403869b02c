/* SPDX-License-Identifier: GPL-2.0-or-later
 * biclouds_bench_rays: ray casting throughput on a scene of >= 1 M triangles.
 *   biclouds_bench_rays [MILLION_TRIANGLES] [RAYS]
 * Prints primary rays per second (nearest opaque hit) and face-list rays per
 * second (every crossing collected, all faces transparent), on 1 thread and
 * on all threads, measured side by side in one run; then face lists of
 * coherent camera rays (a regular grid of sqrt(RAYS)^2) one by one against
 * packets of 16, in alternating pairs. */
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "RE_scene.h"
#include "raytrace.h"

static double now(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + ts.tv_nsec * 1e-9;
}

/* A UV sphere of about `tris` triangles. */
static void add_sphere(RE_Scene *s, const char *name, long tris)
{
  const int rings = (int)sqrt(tris / 4.0) + 2, seg = (int)(tris / (2.0 * (rings - 1)));
  const int nv = 2 + (rings - 1) * seg, nt = 2 * seg + 2 * seg * (rings - 2);
  float *v = malloc(sizeof(float) * 3 * (size_t)nv);
  int *t = malloc(sizeof(int) * 3 * (size_t)nt);
  size_t k = 0, n = 0;
  v[k++] = 0, v[k++] = 0, v[k++] = 1;
  for (int i = 1; i < rings; i++) {
    for (int j = 0; j < seg; j++) {
      const double th = M_PI * i / rings, ph = 2 * M_PI * j / seg;
      /* a bumpy sphere so the BVH is not trivially regular */
      const double r = 1.0 + 0.05 * sin(7 * ph) * sin(5 * th);
      v[k++] = (float)(r * sin(th) * cos(ph));
      v[k++] = (float)(r * sin(th) * sin(ph));
      v[k++] = (float)(r * cos(th));
    }
  }
  v[k++] = 0, v[k++] = 0, v[k++] = -1;
  for (int j = 0; j < seg; j++) t[n++] = 0, t[n++] = 1 + j, t[n++] = 1 + (j + 1) % seg;
  for (int i = 0; i < rings - 2; i++) {
    for (int j = 0; j < seg; j++) {
      const int a = 1 + i * seg + j, b = a + seg, a1 = 1 + i * seg + (j + 1) % seg, b1 = a1 + seg;
      t[n++] = a, t[n++] = b, t[n++] = b1, t[n++] = a, t[n++] = b1, t[n++] = a1;
    }
  }
  const int base = 1 + (rings - 2) * seg;
  for (int j = 0; j < seg; j++) t[n++] = base + j, t[n++] = nv - 1, t[n++] = base + (j + 1) % seg;
  const int m = RE_scene_add(s, RE_DATA_MESH, name);
  RE_scene_set_mesh(s, m, nv, v, nt, t, NULL);
  free(v);
  free(t);
}

typedef struct Job {
  const RayTracer *rt;
  int first, count, listmode;
  long hits;
} Job;

static int all_transparent(const RayHit *h, void *u) { return 0; }

/* Rays from a camera 6 units away through a jittered 2.2 x 2.2 window. */
static void *run(void *arg)
{
  Job *j = arg;
  RayHit hits[RAY_MAX_HITS];
  unsigned seed = 12345u + (unsigned)j->first;
  const float o[3] = {0.0f, -6.0f, 0.3f};
  for (int i = 0; i < j->count; i++) {
    seed = seed * 1664525u + 1013904223u;
    const float x = ((seed >> 8) & 0xFFFF) / 65536.0f * 2.6f - 1.3f;
    seed = seed * 1664525u + 1013904223u;
    const float z = ((seed >> 8) & 0xFFFF) / 65536.0f * 2.6f - 1.3f;
    float d[3] = {x, 6.0f, z - 0.3f};
    const float l = sqrtf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    d[0] /= l, d[1] /= l, d[2] /= l;
    j->hits += ray_facelist(j->rt, o, d, 0.0f, 1e30f, j->listmode ? all_transparent : NULL, NULL,
                            hits, NULL);
  }
  return NULL;
}

/* Camera rays on a regular grid over the same window, as a render's pixels
 * (side x side of them, row by row in blocks of 4 x 4), every face
 * transparent: face lists one by one, or in packets of 16 (raytrace.h). */
enum { GRID_BLOCK = 4 };

static void grid_ray(int side, int px, int py, float r_d[3])
{
  const float x = (px + 0.5f) / side * 2.6f - 1.3f, z = (py + 0.5f) / side * 2.6f - 1.3f;
  float d[3] = {x, 6.0f, z - 0.3f};
  const float l = sqrtf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  r_d[0] = d[0] / l, r_d[1] = d[1] / l, r_d[2] = d[2] / l;
}

typedef struct GridJob {
  const RayTracer *rt;
  int side, row0, row1, packets;
  long hits, rays;
} GridJob;

static void *run_grid(void *arg)
{
  GridJob *j = arg;
  static const float o[3] = {0.0f, -6.0f, 0.3f};
  RayHit hits[RAY_MAX_HITS];
  RayPacket *p = malloc(sizeof(RayPacket));
  if (!p) return NULL;
  for (int y0 = j->row0; y0 < j->row1; y0 += GRID_BLOCK) {
    for (int x0 = 0; x0 < j->side; x0 += GRID_BLOCK) {
      p->n = 0;
      for (int y = y0; y < y0 + GRID_BLOCK && y < j->row1; y++) {
        for (int x = x0; x < x0 + GRID_BLOCK && x < j->side; x++) {
          const int i = p->n++;
          memcpy(p->orig[i], o, sizeof(o));
          grid_ray(j->side, x, y, p->dir[i]);
          p->tmin[i] = 0.0f;
          p->tmax[i] = 1e30f;
        }
      }
      if (j->packets) ray_packet_trace(j->rt, p, all_transparent, NULL);
      for (int i = 0; i < p->n; i++) {
        j->hits += j->packets ? ray_packet_facelist(j->rt, p, i, all_transparent, NULL, hits, NULL)
                              : ray_facelist(j->rt, p->orig[i], p->dir[i], p->tmin[i], p->tmax[i],
                                             all_transparent, NULL, hits, NULL);
      }
      j->rays += p->n;
    }
  }
  free(p);
  return NULL;
}

/* Rays per second over the grid with `threads` threads (rows split in bands). */
static double measure_grid(const RayTracer *rt, int threads, int side, int packets, double *r_hits)
{
  pthread_t tid[64];
  GridJob jobs[64];
  const int band = (side / threads + GRID_BLOCK - 1) / GRID_BLOCK * GRID_BLOCK;
  const double t0 = now();
  int started = 0;
  for (int i = 0; i < threads && i * band < side; i++) {
    const int r1 = (i + 1) * band < side ? (i + 1) * band : side;
    jobs[i] = (GridJob){rt, side, i * band, r1, packets, 0, 0};
    pthread_create(&tid[i], NULL, run_grid, &jobs[i]);
    started++;
  }
  long hits = 0, rays = 0;
  for (int i = 0; i < started; i++) {
    pthread_join(tid[i], NULL);
    hits += jobs[i].hits;
    rays += jobs[i].rays;
  }
  const double dt = now() - t0;
  *r_hits = rays ? (double)hits / rays : 0.0;
  return rays / dt;
}

static double measure(const RayTracer *rt, int threads, int rays, int listmode, double *r_hits)
{
  pthread_t tid[64];
  Job jobs[64];
  const double t0 = now();
  for (int i = 0; i < threads; i++) {
    jobs[i] = (Job){rt, i * (rays / threads), rays / threads, listmode, 0};
    pthread_create(&tid[i], NULL, run, &jobs[i]);
  }
  long hits = 0;
  for (int i = 0; i < threads; i++) {
    pthread_join(tid[i], NULL);
    hits += jobs[i].hits;
  }
  const double dt = now() - t0;
  *r_hits = (double)hits / rays;
  return (rays / threads) * threads / dt;
}

int main(int argc, char **argv)
{
  const double mtris = argc > 1 ? atof(argv[1]) : 1.0;
  const int rays = argc > 2 ? atoi(argv[2]) : 400000;
  const int cpus = (int)sysconf(_SC_NPROCESSORS_ONLN);
  RE_Scene *s = RE_scene_new();
  /* one big sphere and a row of 8 small ones in front of it */
  add_sphere(s, "Big", (long)(mtris * 1e6 * 0.75));
  add_sphere(s, "Small", (long)(mtris * 1e6 * 0.25 / 8));
  const float ident[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  int o = RE_scene_add(s, RE_DATA_OBJECT, "Big");
  RE_scene_set_string(s, RE_DATA_OBJECT, o, "mesh", "Big");
  for (int i = 0; i < 8; i++) {
    char name[32];
    snprintf(name, sizeof(name), "Small%d", i);
    float m[16];
    memcpy(m, ident, sizeof(m));
    m[0] = m[5] = m[10] = 0.3f;
    m[3] = -1.05f + 0.3f * i;
    m[7] = -1.5f;
    m[11] = 0.3f * (i % 3) - 0.3f;
    o = RE_scene_add(s, RE_DATA_OBJECT, name);
    RE_scene_set_string(s, RE_DATA_OBJECT, o, "mesh", "Small");
    RE_scene_set_floatv(s, RE_DATA_OBJECT, o, "matrix", m, 16);
  }
  if (RE_scene_validate(s) != RE_OK) {
    fprintf(stderr, "%s\n", RE_scene_error(s));
    return 1;
  }
  double t0 = now();
  RayTracer *rt = ray_build(s);
  const double tbuild = now() - t0;
  printf("scene: %ld triangles, BVH build %.2f s, %d rays per measurement, %d cpus\n",
         ray_triangle_count(rt), tbuild, rays, cpus);
  double h;
  measure(rt, 1, rays / 10, 0, &h); /* warm up */
  const int nthreads[2] = {1, cpus};
  for (int k = 0; k < 2; k++) {
    const double p = measure(rt, nthreads[k], rays, 0, &h);
    double hl;
    const double f = measure(rt, nthreads[k], rays, 1, &hl);
    printf("threads %d: primary %.3f Mrays/s (%.2f hits/ray) | face-list %.3f Mrays/s "
           "(%.2f crossings/ray) | face-list / primary %.2f\n",
           nthreads[k], p * 1e-6, h, f * 1e-6, hl, f / p);
  }
  /* coherent camera rays: one by one against packets, in alternating pairs */
  const int side = (int)sqrt((double)rays);
  enum { GRID_PAIRS = 5 };
  for (int k = 0; k < 2; k++) {
    double ratio[GRID_PAIRS], single = 0.0, packed = 0.0, hs = 0.0, hp = 0.0;
    for (int i = 0; i < GRID_PAIRS; i++) {
      double a, b;
      if (i % 2) {
        a = measure_grid(rt, nthreads[k], side, 0, &hs);
        b = measure_grid(rt, nthreads[k], side, 1, &hp);
      }
      else {
        b = measure_grid(rt, nthreads[k], side, 1, &hp);
        a = measure_grid(rt, nthreads[k], side, 0, &hs);
      }
      ratio[i] = b / a;
      single += a / GRID_PAIRS;
      packed += b / GRID_PAIRS;
    }
    /* the median of the pairs' ratios (insertion sort of five) */
    for (int i = 1; i < GRID_PAIRS; i++) {
      for (int j = i; j > 0 && ratio[j] < ratio[j - 1]; j--) {
        const double t = ratio[j];
        ratio[j] = ratio[j - 1], ratio[j - 1] = t;
      }
    }
    printf("threads %d: camera grid %dx%d, face-list one by one %.3f Mrays/s (%.2f crossings/ray) "
           "| in packets of %d %.3f Mrays/s (%.2f crossings/ray) | packets / one by one %.2f "
           "(median of %d pairs)\n",
           nthreads[k], side, side, single * 1e-6, hs, RAY_PACKET, packed * 1e-6, hp,
           ratio[GRID_PAIRS / 2], GRID_PAIRS);
  }
  ray_free(rt);
  RE_scene_free(s);
  return 0;
}
