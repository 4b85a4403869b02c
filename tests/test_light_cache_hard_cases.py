# SPDX-License-Identifier: GPL-2.0-or-later
"""The light cache on the hard cases (issue 20, part 1: "error against
marched shadows at the same SampStep, on every demo and on the hard cases:
RMSE <= 0.005 at the default resolution").  The cases of
tests/blender/demo_hard_cases.py are exported by the add-on, rendered with
marched shadows and with the cache (light_cache_resolution the default),
and compared over RGBA as tools/light_cache_json_error does.  Where the
cache declines a scene (an open mesh, a ShadStep spanning the cloud) it says
so, and the picture is marching's."""
import json
import os
import shutil
import sys

import numpy as np
import pytest

import relib

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "blender"))
import addon_runner as R  # noqa: E402

# The bound (display values: the scenes are rendered as the add-on exports them).
RMSE_MAX = 0.005
CASES = ["camera_inside", "overlapping", "opaque_inside", "ztransp", "open_mesh",
         "extreme_density", "tiny_step", "huge_step", "ten_slots", "anim_1"]
DECLINED = {"open_mesh": "not closed", "huge_step": "shad_step"}

needs_blender = pytest.mark.skipif(shutil.which(R.BLENDER) is None, reason="needs blender")


@pytest.fixture(scope="module")
def scenes(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("hard_json")
    rc, out = R.script("demo_hard_cases.py", tmp, tmp, "--export")
    assert "HARD_CASES done" in out, out[-3000:]
    return tmp


@needs_blender
@pytest.mark.parametrize("case", CASES)
def test_cached_hard_case_is_within_the_bound_of_marching(scenes, case):
    with open(scenes / f"hard_{case}.json") as f:
        s = json.load(f)
    marched = relib.render(relib.variant(s, settings={"use_light_cache": False}))
    cached = relib.render(relib.variant(s, settings={"use_light_cache": True}))
    e = float(np.sqrt(np.mean((cached.rgba - marched.rgba) ** 2)))
    st = cached.stats
    print(f"{case}: RMSE {e:.5f}, lookups {st['light_cache_lookups']}, "
          f"marched {st['light_cache_marched']}, texels {st['light_cache_texels']}")
    if case in DECLINED:
        assert st["light_cache_nodes"] == 0, st
        assert any("light cache is not used" in w and DECLINED[case] in w
                   for w in cached.warnings), cached.warnings
        assert np.array_equal(cached.rgba, marched.rgba)
        return
    assert st["light_cache_lookups"] > 0, st
    assert e <= RMSE_MAX, (case, e)
