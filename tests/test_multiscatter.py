# SPDX-License-Identifier: GPL-2.0-or-later
"""Multiple scattering by octaves (issue 20, part 2; cloud_ms.h): the
material setting scattering = OCTAVES sums N single-scattering terms, octave
i with the shadow's optical depth times a^i, weight b^i and phase asymmetry
c^i g (Wrenninge et al. 2013).

Checked: SINGLE (the default) and a one-octave sum are single scattering
bit for bit, on every lamp path (constant, cached, marched, local lamps,
overlapping clouds); albedo 0 gives single scattering's image exactly; more
octaves never lose light; and on a slab lit from the front the render is the
octave sum's closed form
    sum_i b^i p(c^i g) c E sigma / (sigma + a^i sigma_s) (1 - exp(-(sigma + a^i sigma_s) L))
(test_thick_media's front case with sigma_s scaled by a^i), within 1 %.
The octave method does not conserve energy (docs/clouds.md, "Multiple
scattering"), so no slab's reflected plus transmitted light is asserted to
be its incident light; what it promises is tested instead."""
import math
import os

import numpy as np
import pytest

import relib
import test_clouds as tc
import test_light_cache as tlc
import test_thick_media as ttm

OCT = {"scattering": "OCTAVES"}
HG = {"phase": "HENYEY_GREENSTEIN", "asymmetry": 0.8}


def with_material(s, **mat):
    s = relib.variant(s)
    for m in s["materials"]:
        if m.get("type") == "CLOUD":
            m.update(mat)
    return s


def cloud(w=32, h=24, **settings):
    return tlc.noisy_cloud(w=w, h=h, **settings)


def two_lamps(s):
    s = relib.variant(s)
    s["lamps"].append(dict(tlc.BULB))
    return s


def overlapping(s):
    """A second, smaller cloud object inside the first (two open slots)."""
    s = relib.variant(s)
    o = dict(s["objects"][0])
    o["name"] = "Inner"
    o["matrix"] = relib.translate(0.3, 0, 0.2, 0.6)
    s["objects"].append(o)
    return s


CASES = {
    "marched": lambda: cloud(),
    "marched_hg": lambda: with_material(cloud(), **HG),
    "cached": lambda: tlc.cached(with_material(cloud(), **HG), 24),
    "unshadowed_sun": lambda: with_material(cloud(), receive_shadow=False, **HG),
    "local_lamps": lambda: two_lamps(with_material(cloud(), **HG)),
    "local_lamps_cached": lambda: tlc.cached(two_lamps(cloud()), 24),
    "overlap": lambda: overlapping(with_material(cloud(), **HG)),
}


def same_bits(a, b):
    for name in a.passes:
        assert np.array_equal(a.passes[name].view(np.uint32), b.passes[name].view(np.uint32)), name


@pytest.mark.parametrize("case", sorted(CASES))
def test_single_and_one_octave_are_single_scattering_bit_for_bit(case):
    s = CASES[case]()
    base = relib.render(s)
    assert base.stats["ms_octave_terms"] == 0
    same_bits(relib.render(with_material(s, scattering="SINGLE")), base)
    one = relib.render(with_material(s, ms_octaves=1, **OCT))
    same_bits(one, base)
    assert one.stats["ms_octave_terms"] == 0
    # and the octaves do change this image (the test can fail)
    many = relib.render(with_material(s, ms_octaves=4, **OCT))
    assert many.rgba[..., :3].sum() > base.rgba[..., :3].sum() * 1.01


def test_albedo_zero_is_single_scattering_exactly():
    """A black medium (its emission and ambient light are albedo times too,
    march formula L_s = c (...)) scatters nothing in any octave: every pass
    is single scattering's bit for bit; and a channel of albedo 0 in a
    coloured medium stays single scattering's while the others gain."""
    s = with_material(cloud(), color=[0, 0, 0], emit=0.5, emission=2.0, **HG)
    base = relib.render(s)
    assert base.rgba[..., 3].sum() > 0  # the medium is there
    for octaves in (2, 8, 16):
        same_bits(relib.render(with_material(s, ms_octaves=octaves, **OCT)), base)
    s = with_material(cloud(), color=[0.9, 0, 0.6], **HG)
    base = relib.render(s)
    r = relib.render(with_material(s, ms_octaves=8, **OCT))
    assert np.array_equal(r.rgba[..., 1].view(np.uint32), base.rgba[..., 1].view(np.uint32))
    assert r.rgba[..., 0].sum() > 1.05 * base.rgba[..., 0].sum()


