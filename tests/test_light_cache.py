# SPDX-License-Identifier: GPL-2.0-or-later
"""The light cache (issue 8): cloud samples read lamp shadows from a world-
space grid.  Checked against direct shadow marching (error falling with the
resolution), for sun (sweep), point and soft lamps, surfaces casting shafts;
no flicker when only the camera moves; memory bound; thread invariance."""
import ctypes
import json
import os
import re
import subprocess

import numpy as np
import pytest

import relib
import test_clouds as tc


BULB = {"name": "Bulb", "type": "LOCAL", "energy": 8.0, "distance": 5.0, "use_shadow": True,
        "matrix": relib.translate(3, -2, 3)}
INSIDE = {"name": "Inside", "type": "LOCAL", "energy": 2.0, "use_shadow": True,
          "matrix": relib.translate(0.2, 0.1, 0.3)}


def noisy_cloud(w=64, h=48, **settings):
    s = tc.textured(tc.cloud_scene(w=w, h=h, size=2.0, density=2.0, sun=2.0, step=0.1,
                                   shad_step=0.05, ortho=False),
                    tex={"name": "N", "type": "CLOUDS", "noise_scale": 0.5, "noise_depth": 2})
    s["camera"] = {"matrix": relib.look_at((0, -9, 3), (0, 0, 0)), "lens": 35}
    s["lamps"][0]["matrix"] = relib.look_at((5, 3, 8), (0, 0, 0))
    s["settings"].update(settings)
    return s


def cached(s, res=48, **more):
    return relib.variant(s, settings=dict({"use_light_cache": True,
                                           "light_cache_resolution": res}, **more))


def rel_rmse(a, ref):
    return float(np.sqrt(np.mean((a.rgba - ref.rgba) ** 2)) / ref.rgba[..., :3].mean())


def map_bytes(st, sch, ndir=1):
    """The cache's bytes when a sun's maps hold its shadows: the (smallest)
    grid's sigma, the texel table (a start per texel, and one more a map)
    and per depth node its depth, tau and sch channels of S."""
    return (4 * st["light_cache_nodes"] + 4 * (st["light_cache_texels"] + ndir)
            + 4 * (2 + sch) * st["light_cache_texel_nodes"])


def test_off_by_default():
    st = relib.render(noisy_cloud(w=16, h=12)).stats
    assert st["light_cache_nodes"] == st["light_cache_lookups"] == 0
    assert st["shadow_march_samples"] > 0


def test_sun_cache_converges_to_direct_marching():
    s = noisy_cloud()
    ref = relib.render(s)
    errs = []
    for res in (12, 24, 48):
        r = relib.render(cached(s, res))
        st = r.stats
        assert st["light_cache_lookups"] == st["lit_samples"] > 0
        # no surfaces to test; a shadow ray (a sharp sun: one) only where a lookup's texels
        # disagree (light_cache_marched), rare even at 12
        assert st["shadow_rays"] == st["light_cache_marched"] <= 0.01 * st["lit_samples"], st
        assert (st["shadow_march_samples"] == 0) == (st["shadow_rays"] == 0), st
        # clouds alone: no S in the sun's maps, the grid only its sigma
        assert st["light_cache_bytes"] == map_bytes(st, 0), st
        assert st["light_cache_nodes"] == 64  # the smallest grid: no lamp in it, no walks
        tc.all_finite(r)
        errs.append(rel_rmse(r, ref))
    assert errs[0] > errs[1] > errs[2], errs
    assert errs[2] < 0.05, errs


def test_overlapping_clouds_in_one_cache_match_direct_marching():
    """A second cloud overlapping the first: the grid's rows enter and leave
    both (each cloud's nodes are evaluated as runs along the row, their
    extinctions summed where they overlap), and the cache converges to direct
    marching.  (Taking one cloud's extinction in the overlap instead stalls the
    error at 0.08.)"""
    s = noisy_cloud()
    s["materials"].append(dict(s["materials"][0], name="Second", density=2.0, shad_density=2.0))
    s["objects"].append({"name": "Cloud2", "mesh": s["objects"][0]["mesh"],
                         "materials": ["Second"], "matrix": relib.translate(1.5, 0.5, 0.3, 0.6)})
    ref = relib.render(s)
    # the shadow's edges blur over a cell: 0.061 / 0.048 / 0.026 here
    errs = [rel_rmse(relib.render(cached(s, res)), ref) for res in (48, 96, 192)]
    assert errs[0] > errs[1] > errs[2], errs
    assert errs[2] < 0.04, errs
    # the second cloud's shadow is in the cache: without its shadow the image is brighter
    light = relib.variant(s)
    light["materials"][1] = dict(light["materials"][1], shad_density=0.0)
    a, b = relib.render(cached(s)), relib.render(cached(light))
    assert a.passes["Cloud"][..., 0].sum() < 0.97 * b.passes["Cloud"][..., 0].sum()


