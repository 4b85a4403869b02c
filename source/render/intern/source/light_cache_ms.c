/* SPDX-License-Identifier: GPL-2.0-or-later
 * Multiple scattering PATHS: the multiply scattered radiance on a grid over
 * the clouds, estimated by random walks from its nodes (docs/clouds.md,
 * "Multiple scattering by random walks").
 *
 * The radiative transfer equation (Chandrasekhar 1960; pbrt-v4 ch. 14)
 * splits the light scattered at x toward the viewer into the direct lamps'
 * (the march's single scattering, thesis eq. 10) and the in-scattering of
 * L_ms, the radiance arriving at x from direction w that has scattered at
 * least once before:
 *   L_ms(x, w) = int_0^inf T(x, y) sigma_s(y) [sum_l E_l p(w_l, w) T_l(y)
 *                + int p(w', w) L_ms(y, w') dw'] dt,   y = x + t w,
 * T(x, y) the transmittance between x and y, T_l(y) lamp l's shadow.  A
 * random walk from x along w estimates it without bias: delta tracking
 * (Woodcock 1965) through the light cache's extinction sigma with the
 * majorant max sigma picks the vertices y_k with density sigma T, where the
 * weight beta_k = albedo^k (the throughput) times the next-event estimate
 * sum_l E_l p(w_l . w_k) T_l(y_k) (T_l the light cache's S exp(-tau), exact
 * for what the cache holds) adds one scattering order each; the walk goes on
 * in a direction sampled from the phase function (Henyey-Greenstein
 * exactly, other phases uniformly with the weight p), and Russian roulette
 * ends walks of small throughput without bias.
 *
 * Each node projects L_ms(x, .) onto real spherical harmonics of order 1
 * to 4 from rs->ms_walks walks in stratified directions (Hammersley points
 * rotated per node): c_lm = int L_ms Y_lm dw ~ 4 pi / N sum_i L_i Y_lm(w_i).
 * A camera sample convolves it with its phase (Funk-Hecke: int p(w . v)
 * Y_lm(w) dw = k_l Y_lm(v), k_l = g^l for Henyey-Greenstein):
 *   L_s,ms(x, v) = albedo 4 pi sum_lm k_l c_lm(x) Y_lm(v)   (BI's units),
 * c_lm trilinear between nodes.  Order 0 holds instead the camera's lobe
 * itself, int p(w . v) / 4 pi L_ms(x, w) dw for the view v at the node, by
 * walks whose first directions are drawn from p around v (no truncation:
 * a Henyey-Greenstein g of 0.8 weighs band l by 0.8^l, which no low order
 * holds), its walks in the real medium (no delta-Eddington split).  Every random number comes from a hash of
 * the node and the walk: pictures do not depend on threads or timing. */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "lamp.h"
#include "light_cache_intern.h"
#include "medium.h"
#include "qmc.h"
#include "scene.h"
#include "shadow.h"

#define MS_PI 3.14159265358979f
#define MS_FOUR_PI 12.5663706143592f
/* The smallest radiance grid: two nodes per axis bound a trilinear cell. */
#define MS_MIN_NODES 2
/* Resolution is lowered by this factor until the coefficients fit. */
#define MS_SHRINK 0.8f
/* Scattering vertices a walk takes at most: a non-absorbing medium of
 * optical size 30 needs about 900 for a walk to diffuse out; beyond this
 * the rest of the walk's light is dropped (a bias below 1e-3 there). */
#define MS_MAX_VERTICES 4096
/* Russian roulette starts below this throughput (its largest channel): a
 * walk survives with probability beta / MS_RR_BETA and carries MS_RR_BETA,
 * so that no walk's weight grows past it (unbiased; a smaller value ends
 * walks sooner for more noise). */
#define MS_RR_BETA 0.25f
/* A node's walks read the stop request every MS_STOP_CHECK_WALKS walks,
 * not only between nodes: a node of the panel's most walks (65536) in an
 * optically thick, white cloud takes seconds (a box of optical half size
 * 300: about 2 s, its rows of 3 nodes 7 s), so a cancel waited for the
 * caller's row; 64 such walks take about 2 ms, a check an atomic load (and
 * on the caller's thread the cancel callback, at most every
 * LC_CANCEL_POLL_SECONDS).  Counted in ms_stop_checks. */
#define MS_STOP_CHECK_WALKS 64
/* Salts of the hashes seeding the nodes' rotations and the walks. */
#define MS_SALT_ROTATE 0x6d73726fu
#define MS_SALT_WALK 0x6d73776bu
/* Henyey-Greenstein |g| below this is sampled as isotropic: the inverse
 * CDF divides by g (float keeps it exact above). */
#define MS_HG_ISOTROPIC 1e-3f
/* The delta-Eddington split's asymmetry at most: at g -> 1 the scaled
 * medium's extinction 1 - g^2 a vanishes (an empty walk, all the light in
 * the camera's delta term); 0.99 keeps a hundredth of it. */
