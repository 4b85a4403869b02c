# SPDX-License-Identifier: GPL-2.0-or-later
"""The shared library as a product (issue 18, item 4): it exports only the
public RE_ API (built with -fvisibility=hidden, RE_API marks what is
public), its counters are named by the library itself (RE_stats_count /
RE_stats_name, the RE_STATS_COUNTERS table) and one constructor takes the
options (RE_render_new)."""
import ctypes
import re
import shutil
import subprocess

import pytest

import relib
import test_clouds as tc


def exported(path):
    p = subprocess.run(["nm", "-D", "--defined-only", path], capture_output=True, text=True,
                       check=True)
    return [line.split()[-1] for line in p.stdout.splitlines() if line.strip()]


@pytest.mark.skipif(shutil.which("nm") is None, reason="no nm")
def test_the_shared_library_exports_only_re_symbols():
    names = exported(relib.LIB)
    assert "RE_render_new" in names and "RE_stats_name" in names, names
    leaked = [n for n in names if not n.startswith("RE_")]
    assert leaked == [], leaked
    # and every function a public header declares is exported
    headers = subprocess.run(
        "cat " + relib.ROOT + "/source/render/extern/include/RE_*.h", shell=True,
        capture_output=True, text=True, check=True).stdout
    declared = set(re.findall(r"^RE_API [^;(]*?\b(RE_\w+)\(", headers, re.M))
    assert len(declared) > 50
    assert declared - set(names) == set(), declared - set(names)
    # and every function they declare is marked RE_API (else it is not exported)
    unmarked = [ln for ln in headers.splitlines()
                if re.match(r"[A-Za-z_][\w \*]*\bRE_\w+\(", ln)
                and not ln.startswith(("RE_API ", "typedef "))]
    assert unmarked == [], unmarked


def test_counters_are_named_by_the_library():
    c = relib.capi()
    L = c.lib()
    n = L.RE_stats_count()
    names = [L.RE_stats_name(i).decode() for i in range(n)]
    assert len(set(names)) == n > 20
    assert names[0] == "camera_samples" and "end_probes" in names
    assert L.RE_stats_name(n) is None and L.RE_stats_name(-1) is None
    assert all(L.RE_stats_doc(i) for i in range(n))
    # the ctypes mirror is built from them and has RE_Stats's size: its last
    # counter lies where the C struct's does (the header's field list)
    header = open(relib.ROOT + "/source/render/extern/include/RE_render.h").read()
    table = re.findall(r"^  X\((\w+), (?:SUM|ONCE), ", header, re.M)
    assert table == names
    Stats = c.stats_type(L)
    assert [f for f, _ in Stats._fields_[4:]] == names
    assert ctypes.sizeof(Stats) == 24 + 8 * n


def test_stats_values_by_index_match_the_fields():
    c = relib.capi()
    L = c.lib(("scene", "render", "file"))
    value = L.cdll.RE_stats_value
    value.restype = ctypes.c_uint64
    value.argtypes = [ctypes.c_void_p, ctypes.c_int]
    sp = ctypes.c_void_p()
    err = ctypes.create_string_buffer(1024)
    path = relib.write_json(tc.cloud_scene(w=12, h=8))
    assert L.RE_scenefile_read(path.encode(), ctypes.byref(sp), err, len(err)) == 0, err.value
    r = L.RE_render_new(sp, None)
    assert r and L.RE_render_frame(r, None) == 0
    st = c.stats_type(L)()
    L.RE_render_stats(r, ctypes.byref(st))
    d = st.as_dict()
    assert d["volume_samples"] > 0 and d["camera_samples"] == 12 * 8
    for i in range(L.RE_stats_count()):
        assert value(ctypes.byref(st), i) == d[L.RE_stats_name(i).decode()]
    assert value(ctypes.byref(st), L.RE_stats_count()) == 0
    L.RE_render_free(r)
    L.RE_scene_free(sp)


def test_no_options_and_zeroed_options_are_the_same_render():
    c = relib.capi()
    L = c.lib(("scene", "render", "file"))
    sp = ctypes.c_void_p()
    err = ctypes.create_string_buffer(1024)
    path = relib.write_json(tc.cloud_scene(w=12, h=8))
    assert L.RE_scenefile_read(path.encode(), ctypes.byref(sp), err, len(err)) == 0, err.value
    imgs = []
    for opt in (None, ctypes.byref(c.RenderOptions())):
        r = L.RE_render_new(sp, opt)
        assert r and L.RE_render_frame(r, None) == 0
        ptr = L.RE_render_pass(r, b"Combined", None)
        imgs.append(bytes(ctypes.string_at(ptr, 12 * 8 * 4 * 4)))
        L.RE_render_free(r)
    L.RE_scene_free(sp)
    assert imgs[0] == imgs[1] and any(imgs[0])