def test_no_flicker_when_only_the_camera_moves():
    """The grid is fixed in world space: two camera positions give the same
    cached lighting at the same world points."""
    lib = ctypes.CDLL(relib.LIB)
    fn = lib.RE_render_light_cache_lookup
    fn.restype = ctypes.c_int
    fn.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.POINTER(ctypes.c_float),
                   ctypes.POINTER(ctypes.c_float)]
    pts = np.random.default_rng(1).uniform(-2, 2, (300, 3)).astype(np.float32)

    def probe(r):
        out = np.zeros((len(pts), 3), np.float32)
        for i, p in enumerate(pts):
            assert fn(r, 0, p.ctypes.data_as(ctypes.POINTER(ctypes.c_float)),
                      out[i].ctypes.data_as(ctypes.POINTER(ctypes.c_float))) in (1, 2)
        return out

    a = cached(noisy_cloud(w=16, h=12))
    b = relib.variant(a)
    b["camera"]["matrix"] = relib.look_at((7, 5, -2), (0.5, 0, 0))
    va = relib.render(a, probe=probe).probe
    vb = relib.render(b, probe=probe).probe
    assert np.array_equal(va, vb)
    assert va.min() < 0.5 < va.max()  # the points see real shadows


def test_surfaces_cast_shafts_into_cached_clouds():
    s = noisy_cloud()
    s["materials"].append({"name": "Blocker", "color": [1, 1, 1]})
    s["meshes"].append(relib.quad_mesh("Blocker", 0.7))
    s["objects"].append({"name": "Blocker", "mesh": "Blocker", "materials": ["Blocker"],
                         "matrix": relib.translate(1.5, 1.0, 4.0)})
    ref, r = relib.render(s), relib.render(cached(s))
    assert r.stats["shadow_rays"] > 0  # the grid's rays toward the sun meet the blocker
    no_blocker = relib.render(cached(relib.variant(s, objects=s["objects"][:1])))
    assert r.passes["Cloud"][..., 0].sum() < 0.97 * no_blocker.passes["Cloud"][..., 0].sum()
    # the shaft's edges blur over a cell: about 8% relative RMSE at 48 nodes
    assert rel_rmse(r, ref) < 0.10


def test_coloured_shadow_keeps_rgb_and_matches_direct_marching():
    """A ZTransp green glass over a TraShadow cloud tints the cached shadow:
    the cache keeps three channels there, and agrees with direct marching."""
    s = noisy_cloud()
    s["materials"][0]["transparent_shadow"] = True
    s["materials"].append({"name": "Glass", "color": [0.2, 1.0, 0.2], "ztransp": True,
                           "alpha": 0.5})
    s["meshes"].append(relib.quad_mesh("Glass", 3.0))  # over the whole cloud
    s["objects"].append({"name": "Glass", "mesh": "Glass", "materials": ["Glass"],
                         "matrix": relib.translate(1.5, 1.0, 4.0)})
    ref, r = relib.render(s), relib.render(cached(s))
    # per depth node: its depth, the optical depth and the surfaces' RGB factor
    assert r.stats["light_cache_bytes"] == map_bytes(r.stats, 3)
    assert rel_rmse(r, ref) < 0.10
    grey = relib.render(cached(relib.variant(s, objects=s["objects"][:1])))
    assert grey.stats["light_cache_bytes"] == map_bytes(grey.stats, 0)

    def green_over_red(x):
        return float(x.passes["Cloud"][..., 1].sum() / x.passes["Cloud"][..., 0].sum())
    # glass transmits R 0.1, G 0.5 (5x); ambient light is untinted
    assert green_over_red(r) > 2 * green_over_red(grey)


def with_blockers(s, spots, size=0.3):
    """Opaque quads of half size `size` at the given points (caster bounds)."""
    s = relib.variant(s)
    s["materials"].append({"name": "Blocker", "color": [1, 1, 1]})
    s["meshes"].append(relib.quad_mesh("Blocker", size))
    for i, (x, y, z) in enumerate(spots):
        s["objects"].append({"name": f"Blocker{i}", "mesh": "Blocker", "materials": ["Blocker"],
                             "matrix": relib.translate(x, y, z)})
    return s


def test_sweep_traces_only_segments_near_casters():
    """A floor under the cloud overlaps the bottom of the clouds' box only: the
    sun's maps trace a surface ray from each texel's first node and for the
    depth segments near the floor, not for every depth node (the build's
    rays are counted in shadow_rays, its nodes before simplification in
    light_cache_steps), and the image is the one of direct marching to the
    shafts' tolerance."""
    s = with_blockers(noisy_cloud(w=32, h=24), [(0.0, 0.0, -2.0)], size=4.0)
    r = relib.render(cached(s, 48))
    st = r.stats
    # the floor's own shading casts at most one ray per pixel (sharp sun)
    assert st["shadow_rays"] < 0.25 * st["light_cache_steps"], st
    assert st["shadow_rays"] < 2 * st["light_cache_texels"] + 32 * 24, st
    assert rel_rmse(r, relib.render(s)) < 0.10


