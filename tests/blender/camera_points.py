# SPDX-License-Identifier: GPL-2.0-or-later
"""Run in Blender: for several camera set-ups, Blender's own
world_to_camera_view of sample points.  Writes JSON to the path after '--'."""
import json
import random
import sys

import bpy
from bpy_extras.object_utils import world_to_camera_view
from mathutils import Euler, Vector

out = sys.argv[sys.argv.index("--") + 1]
rng = random.Random(7)
scene = bpy.context.scene
cam_data = bpy.data.cameras.new("Cam")
cam = bpy.data.objects.new("Cam", cam_data)
scene.collection.objects.link(cam)
scene.camera = cam

cases = []
setups = [
    dict(type="PERSP", lens=50, sensor_fit="AUTO", res=(640, 480), pct=100, asp=(1, 1)),
    dict(type="PERSP", lens=24, sensor_fit="AUTO", res=(480, 640), pct=50, asp=(1, 1)),
    dict(type="PERSP", lens=35, sensor_fit="HORIZONTAL", res=(320, 240), pct=100, asp=(1, 1), shift=(0.2, -0.1)),
    dict(type="PERSP", lens=85, sensor_fit="VERTICAL", res=(300, 500), pct=100, asp=(1, 1), sensor=(32, 20)),
    dict(type="PERSP", lens=40, sensor_fit="AUTO", res=(400, 300), pct=100, asp=(2, 1)),
    dict(type="PERSP", lens=40, sensor_fit="AUTO", res=(400, 300), pct=100, asp=(1, 3), shift=(-0.3, 0.25)),
    dict(type="ORTHO", ortho_scale=7.5, sensor_fit="AUTO", res=(640, 360), pct=100, asp=(1, 1)),
    dict(type="ORTHO", ortho_scale=3.0, sensor_fit="VERTICAL", res=(200, 400), pct=100, asp=(1, 1), shift=(0.1, 0.4)),
]
for k, st in enumerate(setups):
    cam_data.type = st["type"]
    if st["type"] == "PERSP":
        cam_data.lens = st["lens"]
    else:
        cam_data.ortho_scale = st["ortho_scale"]
    cam_data.sensor_fit = st["sensor_fit"]
    cam_data.sensor_width, cam_data.sensor_height = st.get("sensor", (36, 24))
    cam_data.shift_x, cam_data.shift_y = st.get("shift", (0, 0))
    cam_data.clip_start, cam_data.clip_end = 0.1, 1000
    scene.render.resolution_x, scene.render.resolution_y = st["res"]
    scene.render.resolution_percentage = st["pct"]
    scene.render.pixel_aspect_x, scene.render.pixel_aspect_y = st["asp"]
    cam.location = (rng.uniform(-5, 5), rng.uniform(-8, -3), rng.uniform(1, 4))
    cam.rotation_euler = Euler((rng.uniform(1.0, 1.4), rng.uniform(-0.2, 0.2), rng.uniform(-0.5, 0.5)))
    cam.scale = (1.0 + k * 0.1, 1.0, 0.7)  # scale must not matter
    bpy.context.view_layer.update()
    pts, res = [], []
    for _ in range(60):
        p = Vector((rng.uniform(-6, 6), rng.uniform(-2, 8), rng.uniform(-3, 5)))
        v = world_to_camera_view(scene, cam, p)
        pts.append(list(p))
        res.append(list(v))
    cases.append(dict(camera=dict(type=st["type"], lens=cam_data.lens, ortho_scale=cam_data.ortho_scale,
                                  sensor_width=cam_data.sensor_width, sensor_height=cam_data.sensor_height,
                                  sensor_fit=st["sensor_fit"], shift_x=cam_data.shift_x,
                                  shift_y=cam_data.shift_y, clip_start=cam_data.clip_start,
                                  clip_end=cam_data.clip_end,
                                  matrix=[list(r) for r in cam.matrix_world]),
                      settings=dict(resolution_x=st["res"][0], resolution_y=st["res"][1],
                                    percentage=st["pct"], pixel_aspect_x=float(st["asp"][0]),
                                    pixel_aspect_y=float(st["asp"][1])),
                      points=pts, view=res))
with open(out, "w") as f:
    json.dump(cases, f)
