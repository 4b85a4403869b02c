# SPDX-License-Identifier: GPL-2.0-or-later
"""`-- VDB OUTDIR`: a Volume object loading VDB (grid "density") with a Cloud
material rendered by BI Clouds at 48x36 (transparent sky) to OUTDIR/volume.png
and exported to OUTDIR/volume.json, then the same object with a surface material (warned, not rendered) to
OUTDIR/surface.png.  Prints "VOLUME_BOX x0 y0 x1 y1": the pixel rectangle the
grid's bound box projects to, y from the top."""
import os
import sys

import bpy
from bpy_extras.object_utils import world_to_camera_view
from mathutils import Vector

sys.path.insert(0, os.path.dirname(__file__))
from addon_lib import args, base_scene, cloud_material, render_to  # noqa: E402

vdb, out = args()[:2]
W, H = 48, 36
s = base_scene(W, H)
s.render.film_transparent = True
s.bi_clouds.alpha_mode = "PREMUL"
bpy.data.objects.remove(bpy.data.objects["Cube"])
data = bpy.data.volumes.new("Sphere")
data.filepath = vdb
ob = bpy.data.objects.new("Sphere", data)
s.collection.objects.link(ob)
ob.location = (0.3, 0.0, 0.2)
data.materials.append(cloud_material("Smoke", density=6.0, step=0.03))
render_to(os.path.join(out, "volume.png"))

xs, ys = [], []
for c in ob.bound_box:
    v = world_to_camera_view(s, s.camera, ob.matrix_world @ Vector(c))
    xs.append(v.x * W)
    ys.append((1.0 - v.y) * H)
print(f"VOLUME_BOX {min(xs):.3f} {min(ys):.3f} {max(xs):.3f} {max(ys):.3f}", flush=True)

bpy.ops.export_scene.bi_clouds(filepath=os.path.join(out, "volume.json"))
surface = bpy.data.materials.new("Surface")
surface.bi_clouds.type = "NORMAL"
data.materials[0] = surface
render_to(os.path.join(out, "surface.png"))
print("VOLUME_SCENE done", flush=True)
