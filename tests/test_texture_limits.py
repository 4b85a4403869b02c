# SPDX-License-Identifier: GPL-2.0-or-later
"""Float-to-int truncations at their limits (tests/c/test_texture_limits.c): Wood's Saw
wave past a / 2pi = 2^31, at the infinities and NaN against Blender 3.4.1's
Texture.evaluate (tests/blender/texture_wave_limits.py), and Map To Hard of NaN and
infinite texture values against BI's clamp-then-truncate.  Under the clang-ubsan
variant (tests/test_sanitizers.py) the same program proves the truncations defined."""
import os
import re
import subprocess

import relib
from test_textures import _blender_json


def _run(args):
    exe = os.path.join(relib.BIN, "test_texture_limits")
    assert os.path.exists(exe), f"{exe} missing: build first (tools/build)"
    p = subprocess.run([exe] + args, capture_output=True, text=True, timeout=120)
    print(p.stdout)
    m = re.search(r"(\d+) passed, (\d+) failed", p.stdout)
    assert m, p.stdout + p.stderr
    return p, int(m.group(1)), int(m.group(2))


def test_saw_matches_blender_past_int():
    ref = _blender_json("texture_wave_limits.py", "texture_wave_limits")
    p, passed, failed = _run([ref])
    assert p.returncode == 0 and failed == 0, p.stdout + p.stderr
    assert passed >= 4 * 4 * 50  # 4 configurations x 54 points x 4 channels


def test_map_to_hard_of_nan_and_inf():
    p, passed, failed = _run([])
    assert p.returncode == 0 and failed == 0, p.stdout + p.stderr
    assert passed >= 14


def _hard_nan_scene(clamp):
    """A Phong quad whose Map To Hard slot (factor 1e30) gets Wood's unclamped Saw of
    Global coordinates times 1e29: tin up to ~1e31, so 128 (tin f + (1 - tin f) 50 / 128)
    is inf - inf = NaN where tin f overflows, hardness INT_MIN (as BI), and
    powf(n.h, INT_MIN) an infinite specular.  Clamped, tin stays 0..1: all finite."""
    s = relib.base_scene(16, 12)
    s["textures"] = [{"name": "W", "type": "WOOD", "noise_basis_2": "SAW", "use_clamp": clamp}]
    s["materials"] = [{"name": "S", "spec": 0.5, "hard": 50, "specular_shader": "PHONG",
                       "mtex": [{"texture": "W", "texture_coords": "GLOBAL", "map_color": 0,
                                 "map_hard": 1, "hard_factor": 1e30, "scale": [1e29] * 3}]}]
    s["meshes"] = [relib.quad_mesh(size=2)]
    s["objects"] = [{"name": "Q", "mesh": "Quad", "materials": ["S"]}]
    s["lamps"] = [{"name": "P", "type": "LOCAL", "matrix": relib.translate(0.5, 0.3, 2)}]
    return s


def test_nonfinite_pass_values_counted_and_reported():
    """store_pixel replaces a NaN or infinite value (Combined 0) and counts it in the
    render's nonfinite_replaced; biclouds warns.  The clamped control counts none."""
    import numpy as np
    bad = relib.render(_hard_nan_scene(False), allow_nonfinite=True)
    good = relib.render(_hard_nan_scene(True))
    assert good.stats["nonfinite_replaced"] == 0
    n = bad.stats["nonfinite_replaced"]
    assert n > 0
    for r in (bad, good):
        assert all(np.isfinite(p).all() for p in r.passes.values())
    # each bad value zeroed one Combined channel of a lit pixel: as many exact zeros more
    zeros = int((bad.rgba == 0).sum()) - int((good.rgba == 0).sum())
    assert 0 < zeros <= n
    path = relib.write_json(_hard_nan_scene(False))
    try:
        p = relib.run_biclouds(["-b", path, "-o", os.path.join(relib.OUT, "hard_nan_#.exr"), "-q"],
                               check=0, allow_nonfinite=True)
    finally:
        os.unlink(path)
    assert f"{n} pass values came out NaN or Inf" in p.stderr, p.stderr
