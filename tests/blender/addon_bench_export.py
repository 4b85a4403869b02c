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
# For comparison: the same reads into mismatched dtypes (float64 / int64),
# which foreach_get converts element by element.
import numpy as np  # noqa: E402
me = bpy.context.active_object.evaluated_get(dg).data
me.calc_loop_triangles()
for label, fd, idt in (("float32/int32", np.float32, np.int32),
                       ("float64/int64", np.float64, np.int64)):
    t0 = time.perf_counter()
    co = np.empty(len(me.vertices) * 3, dtype=fd)
    me.vertices.foreach_get("co", co)
    tris = np.empty(len(me.loop_triangles) * 3, dtype=idt)
    me.loop_triangles.foreach_get("vertices", tris)
    print(f"EXPORT_DTYPE {label} foreach_get {time.perf_counter() - t0:.4f} s")
done()
