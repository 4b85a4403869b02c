# SPDX-License-Identifier: GPL-2.0-or-later
"""Optically thick cells and deep transmittance (issue 16, items 1 and 2):
homogeneous media lit by a sun, checked pixel by pixel against the closed
form of the single-scattering integral (a slab lit from the front, from
behind and from the side) and against an exact quadrature of it over the
same mesh (a sphere), for optical depths per cell from 1e-4 to 1e3 at every
SampStep up to the object's size.

With isotropic phase, albedo c and a sun of energy E the march's pixel is
    c E int_0^L sigma exp(-sigma t) T_sun(t) dt
(clouds.h: RGB / 4 pi is the single-scattering solution), T_sun(t) the
sun's transmittance exp(-sigma_s d(t)), d the path to the medium's boundary
toward the sun.  Along each camera ray:
  front (sun behind the camera)  T_sun = exp(-sigma_s t):
      c E sigma / (sigma + sigma_s) (1 - exp(-(sigma + sigma_s) L))
  behind (sun facing the camera) T_sun = exp(-sigma_s (L - t)):
      c E sigma exp(-sigma_s L) (1 - exp(-(sigma - sigma_s) L)) / (sigma - sigma_s)
  side (sun along x)             T_sun = exp(-sigma_s (X - x)), constant:
      c E (1 - exp(-sigma L)) exp(-sigma_s (X - x))."""
import math

import numpy as np
import pytest

import relib

E_SUN, COLOR = 1.0, (1.0, 1.0, 1.0)
# A slab 2^-6 BU thick (the issue's was 0.02), 2 x 2 BU across, seen from
# 2^-7 above it: its faces lie at distances float holds exactly.  The ray
# tracer keeps coordinates relative to the camera in float (raytrace.c), so a
# point is where it is to ~6e-8 of its distance from the camera: a medium
# whose mean free path is below ~1e-5 of that distance is resolved to the
# rounding of its points, not by the integration (1 % at a mean free path of
# 8e-6 seen from 4 BU).  Close to the camera, the cells of optical depth 1e3
# at the smallest steps (mean free path 3e-7) are 300 roundings long.
SLAB_D = 2.0 ** -6
SLAB_HALF = 1.0
CAM_Z = 3 * 2.0 ** -7
W = H = 4                # pixels: all well inside the slab
ORTHO = 0.8              # view width: x, y within +-0.4
REL_TOL = 0.01           # the issue's goal: 1 % relative error ...
ABS_TOL = 1e-6           # ... or below float resolution of a pixel ~1 (exp(-1e3) = 0)
CELL_TAUS = [1e-4, 1e-2, 1.0, 10.0, 1e3]
SLAB_STEPS = [SLAB_D / 50, SLAB_D / 7, SLAB_D / 2, SLAB_D, 0.05, 0.2, 2.0]

SUNS = {  # light travels along the lamp's local -Z
    "front": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 10], [0, 0, 0, 1]],
    "behind": [[1, 0, 0, 0], [0, -1, 0, 0], [0, 0, -1, -10], [0, 0, 0, 1]],
    "side": relib.look_at((10, 0, 0), (0, 0, 0)),
}


def medium_scene(mesh, matrix, sigma, step, sun, w=W, h=H, ortho=ORTHO, cam_z=CAM_Z, **mat):
    s = relib.base_scene(w, h, alpha_mode="PREMUL", osa=0)
    s["camera"] = {"matrix": relib.translate(0, 0, cam_z), "type": "ORTHO",
                   "ortho_scale": ortho, "clip_start": 0.01, "clip_end": 1000}
    s["world"] = {"horizon": [0, 0, 0], "ambient": [0, 0, 0]}
    m = {"name": "M", "type": "CLOUD", "density": sigma, "shad_density": sigma,
         "samp_step": step, "shad_step": step, "color": list(COLOR), "amb": 0}
    m.update(mat)
    s["materials"] = [m]
    s["meshes"] = [mesh]
    s["objects"] = [{"name": "Medium", "mesh": mesh["name"], "materials": ["M"],
                     "matrix": matrix}]
    s["lamps"] = [{"name": "Sun", "type": "SUN", "energy": E_SUN, "use_shadow": True,
                   "matrix": SUNS[sun]}]
    return s


def pixel_xy(w, h, ortho):
    """World x, y of the pixel centres (camera.c: ortho, width-fitted; row 0
    at the bottom)."""
    ps = ortho / w
    x = (np.arange(w) + 0.5) * ps - 0.5 * w * ps
    y = (np.arange(h) + 0.5) * ps - 0.5 * h * ps
    return np.meshgrid(x, y)


def slab_exact(sun, sigma, L, x):
    s, ss = sigma, sigma
    if sun == "front":
        v = s / (s + ss) * -math.expm1(-(s + ss) * L)
        return np.full_like(x, v)
    if sun == "behind":
        # sigma = sigma_s: sigma L exp(-sigma L)
        return np.full_like(x, s * L * math.exp(-ss * L))
    return -math.expm1(-s * L) * np.exp(-ss * (SLAB_HALF - x))


