# SPDX-License-Identifier: GPL-2.0-or-later
"""The light cache's bias (issue 16, item 3): on media of constant density in
boxes, the cached transmittance against its closed form exp(-sum sigma_i L_i),
L_i the length of the path toward the lamp inside box i, at random points
read through RE_render_light_cache_lookup.

"Away from the edges" leaves out the points within EDGE_CELLS cells of a
box's face or of a shadow edge (where the set of faces the path to the lamp
crosses changes within that distance: T's gradient jumps there and the
trilinear lookup blurs it over a cell, the cache's documented blur).

Run as a script it prints the table docs/clouds.md quotes (the rows whose
names hold one of the arguments, when given):
    python3 tests/test_light_cache_bias.py [NAME...]
"""
import ctypes
import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import relib  # noqa: E402
import test_clouds as tc  # noqa: E402

EDGE_CELLS = 1.5
GOAL_MEAN = 0.002   # |mean bias| at resolution 64
GOAL_MAX = 0.02     # any point away from the edges at resolution 64
SUN = (5, 3, 8)     # tests/test_light_cache.py's sun
SHALLOW = (0.3, 0.2, 1)  # light entering through the side faces at a shallow angle
POINT = ("point", (1.5, -1.0, 1.5))

CUBE = [((0, 0, 0), 0.5, 2.0)]
# a dense cube overlapping a lighter one: its faces fall anywhere between the
# grid's nodes (the bounds of both place the grid)
TWO_CUBES = [((0, 0, 0), 0.5, 2.0), ((0.37, 0.23, 0.29), 0.3, 6.0)]


def _lookup_fn():
    lib = ctypes.CDLL(relib.LIB)
    fn = lib.RE_render_light_cache_lookup
    fn.restype = ctypes.c_int
    P = ctypes.POINTER(ctypes.c_float)
    fn.argtypes = [ctypes.c_void_p, ctypes.c_int, P, P]
    return fn, P


def probe(pts):
    fn, P = _lookup_fn()

    def run(r):
        out = np.zeros((len(pts), 3), np.float32)
        for i, p in enumerate(pts):
            assert fn(r, 0, p.ctypes.data_as(P), out[i].ctypes.data_as(P)) in (1, 2)
        return out[:, 0]
    return run


def lamp_dict(light):
    if light[0] == "spot":  # a sharp Spot at light[1] aimed at the origin, its cone over the boxes
        return {"name": "Spot", "type": "SPOT", "energy": 1.0, "use_shadow": True,
                "spot_size": 2.0, "matrix": relib.look_at(light[1], (0, 0, 0))}
    if isinstance(light[0], str):
        return {"name": "Bulb", "type": "LOCAL", "energy": 1.0, "use_shadow": True,
                "matrix": relib.translate(*light[1])}
    eye = tuple(10 * np.asarray(light, float) / np.linalg.norm(light))
    return {"name": "Sun", "type": "SUN", "energy": 1.0, "use_shadow": True,
            "matrix": relib.look_at(eye, (0, 0, 0))}


def boxes_scene(boxes, res, light, texture_box=None):
    """Cloud cubes (centre, half size, sigma) lit by one lamp, the light
    cache at resolution res; texture_box (centre, half size, density): a
    further cloud whose density follows a Clouds noise texture."""
    s = tc.cloud_scene(w=4, h=4, size=1.0, density=1.0)
    m0 = s["materials"][0]
    s["materials"], s["meshes"], s["objects"] = [], [], []
    for n, (c, h, sg) in enumerate(boxes):
        s["materials"].append(dict(m0, name=f"M{n}", density=sg, shad_density=sg))
        s["meshes"].append(relib.cube_mesh(f"Cube{n}", h))
        s["objects"].append({"name": f"Ob{n}", "mesh": f"Cube{n}", "materials": [f"M{n}"],
                             "matrix": relib.translate(*c)})
    if texture_box is not None:
        c, h, sg = texture_box
        s["textures"] = [{"name": "N", "type": "CLOUDS", "noise_scale": 0.3, "noise_depth": 2}]
        s["materials"].append(dict(m0, name="Tex", density=sg, shad_density=sg, alpha=0.0,
                                   mtex=[{"texture": "N", "map_alpha": 1, "map_color": 0}]))
        s["meshes"].append(relib.cube_mesh("TexCube", h))
        s["objects"].append({"name": "TexCloud", "mesh": "TexCube", "materials": ["Tex"],
                             "matrix": relib.translate(*c)})
    s["lamps"] = [lamp_dict(light)]
    s["settings"].update({"use_light_cache": True, "light_cache_resolution": res})
    return s


