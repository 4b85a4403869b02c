# SPDX-License-Identifier: GPL-2.0-or-later
"""Registration and defaults: the engine, the panels, and every add-on
property that feeds a C field has the C table's default (two tables written
independently: properties.py and props_*.c)."""
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(__file__))
from addon_lib import base_scene, capi, check, done  # noqa: E402

engines = {c.bl_idname: c for c in bpy.types.RenderEngine.__subclasses__()}
check("BI_CLOUDS" in engines, "engine BI_CLOUDS not registered")
check(engines["BI_CLOUDS"].bl_label == "Blender Internal Clouds", "engine label")
import bi_clouds  # noqa: E402
check(bi_clouds.bl_info["name"] == "BI Clouds" and bi_clouds.bl_info["blender"] == (3, 4, 0)
      and bi_clouds.bl_info["license"] == "GPL-2.0-or-later", "bl_info")
s = base_scene()
check(s.render.engine == "BI_CLOUDS", "engine selectable")
for panel in ("RENDER_PT_format", "RENDER_PT_output", "RENDER_PT_frame_range",
              "DATA_PT_lens", "DATA_PT_camera", "TEXTURE_PT_clouds",
              "EEVEE_MATERIAL_PT_context_material", "WORLD_PT_context_world"):
    check("BI_CLOUDS" in getattr(bpy.types, panel).COMPAT_ENGINES, f"{panel} not shown")
for panel in ("RENDER_PT_bi_clouds", "MATERIAL_PT_bi_clouds", "MATERIAL_PT_bi_clouds_textures",
              "DATA_PT_bi_clouds_lamp", "DATA_PT_bi_clouds_shadow", "WORLD_PT_bi_clouds",
              "WORLD_PT_bi_clouds_preview"):
    check(hasattr(bpy.types, panel), f"{panel} not registered")
check(hasattr(bpy.types, "EXPORT_SCENE_OT_bi_clouds"), "export operator")

L = capi.lib()
check(L.version == capi.EXPECTED_VERSION, f"library version {L.version}")
sc = capi.Scene(L)
mat = bpy.data.materials.new("M")
light = bpy.data.lights.new("L", "POINT")
world = bpy.data.worlds.new("W")
mat.bi_clouds.texture_slots.add()
slot = mat.bi_clouds.texture_slots[0]
m_id = sc.add(capi.MATERIAL, "M")
l_id = sc.add(capi.LAMP, "L")
pairs = [(capi.MATERIAL, m_id, mat.bi_clouds), (capi.LAMP, l_id, light.bi_clouds),
         (capi.WORLD, 0, world.bi_clouds), (capi.SETTINGS, 0, s.bi_clouds),
         (capi.MTEX, m_id * capi.MAX_MTEX, slot)]
compared = 0
from bi_clouds.export import MAP_VALUES  # noqa: E402
for dtype, i, group, in pairs:
    for field, (kind, doc) in sc.fields(dtype).items():
        if not hasattr(group, field) or kind == "ref":
            continue
        v = getattr(group, field)
        c = sc.get(dtype, i, field)
        if isinstance(v, str) and v in MAP_VALUES:
            v = MAP_VALUES[v]
        if hasattr(v, "__len__") and not isinstance(v, str):
            ok = all(abs(a - b) < 1e-5 for a, b in zip(v, c))
        elif isinstance(v, str):
            ok = v == c
        else:
            ok = abs(float(v) - float(c)) < 1e-5 * max(1, abs(float(c)))
        check(ok, f"{capi.fields and dtype}:{field}: add-on default {v!r} != C default {c!r}")
        compared += 1
print("compared defaults:", compared)
check(compared >= 60, f"only {compared} defaults compared")

# Every value the UI lets a user set (a property's hard min and max, as
# Blender stores it: float32) is one the library accepts.
limits = 0
for dtype, i, group, in pairs:
    for field, (kind, doc) in sc.fields(dtype).items():
        p = group.bl_rna.properties.get(field)
        if p is None or p.type not in ("FLOAT", "INT") or getattr(p, "array_length", 0):
            continue
        for lim in (p.hard_min, p.hard_max):
            setattr(group, field, lim)
            v = getattr(group, field)
            try:
                sc.set(dtype, i, field, v)
            except capi.SceneError as e:
                check(False, f"{field} = {v!r} (the property's limit) refused: {e}")
            limits += 1
print("property limits accepted:", limits)
check(limits >= 80, f"only {limits} limits checked")
# Material type and Cloud settings exist with the thesis's names.
for p in ("type", "density", "samp_step", "shad_density", "shad_step", "phase", "asymmetry",
          "emission", "jitter", "depth_cutoff"):
    check(p in mat.bi_clouds.bl_rna.properties, p)
# Tooltips say the unit and the effect on render time (issue 6).
for p, words in (("samp_step", ("Blender units", "time")), ("shad_step", ("Blender units", "time")),
                 ("density", ("Blender unit", "time")), ("shad_density", ("Blender unit",)),
                 ("depth_cutoff", ("time",)), ("jitter", ("time",))):
    doc = mat.bi_clouds.bl_rna.properties[p].description
    check(all(w in doc for w in words), f"{p} tooltip lacks {words}: {doc!r}")
sc.free()
done()
