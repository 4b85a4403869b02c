# SPDX-License-Identifier: GPL-2.0-or-later
"""Blender side helpers of the add-on tests (imported by tests/blender/addon_*.py)."""

import sys

import bpy

import bi_clouds
from bi_clouds import capi, export  # noqa: F401  (re-exported to the test scripts)


def args():
    return sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []


def check(cond, msg):
    if not cond:
        raise AssertionError(msg)


def base_scene(w=48, h=36, engine="BI_CLOUDS"):
    """Factory scene (cube, camera, light) set up for small BI Clouds renders
    with the Standard view transform (PNG values are the render's, sRGB coded)."""
    s = bpy.context.scene
    s.render.engine = engine
    s.render.resolution_x, s.render.resolution_y = w, h
    s.render.resolution_percentage = 100
    s.view_settings.view_transform = "Standard"
    s.view_settings.look = "None"
    s.render.image_settings.file_format = "PNG"
    s.render.image_settings.color_mode = "RGBA"
    s.render.film_transparent = False
    return s


def cloud_material(name="Cloud", density=2.0, step=0.05):
    m = bpy.data.materials.new(name)
    m.bi_clouds.type = "CLOUD"
    m.bi_clouds.density = density
    m.bi_clouds.samp_step = step
    m.bi_clouds.shad_step = step
    m.diffuse_color = (1, 1, 1, 1)
    return m


def assign(ob, mat):
    ob.data.materials.clear()
    ob.data.materials.append(mat)


def render_to(path):
    s = bpy.context.scene
    s.render.filepath = path
    bpy.ops.render.render(write_still=True)


def read_png(path):
    """Pixels as float rows (top row first), via Blender's image loader."""
    img = bpy.data.images.load(path, check_existing=False)
    w, h = img.size
    import numpy as np
    px = np.empty(w * h * 4, dtype=np.float32)
    img.pixels.foreach_get(px)
    bpy.data.images.remove(img)
    return px.reshape(h, w, 4)[::-1]


def cloud_stats(path):
    """Statistics of the object's pixels in a render over a plain sky (the
    pixels that differ from the top-left corner's by more than 0.03): their
    count, mean, spread, clipped fraction (a channel at 255), and "detail",
    the mean absolute difference between the luminance and its 7x7 box blur
    inside the object away from its outline (the mask eroded by 4 pixels):
    a texture's structure, where a flat box has only its shading."""
    import numpy as np
    px = read_png(path)[..., :3]
    bg = px[2, 2]
    mask = np.abs(px - bg).max(axis=2) > 0.03
    cloud = px[mask].max(axis=1)
    lum = px.mean(axis=2)
    blur = np.zeros_like(lum)
    inner = mask.copy()
    for dy in range(-3, 4):
        for dx in range(-3, 4):
            blur += np.roll(lum, (dy, dx), axis=(0, 1)) / 49.0
    for dy in range(-4, 5):
        for dx in range(-4, 5):
            inner &= np.roll(mask, (dy, dx), axis=(0, 1))
    return {"pixels": int(mask.sum()), "of": int(mask.size), "mean": float(cloud.mean()),
            "std": float(cloud.std()), "clipped": float((cloud >= 254.5 / 255).mean()),
            "detail": float(np.abs(lum - blur)[inner].mean()), "inner": int(inner.sum()),
            "background": float(bg.mean())}


def done():
    print("ADDON_TEST OK", flush=True)