#define MS_DE_G_MAX 0.99f

/* ------------------------------------------------------------ the basis */

/* Real spherical harmonics Y_00 .. Y_44 at unit d (the first nc of them;
 * Sloan 2008, "Stupid Spherical Harmonics (SH) Tricks", appendix A2):
 * sqrt(1/4pi), sqrt(3/4pi) (y, z, x), sqrt(15/4pi) (xy, yz, xz),
 * sqrt(5/16pi) (3z^2 - 1), sqrt(15/16pi) (x^2 - y^2), then ms_sh_band3 and
 * ms_sh_band4.  Bands 0-2 are computed as before order 3 existed (the same
 * floats: orders 1 and 2 keep their pictures bit for bit). */
static void ms_sh_band3(const float d[3], float *r_y);
static void ms_sh_band4(const float d[3], float *r_y);
static void ms_sh_basis(const float d[3], int nc, float *r_y)
{
  r_y[0] = 0.282095f;
  if (nc < 4) return;
  r_y[1] = 0.488603f * d[1];
  r_y[2] = 0.488603f * d[2];
  r_y[3] = 0.488603f * d[0];
  if (nc < 9) return;
  r_y[4] = 1.092548f * d[0] * d[1];
  r_y[5] = 1.092548f * d[1] * d[2];
  r_y[6] = 0.315392f * (3.0f * d[2] * d[2] - 1.0f);
  r_y[7] = 1.092548f * d[0] * d[2];
  r_y[8] = 0.546274f * (d[0] * d[0] - d[1] * d[1]);
  if (nc < 16) return;
  ms_sh_band3(d, r_y + 9);
  if (nc < 25) return;
  ms_sh_band4(d, r_y + 16);
}

/* Band 3, m = -3..3: sqrt(35/32pi) y (3x^2 - y^2), sqrt(105/4pi) xyz,
 * sqrt(21/32pi) y (5z^2 - 1), sqrt(7/16pi) z (5z^2 - 3), sqrt(21/32pi)
 * x (5z^2 - 1), sqrt(105/16pi) z (x^2 - y^2), sqrt(35/32pi) x (x^2 - 3y^2). */
static void ms_sh_band3(const float d[3], float *r_y)
{
  const float x = d[0], y = d[1], z = d[2], z2 = z * z;
  r_y[0] = 0.590044f * y * (3.0f * x * x - y * y);
  r_y[1] = 2.890611f * x * y * z;
  r_y[2] = 0.457046f * y * (5.0f * z2 - 1.0f);
  r_y[3] = 0.373176f * z * (5.0f * z2 - 3.0f);
  r_y[4] = 0.457046f * x * (5.0f * z2 - 1.0f);
  r_y[5] = 1.445306f * z * (x * x - y * y);
  r_y[6] = 0.590044f * x * (x * x - 3.0f * y * y);
}

/* Band 4, m = -4..4: 3/4 sqrt(35/pi) xy (x^2 - y^2), 3/4 sqrt(35/2pi)
 * yz (3x^2 - y^2), 3/4 sqrt(5/pi) xy (7z^2 - 1), 3/4 sqrt(5/2pi)
 * yz (7z^2 - 3), 3/16 sqrt(1/pi) (35z^4 - 30z^2 + 3), 3/4 sqrt(5/2pi)
 * xz (7z^2 - 3), 3/8 sqrt(5/pi) (x^2 - y^2)(7z^2 - 1), 3/4 sqrt(35/2pi)
 * xz (x^2 - 3y^2), 3/16 sqrt(35/pi) (x^2 (x^2 - 3y^2) - y^2 (3x^2 - y^2)). */
static void ms_sh_band4(const float d[3], float *r_y)
{
  const float x = d[0], y = d[1], z = d[2], x2 = x * x, y2 = y * y, z2 = z * z;
  r_y[0] = 2.503343f * x * y * (x2 - y2);
  r_y[1] = 1.770131f * y * z * (3.0f * x2 - y2);
  r_y[2] = 0.946175f * x * y * (7.0f * z2 - 1.0f);
  r_y[3] = 0.669047f * y * z * (7.0f * z2 - 3.0f);
  r_y[4] = 0.105786f * (35.0f * z2 * z2 - 30.0f * z2 + 3.0f);
  r_y[5] = 0.669047f * x * z * (7.0f * z2 - 3.0f);
  r_y[6] = 0.473087f * (x2 - y2) * (7.0f * z2 - 1.0f);
  r_y[7] = 1.770131f * x * z * (x2 - 3.0f * y2);
  r_y[8] = 0.625836f * (x2 * (x2 - 3.0f * y2) - y2 * (3.0f * x2 - y2));
}

