# SPDX-License-Identifier: GPL-2.0-or-later
"""Voxel grids (issue 19): the C program tests/c/test_voxel.c checks the
sparse grid's sampling (every interpolation and extension against closed
forms), its bounds over random boxes and its memory; here the files
(.bvox, raw 8-bit, OpenVDB written by bin/biclouds_vdb_write), their
errors, the public API and the scene file."""
import ctypes
import json
import math
import os
import re
import struct
import subprocess

import numpy as np
import pytest

import relib

VDB_WRITE = os.path.join(relib.BIN, "biclouds_vdb_write")
VOXEL = 10
TEXTURE = 3


def _lib():
    L = ctypes.CDLL(relib.LIB)
    L.RE_scene_new.restype = ctypes.c_void_p
    L.RE_scene_free.argtypes = [ctypes.c_void_p]
    L.RE_scene_add.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_char_p]
    L.RE_scene_set_string.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_int,
                                      ctypes.c_char_p, ctypes.c_char_p]
    L.RE_scene_set_float.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_int,
                                     ctypes.c_char_p, ctypes.c_double]
    L.RE_scene_set_floatv.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_int,
                                      ctypes.c_char_p, ctypes.POINTER(ctypes.c_float), ctypes.c_int]
    L.RE_scene_set_voxels.argtypes = [ctypes.c_void_p, ctypes.c_int] + [ctypes.c_int] * 4 + [
        ctypes.POINTER(ctypes.c_float)]
    L.RE_scene_voxel_box.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.POINTER(ctypes.c_float)]
    L.RE_scene_voxel_info.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.POINTER(ctypes.c_int),
                                      ctypes.POINTER(ctypes.c_int), ctypes.POINTER(ctypes.c_double)]
    L.RE_scene_error.argtypes = [ctypes.c_void_p]
    L.RE_scene_error.restype = ctypes.c_char_p
    L.RE_texture_evaluate.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.POINTER(ctypes.c_float),
                                      ctypes.POINTER(ctypes.c_float)]
    return L


@pytest.fixture
def L():
    return _lib()


VARIANTS = [v for v in ("release", "asan")
            if os.path.exists(os.path.join(relib.ROOT, "build", v, "bin", "test_voxel"))]


@pytest.mark.parametrize("variant", VARIANTS)
def test_grid_c_program(variant):
    exe = os.path.join(relib.ROOT, "build", variant, "bin", "test_voxel")
    p = subprocess.run([exe], capture_output=True, text=True, timeout=900)
    m = re.search(r"(\d+) passed, (\d+) failed", p.stdout)
    assert m and p.returncode == 0 and m.group(2) == "0", p.stdout + p.stderr
    assert int(m.group(1)) > 2000


def _fv(vals):
    return (ctypes.c_float * len(vals))(*vals)


def _voxels(L, sc, fmt, path, grid=None, **fields):
    v = L.RE_scene_add(sc, VOXEL, b"V")
    assert v == 0
    assert L.RE_scene_set_string(sc, VOXEL, v, b"file_format", fmt.encode()) == 0
    assert L.RE_scene_set_string(sc, VOXEL, v, b"filepath", str(path).encode()) == 0
    if grid is not None:
        assert L.RE_scene_set_string(sc, VOXEL, v, b"grid", grid.encode()) == 0
    for k, val in fields.items():
        assert L.RE_scene_set_floatv(sc, VOXEL, v, k.encode(), _fv(val), 3) == 0
    return v


def _box(L, sc, v):
    m = (ctypes.c_float * 16)()
    st = L.RE_scene_voxel_box(sc, v, m)
    return st, list(m), L.RE_scene_error(sc).decode()


