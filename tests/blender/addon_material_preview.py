# SPDX-License-Identifier: GPL-2.0-or-later
"""The Material tab's preview icons rendered by BI Clouds (bl_use_preview),
in a real window under Xvfb: see tests/test_addon_viewport.py.  Open
demos/demo_smoke.blend on the command line.  The Properties editor shows
the Cloud material, then the ground's surface material: Blender renders
each slot's icon through the engine's render() with its preview scene.

Prints PREVIEW_ICON <material> <type> <w> <h> <mean> <spread> <centre> <corner>
(the icon's grey level statistics: mean and spread over the icon, the
mean of its centre 8x8 and of its four 4x4 corners), then PREVIEW_DONE."""
import bpy
import numpy as np

WAIT = 6.0  # seconds for the icon job of each material
s = bpy.context.scene
mats = [next(m for m in bpy.data.materials if m.bi_clouds.type == t) for t in ("CLOUD", "NORMAL")]
owners = [next(o for o in s.objects if o.active_material == m) for m in mats]
step = {"k": 0}


def props():
    win = bpy.context.window_manager.windows[0]
    return next(a for a in win.screen.areas if a.type == "PROPERTIES")


def icon_stats(m):
    p = m.preview
    w, h = p.icon_size
    px = np.array(p.icon_pixels_float[:], dtype=np.float32).reshape(h, w, 4)[..., :3].mean(2)
    c = px[h // 2 - 4:h // 2 + 4, w // 2 - 4:w // 2 + 4].mean()
    corner = np.mean([px[:4, :4].mean(), px[:4, -4:].mean(), px[-4:, :4].mean(),
                      px[-4:, -4:].mean()])
    return w, h, px.mean(), px.std(), c, corner


def show_next():
    if step["k"] > 0:
        m = mats[step["k"] - 1]
        w, h, mean, std, c, corner = icon_stats(m)
        print(f"PREVIEW_ICON {m.name} {m.bi_clouds.type} {w} {h} {mean:.4f} {std:.4f} "
              f"{c:.4f} {corner:.4f}", flush=True)
    if step["k"] == len(mats):
        print("PREVIEW_DONE", flush=True)
        bpy.ops.wm.quit_blender()
        return None
    bpy.context.view_layer.objects.active = owners[step["k"]]
    try:
        props().spaces.active.context = "MATERIAL"
    except TypeError:  # the editor's tabs are not drawn yet
        return 0.5
    step["k"] += 1
    return WAIT


bpy.app.timers.register(show_next, first_interval=1.5)
