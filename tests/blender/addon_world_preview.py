# SPDX-License-Identifier: GPL-2.0-or-later
"""The World tab's preview rendered by BI Clouds (ui.WORLD_PT_bi_clouds_preview,
template_preview -> the engine's render() with is_preview), in a real window
under Xvfb: see tests/test_addon_world_preview.py.  Open a demo .blend on
the command line.  `-- <demo_shot.png> <paper_shot.png>`

The big area becomes a Properties editor on the World tab; once a preview
render finished (engine.preview_log) and had time to be drawn, a screenshot
of the demo's own world (demo_shot).  Then the world becomes a Paper sky
from pure red (horizon) to pure blue (zenith), the view transform Standard;
once the next preview render finished, a second screenshot (paper_shot),
whose red-blue mixtures are measured: only the preview shows them (the
Horizon and Zenith swatches are pure red and pure blue).

Prints
  WP_RENDERS <phase> <w>x<h> ...  the preview renders of each phase (demo, paper)
  WP_SHOT <path> <exists>
  WP_PAPER <pixels> <rows> <slope>  the pixels mixing red and blue, how many
            rows they span, and the least-squares slope of their blue share
            b / (r + b) per row counted from the top (a Paper sky: negative,
            the zenith at the top)
  WP_DONE
"""
import os
import sys
import time

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from addon_lib import args  # noqa: E402
from bi_clouds import engine  # noqa: E402

demo_shot, paper_shot = args()[0], args()[1]
DRAW_SECONDS = 1.5   # after a preview render: the editor redraws with it
MAX_WAIT = 60.0      # seconds for a preview render at most
# a pixel mixes red and blue when both exceed MIX_MIN and green stays under
# GREEN_SHARE times the smaller: the UI's greys have all three about equal,
# its blue (selected buttons, #4772b3) has more green than red
MIX_MIN = 0.1
GREEN_SHARE = 0.5
state = {"since": 0, "t": None}


def big_area():
    win = bpy.context.window_manager.windows[0]
    return win, max(win.screen.areas, key=lambda a: a.width * a.height)


def to_properties():
    bpy.context.preferences.view.show_tooltips = False  # no tooltip over the shot
    big_area()[1].type = "PROPERTIES"
    bpy.app.timers.register(to_world, first_interval=0.5)


def to_world():
    try:
        big_area()[1].spaces.active.context = "WORLD"
    except TypeError:  # the editor's tabs are not drawn yet
        return 0.5
    state["t"] = time.perf_counter()
    bpy.app.timers.register(wait_render(demo_shot, "demo", make_paper_sky), first_interval=0.2)
    return None


def wait_render(shot, phase, then):
    """A timer: once a preview render finished after the phase began and
    DRAW_SECONDS passed, the screenshot, then `then`."""
    def poll():
        log = list(engine.preview_log)[state["since"]:]
        now = time.perf_counter()
        if not log and now - state["t"] < MAX_WAIT:
            return 0.2
        if log and now - log[-1][0] < DRAW_SECONDS:
            return 0.2
        print(f"WP_RENDERS {phase} " + " ".join(f"{w}x{h}" for _t, w, h in log), flush=True)
        win, area = big_area()
        with bpy.context.temp_override(window=win, area=area):
            bpy.ops.screen.screenshot_area(filepath=shot)
        print(f"WP_SHOT {shot} {os.path.exists(shot)}", flush=True)
        then()
        return None
    return poll


def make_paper_sky():
    s = bpy.context.scene
    s.view_settings.view_transform = "Standard"
    s.view_settings.look = "None"
    w = s.world
    w.color = (1.0, 0.0, 0.0)
    bc = w.bi_clouds
    bc.zenith = (0.0, 0.0, 1.0)
    bc.sky_blend, bc.sky_real, bc.sky_paper = True, False, True
    state["since"] = len(engine.preview_log)
    state["t"] = time.perf_counter()
    bpy.app.timers.register(wait_render(paper_shot, "paper", report_paper), first_interval=0.2)


def report_paper():
    img = bpy.data.images.load(paper_shot)
    w, h = img.size
    px = np.array(img.pixels[:], dtype=np.float32).reshape(h, w, 4)[::-1]  # top row first
    bpy.data.images.remove(img)
    r, g, b = px[..., 0], px[..., 1], px[..., 2]
    low = np.minimum(r, b)
    mix = (low > MIX_MIN) & (g < GREEN_SHARE * low)
    rows, _cols = np.nonzero(mix)
    share = (b / np.maximum(r + b, 1e-6))[mix]
    slope = float(np.polyfit(rows, share, 1)[0]) if rows.size > 1 else 0.0
    nrows = int(np.unique(rows).size)
    print(f"WP_PAPER {int(mix.sum())} {nrows} {slope:.5f}", flush=True)
    print("WP_DONE", flush=True)
    bpy.ops.wm.quit_blender()


bpy.app.timers.register(to_properties, first_interval=1.0)
bpy.app.timers.register(lambda: bpy.ops.wm.quit_blender(), first_interval=3 * MAX_WAIT)