def directions(p, light):
    """Unit directions toward the lamp and the path's end (t)."""
    if isinstance(light[0], str):
        d = np.asarray(light[1], float) - p
        dist = np.linalg.norm(d, axis=1)
        return d / dist[:, None], dist
    l = np.asarray(light, float) / np.linalg.norm(light)
    return np.broadcast_to(l, p.shape), np.full(len(p), np.inf)


def segment_in_box(p, l, tmax, c, h):
    """Length of p + t l, 0 <= t <= tmax, inside the box (slabs)."""
    t0, t1 = np.zeros(len(p)), tmax.copy()
    with np.errstate(divide="ignore", invalid="ignore"):
        for a in range(3):
            lo = (c[a] - h - p[:, a]) / l[:, a]
            hi = (c[a] + h - p[:, a]) / l[:, a]
            t0 = np.maximum(t0, np.minimum(lo, hi))
            t1 = np.minimum(t1, np.maximum(lo, hi))
    return np.maximum(t1 - t0, 0.0)


def exact(p, light, boxes):
    l, tmax = directions(p, light)
    return np.exp(-sum(sg * segment_in_box(p, l, tmax, np.asarray(c, float), h)
                       for c, h, sg in boxes))


def _faces_key(p, light, boxes):
    """Per point: for each box, whether p is inside, and the faces through
    which its path to the lamp enters and leaves (-1: none)."""
    l, tmax = directions(p, light)
    key = []
    for c, h, _ in boxes:
        c = np.asarray(c, float)
        key.append(np.all(np.abs(p - c) < h, axis=1))
        t_in, f_in = np.full(len(p), -np.inf), np.full(len(p), -1)
        t_out, f_out = np.full(len(p), np.inf), np.full(len(p), -1)
        with np.errstate(divide="ignore", invalid="ignore"):
            for a in range(3):
                lo = (c[a] - h - p[:, a]) / l[:, a]
                hi = (c[a] + h - p[:, a]) / l[:, a]
                near, far = np.minimum(lo, hi), np.maximum(lo, hi)
                f_in = np.where(near > t_in, a, f_in)
                t_in = np.maximum(t_in, near)
                f_out = np.where(far < t_out, a, f_out)
                t_out = np.minimum(t_out, far)
        hit = segment_in_box(p, l, tmax, c, h) > 0
        key += [np.where(hit & (t_in > 0), f_in, -1), np.where(hit, f_out, -1)]
    return np.array(key)


def near_edges(p, light, boxes, dist):
    """Points within dist (each axis) of a face or of a shadow edge."""
    k0 = _faces_key(p, light, boxes)
    edge = np.zeros(len(p), bool)
    for off in np.array(np.meshgrid(*[[-dist, 0.0, dist]] * 3)).reshape(3, -1).T:
        edge |= np.any(_faces_key(p + off, light, boxes) != k0, axis=0)
    return edge


def grid_cell(res, boxes):
    """The cache's cell for the clouds' bounds (light_cache_build's rule)."""
    lo = np.min([np.asarray(c, float) - h for c, h, _ in boxes], axis=0)
    hi = np.max([np.asarray(c, float) + h for c, h, _ in boxes], axis=0)
    ext = (hi - lo).max()
    return float(np.cbrt(np.prod(np.maximum(hi - lo, ext / (res - 1)))) / (res - 1))


def inside_points(boxes, n, seed):
    """n random points inside the union of the boxes."""
    rng = np.random.default_rng(seed)
    lo = np.min([np.asarray(c, float) - h for c, h, _ in boxes], axis=0)
    hi = np.max([np.asarray(c, float) + h for c, h, _ in boxes], axis=0)
    p = rng.uniform(lo, hi, (4 * n, 3))
    inside = np.zeros(len(p), bool)
    for c, h, _ in boxes:
        inside |= np.all(np.abs(p - np.asarray(c, float)) < h, axis=1)
    return p[inside][:n].astype(np.float32)