def check(got, want, what):
    err = np.abs(got - want)
    bad = err > REL_TOL * np.abs(want) + ABS_TOL
    assert not bad.any(), (f"{what}: got {got[bad][:4]}, exact {want[bad][:4]} "
                           f"(rel err {(err / np.maximum(np.abs(want), 1e-300))[bad][:4]})")


def slab_matrix():
    return [[SLAB_HALF, 0, 0, 0], [0, SLAB_HALF, 0, 0], [0, 0, SLAB_D / 2, 0], [0, 0, 0, 1]]


@pytest.mark.parametrize("sun", ["front", "behind", "side"])
@pytest.mark.parametrize("step", SLAB_STEPS)
def test_slab_single_scattering_exact_at_any_step_and_density(sun, step):
    for tau in CELL_TAUS:
        sigma = tau / step
        r = relib.render(medium_scene(relib.cube_mesh(), slab_matrix(), sigma, step, sun))
        got = r.rgba[..., 0].astype(np.float64)
        x, _ = pixel_xy(W, H, ORTHO)
        want = slab_exact(sun, sigma, SLAB_D, x)
        check(got, want, f"slab lit from {sun}, step {step}, cell optical depth {tau}")
        # alpha is 1 - exp(-sigma L) whatever the light (no march stops early);
        # the face crossings are float distances from the camera 6 BU away
        # (ulp 5e-7, 2.4e-5 of the slab)
        a = r.rgba[..., 3].astype(np.float64)
        assert np.allclose(a, -math.expm1(-sigma * SLAB_D), rtol=1e-4, atol=1e-7)


def test_issue_case_dense_thin_slab_from_behind():
    """The issue's numbers: density 500, 0.02 thick, lit from behind, was 13x
    too bright at SampStep 0.025 and 30-80x at 0.05-0.2."""
    d = 0.02
    m = [[SLAB_HALF, 0, 0, 0], [0, SLAB_HALF, 0, 0], [0, 0, d / 2, 0], [0, 0, 0, 1]]
    for step in (0.025, 0.05, 0.1, 0.2):
        r = relib.render(medium_scene(relib.cube_mesh(), m, 500.0, step, "behind", cam_z=6.0))
        want = 500.0 * d * math.exp(-500.0 * d)
        assert r.rgba[..., 0] == pytest.approx(np.full((H, W), want), rel=REL_TOL)
        assert r.stats["thick_cells"] > 0


def test_no_hidden_stop_behind_deep_transmittance():
    """A thin dense slab lit from behind: the light comes from where the
    camera's transmittance is below 1e-3 (BI's ZTransp stop): all of it is
    marched with Depth Cutoff 0, and a cutoff of 1e-3 loses what it says."""
    sigma, step = 800.0, SLAB_D / 800     # optical depth 12.5, cells of 0.016: thin
    want = sigma * SLAB_D * math.exp(-sigma * SLAB_D)
    r = relib.render(medium_scene(relib.cube_mesh(), slab_matrix(), sigma, step, "behind"))
    assert r.rgba[..., 0] == pytest.approx(np.full((H, W), want), rel=REL_TOL)
    assert r.rgba[..., 3] == pytest.approx(np.full((H, W), -math.expm1(-sigma * SLAB_D)),
                                           rel=1e-6)
    cut = relib.render(medium_scene(relib.cube_mesh(), slab_matrix(), sigma, step, "behind",
                                    depth_cutoff=1e-3))
    # light beyond T = 1e-3 is sigma (L - t*) exp(-sigma L) with exp(-sigma t*) = 1e-3
    t_star = -math.log(1e-3) / sigma
    kept = sigma * t_star * math.exp(-sigma * SLAB_D)
    assert cut.rgba[..., 0] == pytest.approx(np.full((H, W), kept), rel=0.02)
    assert cut.rgba[0, 0, 0] < 0.6 * r.rgba[0, 0, 0]


# ------------------------------------------------------------------ sphere

def mesh_arrays(mesh):
    v = np.array(mesh["vertices"], float).reshape(-1, 3)
    t = np.array(mesh["triangles"], int).reshape(-1, 3)
    return v[t]  # (n, 3 vertices, 3)


def convex_exit(tris, p, d):
    """Distance from interior points p (n, 3) along unit d to the boundary of
    the convex mesh: min over faces whose outward normal faces d."""
    n = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    n /= np.linalg.norm(n, axis=1)[:, None]
    off = np.einsum("ij,ij->i", n, tris[:, 0])
    nd = n @ d
    out = nd > 1e-12
    dist = (off[out][None, :] - p @ n[out].T) / nd[out][None, :]
    return dist.min(axis=1)


def chord(tris, x, y):
    """Entry z (top) and length of the vertical chord through (x, y)."""
    p = np.array([[x, y, 0.0]])
    up = convex_exit(tris, p, np.array([0.0, 0.0, 1.0]))[0]
    down = convex_exit(tris, p, np.array([0.0, 0.0, -1.0]))[0]
    return up, up + down


