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
# Fluid settings that hold the simulation's state, not the demo's settings (the
# grids of an original object are not readable: only evaluated objects hold them).
FLUID_STATE = {"density_grid", "velocity_grid", "flame_grid", "color_grid", "heat_grid",
               "temperature_grid", "domain_resolution", "has_cache_baked_any",
               "has_cache_baked_data", "has_cache_baked_noise", "has_cache_baked_mesh",
               "has_cache_baked_particles", "has_cache_baked_guide", "cache_frame_pause_data",
               "cache_frame_pause_noise", "cache_frame_pause_mesh",
               "cache_frame_pause_particles", "cache_frame_pause_guide", "is_cache_baking_any",
               "is_cache_baking_data", "is_cache_baking_noise", "is_cache_baking_mesh",
               "is_cache_baking_particles", "is_cache_baking_guide", "cache_resumable"}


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


def props(struct, skip=()):
    out = {}
    for p in struct.bl_rna.properties:
        k = p.identifier
        if k in SKIP or k in skip:
            continue
        if p.type in SIMPLE:
            v = getattr(struct, k)
            out[k] = sorted(v) if isinstance(v, set) else value(v)
        elif p.type == "POINTER" and isinstance(getattr(struct, k, None), bpy.types.ID):
            out[k] = getattr(struct, k).name
    return out


def modifier(md):
    """A modifier's settings; a fluid modifier's domain or flow settings too."""
    out = props(md)
    for sub in ("domain_settings", "flow_settings", "effector_settings"):
        st = getattr(md, sub, None)
        if st is not None and md.fluid_type == sub.split("_")[0].upper():
            out[sub] = props(st, FLUID_STATE)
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
            "vertices": len(ob.data.vertices) if ob.type == "MESH" else 0,
            "hide_render": ob.hide_render, "modifiers": [modifier(md) for md in ob.modifiers]}
    for m in bpy.data.materials:
        d["materials"][m.name] = {"diffuse_color": value(m.diffuse_color),
                                  **props(m.bi_clouds),
                                  "slots": [props(sl) for sl in m.bi_clouds.texture_slots]}
    for t in bpy.data.textures:
        d["textures"][t.name] = props(t)
        if hasattr(t, "bi_clouds"):
            d["textures"][t.name]["bi_clouds"] = props(t.bi_clouds)
        if t.use_color_ramp:
            d["textures"][t.name]["ramp"] = [(value(e.position), value(e.color))
                                             for e in t.color_ramp.elements]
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