def measure(boxes, light, res, n=6000, seed=3, texture_box=None, select=None):
    """Relative error of the cached transmittance at n points inside the
    boxes: (all errors, errors away from the edges)."""
    pts = inside_points(boxes, n, seed)
    p = pts.astype(float)
    if select is not None:
        keep = select(p)
        pts, p = pts[keep], p[keep]
    got = relib.render(boxes_scene(boxes, res, light, texture_box), probe=probe(pts)).probe
    allb = boxes + ([texture_box] if texture_box else [])
    rel = got / exact(p, light, boxes) - 1.0
    edge = near_edges(p, light, allb, EDGE_CELLS * grid_cell(res, allb))
    return rel, rel[~edge]


def check_goals(rel64, away64, label, mean_all=GOAL_MEAN):
    """The goals at resolution 64: mean bias within GOAL_MEAN away from the
    edges and within mean_all over all points, no point away from the edges
    off by more than GOAL_MAX."""
    assert len(away64) > 0.3 * len(rel64), label  # most points are away from the edges
    assert abs(away64.mean()) <= GOAL_MEAN, f"{label}: mean bias {away64.mean():+.4%} away"
    assert abs(rel64.mean()) <= mean_all, f"{label}: mean bias {rel64.mean():+.4%}"
    assert np.abs(away64).max() <= GOAL_MAX, f"{label}: worst {np.abs(away64).max():.3%}"


@pytest.mark.parametrize("light", [SUN, SHALLOW, POINT], ids=["sun", "shallow_sun", "point"])
def test_cube_bias(light):
    """A unit cube of density 2: mean bias within 0.2 % at resolution 64, no
    point away from the edges off by more than 2 %, the error falling with
    the resolution.  (Before: -0.32 % mean for the shallow sun at 64, -1.5 %
    and -3.3 % wherever its light entered through the side faces: the sun's
    sweep resampled T on every slice, rounding off its kink there.)"""
    errs = []
    for res in (16, 32, 64):
        rel, away = measure(CUBE, light, res)
        errs.append(np.abs(rel).mean())
    check_goals(rel, away, "cube")
    assert errs[0] > errs[1] > errs[2], errs


@pytest.mark.parametrize("light", [SUN, POINT], ids=["sun", "point"])
def test_two_overlapping_cubes_bias(light):
    """A cube of density 6 overlapping one of density 2 (their extinctions
    add): the goals as for one cube.  (Before: -4 % mean away from the edges
    at 64, -17 % at worst: the nodes sampled the medium at their points, so a
    face between two nodes moved to midway between them.)"""
    errs = []
    for res in (16, 32, 64):
        rel, away = measure(TWO_CUBES, light, res)
        errs.append(np.abs(rel).mean())
    check_goals(rel, away, "two cubes")
    assert errs[0] > errs[1] > errs[2], errs


BESIDE = [((0, 0, 0), 0.3, 6.0)]
TEXTURED = ((-0.45, -0.3, -0.75), 0.45, 3.0)  # in the cube's shadow, touching it


def misses_textured(p):
    """The points whose path to the sun misses the textured cloud."""
    l = np.asarray(SUN, float) / np.linalg.norm(SUN)
    return segment_in_box(p, np.broadcast_to(l, p.shape), np.full(len(p), np.inf),
                          np.asarray(TEXTURED[0], float), TEXTURED[1]) == 0


def measure_shadow_in_textured(res, n=6000, seed=5):
    """The cube's shadow factor in the textured cloud: the cache with the
    cube against the cache with its ShadDensity 0, relative to exp(-sigma L),
    at the points whose path crosses the cube: (all, away from the edges)."""
    pts = inside_points([TEXTURED], n, seed)
    p = pts.astype(float)
    l = np.asarray(SUN, float) / np.linalg.norm(SUN)
    shadowed = segment_in_box(p, np.broadcast_to(l, p.shape), np.full(len(p), np.inf),
                              np.zeros(3), BESIDE[0][1]) > 0
    assert shadowed.mean() > 0.2
    with_cube = relib.render(boxes_scene(BESIDE, res, SUN, TEXTURED), probe=probe(pts)).probe
    clear = [(BESIDE[0][0], BESIDE[0][1], 0.0)]
    without = relib.render(boxes_scene(clear, res, SUN, TEXTURED), probe=probe(pts)).probe
    assert np.all(without > 0.02)  # the textured cloud lets light through
    rel = (with_cube / without) / exact(p, SUN, BESIDE) - 1.0
    allb = BESIDE + [TEXTURED]
    edge = near_edges(p, SUN, allb, EDGE_CELLS * grid_cell(res, allb))
    return rel[shadowed], rel[shadowed & ~edge]


