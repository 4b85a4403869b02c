# SPDX-License-Identifier: GPL-2.0-or-later
"""`-- OUTDIR`: build and bake a small Mantaflow smoke domain for
tests/test_voxel_blender.py and save it as OUTDIR/smoke.blend (cache in
OUTDIR/cache, resolution 32, frames 1..3, saved before the bake so the cache
path is relative to the file), BI Clouds at 64x48 with a transparent sky.
Prints "DOMAIN_BOX x0 y0 x1 y1": the pixel rectangle the domain's eight
corners project to, y from the top."""
import os
import sys

import bpy
from bpy_extras.object_utils import world_to_camera_view
from mathutils import Vector

sys.path.insert(0, os.path.dirname(__file__))
from addon_lib import args, check  # noqa: E402

RESOLUTION = 32
FRAMES = 3
W, H = 64, 48

out = args()[0]
# The domain and flow first, baked, then the rest of the scene: built in the
# other order (camera, lamp, world, render settings first) Blender 3.4.1 failed
# to bake in the background ("'NoneType' object has no attribute 'getDataPointer'").
bpy.ops.wm.read_homefile(use_empty=True)
bpy.ops.wm.save_as_mainfile(filepath=os.path.join(out, "smoke.blend"))
bpy.ops.mesh.primitive_cube_add(location=(0.0, 0.0, 1.0))
dom = bpy.context.object
bpy.ops.mesh.primitive_uv_sphere_add(location=(0.0, 0.0, 0.3), radius=0.25)
flow = bpy.context.object
md = dom.modifiers.new("Fluid", "FLUID")
md.fluid_type = "DOMAIN"
ds = md.domain_settings
ds.domain_type = "GAS"
ds.resolution_max = RESOLUTION
ds.cache_directory = "//cache"
ds.cache_type = "ALL"
ds.cache_frame_start, ds.cache_frame_end = 1, FRAMES
ds.use_noise = False
fm = flow.modifiers.new("Fluid", "FLUID")
fm.fluid_type = "FLOW"
fm.flow_settings.flow_type = "BOTH"
fm.flow_settings.flow_behavior = "INFLOW"
s = bpy.context.scene
s.frame_start, s.frame_end = 1, FRAMES
with bpy.context.temp_override(object=dom, active_object=dom):
    check(bpy.ops.fluid.bake_all() == {"FINISHED"}, "bake failed")
check(os.path.exists(os.path.join(out, "cache", "data", f"fluid_data_{FRAMES:04d}.vdb")),
      os.listdir(out))
flow.hide_render = flow.hide_viewport = True  # the export operator reads the viewport depsgraph

s.render.engine = "BI_CLOUDS"
s.render.resolution_x, s.render.resolution_y, s.render.resolution_percentage = W, H, 100
s.view_settings.view_transform = "Standard"
s.render.image_settings.file_format = "PNG"
s.render.image_settings.color_mode = "RGBA"
s.bi_clouds.alpha_mode = "PREMUL"
s.world = bpy.data.worlds.new("World")
cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
s.collection.objects.link(cam)
cam.location = (0.0, -6.0, 1.0)
cam.rotation_euler = (Vector((0.0, 0.0, 1.0)) - cam.location).to_track_quat("-Z", "Y").to_euler()
s.camera = cam
sun = bpy.data.objects.new("Sun", bpy.data.lights.new("Sun", "SUN"))
s.collection.objects.link(sun)
sun.rotation_euler = (0.6, 0.2, 0.0)
m = bpy.data.materials.new("Smoke")
m.bi_clouds.type = "CLOUD"
m.bi_clouds.density = 20.0
m.bi_clouds.samp_step = m.bi_clouds.shad_step = 0.05
dom.data.materials.append(m)
bpy.ops.wm.save_as_mainfile(filepath=os.path.join(out, "smoke.blend"))

xs, ys = [], []
for c in dom.bound_box:
    v = world_to_camera_view(s, cam, dom.matrix_world @ Vector(c))
    xs.append(v.x * W)
    ys.append((1.0 - v.y) * H)
print(f"DOMAIN_BOX {min(xs):.3f} {min(ys):.3f} {max(xs):.3f} {max(ys):.3f}", flush=True)
print("VOXEL_SCENE done", flush=True)
