# SPDX-License-Identifier: GPL-2.0-or-later
"""Issue 17 item 6 hunted: the first render of a Blender session in a real
window (under Xvfb) with as much going on beside it as a user's first minute
has, to catch a tile write that meets a str ("descriptor 'foreach_set' for
'bpy_prop_array' objects doesn't apply to a 'str' object").

Arguments: W H STEP [OPTIONS]
  W H      the render's size (the issue's is 1920 1080)
  STEP     the Cloud's SampStep and ShadStep (larger: a shorter render)
  OPTIONS  a comma separated subset of
    material   the Properties editor shows the Material tab: Blender renders
               the material preview with BI Clouds beside the F12 render
    busy       a 0.01 s UI timer making strings, lists and dicts and asking
               every area to redraw (panels' Python draw code runs all along)
    switch     sys.setswitchinterval(1e-5): Python threads change hands 500
               times as often, so an interleaving of two threads' Python code
               that needs bad luck at 5 ms needs much less
    eager      the engine writes tiles to Blender's result as soon as they are
               done (engine.RESULT_UPDATE_* 0): many more foreach_set calls
    density    (with busy) the material's Density changes every 0.05 s while rendering
               (a property write from the main thread)
    redraw     a 0.05 s UI timer redraws the window with an operator while the
               render runs (wm.redraw_timer, as tests/blender/addon_panels.py)
    override   the render is started, and redraw's operator called, inside
               bpy.context.temp_override(window, area), as tests did before:
               Blender 3.4.1 then runs Python's allocator on the main thread
               without the GIL whenever another thread (the material preview's
               or the render's Python) holds it (docs/design.md, "The add-on's
               result writes"); without it operators get the timer's context

Prints
  RACE_ALLOC <name>           Python's allocator (pymalloc_debug when
                              PYTHONMALLOC=debug reached Blender's Python)
  RACE_WRITES <n>             foreach_set calls of the render's tile writes
  RACE_REDRAWS <n>            redraw's operator calls while the job ran
  RACE_DONE <seconds>         the job ended (or RACE_TIMEOUT)
"""
import os
import sys
import time

import bpy

sys.path.insert(0, os.path.dirname(__file__))
from addon_lib import args, assign, base_scene, cloud_material  # noqa: E402
from bi_clouds import engine as bi_engine  # noqa: E402

W, H, STEP = int(args()[0]), int(args()[1]), float(args()[2])
OPTS = set(args()[3].split(",")) if len(args()) > 3 and args()[3] else set()
START_AFTER = 1.5   # seconds after the file opened: the window is drawn
TIMEOUT = 300.0     # the longest the job may run
try:
    import _testcapi
    print(f"RACE_ALLOC {_testcapi.pymem_getallocatorsname()}", flush=True)
except Exception as e:  # noqa: BLE001
    print(f"RACE_ALLOC unknown ({e})", flush=True)
if "switch" in OPTS:
    sys.setswitchinterval(1e-5)

s = base_scene(W, H, "BI_CLOUDS")
m = cloud_material(density=3.0, step=STEP)
sl = m.bi_clouds.texture_slots.add()
sl.texture = bpy.data.textures.new("Puff", "CLOUDS")
sl.texture.noise_scale = 0.4
sl.map_color, sl.map_alpha = "OFF", "ON"
assign(bpy.data.objects["Cube"], m)
bpy.context.view_layer.objects.active = bpy.data.objects["Cube"]
bpy.context.preferences.view.render_display_type = "AREA"
if "eager" in OPTS:
    bi_engine.RESULT_UPDATE_MIN_SECONDS = 0.0
    bi_engine.RESULT_UPDATE_IDLE_RATIO = 0.0
    bi_engine.RESULT_UPDATE_NO_DRAW_SECONDS = 0.0

writes = [0]
inner_set = bi_engine.set_pass_rect


def counting_set(layer, name, rows):
    writes[0] += 1
    return inner_set(layer, name, rows)


bi_engine.set_pass_rect = counting_set
if "material" in OPTS:
    for win in bpy.context.window_manager.windows:
        for area in win.screen.areas:
            if area.type == "PROPERTIES":
                area.spaces[0].context = "MATERIAL"

state = {"start": None, "junk": [], "n": 0, "redraws": 0}


def busy():
    """Strings, lists, dicts made and dropped, every area redrawn."""
    j = state["junk"]
    j.append({f"k{i}": f"value {i} {time.perf_counter()}" for i in range(50)})
    if len(j) > 20:
        del j[:10]
    for win in bpy.context.window_manager.windows:
        for area in win.screen.areas:
            area.tag_redraw()
    if "density" in OPTS and state["start"] is not None and state["n"] % 5 == 0:
        m.bi_clouds.density = 3.0 + 0.5 * (state["n"] % 2)
    state["n"] += 1
    return None if state.get("end") else 0.01


def redraw():
    """The window drawn by an operator called from Python."""
    if state["start"] is not None:
        if "override" in OPTS:
            win = bpy.context.window_manager.windows[0]
            with bpy.context.temp_override(window=win, area=win.screen.areas[0]):
                bpy.ops.wm.redraw_timer(type="DRAW_WIN", iterations=1)
        else:
            bpy.ops.wm.redraw_timer(type="DRAW_WIN", iterations=1)
        state["redraws"] += 1
    return None if state.get("end") else 0.05


def finish():
    print(f"RACE_REDRAWS {state['redraws']}", flush=True)
    print(f"RACE_WRITES {writes[0]}", flush=True)
    bpy.ops.wm.quit_blender()


def tick():
    now = time.perf_counter()
    if state["start"] is None:
        if now - T0 < START_AFTER:
            return 0.1
        if "override" in OPTS:
            win = bpy.context.window_manager.windows[0]
            area = max(win.screen.areas, key=lambda a: a.width * a.height)
            with bpy.context.temp_override(window=win, area=area):
                bpy.ops.render.render("INVOKE_DEFAULT")
        else:  # a timer's context has the window: no Python context dict
            bpy.ops.render.render("INVOKE_DEFAULT")
        state["start"] = time.perf_counter()
        return 0.1
    if bpy.app.is_job_running("RENDER"):
        if now - state["start"] < TIMEOUT:
            return 0.1
        print("RACE_TIMEOUT", flush=True)
    else:
        print(f"RACE_DONE {now - state['start']:.2f}", flush=True)
    state["end"] = now
    bpy.app.timers.register(finish, first_interval=0.3)
    return None


T0 = time.perf_counter()
bpy.app.timers.register(tick, first_interval=0.1)
if "busy" in OPTS:
    bpy.app.timers.register(busy, first_interval=0.05)
if "redraw" in OPTS:
    bpy.app.timers.register(redraw, first_interval=0.05)
