# SPDX-License-Identifier: GPL-2.0-or-later
"""Volume data BI Clouds cannot render (issue 17 item 3, issue 19): a Volume
object without a file, a fluid (smoke) domain not baked and Motion Blur each
give a warning naming the object or the setting.  Prints "CASE plain" and renders the scene without
them, then "CASE unsupported" and renders it with all three; `-- OUTDIR`."""
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(__file__))
from addon_lib import args, base_scene, check, done, render_to  # noqa: E402

out = args()[0]
s = base_scene(32, 24)
print("CASE plain", flush=True)
render_to(os.path.join(out, "plain.png"))

vol = bpy.data.objects.new("Fog Volume", bpy.data.volumes.new("FogData"))
s.collection.objects.link(vol)
bpy.ops.mesh.primitive_cube_add(size=4.0, location=(0.0, 0.0, 1.0))
domain = bpy.context.active_object
domain.name = "Smoke Domain"
md = domain.modifiers.new("Fluid", "FLUID")
md.fluid_type = "DOMAIN"
md.domain_settings.cache_directory = os.path.join(out, "cache_fluid")
md.domain_settings.cache_type = "ALL"  # baked only on request: not baked (Replay simulates)
s.render.use_motion_blur = True
check(vol.type == "VOLUME", vol.type)
print("CASE unsupported", flush=True)
render_to(os.path.join(out, "unsupported.png"))
done()