def test_cube_beside_a_textured_cloud_bias():
    """A dense cube (density 6) beside a cloud textured by noise, which lies
    in the cube's shadow and places the grid.  In the cube, whose paths to
    the sun miss the textured cloud: the closed form.  In the textured
    cloud, behind the cube: the cube's shadow factor exp(-sigma L) from the
    cache with the cube against the cache with the cube's ShadDensity 0
    (same grid, the textured cloud's own transmittance divides out).
    (Before: -6.1 % mean at 64 in the cube, -7.1 % in its shadow.)"""
    cube, tex = BESIDE, TEXTURED
    errs = []
    for res in (16, 32, 64):
        rel, away = measure(cube, SUN, res, texture_box=tex, select=misses_textured)
        errs.append(np.abs(rel).mean())
    # over all its points the mean is that of the blur of its edges (T's kink
    # where the paths' exit face changes; density 6 over cells of 0.023:
    # +0.40 % measured at 64, the same without the textured cloud's extinction)
    check_goals(rel, away, "cube beside a textured cloud", mean_all=0.006)
    assert errs[0] > errs[1] > errs[2], errs
    rel, away = measure_shadow_in_textured(64)
    check_goals(rel, away, "the cube's shadow in the textured cloud",
                mean_all=0.006)  # +0.38 % measured, its edges' blur as above


def _table():
    rows = [("cube, sun", CUBE, SUN), ("cube, shallow sun", CUBE, SHALLOW),
            ("cube, point lamp", CUBE, POINT), ("two cubes, sun", TWO_CUBES, SUN),
            ("two cubes, point lamp", TWO_CUBES, POINT)]
    print("| scene | resolution | mean bias | mean bias away from edges | worst away from edges |")
    print("|---|---|---|---|---|")
    runs = [(name, lambda res, b=boxes, li=light: measure(b, li, res, n=20000))
            for name, boxes, light in rows]
    runs += [("dense cube beside a textured cloud, sun",
              lambda res: measure(BESIDE, SUN, res, n=20000, texture_box=TEXTURED,
                                  select=misses_textured)),
             ("its shadow in the textured cloud",
              lambda res: measure_shadow_in_textured(res, n=20000))]
    for name, run in runs:
        if len(sys.argv) > 1 and not any(a in name for a in sys.argv[1:]):
            continue
        for res in (32, 64, 256):
            rel, away = run(res)
            print(f"| {name} | {res} | {rel.mean():+.3%} | {away.mean():+.3%} | "
                  f"{np.abs(away).max():.2%} |", flush=True)


if __name__ == "__main__":
    _table()


@pytest.mark.parametrize("light", [SUN, SHALLOW], ids=["sun", "shallow_sun"])
def test_sun_maps_are_exact_on_homogeneous_boxes(light):
    """A sun's maps hold each texel ray's optical depth with nodes on the
    boxes' faces (a homogeneous medium is linear in depth between them), so
    away from the lateral edges the cached transmittance is the closed form
    exp(-sum sigma_i L_i) to float rounding, at every resolution (the grid
    it replaced: up to 0.74 % off away from the edges at 64)."""
    for boxes in (CUBE, TWO_CUBES):
        for res in (64, 128):
            rel, away = measure(boxes, light, res, n=3000)
            assert len(away) > 0.3 * len(rel)
            assert np.abs(away).max() < 2e-4, (res, np.abs(away).max())


@pytest.mark.parametrize("light", [("spot", (1.5, -1.0, 1.5)), ("spot", (3.0, 2.0, 0.6))],
                         ids=["spot_above", "spot_shallow"])
