/* SPDX-License-Identifier: GPL-2.0-or-later
 * biclouds_bench_rays: ray casting throughput on a scene of >= 1 M triangles.
 *   biclouds_bench_rays [MILLION_TRIANGLES] [RAYS]
 * Prints primary rays per second (nearest opaque hit) and face-list rays per
 * second (every crossing collected, all faces transparent), on 1 thread and
 * on all threads, measured side by side in one run. */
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
  ray_free(rt);
  RE_scene_free(s);
  return 0;
}
