# SPDX-License-Identifier: GPL-2.0-or-later
"""Issue 18 item 4: the benchmark programs use only the public API.  The
compiled texture stack (RE_texture.h: RE_texture_stack_new / _eval_n) gives
what RE_texture_stack_evaluate gives point by point, and the tracer
(RE_bench.h) the face lists of a known mesh, alone and in packets."""
import ctypes
import glob
import os
import re
from ctypes import POINTER, c_float, c_int, c_long, c_void_p

import numpy as np
import pytest

import relib


class Point(ctypes.Structure):  # RE_TexPoint
    _fields_ = [("glob", c_float * 3), ("orco", c_float * 3), ("normal", c_float * 3),
                ("uv", c_float * 2), ("window", c_float * 2)]


class Channels(ctypes.Structure):  # RE_TexChannels
    _fields_ = [("col", c_float * 3), ("alpha", c_float), ("emit", c_float), ("ref", c_float),
                ("spec", c_float), ("hard", c_float), ("amb", c_float)]


def _bind(L, name, restype, argtypes):
    fn = getattr(L.cdll, name)
    fn.restype, fn.argtypes = restype, argtypes
    return fn


def test_benchmarks_include_only_public_headers():
    srcs = glob.glob(os.path.join(relib.ROOT, "source", "bench", "*.c"))
    assert len(srcs) >= 2
    for src in srcs:
        quoted = re.findall(r'^#include "([^"]+)"', open(src).read(), re.M)
        assert quoted and all(re.fullmatch(r"RE_\w+\.h", h) for h in quoted), (src, quoted)


def _cube(sc, c, name="Cube", half=1.0):
    co = np.array([[x, y, z] for z in (-half, half) for y in (-half, half) for x in (-half, half)],
                  dtype=np.float32)
    quads = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    tris = np.array([t for a, b, d, e in quads for t in ((a, b, d), (a, d, e))], dtype=np.int32)
    sc.set_mesh(sc.add(c.MESH, name), co, tris, None)


def _stack_scene(c):
    sc = c.Scene(c.lib(("scene",)))
    for name, ttype in (("N", "CLOUDS"), ("W", "WOOD")):
        t = sc.add(c.TEXTURE, name)
        sc.set(c.TEXTURE, t, "type", ttype)
    m = sc.add(c.MATERIAL, "M")
    sc.set(c.MATERIAL, m, "type", "CLOUD")
    sc.set(c.MATERIAL, m, "alpha", 0.25)
    for s, (tex, blend) in enumerate((("N", "MIX"), ("W", "MULTIPLY"))):
        sc.set(c.MTEX, m * c.MAX_MTEX + s, "texture", tex)
        sc.set(c.MTEX, m * c.MAX_MTEX + s, "map_alpha", 1)
        sc.set(c.MTEX, m * c.MAX_MTEX + s, "blend_type", blend)
    sc.set(c.MTEX, m * c.MAX_MTEX + 1, "texture_coords", "GLOBAL")
    return sc, m


