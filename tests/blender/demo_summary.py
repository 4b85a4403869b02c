# SPDX-License-Identifier: GPL-2.0-or-later
"""`-- FILE.blend ...`: print one line "SUMMARY <file> <json>" per file with
what a demo is made of: render settings, world, objects (matrices), lights,
cameras, materials with their BI Clouds settings and texture slots, textures.
Every simple RNA property is listed (floats rounded), pointers by name, so
two files built the same way give the same summary."""
import json
import os
import sys

import bpy

SIMPLE = {"BOOLEAN", "INT", "FLOAT", "STRING", "ENUM"}
# Properties that differ between two saves of the same content.
SKIP = {"rna_type", "name_full", "is_evaluated", "session_uid", "users", "tag",
        "is_runtime_data", "is_missing", "filepath", "is_dirty", "is_library_indirect",
        "use_extra_user", "is_embedded_data"}


def value(v):
    if isinstance(v, float):
        return round(v, 5)
    if hasattr(v, "__len__") and not isinstance(v, str):
        try:
            return [value(x) for x in v]
        except TypeError:
            return str(v)
    if isinstance(v, set):
        return sorted(v)
    return v


def props(struct):
    out = {}
    for p in struct.bl_rna.properties:
        k = p.identifier
        if k in SKIP:
            continue
        if p.type in SIMPLE:
            v = getattr(struct, k)
            out[k] = sorted(v) if isinstance(v, set) else value(v)
        elif p.type == "POINTER" and isinstance(getattr(struct, k, None), bpy.types.ID):
            out[k] = getattr(struct, k).name
    return out


def summary():
    s = bpy.context.scene
    r = s.render
    d = {
        "render": {k: value(getattr(r, k)) for k in (
            "engine", "resolution_x", "resolution_y", "resolution_percentage", "filepath")},
        "view_transform": s.view_settings.view_transform,
        "look": s.view_settings.look,
        "frames": [s.frame_start, s.frame_end, s.frame_current],
        "camera": s.camera.name if s.camera else None,
        "scene": props(s.bi_clouds),
        "world": {"color": value(s.world.color), **props(s.world.bi_clouds)},
        "objects": {}, "materials": {}, "textures": {}, "lights": {}, "cameras": {},
    }
    for ob in s.objects:
        d["objects"][ob.name] = {
            "type": ob.type, "data": ob.data.name if ob.data else None,
            "matrix": value([list(row) for row in ob.matrix_world]),
            "materials": [m.name if m else None for m in getattr(ob.data, "materials", [])],
            "vertices": len(ob.data.vertices) if ob.type == "MESH" else 0}
    for m in bpy.data.materials:
        d["materials"][m.name] = {"diffuse_color": value(m.diffuse_color),
                                  **props(m.bi_clouds),
                                  "slots": [props(sl) for sl in m.bi_clouds.texture_slots]}
    for t in bpy.data.textures:
        d["textures"][t.name] = props(t)
    for la in bpy.data.lights:
        d["lights"][la.name] = {**props(la), "bi_clouds": props(la.bi_clouds)}
    for c in bpy.data.cameras:
        d["cameras"][c.name] = props(c)
    return d


argv = sys.argv[sys.argv.index("--") + 1:]
for path in argv:
    bpy.ops.wm.open_mainfile(filepath=path)
    print(f"SUMMARY {os.path.basename(path)} {json.dumps(summary(), sort_keys=True)}",
          flush=True)