def _texture(L, sc, interp="NEREASTNEIGHBOR", ext="EXTEND"):
    t = L.RE_scene_add(sc, TEXTURE, b"T")
    for f, val in (("type", "VOXEL_DATA"), ("voxels", "V"), ("interpolation", interp),
                   ("voxel_extension", ext)):
        assert L.RE_scene_set_string(sc, TEXTURE, t, f.encode(), val.encode()) == 0
    assert L.RE_scene_set_float(sc, TEXTURE, t, b"use_clamp", 0) == 0  # values above 1
    return t


def _eval(L, sc, t, co):
    r = (ctypes.c_float * 4)()
    assert L.RE_texture_evaluate(sc, t, _fv(co), r) == 0, L.RE_scene_error(sc)
    return list(r)


def _bvox(path, vals, frames=1):
    nz, ny, nx = vals.shape
    with open(path, "wb") as f:
        f.write(struct.pack("<4i", nx, ny, nz, frames))
        for i in range(frames):
            f.write((vals + i).astype("<f4").tobytes())


def test_bvox_frames_box_and_values(L, tmp_path):
    vals = np.arange(4 * 3 * 2, dtype=np.float32).reshape(2, 3, 4)  # z, y, x
    _bvox(tmp_path / "g.bvox", vals, frames=2)
    sc = L.RE_scene_new()
    v = _voxels(L, sc, "BLENDER_VOXEL", tmp_path / "g.bvox", box_min=[0, 0, 0], box_max=[4, 2, 1])
    assert L.RE_scene_set_float(sc, VOXEL, v, b"frame", 1) == 0
    st, m, err = _box(L, sc, v)
    assert st == 0, err
    assert m == [2, 0, 0, 2, 0, 1, 0, 1, 0, 0, 0.5, 0.5, 0, 0, 0, 1]
    t = _texture(L, sc)
    for (x, y, z) in ((0, 0, 0), (3, 2, 1), (1, 2, 0)):
        co = [-1 + (2 * x + 1) / 4, -1 + (2 * y + 1) / 3, -1 + (2 * z + 1) / 2]
        assert _eval(L, sc, t, co)[3] == vals[z, y, x] + 1  # frame 1
    res, ch, nbytes = (ctypes.c_int * 3)(), ctypes.c_int(), ctypes.c_double()
    assert L.RE_scene_voxel_info(sc, v, res, ctypes.byref(ch), ctypes.byref(nbytes)) == 0
    assert list(res) == [4, 3, 2] and ch.value == 1 and nbytes.value > 0
    L.RE_scene_free(sc)


def test_raw8(L, tmp_path):
    data = bytes(range(0, 250, 10))[:8]
    (tmp_path / "g.raw").write_bytes(data)
    sc = L.RE_scene_new()
    v = _voxels(L, sc, "RAW_8BIT", tmp_path / "g.raw", resolution=[2, 2, 2])
    assert _box(L, sc, v)[0] == 0
    t = _texture(L, sc)
    got = _eval(L, sc, t, [0.5, -0.5, 0.5])[3]  # voxel (1, 0, 1) = byte 5
    assert got == pytest.approx(data[5] / 255.0, abs=1e-7)
    L.RE_scene_free(sc)


def _vdb(tmp_path, name, typ, vals, *extra):
    nz, ny, nx = vals.shape[:3]
    f = tmp_path / f"{name}_{typ}.f32"
    vals.astype("<f4").tofile(f)
    out = tmp_path / f"{name}_{typ}.vdb"
    subprocess.run([VDB_WRITE, str(out), name, typ, str(nx), str(ny), str(nz), "--values", str(f),
                    *extra], check=True)
    return out


