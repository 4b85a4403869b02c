# SPDX-License-Identifier: GPL-2.0-or-later
"""Issue 17 item 6 from a user's side: Blender's own Object > Quick Effects >
Quick Smoke (a Python operator whose execute calls operators with a context
dict, bl_operators/object_quick_effects.py) run again and again while the 3D
view renders in Rendered shading with BI Clouds (preview.py's worker thread
runs Python).  Not run by pytest (it aborts in about 1 of 3 sessions, a
hazard the add-on cannot remove: docs/design.md, "The add-on's result
writes"); run it in a window with Python's debug allocator:

  PYTHONMALLOC=debug xvfb-run -a -s "-screen 0 1280x800x24" blender \\
      --factory-startup --python-use-system-env --addons bi_clouds FILE.blend \\
      --python tests/blender/addon_race_quick_effects.py -- [ROUNDS [SHADING]]

SHADING RENDERED (the default) or SOLID (the control: no engine thread).

Prints Q_ALLOC <allocator>, Q_EFFECT <n> <result> per Quick Smoke, Q_DONE;
an abort "Python memory allocator called without holding the GIL" instead
when the main thread met the viewport thread's Python.
"""
import os
import sys
import time

import bpy

sys.path.insert(0, os.path.dirname(__file__))
from addon_lib import args, assign, base_scene, cloud_material  # noqa: E402

ROUNDS = int(args()[0]) if args() else 12
SHADING = args()[1] if len(args()) > 1 else "RENDERED"
EFFECT_SECONDS = 0.5  # between two Quick Smokes: the view re-renders after each
try:
    import _testcapi
    print(f"Q_ALLOC {_testcapi.pymem_getallocatorsname()}", flush=True)
except ImportError as e:
    print(f"Q_ALLOC unknown ({e})", flush=True)
base_scene(640, 360, "BI_CLOUDS")
assign(bpy.data.objects["Cube"], cloud_material(density=3.0, step=0.05))
state = {"n": 0}


def start():
    for area in bpy.context.window_manager.windows[0].screen.areas:
        if area.type == "VIEW_3D":
            area.spaces[0].shading.type = SHADING
    bpy.app.timers.register(effect, first_interval=1.0)


def effect():
    cube = bpy.data.objects["Cube"]
    for ob in bpy.context.view_layer.objects:
        ob.select_set(ob == cube)
    bpy.context.view_layer.objects.active = cube
    r = bpy.ops.object.quick_smoke()  # no override here: Quick Smoke makes its own
    state["n"] += 1
    print(f"Q_EFFECT {state['n']} {sorted(r)} {time.perf_counter():.3f}", flush=True)
    if state["n"] >= ROUNDS:
        print("Q_DONE", flush=True)
        bpy.ops.wm.quit_blender()
        return None
    return EFFECT_SECONDS


bpy.app.timers.register(start, first_interval=1.5)
