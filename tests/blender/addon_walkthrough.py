# SPDX-License-Identifier: GPL-2.0-or-later
"""docs/addon.md's "A cloud in ten steps", clicked through in a real window
(under Xvfb: tests/test_addon_ux.py), from the factory file: open a .blend
saved from --factory-startup on the command line (no splash).  The big 3D
viewport becomes the Properties editor; each step runs in its own timer
callback, so the window redraws between steps, and buttons are pressed
through their operators; a step that fails (the window not redrawn yet)
is tried again, at most 20 times.  Writes OUTDIR/walkthrough_<name>.png and prints
"SHOT <name>" per screenshot, "RENDER <json>" (addon_lib.cloud_stats) of the
final render, then "WALKTHROUGH DONE".  `-- OUTDIR`."""
import json
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(__file__))
from addon_lib import args, check, cloud_stats  # noqa: E402

out = args()[0]
STEP_SECONDS = 1.0


def big_area():
    win = bpy.context.window_manager.windows[0]
    return win, max(win.screen.areas, key=lambda a: a.width * a.height)


def region(area):
    return next(r for r in area.regions if r.type == "WINDOW")


def shot(name):
    win, area = big_area()
    win.cursor_warp(2, 2)  # no tooltip in the picture
    path = os.path.join(out, f"walkthrough_{name}.png")
    with bpy.context.temp_override(window=win, area=area, region=region(area)):
        bpy.ops.screen.screenshot_area(filepath=path)
    print("SHOT", name, os.path.exists(path), flush=True)


def tab(context):
    win, area = big_area()
    area.spaces.active.context = context


def override():
    win, area = big_area()
    ob = bpy.context.view_layer.objects.active
    return bpy.context.temp_override(window=win, area=area, region=region(area), object=ob,
                                     material=ob.active_material if ob else None)


def scroll(lines):
    win, area = big_area()
    with bpy.context.temp_override(window=win, area=area, region=region(area)):
        for _ in range(lines):
            bpy.ops.view2d.scroll_down()


def s_open():
    win, area = big_area()
    area.type = "PROPERTIES"


def s_engine():
    # Step 2: Render Properties > Render Engine > Blender Internal Clouds.
    tab("RENDER")
    bpy.context.scene.render.engine = "BI_CLOUDS"


def s_material_tab():
    # Step 3: the cube selected (as in the factory file), the Material tab.
    cube = bpy.data.objects["Cube"]
    check(bpy.context.view_layer.objects.active == cube, "the cube is active")
    tab("MATERIAL")


def s_cloud():
    # Step 4: the Cloud button of the BI Material panel.
    with override():
        check(bpy.ops.bi_clouds.material_type(type="CLOUD") == {"FINISHED"}, "Cloud button")


def s_textures():
    scroll(14)


def s_light():
    # Step 7: the lamp: select it, Object Data tab.
    light = bpy.data.objects["Light"]
    for ob in bpy.context.view_layer.objects:
        ob.select_set(ob == light)
    bpy.context.view_layer.objects.active = light
    tab("DATA")


def s_render():
    # Step 9: F12 (a small render for the picture: 25 %).
    s = bpy.context.scene
    s.render.resolution_percentage = 25
    s.render.filepath = os.path.join(out, "walkthrough_result.png")
    bpy.ops.render.render(write_still=True)
    print("RENDER", json.dumps(cloud_stats(s.render.filepath)), flush=True)
    print("SHOT result", os.path.exists(s.render.filepath), flush=True)


def s_quit():
    print("WALKTHROUGH DONE", flush=True)
    bpy.ops.wm.quit_blender()


STEPS = [s_open, s_engine, lambda: shot("engine"), s_material_tab,
         lambda: shot("material_surface"), s_cloud, lambda: shot("material_cloud"),
         s_textures, lambda: shot("textures"), s_light, lambda: shot("lamp"),
         s_render, s_quit]


state = {"step": 0, "tries": 0}
RETRIES = 20  # a step that fails (the window not redrawn yet) is tried again


def run():
    i = state["step"]
    try:
        STEPS[i]()
    except Exception:
        state["tries"] += 1
        if state["tries"] < RETRIES:
            return 0.5
        import traceback
        traceback.print_exc()
        print("WALKTHROUGH FAILED", flush=True)
        bpy.ops.wm.quit_blender()
        return None
    state["step"], state["tries"] = i + 1, 0
    return STEP_SECONDS if i + 1 < len(STEPS) else None


bpy.app.timers.register(run, first_interval=1.0)
