/* SPDX-License-Identifier: GPL-2.0-or-later
 * The light cache's lookup cursor (light_cache.h, LightCacheCursor) changes
 * no bit: along rays through hand-made sun maps, every lookup with a cursor
 * returns the same tau and S, bit for bit, as one without.  The maps hold
 * what the search must get right: texels without nodes, with one, with
 * repeated depths (float rounding can make two nodes' depths equal), depths
 * looked up exactly at a node, before the first and after the last, rays
 * toward and away from the light, jumps that leave the cursor's texels
 * stale, a cursor moved between two maps, and NaN. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "ctest.h"
#include "light_cache_intern.h"

#define NX 23
#define NY 17
#define NODES_MAX 40
#define RAYS 400
#define STEPS 120

static uint64_t rng_state = 0x9e3779b97f4a7c15ull;

static double rnd(void) /* uniform in [0, 1): xorshift64* */
{
  rng_state ^= rng_state >> 12;
  rng_state ^= rng_state << 25;
  rng_state ^= rng_state >> 27;
  return (double)((rng_state * 2685821657736338717ull) >> 11) * (1.0 / 9007199254740992.0);
}

/* A parallel map over texels (0..NX-1, 0..NY-1) at spacing 1, the light
 * along +z (depth s = -z), each texel's node count and depths random
 * (non-decreasing, a fifth of the steps 0), sch channels of S. */
static void map_make(SunMap *m, int sch)
{
  memset(m, 0, sizeof(*m));
  m->l[2] = 1.0f;
  m->e[0][0] = 1.0f;
  m->e[1][1] = 1.0f;
  m->dx = m->inv_dx = 1.0f;
  m->n[0] = NX;
  m->n[1] = NY;
  m->sch = sch;
  const size_t texels = (size_t)NX * NY;
  m->start = malloc((texels + 1) * sizeof(uint32_t));
  m->st = malloc(texels * NODES_MAX * 2 * sizeof(float));
  m->S = sch ? malloc(texels * NODES_MAX * (size_t)sch * sizeof(float)) : NULL;
  uint32_t at = 0;
  for (size_t t = 0; t < texels; t++) {
    m->start[t] = at;
    const double pick = rnd();
    const int n = pick < 0.1 ? 0 : (pick < 0.15 ? 1 : 2 + (int)(rnd() * (NODES_MAX - 2)));
    float s = (float)(-5.0 + 3.0 * rnd()), tau = 0.0f;
    for (int k = 0; k < n; k++, at++) {
      m->st[2 * at] = s;
      m->st[2 * at + 1] = tau;
      for (int c = 0; c < sch; c++) m->S[(size_t)at * sch + c] = (float)rnd();
      s += rnd() < (k == 0 ? 0.3 : 0.2) ? 0.0f : (float)(0.05 + 0.6 * rnd());
      tau += (float)(2.0 * rnd());
    }
  }
  m->start[texels] = at;
  m->nodes = at;
}

static void map_free(SunMap *m)
{
  free(m->start);
  free(m->st);
  free(m->S);
}

/* One lookup of sl at co with cursor cur and without: the same bits. */
static int same_lookup(const SunLamp *sl, const float co[3], LightCacheCursor *cur)
{
  float tau0, tau1, S0[3], S1[3];
  lc_sunmap_lookup(sl, co, &tau0, S0);
  lc_sunmap_lookup_cursor(sl, co, cur, &tau1, S1);
  return memcmp(&tau0, &tau1, sizeof(float)) == 0 && memcmp(S0, S1, sizeof(S0)) == 0;
}

/* A random point over the map, depth in [-6, 15] (past both ends). */
static void random_point(float co[3])
{
  co[0] = (float)(-1.0 + (NX + 1) * rnd());
  co[1] = (float)(-1.0 + (NY + 1) * rnd());
  co[2] = (float)(-15.0 + 21.0 * rnd());
}

/* Minus the depth of a random node of one of the four texels around p
 * (p[2] when they have none). */
static float node_depth(const SunMap *m, const float p[3])
{
  int i = (int)floorf(p[0]) + (rnd() < 0.5), j = (int)floorf(p[1]) + (rnd() < 0.5);
  i = i < 0 ? 0 : (i >= NX ? NX - 1 : i);
  j = j < 0 ? 0 : (j >= NY ? NY - 1 : j);
  const size_t t = (size_t)j * NX + (size_t)i;
  const uint32_t b = m->start[t], e = m->start[t + 1];
  if (b == e) return p[2];
  return -m->st[2 * (b + (uint32_t)(rnd() * (double)(e - b)))];
}

/* RAYS rays of STEPS samples each through sl (one cursor a ray), some
 * samples moved onto a node's depth exactly, some jumps; returns the
 * lookups that differed. */
static int rays_check(const SunLamp *sl, int *r_count)
{
  const SunMap *m = &sl->maps[0];
  int bad = 0;
  for (int r = 0; r < RAYS; r++) {
    LightCacheCursor cur;
    light_cache_cursor_init(&cur);
    float co[3], d[3];
    random_point(co);
    const double step = 0.01 + 0.4 * rnd();
    /* across the texels as fast as along the light, or a tenth as fast */
    const double across = rnd() < 0.5 ? 1.0 : 0.1;
    for (int k = 0; k < 3; k++) d[k] = (float)((2.0 * rnd() - 1.0) * step * (k < 2 ? across : 1.0));
    for (int i = 0; i < STEPS; i++) {
      float p[3] = {co[0] + (float)i * d[0], co[1] + (float)i * d[1], co[2] + (float)i * d[2]};
      const double u = rnd();
      if (u < 0.3) p[2] = node_depth(m, p); /* exactly at a node of a texel around p */
      else if (u < 0.33) random_point(p); /* a jump: the cursor's texels stale */
      bad += !same_lookup(sl, p, &cur);
      (*r_count)++;
    }
  }
  return bad;
}

int main(void)
{
  for (int sch = 0; sch <= 3; sch += 3) {
    SunMap maps[2];
    map_make(&maps[0], sch);
    map_make(&maps[1], sch);
    SunLamp a = {1, &maps[0]}, b = {1, &maps[1]};
    int count = 0;
    const int bad = rays_check(&a, &count);
    CHECK(bad == 0, "sch %d: %d of %d lookups with a cursor differ", sch, bad, count);
    /* one cursor alternating between two maps: each switch forgets */
    LightCacheCursor cur;
    light_cache_cursor_init(&cur);
    int bad2 = 0;
    for (int i = 0; i < 2000; i++) {
      float p[3];
      random_point(p);
      bad2 += !same_lookup(i & 1 ? &b : &a, p, &cur);
    }
    CHECK(bad2 == 0, "sch %d: %d lookups differ with a cursor moved between maps", sch, bad2);
    const float nan_co[3] = {NAN, 3.0f, 1.0f}, nan_s[3] = {3.0f, 3.0f, NAN};
    CHECK(same_lookup(&a, nan_co, &cur) && same_lookup(&a, nan_s, &cur), "sch %d: NaN", sch);
    map_free(&maps[0]);
    map_free(&maps[1]);
  }
  return ctest_finish();
}