@pytest.mark.parametrize("case", ["marched", "marched_hg", "cached", "local_lamps"])
def test_more_octaves_never_lose_light(case):
    s = CASES[case]()
    sums, terms = [], []
    for n in (1, 2, 3, 4, 6, 8, 12, 16):
        r = relib.render(with_material(s, ms_octaves=n, **OCT))
        tc.all_finite(r)
        sums.append(float(r.rgba[..., :3].astype(np.float64).sum()))
        terms.append(r.stats["ms_octave_terms"])
        # no pixel darker than with one octave less (each term adds light)
        if n > 1:
            assert (r.rgba[..., :3] >= prev[..., :3] * (1 - 1e-6) - 1e-7).all(), n
        prev = r.rgba
    assert all(b >= a for a, b in zip(sums, sums[1:])), sums
    assert sums[-1] > 1.05 * sums[0], sums
    # the counter: lamp lights x (octaves - 1), proportional to n - 1
    assert terms[0] == 0 and terms[1] > 0
    assert terms[-1] == 15 * terms[1], terms


def test_alpha_is_the_camera_transmittance_whatever_the_octaves():
    s = cloud()
    base = relib.render(s)
    r = relib.render(with_material(s, ms_octaves=8, **OCT))
    same = base.rgba[..., 3].view(np.uint32) == r.rgba[..., 3].view(np.uint32)
    assert same.all()


def octave_slab_exact(sigma, L, n, a, b, c, phase_of_g):
    """The front-lit slab's pixel (test_thick_media.slab_exact 'front') summed
    over octaves: shadow extinction a^i sigma, weight b^i, phase p(c^i g)."""
    v = 0.0
    for i in range(n):
        ss = sigma * a ** i
        v += b ** i * phase_of_g(c ** i) * sigma / (sigma + ss) * -math.expm1(-(sigma + ss) * L)
    return v


def hg_back(g):
    """Henyey-Greenstein (mean 1) at cos = -1: the front-lit slab's backscatter."""
    return (1 - g * g) / (1 + g) ** 3


@pytest.mark.parametrize("phase", ["iso", "hg"])
@pytest.mark.parametrize("abc", [(0.5, 0.5, 0.5), (0.25, 0.2, 0.7), (0.8, 0.8, 0.3)])
def test_front_lit_slab_is_the_octave_sums_closed_form(phase, abc):
    a, b, c = abc
    n = 8
    L = ttm.SLAB_D
    for tau in (0.5, 4.0, 30.0):
        sigma = tau / L
        step = L / 40
        mat = dict(OCT, ms_octaves=n, ms_attenuation=a, ms_contribution=b, ms_eccentricity=c)
        if phase == "hg":
            mat.update(HG)
        s = ttm.medium_scene(relib.cube_mesh(), ttm.slab_matrix(), sigma, step, "front", **mat)
        r = relib.render(s)
        got = r.rgba[..., 0].astype(np.float64)
        g = 0.8 if phase == "hg" else 0.0
        ph = (lambda k: hg_back(g * k)) if phase == "hg" else (lambda k: 1.0)
        want = octave_slab_exact(sigma, L, n, a, b, c, ph)
        single = octave_slab_exact(sigma, L, 1, a, b, c, ph)
        assert want > 1.1 * single  # the octaves matter here
        ttm.check(got, np.full_like(got, want), f"octave slab tau {tau} abc {abc} {phase}")


def test_cached_octaves_follow_the_marched_ones():
    """The light cache's factors (tau and S apart) give each octave its own
    exp(-a^i tau): the cached image is as close to the marched one with
    octaves as without (the cache's own interpolation error)."""
    s = with_material(cloud(w=48, h=36), **HG)
    ms = with_material(s, ms_octaves=8, **OCT)
    e_single = tlc.rel_rmse(relib.render(tlc.cached(s, 48)), relib.render(s))
    e_ms = tlc.rel_rmse(relib.render(tlc.cached(ms, 48)), relib.render(ms))
    assert e_ms < max(1.5 * e_single, 0.02), (e_single, e_ms)


# ---------------------------------------------------------------- PATHS
# Multiple scattering by random walks from the nodes of a radiance grid
# (light_cache_ms.c): L_ms(x, w) projected on spherical harmonics per node,
# in-scattered at camera samples.  The node estimator is read through
# RE_render_ms_radiance (its SH coefficients at a point).