/* The zonal coefficients k_0..k_LC_MS_ORDER_MAX of material ma's phase (of
 * mean 1, so k_0 = 1): int p(w . v) / 4pi Y_lm(w) dw = k_l Y_lm(v).
 * Henyey-Greenstein g^l; Schlick approximates it (the same); Rayleigh
 * 3/4 (1 + cos^2): 0 and 1/10, then 0; isotropic 0. */
static void ms_zonal(const Material *ma, float r_k[LC_MS_ORDER_MAX + 1])
{
  const float g = ma->asymmetry;
  r_k[0] = 1.0f;
  for (int l = 1; l <= LC_MS_ORDER_MAX; l++) r_k[l] = 0.0f;
  if (ma->phase == MA_PHASE_HG || ma->phase == MA_PHASE_SCHLICK) {
    r_k[1] = g;
    r_k[2] = g * g;
    for (int l = 3; l <= LC_MS_ORDER_MAX; l++) r_k[l] = r_k[l - 1] * g;
  }
  else if (ma->phase == MA_PHASE_RAYLEIGH) {
    r_k[2] = 0.1f;
  }
}

/* ------------------------------------------------------------ the walks */

/* One thread's walking state: what the walks read, a random stream, the
 * build's job (its stop request; polled by the caller's thread), and the
 * counters. */
typedef struct MsWalker {
  const RE_Render *re;
  const LightCache *lc;
  const MsGrid *g;
  uint32_t rng;
  uint64_t vertices;
  Job *job;
  int caller; /* the thread of the job's caller: it asks the cancel callback */
  uint64_t stop_checks;
} MsWalker;

/* A uniform number in [0, 1) from the walker's stream (PCG's output
 * permutation of a linear congruential state, O'Neill 2014). */
static inline float ms_rand(MsWalker *w)
{
  w->rng = w->rng * 747796405u + 2891336453u;
  uint32_t x = ((w->rng >> ((w->rng >> 28u) + 4u)) ^ w->rng) * 277803737u;
  x = (x >> 22u) ^ x;
  return (float)(x >> 8) * (1.0f / 16777216.0f);
}

/* Unit vector of the sphere at (u, v) in [0, 1)^2, area-preserving. */
static void ms_sphere(float u, float v, float r_d[3])
{
  const float z = 1.0f - 2.0f * u, r = sqrtf(fmaxf(0.0f, 1.0f - z * z));
  const float phi = 2.0f * MS_PI * v;
  r_d[0] = r * cosf(phi);
  r_d[1] = r * sinf(phi);
  r_d[2] = z;
}

/* Where p + t d leaves the light cache's box (0 when outside): lc_grid_exit
 * with the far corner g->box_hi computed once (the same floats), inlined in
 * the walks' every segment. */
static inline float ms_box_exit(const LightCache *lc, const MsGrid *g, const float p[3],
                                const float d[3])
{
  float t = FLT_MAX;
  for (int a = 0; a < 3; a++) {
    if (d[a] == 0.0f) continue;
    const float far = ((d[a] > 0.0f ? g->box_hi[a] : lc->bmin[a]) - p[a]) / d[a];
    if (far < t) t = far;
  }
  return t > 0.0f ? t : 0.0f;
}

/* Delta tracking from p along unit d through the light cache's sigma with
 * majorant g->majorant: p moved to the next real collision (returns 1), or
 * 0 when the walk leaves the grid's box first. */
static int ms_track(MsWalker *w, float p[3], const float d[3])
{
  const LightCache *lc = w->lc;
  const float scale = w->g->de_scale, maj = w->g->majorant * scale, inv = 1.0f / maj;
  const float tmax = ms_box_exit(lc, w->g, p, d);
  float t = 0.0f;
  for (;;) {
    t -= logf(1.0f - ms_rand(w)) * inv;
    if (!(t < tmax)) return 0;
    const float q[3] = {p[0] + t * d[0], p[1] + t * d[1], p[2] + t * d[2]};
    float s;
    lc_grid_sample(lc, lc->sigma, 1, q, &s);
    if (ms_rand(w) * maj < s * scale) {
      for (int a = 0; a < 3; a++) p[a] = q[a];
      return 1;
    }
  }
}

/* Lamp li's light at y: its energy e toward y (0: none), lv toward it and
 * its transmittance r_T from the light cache's factors where it holds lamp
 * li and the medium receives its shadow (else 1), as the march lights its
 * samples, the clouds' optical depth scaled by tau_scale (the walks'
 * delta-Eddington medium; 1: the cache's own T). */
