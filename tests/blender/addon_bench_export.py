# SPDX-License-Identifier: GPL-2.0-or-later
"""Export throughput: a ~2 M triangle mesh through the exporter (evaluated
mesh, loop triangles, foreach_get into float32/int32 arrays, RE_scene_set_mesh).
Prints "EXPORT_BENCH triangles <n> seconds <t> rate <tri/s>"."""
import os
import sys
import time

import bpy

sys.path.insert(0, os.path.dirname(__file__))
from addon_lib import base_scene, done, export  # noqa: E402

s = base_scene()
bpy.data.objects.remove(bpy.data.objects["Cube"])
bpy.ops.mesh.primitive_grid_add(x_subdivisions=1000, y_subdivisions=1000, size=4)
dg = bpy.context.evaluated_depsgraph_get()
best = None
for _ in range(3):
    t0 = time.perf_counter()
    sc, info = export.export_scene(dg)
    t = time.perf_counter() - t0
    sc.free()
    best = t if best is None else min(best, t)
n = info["triangles"]
print(f"EXPORT_BENCH triangles {n} seconds {best:.4f} rate {n / best:.0f} "
      f"(mesh part {info['mesh_time']:.4f} s)")
done()