def exp_quadrature(g, t):
    """int exp(g(t)) dt over the nodes t, g linear between them: each interval
    integrated exactly, (b - a) (e^gb - e^ga) / (gb - ga)."""
    ga, gb, dt = g[:-1], g[1:], np.diff(t)
    top, ad = np.maximum(ga, gb), np.abs(gb - ga)
    # (e^gb - e^ga) / (gb - ga) = e^top (1 - e^-|dg|) / |dg|, 1 as dg -> 0
    f = np.where(ad < 1e-9, 1.0, -np.expm1(-ad) / np.where(ad < 1e-9, 1.0, ad))
    return (dt * np.exp(top) * f).sum()


def sphere_exact(tris, sun, sigma, x, y, n=3000):
    """The single-scattering integral along the camera ray through (x, y).
    Sun along the view axis: the sun's path inside the convex mesh is the
    camera's (front) or the rest of the chord (behind), so the slab's closed
    forms hold with the mesh's chord L.  From the side: exp(-sigma t - sigma
    d(t)) integrated with log-linear pieces between nodes spaced both
    uniformly and geometrically from the entry (the light a thick medium
    scatters lies within a few mean free paths of it), d(t) from the mesh's
    own faces; returned with the same at half the nodes, to show it converged."""
    ztop, L = chord(tris, x, y)
    if sun == "front":
        return 0.5 * -math.expm1(-2 * sigma * L), None
    if sun == "behind":
        return sigma * L * math.exp(-sigma * L), None

    def at(n):
        t = np.unique(np.concatenate([np.linspace(0, L, n),
                                      L * np.geomspace(1e-9, 1.0, n)]))
        p = np.stack([np.full_like(t, x), np.full_like(t, y), ztop - t], axis=1)
        d = convex_exit(tris, p, np.array([1.0, 0.0, 0.0]))
        return sigma * exp_quadrature(-sigma * t - sigma * d, t)
    return at(n), at(n // 2)


@pytest.mark.parametrize("sun", ["front", "behind", "side"])
def test_sphere_single_scattering_against_quadrature(sun):
    """A UV sphere of radius 1 (the same 24 x 12 mesh in the quadrature) seen
    from z = 1.25 (face crossings at distances ~0.25: see SLAB_D), at steps
    up to its size and cell optical depths 1e-4 to 1e3."""
    mesh = relib.uv_sphere_mesh(radius=1.0)
    tris = mesh_arrays(mesh)
    w = h = 4
    ortho = 1.4
    xs, ys = pixel_xy(w, h, ortho)
    for step in (0.01, 0.13, 0.7, 2.0):
        for tau in CELL_TAUS:
            sigma = tau / step
            r = relib.render(medium_scene(mesh, relib.translate(0, 0, 0), sigma, step, sun,
                                          w=w, h=h, ortho=ortho, cam_z=1.25))
            got = r.rgba[..., 0].astype(np.float64)
            ref = [[sphere_exact(tris, sun, sigma, xs[j, i], ys[j, i]) for i in range(w)]
                   for j in range(h)]
            want = np.array([[v for v, _ in row] for row in ref])
            if sun == "side":
                half = np.array([[v for _, v in row] for row in ref])
                assert np.allclose(want, half, rtol=1e-3, atol=ABS_TOL), "quadrature converged"
            tol = np.full((h, w), REL_TOL)
            if sun == "side":
                ell = np.array([[skin_length(tris, sigma, xs[j, i], ys[j, i]) for i in range(w)]
                                for j in range(h)])
                tol[ell < FLOAT_SKIN] = FLOAT_SKIN_TOL
            err = np.abs(got - want)
            bad = err > tol * np.abs(want) + ABS_TOL
            assert not bad.any(), (f"sphere lit from {sun}, step {step}, cell optical depth "
                                   f"{tau}: got {got[bad][:3]}, exact {want[bad][:3]}")


# Lit from the side, the light a dense sphere scatters toward the camera
# comes from a skin under its lit faces whose depth is the e-folding length
# of sigma (t + d(t)), d the sun's path (skin_length).  A sample's position
# is float (relative to the world origin, as the ray tracer's rays are): at
# 1 BU it is rounded by up to 6e-8, which moves it within the skin and
# changes its light by up to 6e-8 / skin.  Past FLOAT_SKIN (a skin of ~160
# roundings) that exceeds the 1 % goal; of the cases below only the densest
# at the finest step is there (sigma 1e5, skin 1e-6: 1.3 % measured), and it
# is held to FLOAT_SKIN_TOL.  docs/clouds.md, "Precision".
FLOAT_SKIN = 1e-5
FLOAT_SKIN_TOL = 0.05


def skin_length(tris, sigma, x, y, depth=1e-4):
    """1 / (sigma (1 + d'(0))): the depth over which the light scattered at
    the vertical camera ray's entry through (x, y) falls by e, d' the rate at
    which the sun's path grows with depth (from the mesh's faces)."""
    ztop, _ = chord(tris, x, y)
    p = np.array([[x, y, ztop - 1e-12], [x, y, ztop - depth]])
    d = convex_exit(tris, p, np.array([1.0, 0.0, 0.0]))
    return 1.0 / (sigma * (1.0 + max((d[1] - d[0]) / depth, 0.0)))
