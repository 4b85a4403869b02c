# SPDX-License-Identifier: GPL-2.0-or-later
"""The viewport's Rendered mode in a real window (under Xvfb): see
tests/test_addon_viewport.py.  Open a demo .blend on the command line.

Arguments: MODE ENGINE [SHOT.png]
  MODE    "change": the big 3D view in Rendered shading, then the Cloud
          material's colour changed (a change every engine redraws for),
          timed until the view is still; "shot": the view through the
          scene camera, a screenshot when the last image is drawn
  ENGINE  BI_CLOUDS or CYCLES (Cycles: 16 viewport samples, no denoising)

Prints
  VP_DRAWS <t> ...          when the 3D view finished each draw after the change
                            (its POST_PIXEL handler), from the change
  VP_LOG <t>:<divisor>:<final> ...  BI Clouds: the images the engine drew
  VP_TICKS <t> ...          a 0.05 s UI timer's ticks after the change
  VP_SHOT <path> <exists>, VP_DONE
"""
import os
import sys
import time

import bpy

sys.path.insert(0, os.path.dirname(__file__))
from addon_lib import args  # noqa: E402
from bi_clouds import preview  # noqa: E402

mode, engine = args()[0], args()[1]
shot = args()[2] if len(args()) > 2 else None
TICK = 0.05          # the UI timer
SETTLE = 2.0         # no draw for this long: the view is still
MAX_WAIT = 60.0      # seconds after the change at most
s = bpy.context.scene
s.render.engine = engine
if mode == "change":
    s.bi_clouds.use_shadows = False
if engine == "CYCLES":
    s.cycles.device = "CPU"
    s.cycles.preview_samples = 16
    s.cycles.use_preview_denoising = False
mat = next(m for m in bpy.data.materials if m.bi_clouds.type == "CLOUD")
state = {"t0": None, "draws": [], "ticks": []}


def view3d():
    win = bpy.context.window_manager.windows[0]
    areas = [a for a in win.screen.areas if a.type == "VIEW_3D"]
    return win, max(areas, key=lambda a: a.width * a.height)


def on_draw():
    """POST_PIXEL of the 3D view: when each draw ended (reading the view's
    pixels here gives the overlay's buffer, not the engine's image)."""
    if state["t0"] is not None:
        state["draws"].append(time.perf_counter() - state["t0"])


def start():
    win, area = view3d()
    sp = area.spaces.active
    sp.shading.type = "RENDERED"
    sp.overlay.show_overlays = mode != "shot"
    rv3d = sp.region_3d
    if mode == "shot":
        rv3d.view_perspective = "CAMERA"
        sp.show_gizmo = False
    bpy.app.timers.register(settled(change if mode == "change" else screenshot),
                            first_interval=1.0)


def settled(then):
    """A timer calling `then` once the view has not drawn for SETTLE seconds
    (BI Clouds: its last image drawn)."""
    last = {"n": -1, "t": time.perf_counter()}

    def poll():
        n = len(preview.draw_log) if engine == "BI_CLOUDS" else len(state["draws"])
        now = time.perf_counter()
        final = engine == "BI_CLOUDS" and preview.draw_log and preview.draw_log[-1][2]
        if n != last["n"]:
            last.update(n=n, t=now)
        if (final and now - last["t"] > 0.5) or now - last["t"] > SETTLE:
            then()
            return None
        return 0.1
    return poll


def change():
    preview.draw_log.clear()
    state["draws"].clear()
    state["t0"] = time.perf_counter()
    mat.diffuse_color = (1.0, 0.55, 0.35, 1.0)
    bpy.app.timers.register(tick, first_interval=TICK)
    bpy.app.timers.register(settled(report), first_interval=0.5)


def tick():
    state["ticks"].append(time.perf_counter() - state["t0"])
    return TICK


def report():
    print("VP_DRAWS " + " ".join(f"{t:.4f}" for t in state["draws"]), flush=True)
    t0 = state["t0"]
    print("VP_LOG " + " ".join(f"{t - t0:.4f}:{d}:{int(f)}" for t, d, f, _g in preview.draw_log
                               if t >= t0), flush=True)
    print("VP_TICKS " + " ".join(f"{t:.4f}" for t in state["ticks"]), flush=True)
    bpy.app.timers.unregister(tick)
    screenshot()


def screenshot():
    if shot:
        win, area = view3d()
        with bpy.context.temp_override(window=win, area=area):
            bpy.ops.screen.screenshot_area(filepath=shot)
        print(f"VP_SHOT {shot} {os.path.exists(shot)}", flush=True)
    print("VP_DONE", flush=True)
    bpy.ops.wm.quit_blender()


bpy.types.SpaceView3D.draw_handler_add(on_draw, (), "WINDOW", "POST_PIXEL")
bpy.app.timers.register(start, first_interval=1.5)
bpy.app.timers.register(lambda: bpy.ops.wm.quit_blender(), first_interval=MAX_WAIT + 30)
