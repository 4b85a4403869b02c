# SPDX-License-Identifier: GPL-2.0-or-later
"""A cloud on the first try (issue 17 item 1): the factory scene as a new user
has it (1000 W point lamp, Filmic), the engine chosen, the cube's material
switched to Cloud by the BI Material panel's Cloud button (its operator), the
texture's noise size set; rendered.  Prints one line per render,
"FIRST <case> <json>", with statistics of the cube's pixels; the pytest side
(tests/test_addon_ux.py) checks them.  Cases:
  first      the path above
  flat       the same with Alpha back at 1 (the texture then changes nothing)
  bi1000     the lamp given as BI energy 1000 (what the add-on passed before the
             Watts conversion)
  standard   "first" with the Standard view transform (BI's look)
  standard300  the same with the lamp at 300 W (docs/addon.md, step 8)
(addon_lib.cloud_stats).
`-- OUTDIR`."""
import json
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(__file__))
from addon_lib import args, check, cloud_stats, done  # noqa: E402

out = args()[0]
s = bpy.context.scene
check(s.view_settings.view_transform == "Filmic", "factory view transform")
s.render.engine = "BI_CLOUDS"
s.render.resolution_percentage = 15  # 288 x 162 of the factory 1920 x 1080
cube = bpy.data.objects["Cube"]
mat = cube.active_material
light = bpy.data.objects["Light"].data
check(light.type == "POINT" and light.energy == 1000.0, "factory lamp")

with bpy.context.temp_override(object=cube, material=mat):
    check(bpy.ops.bi_clouds.material_type(type="CLOUD") == {"FINISHED"}, "Cloud button")
bc = mat.bi_clouds
check(bc.type == "CLOUD" and bc.alpha == 0.0, f"type {bc.type}, alpha {bc.alpha}")
check(len(bc.texture_slots) == 1, f"{len(bc.texture_slots)} slots")
slot = bc.texture_slots[0]
check(slot.texture is not None and slot.texture.type == "CLOUDS", "slot texture")
check(slot.map_alpha == "ON" and slot.map_color == "OFF", "slot mapping")
# A second click on Cloud changes nothing.
with bpy.context.temp_override(object=cube, material=mat):
    bpy.ops.bi_clouds.material_type(type="CLOUD")
check(len(bc.texture_slots) == 1, "a second Cloud click added a slot")


def render(case):
    path = os.path.join(out, f"first_{case}.png")
    s.render.filepath = path
    bpy.ops.render.render(write_still=True)
    d = cloud_stats(path)
    print(f"FIRST {case} {json.dumps(d)}", flush=True)


render("first")
bc.alpha = 1.0
render("flat")
bc.alpha = 0.0
light.bi_clouds.energy_mode = "BI"
light.bi_clouds.bi_energy = 1000.0
render("bi1000")
light.bi_clouds.energy_mode = "WATTS"
s.view_settings.view_transform = "Standard"
render("standard")
light.energy = 300.0
render("standard300")
s.view_settings.view_transform = "Filmic"
light.energy = 1000.0

# The texture slot list's + button on a Cloud material at Alpha 1: a Clouds
# texture mapped to Alpha, and Alpha set to 0.
with bpy.context.temp_override(object=cube, material=mat):
    check(bpy.ops.bi_clouds.texture_slot_remove() == {"FINISHED"}, "slot remove")
    bc.alpha = 1.0
    check(bpy.ops.bi_clouds.texture_slot_add() == {"FINISHED"}, "slot add")
check(len(bc.texture_slots) == 1 and bc.alpha == 0.0, f"slot add: alpha {bc.alpha}")
sl = bc.texture_slots[0]
check(sl.texture.type == "CLOUDS" and sl.map_alpha == "ON" and sl.map_color == "OFF",
      "slot add mapping")
# A Surface material's new slot stays BI's default (Col, no texture).
surf = bpy.data.materials.new("Surf")
with bpy.context.temp_override(object=cube, material=surf):
    bpy.ops.bi_clouds.texture_slot_add()
check(surf.bi_clouds.texture_slots[0].texture is None
      and surf.bi_clouds.texture_slots[0].map_color == "ON", "surface slot")
done()