@pytest.mark.skipif(not os.path.exists(VDB_WRITE), reason="biclouds_vdb_write not built")
def test_openvdb_box_and_values(L, tmp_path):
    vals = np.zeros((4, 4, 4), np.float32)
    vals[1:3, 1:4, 2:4] = np.arange(12, dtype=np.float32).reshape(2, 3, 2) + 1  # z, y, x
    path = _vdb(tmp_path, "density", "float", vals, "--origin", "10", "0", "-5",
                "--voxel-size", "0.5", "--translate", "1", "2", "3")
    sc = L.RE_scene_new()
    v = _voxels(L, sc, "OPENVDB", path)
    st, m, err = _box(L, sc, v)
    assert st == 0, err
    # active voxels: index x 12..13, y 1..3, z -4..-3 -> corners x 11.5..13.5 ...; world = 0.5 i + t
    assert m == pytest.approx([0.5, 0, 0, 0.5 * 12.5 + 1, 0, 0.75, 0, 0.5 * 2 + 2, 0, 0, 0.5,
                               0.5 * -3.5 + 3, 0, 0, 0, 1])
    t = _texture(L, sc)
    assert _eval(L, sc, t, [-0.75, -2 / 3, -0.5])[3] == 1.0  # first active voxel
    assert _eval(L, sc, t, [0.75, 2 / 3, 0.5])[3] == 12.0
    L.RE_scene_free(sc)


def _error(L, tmp_path, fmt, path, grid=None, **fields):
    sc = L.RE_scene_new()
    v = _voxels(L, sc, fmt, path, grid, **fields)
    st, _, err = _box(L, sc, v)
    L.RE_scene_free(sc)
    assert st != 0
    return err


@pytest.mark.skipif(not os.path.exists(VDB_WRITE), reason="biclouds_vdb_write not built")
def test_bad_files_name_file_and_grid(L, tmp_path):
    ones = np.ones((3, 3, 3), np.float32)
    good = _vdb(tmp_path, "density", "float", ones)
    err = _error(L, tmp_path, "OPENVDB", tmp_path / "missing.vdb")
    assert "missing.vdb" in err and "density" in err and "cannot open" in err
    err = _error(L, tmp_path, "OPENVDB", good, "smoke")
    assert str(good) in err and "'smoke'" in err and "no such grid" in err and "density" in err
    err = _error(L, tmp_path, "OPENVDB", _vdb(tmp_path, "density", "int", ones))
    assert "density_int.vdb" in err and "wrong type" in err and "'density'" in err
    trunc = tmp_path / "trunc.vdb"
    trunc.write_bytes(good.read_bytes()[:200])
    err = _error(L, tmp_path, "OPENVDB", trunc)
    assert "trunc.vdb" in err and "'density'" in err
    nan = ones.copy()
    nan[1, 2, 0] = np.nan
    err = _error(L, tmp_path, "OPENVDB", _vdb(tmp_path, "density", "float", nan, "--origin", "4", "0", "0"))
    assert "not finite" in err and "(4, 2, 1)" in err and "'density'" in err
    err = _error(L, tmp_path, "OPENVDB", _vdb(tmp_path, "density", "float", ones, "--rotate"))
    assert "rotates" in err
    _bvox(tmp_path / "t.bvox", ones)
    (tmp_path / "short.bvox").write_bytes((tmp_path / "t.bvox").read_bytes()[:40])
    err = _error(L, tmp_path, "BLENDER_VOXEL", tmp_path / "short.bvox")
    assert "short.bvox" in err and "truncated" in err
    _bvox(tmp_path / "nan.bvox", nan)
    err = _error(L, tmp_path, "BLENDER_VOXEL", tmp_path / "nan.bvox")
    assert "nan.bvox" in err and "NaN" in err
    (tmp_path / "junk.bvox").write_bytes(b"\xff" * 64)
    assert "wrong type" in _error(L, tmp_path, "BLENDER_VOXEL", tmp_path / "junk.bvox")
    err = _error(L, tmp_path, "RAW_8BIT", tmp_path / "t.bvox", resolution=[8, 8, 8])
    assert "t.bvox" in err and "truncated" in err


