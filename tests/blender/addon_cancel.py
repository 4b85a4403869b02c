# SPDX-License-Identifier: GPL-2.0-or-later
"""A deliberately long render (many ZTransp layers, OSA 16) for the cancel
test: pytest sends SIGINT (Blender's Esc in background mode) once the
engine reports "BI Clouds: rendering", and times the "cancelled" line."""
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(__file__))
from addon_lib import args, base_scene, done  # noqa: E402

size = int(args()[0]) if args() else 800
s = base_scene(size, size)
s.bi_clouds.use_osa = True
s.bi_clouds.osa_samples = "16"
s.bi_clouds.tile_x = s.bi_clouds.tile_y = 32
m = bpy.data.materials.new("Glass")
m.bi_clouds.ztransp = True
m.bi_clouds.alpha = 0.02
cube = bpy.data.objects["Cube"]
cube.data.materials.append(m)
cube.scale = (3, 3, 3)
arr = cube.modifiers.new("layers", "ARRAY")
arr.count = 40
arr.relative_offset_displace = (0.02, 0.0, 0.0)
print("CANCEL_TEST start", flush=True)
try:
    bpy.ops.render.render()
except RuntimeError as e:
    print("render operator:", e)
print("CANCEL_TEST end", flush=True)
done()