PATHS = {"scattering": "PATHS"}
FOUR_PI = 4.0 * math.pi


def paths(s, walks=64, res=12, order=1, lc_res=32):
    """s with scattering PATHS on the light cache (its radiance grid small:
    tests run in seconds)."""
    s = with_material(s, **PATHS)
    return tlc.cached(s, lc_res, ms_walks=walks, ms_resolution=res, ms_order=order)


def ms_coefs(r, pts):
    """The radiance grid's coefficients at pts (n x 3) of render r: (n, nc, 3)."""
    import ctypes
    lib = ctypes.CDLL(relib.LIB)
    fn = lib.RE_render_ms_radiance
    fn.restype = ctypes.c_int
    fn.argtypes = [ctypes.c_void_p, ctypes.POINTER(ctypes.c_float), ctypes.POINTER(ctypes.c_float)]
    P = ctypes.POINTER(ctypes.c_float)
    out, nc = np.zeros((len(pts), 75), np.float32), 0  # room for order 4: 25 x RGB
    for i, p in enumerate(np.asarray(pts, np.float32)):
        p = np.ascontiguousarray(p)
        nc = fn(r, p.ctypes.data_as(P), out[i].ctypes.data_as(P))
    return out[:, :3 * max(nc, 1)].reshape(len(pts), max(nc, 1), 3), nc


def lc_shadow(r, lamp, pts):
    import ctypes
    lib = ctypes.CDLL(relib.LIB)
    fn = lib.RE_render_light_cache_lookup
    fn.restype = ctypes.c_int
    P = ctypes.POINTER(ctypes.c_float)
    fn.argtypes = [ctypes.c_void_p, ctypes.c_int, P, P]
    out = np.zeros((len(pts), 3), np.float32)
    for i, p in enumerate(np.asarray(pts, np.float32)):
        p = np.ascontiguousarray(p)
        assert fn(r, lamp, p.ctypes.data_as(P), out[i].ctypes.data_as(P)) in (1, 2)
    return out


# A slab 12 x 12 x 1 of optical thickness 2: wide enough (optical half
# width 12) that the light its sides let out of the middle is 0.1-0.5 % (at
# half width 3, 1.7 %: R + T = 0.983 there is the slab's, not the walks').
SLAB_HALF, SLAB_TAU = 6.0, 2.0
SUN_DIRS = {"front": (0.0, 0.0, 1.0), "oblique": (0.6, 0.0, 0.8)}  # toward the sun
# R and T over the middle (|x|, |y| <= 1.2) of that finite slab, albedo 1,
# isotropic: a photon Monte Carlo in numpy (3e6 photons over the top face,
# tracked in 3D until they leave through any face; errors about 5e-4).
SLAB_RT = {"front": (0.5147, 0.4802), "oblique": (0.5682, 0.4304)}


def slab_scene(sun, albedo):
    m = [[SLAB_HALF, 0, 0, 0], [0, SLAB_HALF, 0, 0], [0, 0, 0.5, 0], [0, 0, 0, 1]]
    s = ttm.medium_scene(relib.cube_mesh(), m, SLAB_TAU, 0.05, "front",
                         color=[albedo] * 3)
    d = SUN_DIRS[sun]
    s["lamps"][0]["matrix"] = relib.look_at((10 * d[0], 10 * d[1], 10 * d[2]), (0, 0, 0))
    return s


def net_down_flux(r, z, mu0, de_scale=1.0):
    """The net downward flux at height z, averaged over the slab's middle
    (|x|, |y| <= 1.2: some 25 nodes, whose walks are independent): the sun's
    E mu0 T (light cache) plus the multiply scattered light's
    int L_ms(w) w_z dw = sqrt(4 pi / 3) c_10 (w: where the light comes from;
    Y_10 = sqrt(3 / 4 pi) z)."""
    u = np.linspace(-1.2, 1.2, 9)
    pts = [(x, y, z) for x in u for y in u]
    c, nc = ms_coefs(r, pts)
    assert nc == 4
    direct = ttm.E_SUN * mu0 * (lc_shadow(r, 0, pts) ** de_scale).mean(axis=0)
    return direct + math.sqrt(FOUR_PI / 3.0) * c[:, 2].mean(axis=0), direct


