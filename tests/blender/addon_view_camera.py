# SPDX-License-Identifier: GPL-2.0-or-later
"""preview.view_camera against the projection it maps (blender -b): for
viewport-like projections (perspective, off-centre perspective as in the
camera view with a pan, orthographic with Blender's negative near clip) the
library's camera (RE_render_world_to_camera_view) puts world points where
the projection does.  Prints VIEW_CAMERA <case> <max error in frame widths>."""
import ctypes
import os
import random
import sys

import bpy
from mathutils import Matrix, Vector

sys.path.insert(0, os.path.dirname(__file__))
from addon_lib import base_scene  # noqa: E402
from bi_clouds import capi, export, preview  # noqa: E402


def frustum(l, r, b, t, n, f):
    return Matrix(((2 * n / (r - l), 0, (r + l) / (r - l), 0), (0, 2 * n / (t - b), (t + b) / (t - b), 0),
                   (0, 0, -(f + n) / (f - n), -2 * f * n / (f - n)), (0, 0, -1, 0)))


def ortho(l, r, b, t, n, f):
    return Matrix(((2 / (r - l), 0, 0, -(r + l) / (r - l)), (0, 2 / (t - b), 0, -(t + b) / (t - b)),
                   (0, 0, -2 / (f - n), -(f + n) / (f - n)), (0, 0, 0, 1)))


W, H = 300, 200
CASES = {"persp": frustum(-0.06, 0.06, -0.04, 0.04, 0.1, 100.0),
         "persp_offcentre": frustum(-0.03, 0.09, -0.01, 0.07, 0.1, 100.0),
         "ortho": ortho(-4.5, 1.5, -1.0, 3.0, -50.0, 50.0)}
view = (Matrix.Translation((0.3, -0.2, 0.5)) @ Matrix.Rotation(0.4, 4, "X")
        @ Matrix.Translation((-1.0, 12.0, -3.0)))
base_scene(W, H)
L = capi.lib()
rnd = random.Random(1)
for name, P in CASES.items():
    sc, _ = export.export_scene(bpy.context.evaluated_depsgraph_get(), L=L)
    fields, aspect = preview.view_camera(P, view)
    for k, v in list(preview.pass_settings(W, H, aspect, 1, 0).items()) + list(fields.items()):
        sc.set(capi.SETTINGS if k in ("resolution_x", "resolution_y", "percentage", "osa",
                                      "pixel_aspect_x", "pixel_aspect_y") else capi.CAMERA, 0, k, v)
    r = L.RE_render_new(sc.ptr, None)
    assert r, sc.error()
    worst = 0.0
    for _ in range(200):
        ndc = Vector((rnd.uniform(-1, 1), rnd.uniform(-1, 1), rnd.uniform(-0.9, 0.9), 1.0))
        w = (P @ view).inverted() @ ndc
        co = (ctypes.c_float * 3)(*(w.xyz / w.w))
        out = (ctypes.c_float * 3)()
        L.RE_render_world_to_camera_view(r, co, out)
        worst = max(worst, abs(out[0] - (ndc.x + 1) / 2), abs(out[1] - (ndc.y + 1) / 2) * H / W)
    L.RE_render_free(r)
    sc.free()
    print(f"VIEW_CAMERA {name} {worst:.2e}", flush=True)