static float ms_lamp_light(const RE_Render *re, const LightCache *lc, const Material *ma, int li,
                           const float y[3], float tau_scale, float r_lv[3], float r_T[3])
{
  const LampRen *lr = &re->lamps[li];
  float dist;
  r_T[0] = r_T[1] = r_T[2] = 1.0f;
  float e = lamp_visibility(lr, y, r_lv, &dist);
  if (e <= 0.0f) return 0.0f;
  if (lr->type == LA_AREA) e *= lamp_area_energy(lr, y, r_lv);
  if (e <= 0.0f) return 0.0f;
  if (li < lc->totlamp && lc->sun[li] && shadow_enabled(re, ma, lr)) {
    float tau;
    lc_sunmap_lookup(lc->sun[li], y, &tau, r_T);
    const float k = expf(-tau * tau_scale);
    for (int c = 0; c < 3; c++) r_T[c] *= k;
  }
  else if (li < lc->totlamp && lc->tau[li] && shadow_enabled(re, ma, lr)) {
    float tau, s = 1.0f;
    lc_grid_sample(lc, lc->tau[li], 1, y, &tau);
    const float k = expf(-tau * tau_scale);
    if (lc->surf[li] && lc->grey[li]) lc_grid_sample(lc, lc->surf[li], 1, y, &s);
    if (lc->surf[li] && !lc->grey[li]) lc_grid_sample(lc, lc->surf[li], 3, y, r_T);
    for (int c = 0; c < 3; c++) r_T[c] = (lc->surf[li] && !lc->grey[li] ? r_T[c] : s) * k;
  }
  return e;
}

/* The walks' phase (BI's, of mean 1) at cos: the material's, or with the
 * delta-Eddington asymmetry g' in the scaled medium. */
static float ms_walk_phase(const MsGrid *g, float cos_t)
{
  return g->de_f > 0.0f ? medium_phase_g(g->ma, g->g_walk, cos_t) : medium_phase(g->ma, cos_t);
}

/* Next-event estimate at vertex y reached along d, weighted by wt (the
 * throughput times the albedo), added to r_L: sum over the lamps of
 *   wt E_l (T_l col + (1 - T_l) shadow_color) p(w_l . d) / 4 pi,
 * T_l as ms_lamp_light gives it in the walks' medium. */
static void ms_nee(const MsWalker *w, const float y[3], const float d[3], const float wt[3],
                   float r_L[3])
{
  const RE_Render *re = w->re;
  for (int li = 0; li < re->totlamp; li++) {
    const LampRen *lr = &re->lamps[li];
    float lv[3], T[3];
    const float e = ms_lamp_light(re, w->lc, w->g->ma, li, y, w->g->de_scale, lv, T);
    if (e <= 0.0f) continue;
    /* the light travels along -lv, then toward the walk's start along -d */
    const float ph = ms_walk_phase(w->g, lv[0] * d[0] + lv[1] * d[1] + lv[2] * d[2]) / MS_FOUR_PI;
    for (int c = 0; c < 3; c++) {
      const float col = T[c] * lr->col[c] + (1.0f - T[c]) * lr->la->shadow_color[c];
      r_L[c] += wt[c] * e * col * ph;
    }
  }
}

static void ms_hg_turn(float g, float u, float v, float d[3]);

/* The walk's next direction from d by the medium's phase: Henyey-Greenstein
 * sampled exactly (cos = (1 + g^2 - ((1 - g^2) / (1 - g + 2 g u))^2) / 2g,
 * weight 1), any other phase uniformly (weight p, BI's phase having mean 1);
 * the weight multiplies beta. */
static void ms_scatter(MsWalker *w, float d[3], float beta[3])
{
  const Material *ma = w->g->ma;
  const float u = ms_rand(w), v = ms_rand(w);
  if (ma->phase != MA_PHASE_HG) {
    float n[3];
    ms_sphere(u, v, n);
    const float p = medium_phase(ma, n[0] * d[0] + n[1] * d[1] + n[2] * d[2]);
    for (int a = 0; a < 3; a++) {
      beta[a] *= p;
      d[a] = n[a];
    }
    return;
  }
  ms_hg_turn(w->g->g_walk, u, v, d);
}

/* d turned by a Henyey-Greenstein scattering of asymmetry g at the uniform
 * numbers (u, v): cos = (1 + g^2 - ((1 - g^2) / (1 - g + 2 g u))^2) / 2g
 * (isotropic below MS_HG_ISOTROPIC), the azimuth 2 pi v. */
static void ms_hg_turn(float g, float u, float v, float d[3])
{
  float c = 1.0f - 2.0f * u;
  if (fabsf(g) >= MS_HG_ISOTROPIC) {
    const float s = (1.0f - g * g) / (1.0f - g + 2.0f * g * u);
    c = fminf(1.0f, fmaxf(-1.0f, (1.0f + g * g - s * s) / (2.0f * g)));
  }
  /* an orthonormal frame around d (Duff et al. 2017) */
  const float sg = copysignf(1.0f, d[2]), a = -1.0f / (sg + d[2]), b = d[0] * d[1] * a;
  const float t1[3] = {1.0f + sg * d[0] * d[0] * a, sg * b, -sg * d[0]};
  const float t2[3] = {b, sg + d[1] * d[1] * a, -d[1]};
  const float st = sqrtf(fmaxf(0.0f, 1.0f - c * c)), phi = 2.0f * MS_PI * v;
  const float x = st * cosf(phi), y = st * sinf(phi);
  for (int k = 0; k < 3; k++) d[k] = x * t1[k] + y * t2[k] + c * d[k];
}