@pytest.mark.parametrize("sun", sorted(SUN_DIRS))
def test_paths_white_slab_reflects_plus_transmits_its_incident_light(sun):
    """Albedo 1: the net flux above the slab (incident minus reflected) is
    the net flux below it (transmitted, direct and diffuse), i.e. R + T = 1:
    the walks lose no energy.  Within 1 % (the issue's bound; measured
    0.2-0.7 % over walks 512-1024, grid 14-16, light cache 48-64; the
    finite slab's own R + T is 0.995 front, 0.999 oblique).  Main before
    session 11 measured 0.976 here: the light cache's line through the
    slab's middle dropped the bottom face's crossing on the face diagonal
    and left a hole in the extinction (lc_line_intervals).  R is the finite
    slab's photon Monte Carlo's (SLAB_RT) within 3 %.  With albedo 0.5 the
    slab absorbs (the balance fails: the test can fail)."""
    mu0 = SUN_DIRS[sun][2]
    top, bottom = 0.5 + 0.2, -0.5 - 0.2  # clamped to the grid's outer nodes
    for albedo in (1.0, 0.5):
        s = paths(slab_scene(sun, albedo), walks=512, res=14, lc_res=48)
        s = relib.variant(s, settings=dict(s["settings"], resolution_x=2, resolution_y=2))
        r = relib.render(s, probe=lambda h: (net_down_flux(h, top, mu0),
                                             net_down_flux(h, bottom, mu0)))
        (f_top, d_top), (f_bot, d_bot) = r.probe
        E = ttm.E_SUN * mu0
        R, T = 1.0 - f_top[0] / E, f_bot[0] / E
        assert np.allclose(d_top, E, rtol=1e-3)  # above: unshadowed
        # below: the sun's beam through optical depth 2 / mu0, exactly
        assert abs(d_bot[0] / E - math.exp(-SLAB_TAU / mu0)) < 1e-4, d_bot[0] / E
        assert 0.1 < R < 0.6  # reflects
        if albedo == 1.0:
            assert d_bot[0] < 0.5 * T * E  # transmits mostly diffuse light
            assert abs(R + T - 1.0) < 0.01, (sun, R, T)
            assert abs(R - SLAB_RT[sun][0]) < 0.03 * SLAB_RT[sun][0], (sun, R)
        else:
            assert R + T < 0.9, (sun, R, T)


def test_paths_delta_eddington_white_slab_reflects_plus_transmits():
    """Henyey-Greenstein g 0.8, albedo 1: the walks run in the
    delta-Eddington medium (sigma' = (1 - g^2) sigma, g' = g / (1 + g)) and
    the forward fraction's light is the sun's beam through it, E mu0 T^(1 -
    g^2) (T = exp(-tau), the slab has no surfaces).  Its net flux below
    equals the net flux above (R + T = 1) within 1 %: measured 0.996-1.003
    (walks 512-1024, grid 14-16; on the 6 x 6 slab before session 11, 0.964:
    the scaled medium's mean free path 1.4 let light out through its sides);
    counted with the cache's T instead of the scaled medium's, a third of the
    energy is missing (the split's direct term matters: the test can fail);
    albedo 0.5 absorbs."""
    mu0, scale = SUN_DIRS["front"][2], 1.0 - 0.8 ** 2
    top, bottom = 0.5 + 0.2, -0.5 - 0.2
    E = ttm.E_SUN * mu0
    for albedo in (1.0, 0.5):
        s = paths(with_material(slab_scene("front", albedo), **HG), walks=512, res=14, lc_res=48)
        s = relib.variant(s, settings=dict(s["settings"], resolution_x=2, resolution_y=2))
        sc = 1.0 - 0.64 * albedo
        r = relib.render(s, probe=lambda h: [net_down_flux(h, z, mu0, k)[0][0]
                                             for z in (top, bottom) for k in (sc, 1.0)])
        f_top, f_top_cache, f_bot, f_bot_cache = r.probe
        R, T = 1.0 - f_top / E, f_bot / E
        assert abs(f_top - f_top_cache) < 1e-3 * E  # above: unshadowed either way
        assert 0.01 < R < 0.5
        if albedo == 1.0:
            assert abs(R + T - 1.0) < 0.01, (R, T)
            assert R + f_bot_cache / E < 0.8
        else:
            assert R + T < 0.85, (R, T)


