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