def test_set_voxels_sparse_and_refusals(L):
    sc = L.RE_scene_new()
    v = L.RE_scene_add(sc, VOXEL, b"V")
    n = 256
    vals = np.zeros((n, n, n), np.float32)
    vals[120:130, 120:130, 120:130] = 0.5
    buf = vals.ctypes.data_as(ctypes.POINTER(ctypes.c_float))
    assert L.RE_scene_set_voxels(sc, v, n, n, n, 1, buf) == 0
    res, ch, nbytes = (ctypes.c_int * 3)(), ctypes.c_int(), ctypes.c_double()
    assert L.RE_scene_voxel_info(sc, v, res, ctypes.byref(ch), ctypes.byref(nbytes)) == 0
    assert nbytes.value < vals.nbytes / 50, (nbytes.value, vals.nbytes)
    vals[3, 2, 1] = np.inf
    assert L.RE_scene_set_voxels(sc, v, n, n, n, 1, buf) == 1
    assert "voxels 'V': voxel x 1, y 2, z 3 is not finite" in L.RE_scene_error(sc).decode()
    assert L.RE_scene_set_voxels(sc, v, 2, 2, 2, 2, buf) == 1
    vals[3, 2, 1] = 0
    assert L.RE_scene_set_float(sc, 0, 0, b"voxel_max_mb", 1) == 0
    vals[:] = np.random.default_rng(1).random(vals.shape, dtype=np.float32)
    assert L.RE_scene_set_voxels(sc, v, n, n, n, 1, buf) == 4
    assert "voxel_max_mb" in L.RE_scene_error(sc).decode()
    L.RE_scene_free(sc)


def test_scene_file_inline_values_and_relative_path(tmp_path):
    _bvox(tmp_path / "g.bvox", np.full((2, 2, 2), 0.25, np.float32))
    scene = {"biclouds": 1,
             "voxels": [{"name": "Inline", "size": [2, 1, 1], "values": [0.5, 1.5]},
                        {"name": "File", "file_format": "BLENDER_VOXEL", "filepath": "g.bvox"}],
             "textures": [{"name": "A", "type": "VOXEL_DATA", "voxels": "Inline",
                           "use_clamp": False},
                          {"name": "B", "type": "VOXEL_DATA", "voxels": "File"}]}
    (tmp_path / "s.json").write_text(json.dumps(scene))
    L = _lib()
    L.RE_scenefile_read.argtypes = [ctypes.c_char_p, ctypes.POINTER(ctypes.c_void_p),
                                    ctypes.c_char_p, ctypes.c_int]
    L.RE_scenefile_write.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_char_p, ctypes.c_int]
    p, err = ctypes.c_void_p(), ctypes.create_string_buffer(2048)
    assert L.RE_scenefile_read(str(tmp_path / "s.json").encode(), ctypes.byref(p), err, 2048) == 0, err.value
    assert _eval(L, p, 0, [-0.5, 0, 0])[3] == 0.5 and _eval(L, p, 0, [0.5, 0, 0])[3] == 1.5
    assert _eval(L, p, 1, [0, 0, 0])[3] == 0.25
    assert L.RE_scenefile_write(p, str(tmp_path / "w.json").encode(), err, 2048) == 0
    w = json.loads((tmp_path / "w.json").read_text())
    assert w["voxels"][0]["values"] == [0.5, 1.5] and w["voxels"][0]["size"] == [2, 1, 1]
    assert w["voxels"][1]["filepath"] == str(tmp_path / "g.bvox")
    L.RE_scene_free(p)


# ------------------------------------------------------------ volume objects

SIGMA = 0.7