def test_spot_maps_are_exact_on_homogeneous_boxes(light):
    """A Spot's perspective maps hold each texel ray's optical depth from the
    lamp with nodes on the boxes' faces (exact along the ray), mixed
    bilinearly across texels, where a face's distance from the lamp is not
    linear: away from the edges the cached transmittance is the closed form
    exp(-sum sigma_i L_i) (L_i along the path to the lamp) but for an error
    second order in the texel spacing (measured: mean |error| 2e-5 at 64,
    5e-6 at 128; worst 4e-4 and 1.3e-3, points on a grazing face's edge blur;
    the grid's sweep for a point lamp there: mean 7e-4, worst 0.7 %)."""
    for boxes in (CUBE, TWO_CUBES):
        for res in (64, 128):
            rel, away = measure(boxes, light, res, n=3000)
            assert len(away) > 0.3 * len(rel)
            assert np.abs(away).mean() < 1e-4, (res, np.abs(away).mean())
            assert np.abs(away).max() < 3e-3, (res, np.abs(away).max())


def _radical_inverse2(i):
    r, f = 0.0, 0.5
    while i:
        r, i, f = r + f * (i & 1), i >> 1, f * 0.5
    return r


def soft_spot_points(pos, centre, soft, samples):
    """A soft Spot's shadow points as the cache takes them (light_cache.c,
    spot_points; lamp.c, lamp_shadow_target): min(samples^2, 16) Constant
    QMC (Hammersley) points (i / n, radical inverse base 2 of i) on the disc
    of radius soft / 2 around the lamp facing the clouds' centre, uniform in
    area (r = R sqrt(s0), phi = 2 pi s1), in lamp.c's basis."""
    n = min(samples * samples, 16)
    d = np.asarray(pos, float) - np.asarray(centre, float)
    d /= np.linalg.norm(d)
    a = np.array([0.0, 0.0, 1.0]) if abs(d[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    u = np.cross(a, d)
    u /= np.linalg.norm(u)
    v = np.cross(d, u)
    pts = []
    for i in range(n):
        r, phi = 0.5 * soft * np.sqrt(i / n), 2.0 * np.pi * _radical_inverse2(i)
        pts.append(np.asarray(pos, float) + r * np.cos(phi) * u + r * np.sin(phi) * v)
    return pts


@pytest.mark.parametrize("soft", [0.3, 0.6])
def test_soft_spot_maps_are_exact_on_homogeneous_boxes(soft):
    """A soft Spot (3 x 3 shadow samples) has a perspective map per shadow
    point, and its cached transmittance is their mean, mean_s exp(-sigma
    L_s) (L_s the path inside the cube toward point s): away from the edges
    of every point's shadow that closed form holds as for a sharp Spot
    (measured: mean |error| 2e-5 at 64, 6e-6 at 128; worst 1.9e-4, 5.7e-5).
    The lamp's centre alone is 0.6 % off on average, 9 % at worst: the
    softness is in the cache."""
    pos = (1.5, -1.0, 1.5)
    pts = inside_points(CUBE, 3000, 3)
    p = pts.astype(float)
    for res in (64, 128):
        s = boxes_scene(CUBE, res, ("spot", pos))
        s["lamps"][0].update(shadow_soft_size=soft, shadow_ray_samples=3,
                             shadow_ray_sample_method="CONSTANT_QMC")
        r = relib.render(s, probe=probe(pts))
        assert r.stats["light_cache_texels"] > 8 * (res - 1) ** 2, r.stats  # 9 maps
        disc = soft_spot_points(pos, (0, 0, 0), soft, 3)
        closed = np.mean([exact(p, ("point", tuple(q)), CUBE) for q in disc], axis=0)
        edge = np.zeros(len(p), bool)
        for q in disc:
            edge |= near_edges(p, ("point", tuple(q)), CUBE, EDGE_CELLS * grid_cell(res, CUBE))
        rel = r.probe / closed - 1.0
        away = rel[~edge]
        assert len(away) > 0.3 * len(rel)
        assert np.abs(away).mean() < 1e-4, (res, np.abs(away).mean())
        assert np.abs(away).max() < 3e-3, (res, np.abs(away).max())
        centre_only = r.probe / exact(p, ("point", pos), CUBE) - 1.0
        assert np.abs(centre_only).mean() > 20 * np.abs(rel).mean(), "the cache ignores softness"
