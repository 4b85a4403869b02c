# SPDX-License-Identifier: GPL-2.0-or-later
"""Small renders through the engine: `-- types <outdir>` renders the cube as
Normal, Halo and Cloud; `-- exr <outdir>` writes a multilayer EXR, a
single-layer EXR and a PNG; `-- tiles <outdir>` records the per-tile results
and progress fractions the engine hands Blender; `-- light_cache <outdir>`
renders a textured cloud without and with the light cache.
Prints "STATS <type> <line>" so pytest can check counters."""
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(__file__))
from addon_lib import (args, assign, base_scene, capi, cloud_material, done,  # noqa: E402
                       read_png, render_to)

mode, outdir = args()[:2]
s = base_scene(40, 30)
cube = bpy.data.objects["Cube"]
s.world.color = (0.0, 0.0, 0.0)

if mode == "types":
    for mtype in ("NORMAL", "HALO", "CLOUD"):
        if mtype == "CLOUD":
            # textured, so shadow rays march it (a homogeneous cloud's
            # transmittance is a closed form)
            m = cloud_material("M_CLOUD", density=3.0, step=0.05)
            sl = m.bi_clouds.texture_slots.add()
            sl.texture = bpy.data.textures.new("Puff", "CLOUDS")
            sl.map_color, sl.map_alpha = "OFF", "ON"
        else:
            m = bpy.data.materials.new(f"M_{mtype}")
            m.bi_clouds.type = mtype
            m.diffuse_color = (1, 1, 1, 1)
            m.bi_clouds.halo_size = 0.6
        assign(cube, m)
        # Premul: the sky is transparent, so alpha shows where the object is
        s.bi_clouds.alpha_mode = "PREMUL"
        path = os.path.join(outdir, f"type_{mtype}.png")
        render_to(path)
        px = read_png(path)
        c = px[15, 20, :3].mean()
        corner = px[1, 1, :3].mean()
        print(f"PIXELS {mtype} centre {c:.4f} corner {corner:.4f} alpha {px[15, 20, 3]:.3f} "
              f"corner_alpha {px[1, 1, 3]:.3f}")
elif mode == "light_cache":
    # the Render panel's Light Cache switch reaches the library: the same
    # textured cloud without and with it
    m = cloud_material("M_CLOUD", density=3.0, step=0.05)
    sl = m.bi_clouds.texture_slots.add()
    sl.texture = bpy.data.textures.new("Puff", "CLOUDS")
    sl.map_color, sl.map_alpha = "OFF", "ON"
    assign(cube, m)
    for use in (False, True):
        s.bi_clouds.use_light_cache = use
        s.bi_clouds.light_cache_resolution = 24
        render_to(os.path.join(outdir, f"light_cache_{int(use)}.png"))
elif mode == "tiles":
    # Record the tiles and progress fractions the library hands the engine
    # (the engine writes them to Blender's result in batches while the render
    # runs), by wrapping the callback types engine.py builds them with.
    rects, fractions = [], []
    tile_fn, progress_fn = capi.TileDoneFn, capi.ProgressFn

    def tile_wrap(f):
        def g(user, x, y, w, h):
            rects.append((x, y, w, h))
            f(user, x, y, w, h)
        return tile_fn(g)

    def progress_wrap(f):
        def g(user, frac):
            fractions.append(frac)
            f(user, frac)
        return progress_fn(g)

    render_to(os.path.join(outdir, "one_tile.png"))
    capi.TileDoneFn, capi.ProgressFn = tile_wrap, progress_wrap
    s.bi_clouds.tile_x, s.bi_clouds.tile_y = 16, 16
    render_to(os.path.join(outdir, "tiles.png"))
    capi.TileDoneFn, capi.ProgressFn = tile_fn, progress_fn
    one = read_png(os.path.join(outdir, "one_tile.png"))
    tiled = read_png(os.path.join(outdir, "tiles.png"))
    print("TILED_VS_ONE max", float(abs(one - tiled).max()))
    print("TILES", " ".join(f"{x},{y},{w},{h}" for x, y, w, h in rects))
    print("PROGRESS", " ".join(f"{f:.4f}" for f in fractions))
elif mode == "exr":
    # the cube as a cloud over a ground plane: the Cloud pass holds the cube,
    # the Shadow pass its shadow on the plane
    assign(cube, cloud_material("M_CLOUD", density=3.0, step=0.05))
    bpy.ops.mesh.primitive_plane_add(size=30.0, location=(0.0, 0.0, -1.2))
    assign(bpy.context.object, bpy.data.materials.new("Ground"))
    s.render.image_settings.file_format = "OPEN_EXR_MULTILAYER"
    s.render.image_settings.color_depth = "32"
    s.view_layers[0].use_pass_z = True
    render_to(os.path.join(outdir, "passes.exr"))
    s.render.image_settings.file_format = "OPEN_EXR"  # single layer: RGBA (+ Z)
    s.render.image_settings.use_zbuffer = True
    render_to(os.path.join(outdir, "single.exr"))
    s.render.image_settings.file_format = "PNG"
    render_to(os.path.join(outdir, "plain.png"))
    from bi_clouds import engine
    print("EXTRA_PASSES", ";".join(f"{n}:{c}" for n, _, c, _ in engine.extra_passes()))
done()
