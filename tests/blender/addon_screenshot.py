# SPDX-License-Identifier: GPL-2.0-or-later
"""Screenshot of the Material tab on a Cloud material (run with a window,
under Xvfb: see tests/test_addon_screenshot.py).  `-- <out.png>`.
Open a .blend file first on the command line: Blender then shows no splash."""
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(__file__))
from addon_lib import args, base_scene, cloud_material  # noqa: E402

out = args()[0]
s = base_scene(640, 480)
cube = bpy.data.objects["Cube"]
m = cloud_material("Cloud", density=4.0, step=0.02)
m.bi_clouds.phase = "HENYEY_GREENSTEIN"
m.bi_clouds.asymmetry = 0.3
m.bi_clouds.alpha = 0.0  # the Alpha texture gives the density
cube.data.materials.clear()
cube.data.materials.append(m)
tex = bpy.data.textures.new("Puff", "CLOUDS")
tex.noise_scale = 0.35
tex.noise_depth = 3
slot = m.bi_clouds.texture_slots.add()
slot.texture = tex
slot.map_alpha = "ON"
slot2 = m.bi_clouds.texture_slots.add()
slot2.texture = bpy.data.textures.new("Shape", "BLEND")
slot2.texture_coords = "UV"  # not defined in a cloud: the panel warns
m.bi_clouds.active_texture_index = 0
bpy.context.view_layer.objects.active = cube


def big_area():
    """The largest area (the 3D viewport of the default layout)."""
    win = bpy.context.window_manager.windows[0]
    return win, max(win.screen.areas, key=lambda a: a.width * a.height)


def step1():
    # Turn the big viewport into a Properties editor (screen_full_area from a
    # timer crashes Blender 3.4.1 under Xvfb now and then).
    win, area = big_area()
    area.type = "PROPERTIES"
    return None


def step1b():
    win, area = big_area()
    try:
        area.spaces.active.context = "MATERIAL"
    except TypeError:  # the editor's tabs are not drawn yet: try again
        return 0.5
    bpy.app.timers.register(step2, first_interval=1.5)
    return None


def step2():
    win, area = big_area()
    with bpy.context.temp_override(window=win, area=area):
        bpy.ops.screen.screenshot_area(filepath=out)
    print("SCREENSHOT", out, os.path.exists(out), flush=True)
    bpy.ops.wm.quit_blender()


bpy.app.timers.register(step1, first_interval=1.0)
bpy.app.timers.register(step1b, first_interval=2.0)
