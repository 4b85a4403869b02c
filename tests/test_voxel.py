# SPDX-License-Identifier: GPL-2.0-or-later
"""Voxel grids (issue 19): the C program tests/c/test_voxel.c checks the
sparse grid's sampling (every interpolation and extension against closed
forms), its bounds over random boxes and its memory; here the files
(.bvox, raw 8-bit, OpenVDB written by bin/biclouds_vdb_write), their
errors, the public API and the scene file."""
import ctypes
import json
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


def test_grid_c_program():
    p = subprocess.run([os.path.join(relib.BIN, "test_voxel")], capture_output=True, text=True,
                       timeout=600)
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


def test_volume_object_is_refused_until_the_medium_exists(L):
    """MEDIUM_VOXEL is not built yet: a volume object fails validation with a
    message saying so (never a render that ignores the grid)."""
    sc = L.RE_scene_new()
    v = L.RE_scene_add(sc, VOXEL, b"V")
    assert L.RE_scene_set_voxels(sc, v, 1, 1, 1, 1, _fv([1.0])) == 0
    o = L.RE_scene_add(sc, 7, b"Smoke")
    assert L.RE_scene_set_string(sc, 7, o, b"volume", b"V") == 0
    L.RE_scene_validate.argtypes = [ctypes.c_void_p]
    assert L.RE_scene_validate(sc) == 2
    assert "object 'Smoke'" in L.RE_scene_error(sc).decode()
    assert "not implemented" in L.RE_scene_error(sc).decode()
    L.RE_scene_free(sc)