def test_compiled_stack_matches_point_by_point_evaluation():
    c = relib.capi()
    L = c.lib(("scene",))
    new = _bind(L, "RE_texture_stack_new", c_void_p, [c_void_p, c_int, POINTER(c_int)])
    free = _bind(L, "RE_texture_stack_free", None, [c_void_p])
    chans = _bind(L, "RE_texture_stack_channels", None, [c_void_p, POINTER(Channels)])
    eval_n = _bind(L, "RE_texture_stack_eval_n", None,
                   [c_void_p, POINTER(Point), POINTER(Channels), c_int])
    one = _bind(L, "RE_texture_stack_evaluate", c_int,
                [c_void_p, c_int, POINTER(Point), POINTER(Channels)])
    sc, m = _stack_scene(c)
    status = c_int(-1)
    st = new(sc.ptr, m, ctypes.byref(status))
    assert st and status.value == 0
    try:
        base = Channels()
        chans(st, ctypes.byref(base))
        assert base.alpha == pytest.approx(0.25) and list(base.col) == pytest.approx([0.8] * 3)
        assert base.hard == 50  # the material's defaults, as the renderer starts a sample
        rng = np.random.default_rng(7)
        n = 37  # more than one batch of 16, not a multiple
        pts = (Point * n)()
        for p in pts:
            p.orco[:] = rng.uniform(-1, 1, 3).tolist()
            p.glob[:] = rng.uniform(-3, 3, 3).tolist()
        ch = (Channels * n)(*([base] * n))
        eval_n(st, pts, ch, n)
        alphas = []
        for i in range(n):
            ref = Channels.from_buffer_copy(base)
            assert one(sc.ptr, m, ctypes.byref(pts[i]), ctypes.byref(ref)) == 0
            assert bytes(ref) == bytes(ch[i]), i  # bit for bit
            alphas.append(ch[i].alpha)
        assert len(set(alphas)) > n // 2  # the points gave different densities
        eval_n(st, pts, ch, 0)  # nothing
        eval_n(None, pts, ch, n)
    finally:
        free(st)
    free(None)
    st = new(sc.ptr, 99, ctypes.byref(status))
    assert not st and status.value == c.ERROR_ARGUMENT and "99" in sc.error()
    sc.set(c.MTEX, m * c.MAX_MTEX, "texture", "Missing")
    assert not new(sc.ptr, m, ctypes.byref(status)) and status.value == c.ERROR_SCENE
    assert "Missing" in sc.error()


def test_tracer_face_lists_alone_and_in_packets():
    c = relib.capi()
    L = c.lib(("scene",))
    new = _bind(L, "RE_tracer_new", c_void_p, [c_void_p])
    free = _bind(L, "RE_tracer_free", None, [c_void_p])
    count = _bind(L, "RE_tracer_triangle_count", c_long, [c_void_p])
    F3 = c_float * 3
    one = _bind(L, "RE_tracer_facelist", c_int,
                [c_void_p, POINTER(c_float), POINTER(c_float), c_float, c_float, c_int])
    packet = _bind(L, "RE_tracer_facelist_packet", None,
                   [c_void_p, c_int, POINTER(F3), POINTER(F3), POINTER(c_float), POINTER(c_float),
                    c_int, POINTER(c_int)])
    sc = c.Scene(L)
    _cube(sc, c)
    for k, x in enumerate((0.0, 5.0)):  # two cubes along X
        o = sc.add(c.OBJECT, f"Cube{k}")
        sc.set(c.OBJECT, o, "mesh", "Cube")
        sc.set(c.OBJECT, o, "matrix", [1, 0, 0, x, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1])
    rt = new(sc.ptr)
    assert rt
    try:
        assert count(rt) == 24
        # rays along +X at heights z: through both cubes (4 crossings), or above them (0)
        zs = [-1.45 + 0.2 * i for i in range(16)]
        orig = (F3 * 16)(*[F3(-10.0, 0.1, z) for z in zs])
        dirs = (F3 * 16)(*[F3(1.0, 0.0, 0.0) for _ in zs])
        tmin = (c_float * 16)(*[0.0] * 16)
        tmax = (c_float * 16)(*[1e30] * 16)
        want = [4 if abs(z) < 1 else 0 for z in zs]
        assert 0 in want and 4 in want
        for transparent, expect in ((1, want), (0, [min(w, 1) for w in want])):
            alone = [one(rt, orig[i], dirs[i], 0.0, 1e30, transparent) for i in range(16)]
            assert alone == expect, (transparent, alone)
            for n in (16, 5):
                got = (c_int * 16)(*[-7] * 16)
                packet(rt, n, orig, dirs, tmin, tmax, transparent, got)
                assert list(got)[:n] == expect[:n] and list(got)[n:] == [-7] * (16 - n)
        assert one(rt, orig[8], dirs[8], 0.0, 12.0, 1) == 2  # tmax ends before the second cube
        got = (c_int * 16)(*[-7] * 16)
        packet(rt, 17, orig, dirs, tmin, tmax, 1, got)  # more than a packet: untouched
        packet(rt, 0, orig, dirs, tmin, tmax, 1, got)
        assert list(got) == [-7] * 16
    finally:
        free(rt)
    free(None)
    o = sc.add(c.OBJECT, "Bad")
    sc.set(c.OBJECT, o, "mesh", "NoSuchMesh")
    assert not new(sc.ptr) and "NoSuchMesh" in sc.error()
