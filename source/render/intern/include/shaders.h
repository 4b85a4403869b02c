/* SPDX-License-Identifier: GPL-2.0-or-later
 * BI's diffuse and specular shaders as pure functions of unit vectors.
 *
 * Conventions for every function: `n` the shading normal, `l` the unit vector
 * from the shading point toward the lamp, `v` the unit vector from the point
 * toward the viewer (minus the camera ray direction).  All vectors unit
 * length.  The formulas are BI 2.4x's as restated in BI_FACTS.md
 * ("Materials"); each returns the shader's intensity factor, >= 0. */
#ifndef SHADERS_H
#define SHADERS_H

/* BI 2.49 material defaults of the shader parameters (BI_FACTS.md). */
#define SHADE_DEFAULT_ROUGHNESS 0.5f
#define SHADE_DEFAULT_BLINN_IOR 4.0f

/* Lambert: max(nl, 0). */
float shade_diffuse_lambert(float nl);
/* Oren-Nayar with roughness s: nl (A + B max(0, cos dphi) sin a tan b),
 * A = 1 - 0.5 s^2/(s^2 + 0.33), B = 0.45 s^2/(s^2 + 0.09), a/b the larger /
 * smaller of the light and view angles (b scaled by 0.95 as BI did so tan b
 * stays finite).  0 when nl <= 0. */
float shade_diffuse_orennayar(const float n[3], const float l[3], const float v[3],
                              float roughness);
/* Toon: 1 while the angle acos(n.l) is below `size`, falls linearly to 0 over
 * `smooth` radians beyond it. */
float shade_diffuse_toon(const float n[3], const float l[3], float size, float smooth);
/* Minnaert with darkness d: d <= 1: nl * max(nv nl, 0.1)^(d - 1);
 * d > 1: nl * (1.001 - nv)^(d - 1).  0 when nl <= 0. */
float shade_diffuse_minnaert(const float n[3], const float l[3], const float v[3],
                             float darkness);
/* Fresnel diffuse: clamp01(fac + (1 - fac) (1 - |l.n|)^power); 1 when power
 * is 0.  (`fac` is the "Factor" field, `power` the "Fresnel" field.) */
float shade_diffuse_fresnel(const float n[3], const float l[3], float power, float fac);

/* Phong (BI's, on the half vector h = normalize(l + v)): (n.h)^hard, 0 when n.h <= 0. */
float shade_spec_phong(const float n[3], const float l[3], const float v[3], float hard);
/* CookTorr: (n.h)^hard / (0.1 + max(n.v, 0)), 0 when n.h <= 0. */
float shade_spec_cooktorr(const float n[3], const float l[3], const float v[3], float hard);
/* Blinn: Fresnel(ior, v.h) * G * exp(-acos(n.h)^2 / (2 s^2)) with
 * s = sqrt(1/hard) for hard < 100 else 10/hard, G = min(1, 2 nh nv / vh,
 * 2 nh nl / vh).  0 when ior < 1, n.h <= 0 or n.l <= 0. */
float shade_spec_blinn(const float n[3], const float l[3], const float v[3], float ior,
                       float hard);
/* Toon specular: 1 while acos(n.h) < size, linear to 0 over `smooth`. */
float shade_spec_toon(const float n[3], const float l[3], const float v[3], float size,
                      float smooth);
/* Ward isotropic with rms slope a (>= 0.001):
 * nl exp(-tan^2(acos nh) / a^2) / (4 pi a^2 sqrt(nv nl)), with nh, nv, nl
 * raised to 0.001 when not positive (BI). */
float shade_spec_wardiso(const float n[3], const float l[3], const float v[3], float rms);

#endif