def _volume_scene(values, size, w=16, h=12, box_min=(-1, -1, -1), box_max=(1, 1, 1), sun=None,
                  **settings):
    """A volume object of the inline grid `values` (x fastest) in the box, its
    Cloud material "C" (Density SIGMA, alpha 1: the grid replaces it), seen
    down -Z by an orthographic camera from z = 6, black world."""
    s = relib.base_scene(w, h, alpha_mode="PREMUL", **settings)
    s["camera"] = {"matrix": relib.translate(0, 0, 6), "type": "ORTHO", "ortho_scale": 4,
                   "clip_end": 1000}
    s["world"] = {"horizon": [0, 0, 0], "ambient": [0, 0, 0]}
    s["materials"] = [{"name": "C", "type": "CLOUD", "density": SIGMA, "shad_density": SIGMA,
                       "samp_step": 0.1, "shad_step": 0.1, "color": [1, 0.5, 0.25], "amb": 0}]
    s["voxels"] = [{"name": "G", "size": list(size), "values": [float(x) for x in values],
                    "box_min": list(box_min), "box_max": list(box_max)}]
    s["objects"] = [{"name": "Vol", "volume": "G", "materials": ["C"],
                     "matrix": relib.translate(0, 0, 0)}]
    if sun is not None:
        s["lamps"] = [{"name": "Sun", "type": "SUN", "energy": sun, "use_shadow": True,
                       "matrix": relib.look_at((3, -2, 10), (0, 0, 0))}]
    return s


def _centre(r):
    return r.rgba[r.height // 2, r.width // 2]


@pytest.mark.parametrize("v", [0.25, 0.6, 1.0])
def test_volume_constant_grid_is_a_homogeneous_box(v):
    """A constant grid v in a volume object is a homogeneous Cloud box of
    Density * v: alpha = 1 - exp(-Density v L) straight through (L = the
    box's depth, 1.5), and the same as the mesh box with that density."""
    s = _volume_scene([v] * 5 * 4 * 3, (5, 4, 3), box_min=(-1, -1, -0.25), box_max=(1, 1, 1.25))
    r = relib.render(s)
    assert _centre(r)[3] == pytest.approx(1 - math.exp(-SIGMA * v * 1.5), abs=2e-6)
    assert r.stats["volume_samples"] > 0 and r.stats["texture_evals"] > 0
    assert r.stats["voxel_grids"] == 1 and r.stats["voxel_bytes"] > 0
    # the homogeneous box of Density * v: a mesh, no texture
    h = relib.variant(s, voxels=[], meshes=[relib.cube_mesh()])
    h["materials"][0]["density"] = SIGMA * v
    h["objects"][0] = {"name": "Box", "mesh": "Cube", "materials": ["C"],
                       "matrix": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 0.75, 0.5], [0, 0, 0, 1]]}
    rh = relib.render(h)
    assert rh.stats["voxel_grids"] == 0
    assert np.allclose(r.rgba[..., 3], rh.rgba[..., 3], atol=2e-6, rtol=0)
    assert np.count_nonzero(r.rgba[..., 3]) == np.count_nonzero(rh.rgba[..., 3]) > 0


def _box_mesh(name, lo, hi):
    """The mesh a volume object's box is (voxel_scene.c box_mesh): corners of
    [-1, 1]^3 through the box, bit x, y, z of the corner's index, the same faces."""
    co = []
    for c in range(8):
        co += [hi[k] if c >> k & 1 else lo[k] for k in range(3)]
    quads = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    tris = [i for q in quads for i in (q[0], q[1], q[2], q[0], q[2], q[3])]
    return {"name": name, "vertices": co, "triangles": tris}


def _blob(n=24):
    """A Gaussian blob off centre, exactly 0 beyond a radius: most bricks empty."""
    x = (np.arange(n) + 0.5) / n * 2 - 1
    z, y, xx = np.meshgrid(x, x, x, indexing="ij")
    r2 = (xx - 0.2) ** 2 + (y + 0.1) ** 2 + z ** 2
    g = np.where(r2 < 0.35, np.exp(-4 * r2), 0.0).astype(np.float32)
    return g.ravel(), (n, n, n)


def _clouds_slot(s, blend="MULTIPLY"):
    s["textures"] = [{"name": "Noise", "type": "CLOUDS", "noise_scale": 0.4}]
    s["materials"][0]["mtex"] = [{"texture": "Noise", "map_alpha": 1, "map_color": 0,
                                  "blend_type": blend}]
    return s


