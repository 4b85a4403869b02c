# SPDX-License-Identifier: GPL-2.0-or-later
"""Error paths, each rendered to EXR (Blender 3.4.1 crashes saving EXR when an
engine never began a result).  Prints "CASE <name>" before each render;
pytest checks the lines that follow."""
import math
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(__file__))
from addon_lib import args, base_scene, capi, check, done, render_to  # noqa: E402

outdir = args()[0]
s = base_scene(32, 24)
s.render.image_settings.file_format = "OPEN_EXR"
cube = bpy.data.objects["Cube"]
good_lib = capi.library_path()


def case(name, fn=None):
    print(f"CASE {name}", flush=True)
    if fn:
        fn()
    try:
        render_to(os.path.join(outdir, f"err_{name}.exr"))
    except RuntimeError as e:  # the render operator passes the engine's report on
        print(f"OPERATOR {name}: {e}")


def use_lib(path):
    if path is None:
        os.environ.pop("BI_CLOUDS_LIB", None)
    else:
        os.environ["BI_CLOUDS_LIB"] = path
    capi.reset()


case("missing_lib", lambda: use_lib("/nonexistent/libbiclouds.so"))
case("not_biclouds", lambda: use_lib(
    next(p for p in ("/lib/x86_64-linux-gnu/libm.so.6", "/usr/lib/x86_64-linux-gnu/libm.so.6")
         if os.path.exists(p))))


def stale():
    use_lib(None)
    capi.EXPECTED_VERSION = "9.9.9"


case("stale", stale)


def restore():
    capi.EXPECTED_VERSION = "0.1.0"
    capi.reset()
    m = bpy.data.materials.new("Slotty")
    m.bi_clouds.texture_slots.add()  # points at nothing
    cube.data.materials.clear()
    cube.data.materials.append(m)


case("empty_slot", restore)


def zero_scale():
    cube.data.materials.clear()
    cube.scale = (0, 0, 0)


case("zero_scale", zero_scale)


def nan():
    cube.scale = (1, 1, 1)
    cube.data.vertices[3].co = (math.nan, 0.0, 0.0)
    print("NAN stored:", tuple(cube.data.vertices[3].co))


case("nan", nan)


def bad_value():
    cube.data.vertices[3].co = (1, 1, 1)
    m = bpy.data.materials.new("Bad")
    m.bi_clouds.type = "CLOUD"
    m["bi_clouds"]["samp_step"] = -1.0  # bypasses the UI minimum, as a script might
    cube.data.materials.append(m)


case("bad_value", bad_value)


def cloud_uv():
    m = bpy.data.materials["Bad"]
    m.bi_clouds.samp_step = 0.2
    slot = m.bi_clouds.texture_slots.add()
    slot.texture = bpy.data.textures.new("Flat", "BLEND")
    slot.texture_coords = "UV"  # not defined inside a cloud (thesis appendix 3)


case("cloud_uv", cloud_uv)
done()
