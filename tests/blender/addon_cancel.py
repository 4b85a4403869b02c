# SPDX-License-Identifier: GPL-2.0-or-later
"""A deliberately long render for the cancel test: pytest sends SIGINT
(Blender's Esc in background mode) once the engine reports "BI Clouds:
rendering" (mode tiles: many ZTransp layers, OSA 16) or "BI Clouds:
preparing" (mode cache: a light cache of resolution 256 for a soft lamp,
seconds of build before the first tile) or "BI Clouds: rendering" (mode
slowcloud: the slowest cloud the panel allows, SampStep and ShadStep at
their minimum, a Clouds texture, 8 x 8 soft shadow rays, no light cache:
issue 22, where Esc took 28 s), and times the "cancelled" line.
Arguments: SIZE [MODE]."""
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(__file__))
from addon_lib import args, assign, base_scene, cloud_material, done  # noqa: E402

size = int(args()[0]) if args() else 800
mode = args()[1] if len(args()) > 1 else "tiles"
s = base_scene(size, size)
cube = bpy.data.objects["Cube"]
if mode == "slowcloud":
    m = cloud_material(density=2.0, step=1e-6)  # the panel's minimum (MIN_STEP)
    sl = m.bi_clouds.texture_slots.add()
    sl.texture = bpy.data.textures.new("Puff", "CLOUDS")
    sl.map_color, sl.map_alpha = "OFF", "ON"
    assign(cube, m)
    s.bi_clouds.use_light_cache = False
    light = bpy.data.objects["Light"].data
    light.shadow_soft_size = 0.5
    light.bi_clouds.shadow_ray_samples = 8
elif mode == "cache":
    m = cloud_material(density=3.0, step=0.05)
    sl = m.bi_clouds.texture_slots.add()
    sl.texture = bpy.data.textures.new("Puff", "CLOUDS")
    sl.map_color, sl.map_alpha = "OFF", "ON"
    assign(cube, m)
    s.bi_clouds.use_light_cache = True
    s.bi_clouds.light_cache_resolution = 256
    light = bpy.data.objects["Light"].data
    light.shadow_soft_size = 0.3
    light.bi_clouds.shadow_ray_samples = 4
else:
    s.bi_clouds.use_osa = True
    s.bi_clouds.osa_samples = "16"
    s.bi_clouds.tile_x = s.bi_clouds.tile_y = 32
    m = bpy.data.materials.new("Glass")
    m.bi_clouds.ztransp = True
    m.bi_clouds.alpha = 0.02
    cube.data.materials.append(m)
    cube.scale = (3, 3, 3)
    arr = cube.modifiers.new("layers", "ARRAY")
    arr.count = 40
    arr.relative_offset_displace = (0.02, 0.0, 0.0)
print("CANCEL_TEST start", flush=True)
try:
    bpy.ops.render.render()
except RuntimeError as e:
    print("render operator:", e)
print("CANCEL_TEST end", flush=True)
done()
