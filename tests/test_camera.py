# SPDX-License-Identifier: GPL-2.0-or-later
"""The camera against Blender's own world_to_camera_view (perspective and
orthographic, lens, sensor fit, shift, resolution percentage, pixel aspect,
a scaled camera), and camera rays through the projected points."""
import ctypes
import json
import os
import subprocess

import numpy as np
import pytest

import relib


@pytest.fixture(scope="module")
def blender_cases(tmp_path_factory):
    out = str(tmp_path_factory.mktemp("cam") / "cam.json")
    script = os.path.join(relib.ROOT, "tests", "blender", "camera_points.py")
    subprocess.run(["blender", "-b", "--factory-startup", "--python-exit-code", "1",
                    "--python", script, "--", out], check=True, capture_output=True, timeout=300)
    with open(out) as f:
        return json.load(f)


def make_render(case):
    s = relib.base_scene()
    s["settings"].update(case["settings"])
    s["camera"] = dict(case["camera"])
    path = relib.write_json(s)
    c = relib.capi()
    L = c.lib(("scene", "render", "file"))
    sp = ctypes.c_void_p()
    err = ctypes.create_string_buffer(1024)
    assert L.RE_scenefile_read(path.encode(), ctypes.byref(sp), err, len(err)) == 0, err.value
    os.unlink(path)
    r = L.RE_render_new(sp, None)
    assert r, L.RE_scene_error(sp)
    return L, sp, r


def test_world_to_camera_view_matches_blender(blender_cases):
    assert len(blender_cases) == 8
    for case in blender_cases:
        L, sp, r = make_render(case)
        try:
            for p, want in zip(case["points"], case["view"]):
                if abs(want[2]) < 0.05:  # on the camera plane the projection is ill-conditioned
                    continue
                co = (ctypes.c_float * 3)(*p)
                got = (ctypes.c_float * 3)()
                L.RE_render_world_to_camera_view(r, co, got)
                np.testing.assert_allclose(list(got), want, rtol=2e-5, atol=2e-5,
                                           err_msg=f"{case['camera']} {case['settings']} at {p}")
        finally:
            L.RE_render_free(r)
            L.RE_scene_free(sp)


def test_camera_rays_pass_through_projected_points(blender_cases):
    for case in blender_cases:
        L, sp, r = make_render(case)
        w, h = L.RE_render_width(r), L.RE_render_height(r)
        try:
            for p, v in zip(case["points"], case["view"]):
                if v[2] <= 0.2:
                    continue
                o, d = (ctypes.c_float * 3)(), (ctypes.c_float * 3)()
                L.RE_render_camera_ray(r, v[0] * w, v[1] * h, o, d)
                o, d, p = np.array(o), np.array(d), np.array(p)
                assert abs(np.linalg.norm(d) - 1) < 1e-5
                # distance from p to the ray line
                t = np.dot(p - o, d)
                assert t > 0
                assert np.linalg.norm(o + t * d - p) < 1e-4 * max(1.0, t)
        finally:
            L.RE_render_free(r)
            L.RE_scene_free(sp)