def test_paths_albedo_zero_is_single_scattering_exactly():
    """A channel of albedo 0 scatters nothing more: PATHS leaves it single
    scattering's bit for bit while the others gain; a black medium's
    radiance grid is exactly 0."""
    s = tlc.cached(with_material(cloud(), color=[0.9, 0, 0.6], **HG), 32)
    base = relib.render(s)
    r = relib.render(paths(s))
    assert r.stats["ms_nodes"] > 0 and r.stats["ms_lookups"] > 0
    assert np.array_equal(r.rgba[..., 1].view(np.uint32), base.rgba[..., 1].view(np.uint32))
    assert r.rgba[..., 0].sum() > 1.05 * base.rgba[..., 0].sum()
    assert np.array_equal(r.rgba[..., 3].view(np.uint32), base.rgba[..., 3].view(np.uint32))
    pts = np.random.default_rng(2).uniform(-1, 1, (50, 3))
    black = relib.render(paths(with_material(s, color=[0, 0, 0])),
                         probe=lambda h: ms_coefs(h, pts)[0])
    assert black.stats["ms_vertices"] > 0 and not black.probe.any()


def test_paths_more_walks_converge():
    """The node estimator's error against a 4096-walk reference falls like
    1 / sqrt(walks) (log-log slope about -1/2)."""
    pts = np.random.default_rng(3).uniform(-0.8, 0.8, (200, 3))
    s = with_material(cloud(w=4, h=4), **HG)

    def coefs(walks):
        r = relib.render(paths(s, walks=walks, res=6, order=2), probe=lambda h: ms_coefs(h, pts))
        assert r.stats["ms_walks"] == walks * r.stats["ms_nodes"]
        return r.probe[0].astype(np.float64)

    ref = coefs(4096)
    assert np.abs(ref).max() > 0
    ns = [16, 64, 256]
    errs = [float(np.sqrt(np.mean((coefs(n) - ref) ** 2))) for n in ns]
    slope = np.polyfit(np.log(ns), np.log(errs), 1)[0]
    assert -0.75 < slope < -0.35, (errs, slope)


def test_paths_independent_of_threads_and_single_unchanged():
    """Walks are seeded per node: 1 and 2 threads give the same bits; the
    material's SINGLE ignores the grid settings."""
    s = paths(cloud(), walks=16, res=8)
    a = relib.render(relib.variant(s, settings=dict(s["settings"], threads=1)))
    b = relib.render(relib.variant(s, settings=dict(s["settings"], threads=2)))
    same_bits(a, b)
    single = with_material(s, scattering="SINGLE")
    base = relib.render(tlc.cached(cloud(), 32))
    r = relib.render(single)
    same_bits(r, base)
    assert r.stats["ms_nodes"] == 0 and r.stats["ms_lookups"] == 0


def test_paths_needs_the_light_cache():
    s = with_material(cloud(), **PATHS)
    r = relib.render(s)
    same_bits(r, relib.render(cloud()))
    assert any("light cache" in w for w in r.warnings), r.warnings


def test_paths_orders_3_and_4_extend_order_2():
    """Orders 3 and 4 hold 16 and 25 coefficients per channel; their first 9
    are order 2's bit for bit (the same walks, the same basis), the new
    bands carry light (a cloud lit from one side is not band-limited to
    order 2), and an isotropic medium's picture ignores bands above 0 (its
    zonal factors are 0): order 3's is order 1's bit for bit."""
    pts = np.random.default_rng(5).uniform(-0.8, 0.8, (60, 3))
    s = with_material(cloud(w=8, h=6), **HG)
    got = {}
    for order in (2, 3, 4):
        r = relib.render(paths(s, walks=32, res=8, order=order), probe=lambda h: ms_coefs(h, pts))
        got[order] = r.probe
    assert [got[o][1] for o in (2, 3, 4)] == [9, 16, 25]
    for o in (3, 4):
        assert np.array_equal(got[o][0][:, :9].view(np.uint32), got[2][0].view(np.uint32)), o
    assert np.abs(got[4][0][:, 9:]).max() > 0.01 * np.abs(got[4][0][:, 0]).max()
    iso = cloud(w=8, h=6)
    same_bits(relib.render(paths(iso, walks=16, res=8, order=3)),
              relib.render(paths(iso, walks=16, res=8, order=1)))