/* One walk from x along d0: its estimate of L_ms(x, d0) into r_L. */
static void ms_walk(MsWalker *w, const float x[3], const float d0[3], float r_L[3])
{
  float p[3] = {x[0], x[1], x[2]}, d[3] = {d0[0], d0[1], d0[2]}, beta[3] = {1.0f, 1.0f, 1.0f};
  const float *alb = w->g->albedo;
  r_L[0] = r_L[1] = r_L[2] = 0.0f;
  for (int v = 0; v < MS_MAX_VERTICES; v++) {
    if (!ms_track(w, p, d)) return;
    w->vertices++;
    for (int c = 0; c < 3; c++) beta[c] *= alb[c];
    ms_nee(w, p, d, beta, r_L);
    const float q = fmaxf(beta[0], fmaxf(beta[1], beta[2]));
    if (!(q > 0.0f)) return;
    if (q < MS_RR_BETA) {
      if (ms_rand(w) * MS_RR_BETA >= q) return;
      for (int c = 0; c < 3; c++) beta[c] *= MS_RR_BETA / q;
    }
    ms_scatter(w, d, beta);
  }
}

/* ------------------------------------------------------------ the nodes */

static void ms_node_pos(const MsGrid *g, int i, int j, int k, float r_p[3])
{
  const int ijk[3] = {i, j, k};
  for (int a = 0; a < 3; a++) r_p[a] = g->bmin[a] + g->cell[a] * (float)ijk[a];
}

/* Whether the light cache's sigma is positive at a node of its own within
 * one radiance cell of x: else no sample near x has a medium to light, and
 * the node's walks are skipped (its coefficients 0). */
static int ms_node_needed(const LightCache *lc, const MsGrid *g, const float x[3])
{
  int lo[3], hi[3];
  for (int a = 0; a < 3; a++) {
    const float u0 = floorf((x[a] - g->cell[a] - lc->bmin[a]) * lc->inv_cell[a]);
    const float u1 = ceilf((x[a] + g->cell[a] - lc->bmin[a]) * lc->inv_cell[a]);
    lo[a] = (int)fmaxf(0.0f, u0);
    hi[a] = (int)fminf((float)(lc->n[a] - 1), u1);
  }
  for (int k = lo[2]; k <= hi[2]; k++)
    for (int j = lo[1]; j <= hi[1]; j++)
      for (int i = lo[0]; i <= hi[0]; i++)
        if (lc->sigma[lc_node_index(lc, i, j, k)] > 0.0f) return 1;
  return 0;
}

/* Whether the build was asked to stop (MS_STOP_CHECK_WALKS). */
static int ms_stop_requested(MsWalker *w)
{
  w->stop_checks++;
  if (w->caller) lc_job_poll(w->job);
  return lc_job_stopped(w->job);
}

/* The camera's view direction at x (unit, from the camera toward x; the
 * view axis for an orthographic camera): the `view` its samples near x
 * pass to light_cache_ms_eval. */
static void ms_node_view(const MsGrid *g, const float x[3], float r_v[3])
{
  const CameraRen *cam = &g->re->cam;
  if (cam->ortho) {
    const float ax[3] = {0.0f, 0.0f, -1.0f};
    mat4_mul_dir(r_v, cam->matrix, ax);
  }
  else {
    for (int a = 0; a < 3; a++) r_v[a] = x[a] - cam->origin[a];
  }
  const float len = sqrtf(r_v[0] * r_v[0] + r_v[1] * r_v[1] + r_v[2] * r_v[2]);
  if (!(len > 0.0f)) {
    r_v[0] = r_v[1] = 0.0f;
    r_v[2] = -1.0f;
    return;
  }
  for (int a = 0; a < 3; a++) r_v[a] /= len;
}

/* Order 0's first direction of a walk from (u, v) uniform in [0, 1)^2: drawn
 * from the camera's phase p(w . view) / 4 pi around the node's view
 * (Henyey-Greenstein by ms_hg_turn, weight 1; any other phase uniformly on
 * the sphere, weight p), so that the walks' mean L p / pdf is the lobe's
 * integral int p(w . view) / 4 pi L_ms(x, w) dw.  Returns the weight. */
