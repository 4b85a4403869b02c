# SPDX-License-Identifier: GPL-2.0-or-later
"""Save a .blend for command-line render tests: `-- anim <path>`: a cube whose
Clouds texture uses Object coordinates of an Empty that moves over frames
1-3; `-- cache_anim <path>`: a cloud with the light cache, only the camera
moving over frames 1-3; `-- farm <path>`: 6 frames of a slowish scene with Placeholders and No
Overwrite, for concurrent `blender -b -a` processes."""
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(__file__))
from addon_lib import args, assign, base_scene, done  # noqa: E402

mode, path = args()[:2]
s = base_scene(48, 36)
cube = bpy.data.objects["Cube"]
m = bpy.data.materials.new("Textured")
assign(cube, m)  # slot 0: the one the factory cube's faces use
if mode == "anim":
    empty = bpy.data.objects.new("Mover", None)
    s.collection.objects.link(empty)
    for f, x in ((1, 0.0), (2, 0.6), (3, 1.2)):
        empty.location = (x, 0.3 * x, 0.0)
        empty.keyframe_insert("location", frame=f)
    # 100 W, BI's energy 1 (the factory 1000 W lamp, BI energy 10, would
    # saturate the faces to white and hide the texture).
    bpy.data.objects["Light"].data.energy = 100.0
    tex = bpy.data.textures.new("Puff", "CLOUDS")
    tex.noise_scale = 0.4
    slot = m.bi_clouds.texture_slots.add()
    slot.texture = tex
    slot.texture_coords = "OBJECT"
    slot.object = empty
    slot.color = (1.0, 0.5, 0.0)
    s.frame_start, s.frame_end = 1, 3
elif mode == "cache_anim":
    # a textured cloud with the light cache, the camera moving over frames 1-3
    m.bi_clouds.type = "CLOUD"
    m.bi_clouds.density = m.bi_clouds.shad_density = 3.0
    sl = m.bi_clouds.texture_slots.add()
    sl.texture = bpy.data.textures.new("Puff", "CLOUDS")
    sl.map_color, sl.map_alpha = "OFF", "ON"
    s.bi_clouds.use_light_cache = True
    s.bi_clouds.light_cache_resolution = 16
    cam = s.camera
    for f, dx in ((1, 0.0), (2, 0.3), (3, 0.6)):
        cam.location.x = 7.36 + dx
        cam.keyframe_insert("location", frame=f)
    s.frame_start, s.frame_end = 1, 3
elif mode == "farm":
    s.render.resolution_x, s.render.resolution_y = 160, 120
    s.bi_clouds.use_osa = True
    s.bi_clouds.osa_samples = "16"
    m.bi_clouds.ztransp = True
    m.bi_clouds.alpha = 0.05
    arr = cube.modifiers.new("layers", "ARRAY")
    arr.count = 40  # ~2 s a frame, so both processes get frames (14 gave 0.66 s by session 4)
    arr.relative_offset_displace = (0.02, 0, 0)
    s.frame_start, s.frame_end = 1, 6
    s.render.use_placeholder = True
    s.render.use_overwrite = False
bpy.ops.wm.save_as_mainfile(filepath=path)
done()
