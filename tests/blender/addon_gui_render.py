# SPDX-License-Identifier: GPL-2.0-or-later
"""A render in a real Blender window (under Xvfb): how often a 0.25 s UI
timer ticks while the render job runs, and how long Esc takes to end it.
Esc is a real key press sent through the X server by x_escape.py, a separate
process started with the render (Blender's break flag is set only from
GHOST's key events).  See tests/test_addon_gui.py.

Arguments: ENGINE W H RUN [SHOT.png]
  ENGINE  BI_CLOUDS or CYCLES (the same scene: a cloud on the cube)
  RUN     seconds of rendering before Esc is simulated
  SHOT    a screenshot of the window taken at 0.9 RUN

Prints
  GUI_TICKS <t> <t> ...       perf_counter of every tick while the job ran,
                              from the render's start to Esc
  GUI_DRAWS <t> <t> ...       when the Image editor showing the render drew
  GUI_START <t>, GUI_ESC <t>, GUI_END <t>
                              the operator's call, the Esc key sent (X_ESCAPE),
                              the first tick that found no render job running
  GUI_HANDLER <name> <t>      render_* handlers (on the render thread)
  GUI_RENDER_RETURNED <t>     the engine's render() returned to Blender (a
                              wrapper around the engine class's render)
  GUI_NICE <n> <n> ...        the nice value of each thread, half way
  GUI_SHOT <path> <exists>
"""
import os
import subprocess
import sys
import time

import bpy

sys.path.insert(0, os.path.dirname(__file__))
from addon_lib import args, assign, base_scene, cloud_material  # noqa: E402

engine, W, H, RUN = args()[0], int(args()[1]), int(args()[2]), float(args()[3])
shot = args()[4] if len(args()) > 4 else None
print(f"GUI_PID {os.getpid()}", flush=True)
TICK = 0.25  # the UI timer of the issue
START_AFTER = 1.5  # seconds after the file opened: the window is drawn
SHOT_AT = 0.9  # the screenshot, as a fraction of RUN: tiles have arrived

s = base_scene(W, H, engine)
m = cloud_material(density=3.0, step=0.02)
sl = m.bi_clouds.texture_slots.add()
sl.texture = bpy.data.textures.new("Puff", "CLOUDS")
sl.texture.noise_scale = 0.4
sl.map_color, sl.map_alpha = "OFF", "ON"
assign(bpy.data.objects["Cube"], m)
if engine == "CYCLES":
    # long enough that Esc always comes first
    s.cycles.samples = 100000
    s.cycles.use_adaptive_sampling = False
    s.cycles.use_denoising = False
    s.cycles.device = "CPU"
# the render shown in the big area of this window (no second window)
bpy.context.preferences.view.render_display_type = "AREA"



def stamp_render_return(idname):
    """Wrap the render() of the engine class `idname`: Blender looks the method
    up on the class at each render, so the wrapper sees when render() returns
    (for Cycles as for BI Clouds: what Blender does after it is the same)."""
    cls = next(c for c in bpy.types.RenderEngine.__subclasses__()
               if getattr(c, "bl_idname", None) == idname)
    inner = cls.render

    def render(self, depsgraph):
        try:
            inner(self, depsgraph)
        finally:
            print(f"GUI_RENDER_RETURNED {time.perf_counter():.4f}", flush=True)
    cls.render = render


stamp_render_return(engine)
ticks = []
state = {"start": None, "esc": None, "end": None, "shot": False, "nice": False, "escaper": None}
PYTHON = "/usr/bin/python3"  # the escaper needs no bpy
# Issue 17 item 6: an operator called from Python inside a context override
# (bpy.context.temp_override or a dict) makes Blender 3.4.1's main thread use
# Python objects without holding the GIL whenever another thread holds it,
# here the render's Python (export, tile writes, its cancel poll): Python's
# heap is then corrupted, as the "foreach_set ... to a 'str' object" error
# showed.  So while the render runs, this script calls operators only with
# the timer's own context (docs/design.md, "The add-on's result writes").


def handler(name):
    def h(*_a):
        print(f"GUI_HANDLER {name} {time.perf_counter():.4f}", flush=True)
    return h


for name in ("render_pre", "render_post", "render_cancel", "render_complete", "render_init"):
    getattr(bpy.app.handlers, name).append(handler(name))


draws = []  # when the Image editor (the render view) drew


def count_draw():
    draws.append(time.perf_counter())


bpy.types.SpaceImageEditor.draw_handler_add(count_draw, (), "WINDOW", "POST_PIXEL")


def report():
    print("GUI_TICKS " + " ".join(f"{t:.4f}" for t in ticks
                                  if state["start"] <= t <= state["esc"]), flush=True)
    print("GUI_DRAWS " + " ".join(f"{t:.4f}" for t in draws
                                  if state["start"] <= t <= state["esc"]), flush=True)
    for k in ("start", "esc", "end"):
        print(f"GUI_{k.upper()} {state[k]:.4f}", flush=True)
    bpy.ops.wm.quit_blender()


def thread_nices():
    """The nice value of every thread of this process (Linux /proc)."""
    out = []
    for tid in os.listdir("/proc/self/task"):
        try:
            with open(f"/proc/self/task/{tid}/stat") as f:
                out.append(int(f.read().rsplit(")", 1)[1].split()[16]))
        except (OSError, IndexError, ValueError):
            pass
    return sorted(out)


def tick():
    """The 0.25 s UI timer of the issue: records its ticks, starts the render."""
    now = time.perf_counter()
    ticks.append(now)
    if state["start"] is None:
        if now - T0 < START_AFTER:
            return TICK
        # no context override (the note above handler()): a timer's context has the
        # window, and Blender shows the render in the biggest area
        bpy.ops.render.render("INVOKE_DEFAULT")
        state["start"] = time.perf_counter()
        state["escaper"] = subprocess.Popen(
            [PYTHON, os.path.join(os.path.dirname(__file__), "x_escape.py"), str(RUN)],
            stdout=subprocess.PIPE, text=True)
        bpy.app.timers.register(watch_end, first_interval=max(0.0, RUN - 0.5))
        return TICK
    if not state["nice"] and now - state["start"] >= RUN / 2:
        state["nice"] = True
        print("GUI_NICE " + " ".join(str(n) for n in thread_nices()), flush=True)
    if shot and not state["shot"] and now - state["start"] >= SHOT_AT * RUN:
        state["shot"] = True
        bpy.ops.screen.screenshot(filepath=shot)  # the timer's window, no override
        print(f"GUI_SHOT {shot} {os.path.exists(shot)}", flush=True)
    return None if state["end"] is not None else TICK


def watch_end():
    """Every 10 ms from just before Esc: when the job ended."""
    now = time.perf_counter()
    if state["esc"] is None and state["escaper"].poll() is not None:
        out = state["escaper"].stdout.read()
        print(out.strip(), flush=True)
        if not out.startswith("X_ESCAPE "):
            print("GUI_ERROR no Esc sent", flush=True)
            bpy.ops.wm.quit_blender()
            return None
        state["esc"] = float(out.split()[1])
    if bpy.app.is_job_running("RENDER") and now - state["start"] < RUN + 120.0:
        return 0.01
    state["end"] = now
    if state["esc"] is None or state["end"] < state["esc"]:
        print("GUI_ERROR the render ended before Esc", flush=True)
        state["esc"] = state["esc"] or now
    bpy.app.timers.register(report, first_interval=0.5)
    return None


T0 = time.perf_counter()
bpy.app.timers.register(tick, first_interval=TICK)