static float ms_lobe_dir(const MsGrid *g, const float view[3], float u, float v, float r_d[3])
{
  const Material *ma = g->ma;
  if (ma->phase == MA_PHASE_HG) {
    for (int a = 0; a < 3; a++) r_d[a] = view[a];
    ms_hg_turn(ma->asymmetry, u, v, r_d);
    return 1.0f;
  }
  ms_sphere(u, v, r_d);
  return medium_phase(ma, r_d[0] * view[0] + r_d[1] * view[1] + r_d[2] * view[2]);
}

/* Node (i, j, k)'s coefficients r_c (nc x RGB): g->walks walks in
 * Hammersley directions rotated by the node's hash, each seeded by the
 * node and its number.  Order 0: one value per channel, the camera's lobe
 * int p(w . view) / 4 pi L_ms(x, w) dw, by walks from ms_lobe_dir.
 * Returns the walks run: fewer once the build is asked to stop (the
 * coefficients then unused). */
static int ms_node(MsWalker *w, int i, int j, int k, float *r_c)
{
  const MsGrid *g = w->g;
  float x[3];
  ms_node_pos(g, i, j, k, x);
  const uint32_t node = (uint32_t)(((size_t)k * g->n[1] + j) * g->n[0] + i);
  const uint32_t h = qmc_hash(node ^ MS_SALT_ROTATE);
  const float ofs[2] = {(float)(h & 0xffffu) / 65536.0f, (float)(h >> 16) / 65536.0f};
  memset(r_c, 0, sizeof(float) * 3 * (size_t)g->nc);
  float view[3] = {0.0f, 0.0f, -1.0f};
  if (g->order == 0) ms_node_view(g, x, view);
  for (int s = 0; s < g->walks; s++) {
    if (s % MS_STOP_CHECK_WALKS == 0 && ms_stop_requested(w)) return s;
    float q[2], d[3], L[3], Y[LC_MS_COEFS_MAX];
    qmc_hammersley((uint32_t)s, (uint32_t)g->walks, q);
    qmc_rotate(q, ofs, q);
    if (g->order == 0) {
      Y[0] = ms_lobe_dir(g, view, q[0], q[1], d);
    }
    else {
      ms_sphere(q[0], q[1], d);
    }
    w->rng = qmc_hash(qmc_hash(node + MS_SALT_WALK) ^ (uint32_t)s);
    ms_walk(w, x, d, L);
    if (g->order > 0) ms_sh_basis(d, g->nc, Y);
    for (int c = 0; c < g->nc; c++)
      for (int ch = 0; ch < 3; ch++) r_c[3 * c + ch] += L[ch] * Y[c];
  }
  const float f = (g->order == 0 ? 1.0f : MS_FOUR_PI) / (float)g->walks;
  for (int c = 0; c < 3 * g->nc; c++) r_c[c] *= f;
  return g->walks;
}

/* Row `row` (along X) of the radiance grid's nodes; stops between nodes
 * once the build is cancelled. */
static void ms_row(Job *job, ShadeInput *shi, int row)
{
  const LightCache *lc = job->lc;
  MsGrid *g = lc->ms;
  const int j = row % g->n[1], k = row / g->n[1];
  MsWalker w = {.re = job->re, .lc = lc, .g = g, .job = job, .caller = shi == &job->caller->shi};
  for (int i = 0; i < g->n[0] && !lc_job_stopped(job); i++) {
    float x[3];
    ms_node_pos(g, i, j, k, x);
    const size_t node = ((size_t)k * g->n[1] + j) * g->n[0] + i;
    if (!ms_node_needed(lc, g, x)) continue;
    const int walks = ms_node(&w, i, j, k, &g->coef[node * 3 * (size_t)g->nc]);
    shi->stats.ms_nodes++;
    shi->stats.ms_walks += (uint64_t)walks;
  }
  shi->stats.ms_vertices += w.vertices;
  shi->stats.ms_stop_checks += w.stop_checks;
}

/* ------------------------------------------------------------ the build */

const Material *lc_ms_material(const RE_Render *re)
{
  for (int m = 0; m < re->totmat; m++) {
    const Material *ma = re->mats[m].ma;
    if (ma->type == MA_TYPE_CLOUD && ma->scattering == MA_SCATTER_PATHS) return ma;
  }
  return NULL;
}

/* g's nodes over lc's box at resolution res: about res^3 of them whatever
 * the box's shape (cells near cubes of its volume, thin axes counting as
 * ext / res), spanning the box exactly (each axis its own spacing). */
