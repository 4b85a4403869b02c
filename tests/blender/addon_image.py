# SPDX-License-Identifier: GPL-2.0-or-later
"""Image textures through the engine (`-- <outdir>`), seen from above by an orthographic camera
whose view the objects fill (Orco x runs left to right across the picture):
  surface  a shadeless plane whose colour is an image, red on the left half, blue on the right;
           a second slot's texture samples a float image with a NaN pixel and a third's ramp has
           a NaN colour, which the library refuses: warnings naming the texture and the field,
           the render goes on without them
  export   each image is copied once: 2 images for 4 textures (two share one image)
  cloud    a cube of Cloud material whose density (Alpha) is an image's alpha through Orco:
           1 on the left half, 0 on the right
Prints "PIXELS <case> ..." lines for tests/test_addon_image.py."""
import math
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(__file__))
from addon_lib import (args, assign, base_scene, capi, cloud_material, done,  # noqa: E402
                       export, read_png, render_to)

outdir = args()[0]
W, H = 40, 30
s = base_scene(W, H)
s.world.color = (0.0, 0.0, 0.0)
s.bi_clouds.alpha_mode = "PREMUL"
cam = s.camera
cam.location = (0.0, 0.0, 10.0)
cam.rotation_euler = (0.0, 0.0, 0.0)
cam.data.type = "ORTHO"
cam.data.ortho_scale = 1.6  # inside the objects' 2 x 2 extent: every pixel sees them
cube = bpy.data.objects["Cube"]


def halves(name, left, right, w=8, h=4, float_buffer=True):
    """An image whose left half is `left` (RGBA) and right half `right`."""
    im = bpy.data.images.new(name, w, h, alpha=True, float_buffer=float_buffer)
    px = []
    for _y in range(h):
        for x in range(w):
            px += list(left if x < w // 2 else right)
    im.pixels = px
    return im


def image_texture(name, image, **props):
    t = bpy.data.textures.new(name, "IMAGE")
    t.image = image
    for k, v in props.items():
        setattr(t, k, v)
    return t


def pixels(path):
    px = read_png(path)  # top row first
    y = H // 2
    return px[y, W // 5], px[y, W - 1 - W // 5]


def fmt(p):
    return " ".join(f"{v:.4f}" for v in p)


# -- surface: a plane at z = 0 ------------------------------------------------
cube.hide_render = True
bpy.ops.mesh.primitive_plane_add(size=2.0, location=(0.0, 0.0, 0.0))
plane = bpy.context.active_object
m = bpy.data.materials.new("ImagePlane")
m.bi_clouds.type = "NORMAL"
m.bi_clouds.shadeless = True
m.diffuse_color = (0.5, 0.5, 0.5, 1.0)
sl = m.bi_clouds.texture_slots.add()
sl.texture = image_texture("Halves", halves("RedBlue", (1, 0, 0, 1), (0, 0, 1, 1)),
                           extension="EXTEND", use_interpolation=False)
sl.map_color = "ON"
bad_px = halves("Broken", (0, 1, 0, 1), (0, 1, 0, 1))
p = list(bad_px.pixels)
p[5] = math.nan
bad_px.pixels = p
sl2 = m.bi_clouds.texture_slots.add()
sl2.texture = image_texture("BrokenTex", bad_px)
sl2.map_color = "ON"
# a procedural texture whose ramp colour is NaN (a driver can do that): the library refuses
# the value, the export warns naming texture and field and renders without it
nan_ramp = bpy.data.textures.new("NanRamp", "CLOUDS")
nan_ramp.use_color_ramp = True
nan_ramp.color_ramp.elements[0].color = (math.nan, 0.0, 0.0, 1.0)
sl3 = m.bi_clouds.texture_slots.add()
sl3.texture = nan_ramp
sl3.map_color = "ON"
# a fourth slot whose texture shares the first one's image (and maps nothing)
sl4 = m.bi_clouds.texture_slots.add()
sl4.texture = image_texture("HalvesAgain", bpy.data.images["RedBlue"])
sl4.map_color = "OFF"
assign(plane, m)
# the export copies each image once, whichever textures share it
sc_, info = export.export_scene(bpy.context.evaluated_depsgraph_get(), warn=lambda msg: None)
print(f"EXPORT images {sc_.count(capi.IMAGE)} textures {sc_.count(capi.TEXTURE)} "
      f"info_images {info['images']}", flush=True)
sc_.free()
print("CASE surface", flush=True)
path = os.path.join(outdir, "image_surface.png")
render_to(path)
left, right = pixels(path)
print(f"PIXELS surface left {fmt(left)} right {fmt(right)}", flush=True)

# -- cloud: the cube, density from the image's alpha ---------------------------
plane.hide_render = True
cube.hide_render = False
mc = cloud_material("ImageCloud", density=4.0, step=0.05)
slc = mc.bi_clouds.texture_slots.add()
slc.texture = image_texture("HalfAlpha", halves("AlphaHalves", (1, 1, 1, 1), (0, 0, 0, 0)),
                            extension="EXTEND", use_interpolation=False)
slc.texture_coords = "ORCO"
slc.map_color, slc.map_alpha = "OFF", "ON"
slc.blend_type = "MULTIPLY"  # Alpha = image alpha x the material's 1
assign(cube, mc)
print("CASE cloud", flush=True)
path = os.path.join(outdir, "image_cloud.png")
render_to(path)
left, right = pixels(path)
print(f"PIXELS cloud left {fmt(left)} right {fmt(right)}", flush=True)
done()