def test_paths_order_0_of_an_isotropic_medium_is_band_0():
    """Order 0 holds per node the camera's phase lobe int p(w . v) / 4 pi
    L_ms(x, w) dw, by walks whose first direction is drawn from the phase
    around the node's view; for an isotropic medium that is uniform, the
    walks are order 1's, and the lobe is band 0: c_00 Y_00 (Y_00 =
    sqrt(1 / 4 pi)), the picture order 1's to rounding."""
    pts = np.random.default_rng(6).uniform(-0.8, 0.8, (60, 3))
    s = cloud(w=8, h=6)
    r0 = relib.render(paths(s, walks=32, res=8, order=0), probe=lambda h: ms_coefs(h, pts))
    r1 = relib.render(paths(s, walks=32, res=8, order=1), probe=lambda h: ms_coefs(h, pts))
    (c0, nc0), (c1, nc1) = r0.probe, r1.probe
    assert (nc0, nc1) == (1, 4)
    assert np.abs(c0).max() > 0
    assert np.allclose(c0[:, 0], c1[:, 0] * math.sqrt(1.0 / FOUR_PI), rtol=1e-5, atol=1e-9)
    assert np.allclose(r0.rgba, r1.rgba, rtol=1e-5, atol=1e-7)


def test_paths_order_0_samples_the_lobe_that_order_2_holds_for_rayleigh():
    """Rayleigh's phase 3/4 (1 + cos^2) is band-limited to l = 2 (k = 1, 0,
    1/10), so order 2's camera lobe is exact; order 0 samples the same lobe
    with the same walks (uniform directions weighted by p, no split for
    Rayleigh): under an orthographic camera (one view at every node and
    sample) the two pictures agree to rounding.  Order 1, which drops band
    2, does not (the test can fail)."""
    s = with_material(cloud(w=12, h=9), phase="RAYLEIGH")
    s["camera"] = {"matrix": relib.look_at((0, -9, 3), (0, 0, 0)), "type": "ORTHO",
                   "ortho_scale": 4.0, "clip_end": 1000}
    img = {o: relib.render(paths(s, walks=32, res=8, order=o)).rgba for o in (0, 1, 2)}
    single = relib.render(tlc.cached(s, 32)).rgba
    assert (img[0] - single)[..., :3].mean() > 0.1 * single[..., :3].mean()
    assert np.allclose(img[0], img[2], rtol=2e-5, atol=1e-7)
    assert not np.allclose(img[1], img[2], rtol=1e-3, atol=1e-5)


def test_paths_order_0_rebuilds_the_grid_when_the_camera_moves():
    """Order 0's grid holds the camera's lobe for this view: an
    RE_LightCacheStore keeps it while the camera stays and builds it again
    when the camera moves (the light cache's key holds the camera then):
    the picture is a fresh render's either way; order 1 keeps its cache
    (the camera is not in its key)."""
    import ctypes
    lib = tlc._lib()
    capi = relib.capi()
    for order, reused_after_move in ((0, 0), (1, 1)):
        s = paths(with_material(cloud(w=12, h=9), **HG), walks=16, res=6, order=order)
        path = relib.write_json(s)
        sp = ctypes.c_void_p()
        err = ctypes.create_string_buffer(1024)
        assert lib.RE_scenefile_read(path.encode(), ctypes.byref(sp), err, len(err)) == 0
        store = lib.RE_light_cache_store_new()

        def frame(st):
            r = lib.RE_render_new(sp, ctypes.byref(capi.RenderOptions(store=st)))
            assert r and lib.RE_render_frame(r, None) == 0
            stats = capi.Stats()
            lib.RE_render_stats(r, ctypes.byref(stats))
            img = np.ctypeslib.as_array(lib.RE_render_pass(r, b"Combined", None),
                                        shape=(9, 12, 4)).copy()
            lib.RE_render_free(r)
            return stats.as_dict(), img

        try:
            assert frame(store)[0]["light_cache_reused"] == 0
            assert frame(store)[0]["light_cache_reused"] == 1
            m = relib.look_at((2, -9, 4), (0, 0, 0))
            a = (ctypes.c_float * 16)(*[x for row in m for x in row])
            assert lib.RE_scene_set_floatv(sp, 1, 0, b"matrix", a, 16) == 0
            st, img = frame(store)
            assert st["light_cache_reused"] == reused_after_move, order
            assert np.array_equal(img, frame(None)[1]), order
        finally:
            lib.RE_light_cache_store_free(store)
            lib.RE_scene_free(sp)
            os.unlink(path)