static void ms_grid_place(const LightCache *lc, MsGrid *g, float res)
{
  float ext[3], emax = 0.0f;
  for (int a = 0; a < 3; a++) {
    ext[a] = lc->cell[a] * (float)(lc->n[a] - 1);
    emax = fmaxf(emax, ext[a]);
  }
  double vol = 1.0;
  for (int a = 0; a < 3; a++) vol *= fmax((double)ext[a], (double)emax / (res - 1.0f));
  const float cell = (float)(cbrt(vol) / (res - 1.0f));
  g->nodes = 1;
  for (int a = 0; a < 3; a++) {
    int n = (int)ceilf(ext[a] / cell) + 1;
    if (n < MS_MIN_NODES) n = MS_MIN_NODES;
    g->n[a] = n;
    g->bmin[a] = lc->bmin[a];
    g->cell[a] = ext[a] / (float)(n - 1);
    g->inv_cell[a] = g->cell[a] > 0.0f ? 1.0f / g->cell[a] : 0.0f;
    g->nodes *= (size_t)n;
  }
}

/* g's walking medium from material ma: its albedo, and for
 * Henyey-Greenstein g > 0 the delta-Eddington similarity (Joseph, Wiscombe
 * & Weinman 1976): the phase's forward fraction f = g^2 counted as not
 * scattered, so the walks see sigma' = (1 - f a) sigma, albedo
 * a' = a (1 - f) / (1 - f a) and asymmetry g' = (g - f) / (1 - f), a
 * radiance smooth enough for low-order harmonics; a is the channels' mean
 * (one extinction for the tracking).  The light the forward fraction
 * carries, T_l' - T_l of each lamp, is the camera's delta term
 * (light_cache_ms_eval).  Order 0 walks the real medium: its camera lobe
 * is sampled, so the radiance need not be smooth, and the split's phase
 * (1 - f) HG(g') weighs the angles of 20-60 degrees that light scattered
 * twice at g 0.8 mostly takes at 2/3 of HG(g)'s (docs/clouds.md, PATHS:
 * its bias, 7-8 % on the benchmark sphere, was the floor of orders 1-4). */
static void ms_grid_medium(MsGrid *g, const Material *ma)
{
  float mean = 0.0f;
  for (int c = 0; c < 3; c++) {
    g->albedo[c] = fminf(1.0f, fmaxf(0.0f, ma->color[c]));
    mean += g->albedo[c] / 3.0f;
  }
  g->de_f = 0.0f;
  g->de_scale = 1.0f;
  g->g_walk = ma->asymmetry;
  if (ma->phase != MA_PHASE_HG || !(ma->asymmetry > 0.0f) || g->order == 0) return;
  const float gg = fminf(ma->asymmetry, MS_DE_G_MAX), f = gg * gg;
  g->de_f = f;
  g->de_scale = 1.0f - f * mean;
  g->g_walk = (gg - f) / (1.0f - f);
  for (int c = 0; c < 3; c++) g->albedo[c] *= (1.0f - f) / g->de_scale;
}

/* The grid's layout and its settings from re->rs and material ma, the
 * resolution lowered until the coefficients fit avail bytes. */
static void ms_grid_layout(const RE_Render *re, const LightCache *lc, MsGrid *g,
                           const Material *ma, double avail)
{
  const RenderSettings *rs = re->rs;
  g->order = rs->ms_order < 0 ? 0 : (rs->ms_order > LC_MS_ORDER_MAX ? LC_MS_ORDER_MAX : rs->ms_order);
  g->nc = (g->order + 1) * (g->order + 1);
  g->walks = rs->ms_walks > 1 ? rs->ms_walks : 1;
  g->ma = ma;
  g->re = re;
  ms_grid_medium(g, ma);
  g->majorant = 0.0f;
  for (size_t i = 0; i < lc->nodes; i++) g->majorant = fmaxf(g->majorant, lc->sigma[i]);
  for (int a = 0; a < 3; a++) g->box_hi[a] = lc->bmin[a] + lc->cell[a] * (float)(lc->n[a] - 1);
  const int res0 = rs->ms_resolution > MS_MIN_NODES ? rs->ms_resolution : MS_MIN_NODES + 1;
  float res = (float)res0;
  for (;;) {
    ms_grid_place(lc, g, res);
    const double bytes = (double)g->nodes * (double)g->nc * 3.0 * sizeof(float);
    if (bytes <= avail || res <= (float)MS_MIN_NODES + 1.0f) break;
    res = fmaxf((float)MS_MIN_NODES + 1.0f, floorf(res * MS_SHRINK));
  }
  if (res < (float)res0) {
    scene_warning(re->scene,
                  "multiple scattering: radiance grid resolution lowered from %d to %d to stay "
                  "within light_cache_max_mb %g", res0, (int)res, (double)rs->light_cache_max_mb);
  }
}

int lc_ms_build(Job *job, Worker *workers, int threads, const Material *ma, double avail_bytes)
{
  LightCache *lc = job->lc;
  MsGrid *g = calloc(1, sizeof(MsGrid));
  if (!g) return 0;
  lc->ms = g;
  ms_grid_layout(job->re, lc, g, ma, avail_bytes);
  g->coef = calloc(g->nodes * 3 * (size_t)g->nc, sizeof(float));
  if (!g->coef) return 0;
  if (g->majorant > 0.0f && isfinite(g->majorant)) /* else no medium: L_ms = 0 */
    job->run(job, workers, threads, ms_row, g->n[1] * g->n[2]);
  g->re = NULL; /* the build's: a reused cache outlives its render and materials */
  g->ma = NULL;
  return 1;
}

