/* SPDX-License-Identifier: GPL-2.0-or-later
 * The octave approximation of multiple scattering (see cloud_ms.h). */
#include <math.h>

#include "cloud_ms.h"
#include "medium.h"

static float clamp_unit(float v) { return v > 0.0f ? (v < 1.0f ? v : 1.0f) : 0.0f; }

void ms_octaves_init(const Material *ma, MsOctaves *r)
{
  int n = ms_enabled(ma) ? ma->ms_octaves : 1;
  if (n < 1) n = 1;
  if (n > MA_MS_OCTAVES_MAX) n = MA_MS_OCTAVES_MAX;
  const float a = clamp_unit(ma->ms_attenuation), b = clamp_unit(ma->ms_contribution),
              c = clamp_unit(ma->ms_eccentricity);
  r->n = n;
  r->a[0] = r->b[0] = r->c[0] = 1.0f;
  /* the powers by products: a^i b^i c^i, each within i ulps */
  for (int i = 1; i < n; i++) {
    r->a[i] = r->a[i - 1] * a;
    r->b[i] = r->b[i - 1] * b;
    r->c[i] = r->c[i - 1] * c;
  }
}

void ms_phase_weights(const MsOctaves *o, const Material *ma, float cos_theta, float *r_w)
{
  /* term 0: b^0 = c^0 = 1, so medium_phase(ma, cos) itself */
  r_w[0] = medium_phase(ma, cos_theta);
  if (medium_phase_isotropic(ma)) {
    for (int i = 1; i < o->n; i++) r_w[i] = o->b[i] * r_w[0];
    return;
  }
  for (int i = 1; i < o->n; i++)
    r_w[i] = o->b[i] * medium_phase_g(ma, o->c[i] * ma->asymmetry, cos_theta);
}

void ms_octave_shadow(const MsOctaves *o, int i, const float sh[3], float r_t[3])
{
  for (int k = 0; k < 3; k++) {
    /* T^(a^i) = exp(-a^i tau) for T = exp(-tau); a^i = 0 lights fully */
    const float s = sh[k] > 0.0f ? sh[k] : 0.0f;
    r_t[k] = i == 0 ? sh[k] : (s > 0.0f ? powf(s, o->a[i]) : (o->a[i] > 0.0f ? 0.0f : 1.0f));
  }
}

void ms_octave_shadow_parts(const MsOctaves *o, int i, float tau, const float surf[3],
                            float r_t[3])
{
  /* light_cache_lookup's k = exp(-tau) times S, tau scaled by a^i (a^0 = 1) */
  const float k = expf(-(o->a[i] * tau));
  for (int c = 0; c < 3; c++) r_t[c] = surf[c] * k;
}