@pytest.mark.parametrize("inside", [False, True], ids=["outside", "camera_inside"])
def test_volume_is_the_box_mesh_with_a_voxel_data_slot(inside):
    """The volume object renders as its box mesh whose Cloud material (Alpha
    0) has the grid as slot 0 (VOXEL_DATA, TRILINEAR, CLIP, Orco, MIX 1 onto
    Alpha) before its own slots: bit for bit, with a Clouds slot and a sun,
    seen from outside and from a camera inside the box."""
    vals, size = _blob()
    s = _clouds_slot(_volume_scene(vals, size, w=24, h=18, sun=3, box_min=(-1, -0.5, -1)))
    if inside:
        s["camera"] = {"matrix": relib.look_at((0.1, 0.6, 0.7), (0, 0, -1)), "lens": 20}
    r = relib.render(s)
    m = relib.variant(s, meshes=[_box_mesh("Box", (-1, -0.5, -1), (1, 1, 1))])
    m["textures"].append({"name": "Grid", "type": "VOXEL_DATA", "voxels": "G",
                          "interpolation": "TRILINEAR", "voxel_extension": "CLIP"})
    m["materials"][0]["alpha"] = 0.0
    m["materials"][0]["mtex"].insert(0, {"texture": "Grid", "map_alpha": 1, "map_color": 0,
                                         "blend_type": "MIX"})
    m["objects"][0] = {"name": "Vol", "mesh": "Box", "materials": ["C"],
                       "matrix": relib.translate(0, 0, 0)}
    rm = relib.render(m)
    assert r.stats["volume_samples"] > 0 and r.stats["shadow_rays"] > 0
    for name in r.passes:
        assert np.array_equal(r.passes[name], rm.passes[name]), name


@pytest.mark.parametrize("cache", [False, True])
def test_volume_empty_space_skipping_changes_no_pixel(cache):
    """A blob in a mostly empty grid: the empty-space grid (the bricks' bound
    through the stack) proves samples empty, and skipping them changes no
    bit of any pass, marched or with the light cache."""
    vals, size = _blob()
    s = _volume_scene(vals, size, w=24, h=18, sun=3, use_light_cache=cache,
                      light_cache_resolution=16)
    on = relib.render(s)
    off = relib.render(relib.variant(s, settings={"use_empty_skip": False}))
    assert on.stats["samples_proven_empty"] > 0 and on.stats["empty_cells_proven"] > 0
    assert off.stats["samples_proven_empty"] == 0
    assert on.stats["texture_evals"] < off.stats["texture_evals"]
    assert (on.stats["light_cache_nodes"] > 0) == cache
    for name in on.passes:
        assert np.array_equal(on.passes[name], off.passes[name]), name
    assert on.rgba[..., 3].max() > 0.05


def test_volume_procedural_slot_multiplies_the_grid():
    """A Clouds slot MULTIPLY onto Alpha gives detail: the picture differs
    from the grid alone, and only thins it (A = v tin <= v)."""
    vals, size = _blob()
    s = _volume_scene(vals, size, w=24, h=18)
    alone = relib.render(s).rgba[..., 3]
    detail = relib.render(_clouds_slot(relib.variant(s))).rgba[..., 3]
    assert not np.array_equal(alone, detail)
    assert np.all(detail <= alone + 1e-6)
    assert (alone - detail).max() > 0.01


def test_volume_object_needs_a_cloud_material():
    vals, size = _blob(8)
    s = _volume_scene(vals, size)
    s["materials"][0]["type"] = "NORMAL"
    with pytest.raises(RuntimeError, match="object 'Vol': field 'volume' needs a Cloud material"):
        relib.render(s)
    s["objects"][0]["materials"] = []
    with pytest.raises(RuntimeError, match="the default material"):
        relib.render(s)