/* ------------------------------------------------------------ lookups */

/* The coefficients at co, trilinear between g's nodes (clamped to the
 * grid), into r (nc x RGB). */
static void ms_grid_sample(const MsGrid *g, const float co[3], float *r)
{
  int i0[3];
  float w[3];
  lc_cell_of(g->bmin, g->inv_cell, g->n, co, i0, w);
  const int ch = 3 * g->nc;
  const size_t sx = (size_t)ch, sy = sx * g->n[0], sz = sy * g->n[1];
  const float *v = &g->coef[sx * (((size_t)i0[2] * g->n[1] + i0[1]) * g->n[0] + i0[0])];
  for (int c = 0; c < ch; c++) {
    const float x00 = v[c] + w[0] * (v[sx + c] - v[c]);
    const float x10 = v[sy + c] + w[0] * (v[sy + sx + c] - v[sy + c]);
    const float x01 = v[sz + c] + w[0] * (v[sz + sx + c] - v[sz + c]);
    const float x11 = v[sz + sy + c] + w[0] * (v[sz + sy + sx + c] - v[sz + sy + c]);
    const float y0 = x00 + w[1] * (x10 - x00), y1 = x01 + w[1] * (x11 - x01);
    r[c] = y0 + w[2] * (y1 - y0);
  }
}

int light_cache_has_ms(const LightCache *lc) { return lc != NULL && lc->ms != NULL; }

int light_cache_ms_coefs(const LightCache *lc, const float co[3], float *r_coef)
{
  if (!lc || !lc->ms) return 0;
  ms_grid_sample(lc->ms, co, r_coef);
  return lc->ms->nc;
}

/* The light the delta-Eddington forward fraction carries past the walks'
 * medium, in-scattered at co toward -view, added to r_L: for each lamp of
 * render re E_l (T_l' - T_l) (col - shadow_color) p(w_l . v), T_l' the
 * transmittance of the scaled medium (a delta toward the lamp in the
 * radiance the walks leave out), T_l the cache's, p the material's whole
 * phase (BI's units, mean 1).  re and ma are the rendering frame's: a
 * reused cache outlives the render (and the volume materials) it was
 * built by. */
static void ms_delta_term(const RE_Render *re, const MsGrid *g, const LightCache *lc,
                          const Material *ma, const float co[3], const float view[3],
                          float r_L[3])
{
  for (int li = 0; li < re->totlamp && li < lc->totlamp; li++) {
    const LampRen *lr = &re->lamps[li];
    float lv[3], T[3], Ts[3];
    const float e = ms_lamp_light(re, lc, ma, li, co, 1.0f, lv, T);
    if (e <= 0.0f) continue;
    ms_lamp_light(re, lc, ma, li, co, g->de_scale, lv, Ts);
    const float ph = medium_phase(ma, lv[0] * view[0] + lv[1] * view[1] + lv[2] * view[2]);
    for (int c = 0; c < 3; c++)
      r_L[c] += e * ph * (Ts[c] - T[c]) * (lr->col[c] - lr->la->shadow_color[c]);
  }
}

int light_cache_ms_eval(const RE_Render *re, const LightCache *lc, const Material *ma,
                        const float co[3], const float view[3], float r_L[3])
{
  if (!lc || !lc->ms) return 0;
  const MsGrid *g = lc->ms;
  float c[3 * LC_MS_COEFS_MAX], Y[LC_MS_COEFS_MAX], k[LC_MS_ORDER_MAX + 1];
  ms_grid_sample(g, co, c);
  ms_sh_basis(view, g->nc, Y);
  ms_zonal(ma, k);
  float L[3] = {0.0f, 0.0f, 0.0f};
  if (g->order == 0) { /* the camera's lobe itself (ms_node) */
    for (int ch = 0; ch < 3; ch++) L[ch] = c[ch];
  }
  /* coefficient i is in band l for l^2 <= i < (l + 1)^2 */
  for (int i = 0, l = 0; i < g->nc && g->order > 0; i++) {
    if (i == (l + 1) * (l + 1)) l++;
    const float f = k[l] * Y[i];
    for (int ch = 0; ch < 3; ch++) L[ch] += f * c[3 * i + ch];
  }
  for (int ch = 0; ch < 3; ch++) r_L[ch] = L[ch] > 0.0f ? MS_FOUR_PI * L[ch] : 0.0f;
  if (g->de_f > 0.0f) ms_delta_term(re, g, lc, ma, co, view, r_L);
  return 1;
}
