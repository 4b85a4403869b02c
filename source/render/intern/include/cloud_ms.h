/* SPDX-License-Identifier: GPL-2.0-or-later
 * Multiple scattering in the Cloud medium by the octave approximation
 * (Wrenninge, Kulla, Lundqvist, "Oz: The Great and Volumetric", SIGGRAPH
 * 2013 talk; Wrenninge, "Art-directable multiple volumetric scattering",
 * SIGGRAPH 2015 talk): the light scattered many times is approximated by a
 * sum of single-scattering terms, octave i through a medium whose shadow
 * extinction is a^i sigma, whose scattering is b^i times the single one's
 * and whose phase asymmetry is c^i g (a, b, c in [0, 1]):
 *
 *   L_ms(x, w) = sum_{i=0}^{N-1} b^i p(c^i g, w_l . w) E T(x)^(a^i)
 *
 * with T(x) = exp(-tau(x)) the lamp's shadow transmittance through the
 * clouds, so octave i costs one exponential (or power) and one phase value
 * per lamp and sample: the shadow is traced (or looked up in the light
 * cache's grid, light_cache_lookup_parts) once for all octaves.  Octave 0
 * is the thesis's single scattering (eq. 10) exactly.  The camera's own
 * transmittance is not scaled (the medium the camera sees is the real
 * one); only the light reaching a sample is.
 *
 * What it promises: each octave adds light (the sum never loses energy as
 * N grows), and with b <= a no octave scatters more than the light its
 * thinner medium removes from the beam (its albedo b^i / a^i <= 1).  It
 * does not conserve energy: the sum of the octaves' albedos is not 1, so a
 * white slab's reflected plus transmitted light is not its incident light
 * (docs/clouds.md, "Multiple scattering"; tests/test_multiscatter.py checks
 * the closed form of the octave sum on a slab instead).
 *
 * Where the shadow is an average over several rays (soft lamps, Constant
 * QMC) or passes coloured surfaces, T^(a^i) of the average stands for the
 * average of the octave's transmittances: exact for one ray through clouds
 * only, slightly bright otherwise (T^a is concave).  With the light cache
 * the clouds' optical depth and the surfaces' transmittance are kept apart,
 * and octave i takes S exp(-a^i tau). */
#ifndef CLOUD_MS_H
#define CLOUD_MS_H

#include "material_types.h"

/* The octaves of one material: the factors of term i. */
typedef struct MsOctaves {
  int n;                         /* terms, the first being single scattering */
  float a[MA_MS_OCTAVES_MAX];    /* a^i: the shadow's optical depth factor */
  float b[MA_MS_OCTAVES_MAX];    /* b^i: the term's weight */
  float c[MA_MS_OCTAVES_MAX];    /* c^i: the phase asymmetry's factor */
} MsOctaves;

/* Whether material ma asks for multiple scattering (scattering OCTAVES). */
static inline int ms_enabled(const Material *ma) { return ma->scattering == MA_SCATTER_OCTAVES; }

/* The octaves of material ma (ms_octaves clamped to 1..MA_MS_OCTAVES_MAX,
 * the factors to [0, 1]); term 0 has a = b = c = 1 exactly.  For SINGLE:
 * one term. */
void ms_octaves_init(const Material *ma, MsOctaves *r);

/* r_w[i] = b^i p(c^i g, cos_theta) for i < o->n: the octaves' phase
 * weights of material ma's phase kind (medium_phase_g); r_w[0] is
 * medium_phase(ma, cos_theta) bit for bit. */
void ms_phase_weights(const MsOctaves *o, const Material *ma, float cos_theta, float *r_w);

/* Octave i's shadow transmittance from the shadow sh of a lamp (one value
 * per channel): sh^(a^i), sh itself for i = 0 (bit for bit). */
void ms_octave_shadow(const MsOctaves *o, int i, const float sh[3], float r_t[3]);

/* Octave i's shadow transmittance from the light cache's factors (tau the
 * clouds' optical depth, surf the surfaces' transmittance): surf exp(-a^i
 * tau), light_cache_lookup's value for i = 0 (bit for bit). */
void ms_octave_shadow_parts(const MsOctaves *o, int i, float tau, const float surf[3],
                            float r_t[3]);

#endif