def test_volume_cli_shows_the_voxel_counters(tmp_path):
    vals, size = _blob(16)
    path = relib.write_json(_volume_scene(vals, size), str(tmp_path / "v.json"))
    p = relib.run_biclouds(["-b", path, "-o", str(tmp_path / "v.exr"), "-t", "2"], check=0)
    m = re.search(r"Voxels: grids (\d+) \| ([\d.]+) MiB", p.stdout)
    assert m and m.group(1) == "1", p.stdout


def test_light_cache_store_sees_a_changed_grid():
    """Two renders sharing an RE_LightCacheStore: the same grid reuses the
    cache; a grid changed in place (RE_scene_set_voxels, same size) is a new
    key, so the render builds its cache and matches a render without store."""
    c = relib.capi()
    L = c.lib(("scene", "render", "file", "store"))
    vals, size = _blob()
    path = relib.write_json(_volume_scene(vals, size, w=24, h=18, sun=3, use_light_cache=True,
                                          light_cache_resolution=16))
    sp = ctypes.c_void_p()
    err = ctypes.create_string_buffer(2048)
    assert L.RE_scenefile_read(path.encode(), ctypes.byref(sp), err, len(err)) == 0, err.value
    os.unlink(path)
    store = L.RE_light_cache_store_new()

    def frame(st):
        opt = c.RenderOptions(store=st)
        r = L.RE_render_new(sp, ctypes.byref(opt) if st else None)
        assert r, L.RE_scene_error(sp)
        assert L.RE_render_frame(r, None) == 0
        stats = c.Stats()
        L.RE_render_stats(r, ctypes.byref(stats))
        img = np.ctypeslib.as_array(L.RE_render_pass(r, b"Combined", None), shape=(18, 24, 4)).copy()
        L.RE_render_free(r)
        return stats.as_dict()["light_cache_reused"], img

    vl = _lib()
    try:
        assert frame(store)[0] == 0
        reused, first = frame(store)
        assert reused == 1
        moved = np.roll(np.asarray(vals).reshape(size[::-1]), 3, axis=2).astype(np.float32)
        buf = np.ascontiguousarray(moved)
        assert vl.RE_scene_set_voxels(sp, 0, *size, 1,
                                      buf.ctypes.data_as(ctypes.POINTER(ctypes.c_float))) == 0
        reused, second = frame(store)
        assert reused == 0
        assert not np.array_equal(first, second)
        assert np.array_equal(second, frame(None)[1])
        assert frame(store)[0] == 1
    finally:
        L.RE_light_cache_store_free(store)
        L.RE_scene_free(sp)


ASAN_BICLOUDS = os.path.join(relib.ROOT, "build", "asan", "bin", "biclouds")


@pytest.mark.skipif(not os.path.exists(ASAN_BICLOUDS), reason="no asan build")
def test_volume_render_is_clean_under_asan(tmp_path):
    """Two volume objects (one with a Clouds slot), a sun, the light cache:
    AddressSanitizer + UBSan (gcc) find nothing, leaks included."""
    vals, size = _blob(16)
    s = _clouds_slot(_volume_scene(vals, size, w=12, h=9, sun=2, use_light_cache=True,
                                   light_cache_resolution=8))
    s["voxels"].append({"name": "H", "size": [3, 2, 5], "values": [0.1 * i for i in range(30)],
                        "box_min": [0, -0.5, -0.5], "box_max": [1.8, 0.5, 1.5]})
    s["objects"].append({"name": "Vol2", "volume": "H", "materials": ["C"],
                         "matrix": relib.translate(0.3, 0, 0)})
    path = relib.write_json(s, str(tmp_path / "v.json"))
    p = subprocess.run([ASAN_BICLOUDS, "-b", path, "-o", str(tmp_path / "v.exr"), "-t", "2"],
                       capture_output=True, text=True, timeout=900,
                       env=dict(os.environ, ASAN_OPTIONS="detect_leaks=1"))
    assert p.returncode == 0 and "Voxels: grids 2" in p.stdout, p.stdout + p.stderr[-4000:]
    assert "runtime error" not in p.stderr and "Sanitizer" not in p.stderr, p.stderr[-4000:]