@pytest.mark.parametrize("lamp", [None, BULB], ids=["sun", "point"])
def test_many_casters_trace_every_segment(lamp):
    """More casters than the sweeps keep bounds for (LC_MAX_CASTER_BOXES, 16):
    every segment traces its ray, and the shafts still match direct marching."""
    spots = [(-1.5 + 0.75 * (i % 5), -1.0 + 0.7 * (i // 5), 1.0) for i in range(17)]  # inside
    s = with_blockers(noisy_cloud(w=32, h=24), spots, size=0.2)
    if lamp:
        s["lamps"] = [lamp]
    r = relib.render(cached(s, 48))
    assert r.stats["shadow_rays"] > 0.5 * r.stats["light_cache_nodes"], r.stats
    assert rel_rmse(r, relib.render(s)) < 0.10


@pytest.mark.parametrize("lamp, falls", [
    (BULB, 0.65),
    (INSIDE, 0.65),
    # at the grid's centre: on a node at 24 and 48 (it belongs to no face)
    ({"name": "Centre", "type": "LOCAL", "energy": 2.0, "use_shadow": True,
      "matrix": relib.translate(0, 0, 0)}, 0.65),
    # a sharp Spot's maps (5 texels a grid cell) reach the floor a sharp sun's
    # meet at 96 (the march's own ShadStep sampling) by 48: 0.0064, 0.0011,
    # 0.00079, 0.00084 at 12, 24, 48, 96 (4 texels a cell: 0.0072, 0.0014,
    # 0.00084, 0.00084)
    ({"name": "Spot", "type": "SPOT", "energy": 8.0, "distance": 8.0, "use_shadow": True,
      "spot_size": 1.2, "matrix": relib.look_at((1, -1, 5), (0, 0, 0))}, 0.75),
    # 3 x 3 samples on the area, the cache's Hammersley points against the
    # march's: the error levels off at that sampling difference (0.047 at 96);
    # the soft sun's likewise (its maps: 0.090, 0.019, 0.016, 0.016 at 12, 24,
    # 48, 96; a sharp sun's 0.016, 0.0027, 0.0010, 0.0008)
    ({"name": "SoftArea", "type": "AREA", "energy": 4.0, "distance": 8.0, "use_shadow": True,
      "size": 1.0, "shadow_ray_samples": 3, "matrix": relib.look_at((2, -2, 4), (0, 0, 0))}, 0.8),
    ({"name": "SoftSun", "type": "SUN", "energy": 2.0, "use_shadow": True, "shadow_soft_size": 0.3,
      "shadow_ray_samples": 3, "shadow_ray_sample_method": "CONSTANT_QMC",
      "matrix": relib.look_at((5, 3, 8), (0, 0, 0))}, 0.85),
], ids=lambda v: v["name"] if isinstance(v, dict) else str(v))
def test_other_lamps_match_direct_marching(lamp, falls):
    """Error against direct marching falls about linearly with the resolution
    (measured for the point lamp outside the grid 0.35, 0.15, 0.074, 0.038 at
    12, 24, 48, 96 nodes; inside it 0.10, 0.032, 0.0085, 0.0022)."""
    s = noisy_cloud(w=48, h=36)
    s["lamps"] = [lamp]
    ref = relib.render(s)
    coarse, fine = relib.render(cached(s, 24)), relib.render(cached(s, 48))
    tc.all_finite(fine)
    assert fine.stats["light_cache_lookups"] > 0
    e24, e48 = rel_rmse(coarse, ref), rel_rmse(fine, ref)
    assert e48 < falls * e24 and e48 < 0.10, (e24, e48)


@pytest.mark.parametrize("lamp", [BULB, INSIDE], ids=["outside", "inside"])
def test_point_lamp_build_is_linear_in_the_nodes(lamp):
    """The sweep for a lamp at a point takes a bounded number of steps per
    node (its rays cross each plane once), so doubling the resolution costs
    8 times the steps; a march from every node would cost 16 times.  Rays
    are spaced half a cell where they leave the grid (4 a node) and closer
    toward the lamp: 9-11 steps a node measured for the lamp outside the grid,
    13 inside (each face's rays fan over up to 4 times its nodes' section)."""
    s = noisy_cloud(w=8, h=6)
    s["lamps"] = [lamp]
    st = [relib.render(cached(s, res)).stats for res in (24, 48)]
    per_node = [x["light_cache_steps"] / x["light_cache_nodes"] for x in st]
    assert all(0.5 < p < 20 for p in per_node), per_node
    growth = st[1]["light_cache_steps"] / st[0]["light_cache_steps"]
    nodes = st[1]["light_cache_nodes"] / st[0]["light_cache_nodes"]
    assert growth < 1.25 * nodes, (growth, nodes)


def test_far_point_lamp_is_as_accurate_as_a_near_one():
    """A point lamp 1e6 away (constant falloff) lights the cloud as a sun
    would: the sweep names its rays where they cross the grid, so the
    error stays that of a lamp 1e3 away (positions P + u z computed from
    the lamp lost 0.06 units to float rounding at 1e6: 0.0174 against
    0.0113)."""
    errs = []
    for dist in (1e3, 1e6):
        lamp = {"name": "Far", "type": "LOCAL", "energy": 2.0, "distance": dist,
                "use_shadow": True, "falloff_type": "CONSTANT",
                "matrix": relib.translate(0.5 * dist, 0.3 * dist, 0.8 * dist)}
        s = noisy_cloud(w=48, h=36)
        s["lamps"] = [lamp]
        r = relib.render(cached(s, 48))
        tc.all_finite(r)
        errs.append(rel_rmse(r, relib.render(s)))
    assert errs[1] < 1.15 * errs[0] and errs[1] < 0.02, errs


def test_caster_beside_the_clouds_shadows_the_point_lamp_cache():
    """An opaque quad outside the clouds' bounds, beside them, between a point
    lamp and the cloud: the sweep's rays pass it outside the grid before they
    enter, so its shadow must reach the cached nodes behind it."""
    lib = ctypes.CDLL(relib.LIB)
    fn = lib.RE_render_light_cache_lookup
    fn.restype = ctypes.c_int
    P = ctypes.POINTER(ctypes.c_float)
    fn.argtypes = [ctypes.c_void_p, ctypes.c_int, P, P]
    # the cube spans -2..2; at 24 nodes the grid reaches x = 2.09 and the
    # rays are followed to 2.43: the quad (x 2.10..2.40, z = 1) lies between
    lamp = {"name": "Bulb", "type": "LOCAL", "energy": 8.0, "use_shadow": True,
            "matrix": relib.translate(4, 0, 6)}
    s = noisy_cloud(w=8, h=6)
    s["lamps"] = [lamp]
    blocked = with_blockers(s, [(2.25, 0.0, 1.0)], size=0.15)
    # on the line from the lamp through the quad's centre, inside the cloud
    q = np.array([4 - 1.75 * 1.3, 0.0, 6 - 5 * 1.3], np.float32)

    def probe(r):
        out = np.zeros(3, np.float32)
        assert fn(r, 0, q.ctypes.data_as(P), out.ctypes.data_as(P)) in (1, 2)
        return float(out[0])

    free = relib.render(cached(s, 24), probe=probe).probe
    shadowed = relib.render(cached(blocked, 24), probe=probe).probe
    assert free > 0.2, free
    assert shadowed < 0.3 * free, (shadowed, free)


def test_memory_bound_lowers_the_resolution_with_a_warning():
    r = relib.render(cached(noisy_cloud(w=16, h=12), res=160, light_cache_max_mb=1))
    assert any("light cache" in w and "light_cache_max_mb" in w for w in r.warnings), r.warnings
    assert 0 < r.stats["light_cache_bytes"] <= 1024 * 1024


def test_memory_bound_widens_the_sun_texels_with_a_warning():
    """A sun's maps take what light_cache_max_mb leaves: a tighter bound
    widens their texels, with a warning, and the cache fits it."""
    s = noisy_cloud(w=8, h=6)
    full = relib.render(cached(s, 128))
    assert not full.warnings, full.warnings
    assert full.stats["light_cache_bytes"] > 16 * 2 ** 20
    tight = relib.render(cached(s, 128, light_cache_max_mb=8))
    assert any("sun texels" in w and "light_cache_max_mb" in w for w in tight.warnings), \
        tight.warnings
    assert tight.stats["light_cache_bytes"] <= 8 * 2 ** 20
    assert tight.stats["light_cache_texels"] < full.stats["light_cache_texels"]


def test_no_widening_warning_where_the_budget_alone_sets_the_texels():
    """A wide thin slab (demo_clouds' shape): the memory estimate of its
    finest layouts exceeds 512 MB, but the cells' budget coarsens the texels
    further than the bound would.  The texels are those of an unbounded
    cache, so there is no warning (main warned "sun texels widened" here);
    a bound that does widen them still warns."""
    s = noisy_cloud(w=8, h=6)
    for o in s["objects"]:
        for i, f in enumerate((20, 20, 0.75)):
            for r in range(3):
                o["matrix"][r][i] *= f
    free = relib.render(cached(s, 64, light_cache_max_mb=1e5))
    at512 = relib.render(cached(s, 64, light_cache_max_mb=512))
    assert at512.stats["light_cache_texels"] == free.stats["light_cache_texels"]
    assert at512.stats["light_cache_steps"] == free.stats["light_cache_steps"]
    assert not at512.warnings, at512.warnings
    tight = relib.render(cached(s, 64, light_cache_max_mb=128))
    assert tight.stats["light_cache_texels"] < free.stats["light_cache_texels"]
    assert any("sun texels widened" in w for w in tight.warnings), tight.warnings


@pytest.mark.parametrize("lamp", [INSIDE], ids=["point"])
def test_memory_bound_counts_the_sweeps_working_memory(lamp):
    """light_cache_max_mb bounds the grids as built (sigma, and an RGB grid
    and its clouds' part per lamp: 20 bytes a node) plus the sweep's working
    memory: a bound that holds the grids alone lowers the resolution."""
    s = noisy_cloud(w=8, h=6)
    if lamp:
        s["lamps"] = [lamp]
    full = relib.render(cached(s, 48))
    assert not full.warnings, full.warnings
    grids_mb = 20 * full.stats["light_cache_nodes"] / 2 ** 20
    tight = relib.render(cached(s, 48, light_cache_max_mb=grids_mb * 1.001))
    assert any("light_cache_max_mb" in w for w in tight.warnings), tight.warnings
    assert tight.stats["light_cache_nodes"] < full.stats["light_cache_nodes"]


def test_thread_and_tile_invariance_with_the_cache():
    s = cached(noisy_cloud(w=40, h=30))
    a = relib.render(relib.variant(s, settings={"threads": 1, "tile_x": 8, "tile_y": 8}))
    b = relib.render(relib.variant(s, settings={"threads": 2, "tile_x": 64, "tile_y": 64}))
    for name in a.passes:
        assert np.array_equal(a.passes[name], b.passes[name]), name


def test_no_cache_without_shadow_lamps():
    s = cached(noisy_cloud(w=16, h=12))
    s["lamps"][0]["use_shadow"] = False
    st = relib.render(s).stats
    assert st["light_cache_nodes"] == 0 and st["shadow_rays"] == 0


def _lib():
    lib = ctypes.CDLL(relib.LIB)
    P = ctypes.c_void_p
    for name, res, args in [
            ("RE_light_cache_store_new", P, []), ("RE_light_cache_store_free", None, [P]),
            ("RE_render_new", P, [P, P]), ("RE_render_frame", ctypes.c_int, [P, P]),
            ("RE_render_free", None, [P]), ("RE_scene_free", None, [P]),
            ("RE_render_stats", None, [P, P]),
            ("RE_render_pass", ctypes.POINTER(ctypes.c_float), [P, ctypes.c_char_p, P]),
            ("RE_scenefile_read", ctypes.c_int, [ctypes.c_char_p, ctypes.POINTER(P), ctypes.c_char_p, ctypes.c_int]),
            ("RE_scene_set_floatv", ctypes.c_int, [P, ctypes.c_int, ctypes.c_int, ctypes.c_char_p,
                                                   ctypes.POINTER(ctypes.c_float), ctypes.c_int])]:
        f = getattr(lib, name)
        f.restype, f.argtypes = res, args
    return lib


def test_cache_is_reused_across_frames_when_only_the_camera_moves():
    """An RE_LightCacheStore keeps the cache between frames: a camera move
    reuses it (same image as building it afresh), a lamp move rebuilds it."""
    lib = _lib()
    capi = relib.capi()
    s = cached(noisy_cloud(w=24, h=18))
    path = relib.write_json(s)
    sp = ctypes.c_void_p()
    err = ctypes.create_string_buffer(1024)
    assert lib.RE_scenefile_read(path.encode(), ctypes.byref(sp), err, len(err)) == 0, err.value
    store = lib.RE_light_cache_store_new()

    def frame(st):
        r = lib.RE_render_new(sp, ctypes.byref(capi.RenderOptions(store=st)))
        assert r
        assert lib.RE_render_frame(r, None) == 0
        stats = capi.Stats()
        lib.RE_render_stats(r, ctypes.byref(stats))
        img = np.ctypeslib.as_array(lib.RE_render_pass(r, b"Combined", None), shape=(18, 24, 4)).copy()
        lib.RE_render_free(r)
        return stats.as_dict(), img

    def set_matrix(dtype, idx, m):
        a = (ctypes.c_float * 16)(*[x for row in m for x in row])
        assert lib.RE_scene_set_floatv(sp, dtype, idx, b"matrix", a, 16) == 0

    try:
        st1, _ = frame(store)
        assert st1["light_cache_reused"] == 0 and st1["light_cache_nodes"] > 0
        set_matrix(1, 0, relib.look_at((2, -9, 4), (0, 0, 0)))  # the camera moves
        st2, img2 = frame(store)
        assert st2["light_cache_reused"] == 1 and st2["light_cache_nodes"] == 0
        assert st2["light_cache_lookups"] > 0
        _, fresh = frame(None)
        assert np.array_equal(img2, fresh)
        set_matrix(8, 0, relib.look_at((-5, 3, 8), (0, 0, 0)))  # the sun moves
        st3, _ = frame(store)
        assert st3["light_cache_reused"] == 0 and st3["light_cache_nodes"] > 0
    finally:
        lib.RE_light_cache_store_free(store)
        lib.RE_scene_free(sp)
        os.unlink(path)


def test_key_ignores_empties_no_texture_maps_through():
    """Moving an Empty that no slot names keeps the cache; moving the Empty
    an Object-mapped slot uses rebuilds it."""
    lib = _lib()
    s = cached(noisy_cloud(w=12, h=9))
    s["objects"] += [{"name": "Idle", "matrix": relib.translate(5, 5, 5)},
                     {"name": "Handle", "matrix": relib.translate(0, 0, 0)}]
    s["materials"][0]["mtex"][0].update(texture_coords="OBJECT", object="Handle")
    path = relib.write_json(s)
    sp = ctypes.c_void_p()
    err = ctypes.create_string_buffer(1024)
    assert lib.RE_scenefile_read(path.encode(), ctypes.byref(sp), err, len(err)) == 0, err.value
    store = lib.RE_light_cache_store_new()
    capi = relib.capi()

    def reused():
        r = lib.RE_render_new(sp, ctypes.byref(capi.RenderOptions(store=store)))
        assert r and lib.RE_render_frame(r, None) == 0
        st = capi.Stats()
        lib.RE_render_stats(r, ctypes.byref(st))
        lib.RE_render_free(r)
        return st.light_cache_reused

    def move(idx, m):
        a = (ctypes.c_float * 16)(*[x for row in m for x in row])
        assert lib.RE_scene_set_floatv(sp, 7, idx, b"matrix", a, 16) == 0

    try:
        assert reused() == 0
        move(1, relib.translate(-3, 2, 1))  # Idle
        assert reused() == 1
        move(2, relib.translate(0.5, 0, 0))  # Handle
        assert reused() == 0
    finally:
        lib.RE_light_cache_store_free(store)
        lib.RE_scene_free(sp)
        os.unlink(path)


ASAN_BICLOUDS = os.path.join(relib.ROOT, "build", "asan", "bin", "biclouds")


@pytest.mark.skipif(not os.path.exists(ASAN_BICLOUDS), reason="no asan build")
@pytest.mark.parametrize("lamp", [
    BULB, INSIDE,
    {"name": "Centre", "type": "LOCAL", "energy": 2.0, "use_shadow": True,
     "matrix": relib.translate(0, 0, 0)},
    {"name": "SoftArea", "type": "AREA", "energy": 4.0, "distance": 8.0, "use_shadow": True,
     "size": 1.0, "shadow_ray_samples": 2, "matrix": relib.look_at((2, -2, 4), (0, 0, 0))},
    {"name": "SoftSun", "type": "SUN", "energy": 2.0, "use_shadow": True, "shadow_soft_size": 0.3,
     "shadow_ray_samples": 2, "matrix": relib.look_at((5, 3, 8), (0, 0, 0))},
], ids=lambda v: v["name"])
def test_cache_builds_are_clean_under_asan(lamp, tmp_path):
    """The sweeps (sun and lamps at a point, with casters inside and beside
    the grid) under AddressSanitizer and UBSan: no error, finite pixels."""
    s = with_blockers(noisy_cloud(w=24, h=18), [(2.25, 0.0, 1.0), (0.0, 0.0, 1.5)], size=0.15)
    s["lamps"] = [lamp]
    s = cached(s, 24)
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(s))
    env = dict(os.environ, ASAN_OPTIONS="detect_leaks=1:abort_on_error=0",
               UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1")
    p = subprocess.run([ASAN_BICLOUDS, "-b", str(path), "-o", str(tmp_path / "f_"), "-f", "1"],
                       capture_output=True, text=True, timeout=300, env=env)
    assert p.returncode == 0, p.stdout + p.stderr
    assert "ERROR" not in p.stderr and "runtime error" not in p.stderr, p.stderr
    m = re.search(r"Light cache: nodes (\d+) .* build steps (\d+)", p.stdout)
    assert m and int(m.group(1)) > 0 and int(m.group(2)) > 0, p.stdout


def test_a_cancel_stops_the_build_within_a_fraction_of_a_second():
    """The cache is built while the render is prepared (RE_render_new);
    RE_render_new with a cancel callback polls the cancel callback between rows, so Esc
    in Blender does not wait for a build of seconds (a soft sun at 256: 16
    sweeps of 17 M nodes, 10 s here uncancelled).  Cancelled, it returns NULL
    with "render cancelled"."""
    import time
    c = relib.capi()
    L = c.lib(("scene", "render", "file", "store"))
    s = cached(noisy_cloud(w=16, h=12), res=256)
    s["lamps"][0].update(shadow_soft_size=0.3, shadow_ray_samples=4)
    path = relib.write_json(s)
    sp = ctypes.c_void_p()
    err = ctypes.create_string_buffer(2048)
    assert L.RE_scenefile_read(path.encode(), ctypes.byref(sp), err, len(err)) == 0
    os.unlink(path)
    store = L.RE_light_cache_store_new()
    polls = []

    def cancel(_user):
        polls.append(time.perf_counter())
        return 1 if len(polls) >= 3 else 0  # the third poll asks to stop

    cb = c.Callbacks(cancel=c.CancelFn(cancel))
    try:
        t0 = time.perf_counter()
        opt = c.RenderOptions(store=store, callbacks=ctypes.pointer(cb))
        r = L.RE_render_new(sp, ctypes.byref(opt))
        dt = time.perf_counter() - t0
        assert not r
        assert L.RE_scene_error(sp).decode() == "render cancelled"
        assert len(polls) == 3
        assert dt < 0.5, f"the build took {dt:.2f} s to stop"
    finally:
        L.RE_light_cache_store_free(store)
        L.RE_scene_free(sp)


SPOT = {"name": "Spot", "type": "SPOT", "energy": 8.0, "distance": 8.0, "use_shadow": True,
        "spot_size": 1.2, "matrix": relib.look_at((1, -1, 5), (0, 0, 0))}


def spot_scene(w=40, h=30, lamp=SPOT):
    """noisy_cloud lit by a Spot, a quad between it and the cloud casting a
    shaft into it."""
    s = noisy_cloud(w=w, h=h)
    s["lamps"] = [lamp]
    return with_blockers(s, [(0.5, -0.5, 2.6)], size=0.3)


def test_spot_maps_match_marching_and_are_thread_invariant():
    """A sharp Spot's shadows go to perspective maps (light_cache_texels
    counts their texels; the grid is the smallest): the picture is the marched
    one within the grid's tolerance, and 1 or 2 threads, any tiles, give the
    same bits."""
    s = cached(spot_scene(), 48)
    a = relib.render(relib.variant(s, settings={"threads": 1, "tile_x": 8, "tile_y": 8}))
    b = relib.render(relib.variant(s, settings={"threads": 2, "tile_x": 64, "tile_y": 64}))
    assert a.stats["light_cache_texels"] > 1000 and a.stats["light_cache_texel_nodes"] > 0
    assert a.stats["light_cache_nodes"] <= 64, a.stats["light_cache_nodes"]  # the smallest
    for name in a.passes:
        assert np.array_equal(a.passes[name], b.passes[name]), name
    ref = relib.render(spot_scene())
    assert rel_rmse(a, ref) < 0.05, rel_rmse(a, ref)


def test_sharp_spot_maps_keep_nothing_outside_the_cone():
    """A sharp Spot's texels more than two texels outside its cone are left
    empty (LC_LOCALMAP_CONE_MARGIN: no lookup reads them, a point there gets
    no light from the Spot): a point in the cloud far outside a narrow cone
    reads 1 where a wide cone, holding it, reads the cloud's shadow; a point
    on the axis reads the shadow in both."""
    lib = ctypes.CDLL(relib.LIB)
    fn = lib.RE_render_light_cache_lookup
    fn.restype = ctypes.c_int
    P = ctypes.POINTER(ctypes.c_float)
    fn.argtypes = [ctypes.c_void_p, ctypes.c_int, P, P]
    pts = np.array([[0.0, 0.0, 0.0], [1.8, 1.8, 1.5]], np.float32)  # on the axis; 34 degrees off

    def probe(r):
        out = np.zeros((len(pts), 3), np.float32)
        for i, p in enumerate(pts):
            assert fn(r, 0, p.ctypes.data_as(P), out[i].ctypes.data_as(P)) in (1, 2)
        return out[:, 0]

    def run(size):
        s = noisy_cloud(w=8, h=6)
        s["lamps"] = [dict(SPOT, spot_size=size)]
        return relib.render(cached(s, 48), probe=probe)

    narrow, wide = run(0.4), run(1.6)  # half angles 11.5 and 46 degrees
    assert narrow.stats["light_cache_texels"] > 0 and wide.stats["light_cache_texels"] > 0
    assert narrow.probe[0] < 0.9 and wide.probe[0] < 0.9, (narrow.probe, wide.probe)
    assert wide.probe[1] < 0.99, wide.probe
    assert narrow.probe[1] == 1.0, narrow.probe


def test_spot_inside_the_clouds_bounds_keeps_the_grid():
    """A Spot inside the clouds' bounds with a cone too wide for one map
    (more than LC_LOCALMAP_MAX_TAN around its axis) stays in the grid's sweep."""
    lamp = dict(SPOT, spot_size=2.6, matrix=relib.look_at((0.2, 0.1, 0.3), (0, 0, -1)))
    r = relib.render(cached(spot_scene(w=8, h=6, lamp=lamp), 24))
    assert r.stats["light_cache_texels"] == 0 and r.stats["light_cache_nodes"] > 1000, r.stats


def test_memory_bound_widens_the_spot_texels_with_a_warning():
    """A Spot's maps take what light_cache_max_mb leaves: a tighter bound
    widens their texels, with a warning, and the cache fits it."""
    s = spot_scene(w=8, h=6)
    full = relib.render(cached(s, 64))
    assert not full.warnings, full.warnings
    assert full.stats["light_cache_bytes"] > 4 * 2 ** 20, full.stats["light_cache_bytes"]
    tight = relib.render(cached(s, 64, light_cache_max_mb=2))
    assert any("lamp texels" in w and "light_cache_max_mb" in w for w in tight.warnings), \
        tight.warnings
    assert tight.stats["light_cache_bytes"] <= 2 * 2 ** 20
    assert tight.stats["light_cache_texels"] < full.stats["light_cache_texels"]


def soft_spot_box(soft, w=40, h=30):
    """A homogeneous cloud cube (density 2, half size 1) in perspective, lit
    by a Spot above it, soft with 3 x 3 Constant QMC shadow samples when
    soft > 0."""
    s = tc.cloud_scene(w=w, h=h, size=1.0, density=2.0, step=0.05, shad_step=0.05, ortho=False)
    s["camera"] = {"matrix": relib.look_at((0, -5, 2.5), (0, 0, 0)), "lens": 35}
    lamp = dict(SPOT, matrix=relib.look_at((1, -1, 4), (0, 0, 0)))
    if soft:
        lamp.update(shadow_soft_size=soft, shadow_ray_samples=3,
                    shadow_ray_sample_method="CONSTANT_QMC")
    s["lamps"] = [lamp]
    return s


def test_soft_spot_cached_picture_matches_the_marched_one():
    """A soft Spot's shadows from the cache (a perspective map per shadow
    point) against marched soft shadows on a homogeneous box: relative RMSE
    under 2.5 % at 32 and 64 (measured 1.8 %, 1.6 %: it levels off at the
    difference between the cache's fixed 9 disc points and the march's
    per-sample ones), against 6.6-6.9 % for the sharp Spot's cache (the
    penumbra of a soft lamp is in the cached picture)."""
    ref = relib.render(soft_spot_box(0.6))
    sharp = relib.render(cached(soft_spot_box(0.0), 64))
    for res in (32, 64):
        r = relib.render(cached(soft_spot_box(0.6), res))
        tc.all_finite(r)
        assert r.stats["light_cache_texels"] > 0 and r.stats["light_cache_lookups"] > 0, r.stats
        err = rel_rmse(r, ref)
        print(f"soft spot cache at {res}: relative RMSE {err:.4f} against marching")
        assert err < 0.025, (res, err)
        assert rel_rmse(sharp, ref) > 3 * err, (rel_rmse(sharp, ref), err)


# -- where the maps cannot stand for marching (the hard cases) ----------------

def dense_box(density=1e8, **mat):
    """A cube of Density and ShadDensity `density` under a slanted sun, seen
    from the side (the hard case extreme_density in small): its lit faces'
    light lies within 1 / density of the face."""
    s = tc.cloud_scene(w=48, h=36, density=density, step=0.05, shad_step=0.05, sun=2.0,
                       ortho=False, **mat)
    s["camera"] = {"matrix": relib.look_at((1.5, -6, 2.5), (0, 0, 0)), "lens": 35}
    s["lamps"][0]["matrix"] = relib.look_at((4, -3, 8), (0, 0, 0))
    return s


def rmse(a, b):
    return float(np.sqrt(np.mean((a.rgba - b.rgba) ** 2)))


def test_a_face_too_dense_for_the_texels_is_marched():
    """Density 1e8: the optical depth rises by the cache's clamp within 1e-6
    of a face, between texels 0.02 apart, so the four texels of a lookup at
    a lit face disagree (some inside, some not) and their interpolation was
    black where marching is white (RMSE 0.37 on the hard case).  Such
    lookups march their shadow ray (light_cache_marched); the picture is
    marching's within the accuracy goal."""
    s = dense_box()
    ref = relib.render(s)
    r = relib.render(cached(s, 64))
    st = r.stats
    assert st["light_cache_lookups"] > 0, st
    assert st["light_cache_marched"] > 0.5 * st["light_cache_lookups"], st
    assert rmse(r, ref) <= 0.005, rmse(r, ref)


def test_ordinary_clouds_march_almost_no_cached_shadow():
    """A textured cloud of ordinary density: its lookups' texels agree, a
    marched shadow ray is the rare exception (demo_clouds: 0.02 %)."""
    st = relib.render(cached(noisy_cloud(w=48, h=36), 64)).stats
    assert st["light_cache_lookups"] > 10000, st
    assert st["light_cache_marched"] <= 0.002 * st["light_cache_lookups"], st


def assert_declined(s, *words):
    """Scene s with the cache asked for: no cache, a warning holding words,
    marching's picture bit for bit."""
    ref = relib.render(s)
    r = relib.render(cached(s, 64))
    assert r.stats["light_cache_nodes"] == 0, r.stats
    assert any("light cache is not used" in w and all(x in w for x in words)
               for w in r.warnings), r.warnings
    assert np.array_equal(r.rgba, ref.rgba)


def test_an_open_mesh_gets_marched_shadows_with_a_warning():
    """The maps pair a line's crossings as a closed mesh's, the shadow rays
    by parity: on a box without its top (the hard case open_mesh) the cache
    drew a bright wedge (RMSE 0.098).  The cache declines such a cloud by
    name, and the picture is marching's, bit for bit."""
    s = noisy_cloud(w=24, h=18)
    m = s["meshes"][0]
    v, tri = m["vertices"], m["triangles"]
    m["triangles"] = [i for k in range(0, len(tri), 3) for i in tri[k:k + 3]
                      if not all(v[3 * j + 2] > 0 for j in tri[k:k + 3])]
    assert len(m["triangles"]) == len(tri) - 6
    assert_declined(s, "'Cloud'", "not closed")


def test_a_shad_step_spanning_the_cloud_gets_marched_shadows_with_a_warning():
    """ShadStep at least the cloud's extent: the shadow march samples the
    medium once a cloud, at its segment's middle, the maps once a line, at
    the line's (the hard case huge_step: RMSE 0.011).  The cache declines a
    textured cloud then, naming material and field; a homogeneous one keeps
    it (one cell a line is exact there)."""
    s = noisy_cloud(w=24, h=18)
    s["materials"][0]["shad_step"] = 5.0
    assert_declined(s, "material 'C'", "shad_step 5")
    flat = tc.cloud_scene(w=24, h=18, density=2.0, shad_step=5.0, sun=2.0, ortho=False)
    st = relib.render(cached(flat, 64))
    assert st.stats["light_cache_nodes"] > 0 and not st.warnings, st.warnings
