# SPDX-License-Identifier: GPL-2.0-or-later
"""Small renders through the engine: `-- types <outdir>` renders the cube as
Normal, Halo and Cloud; `-- exr <outdir>` writes a multilayer EXR.
Prints "STATS <type> <line>" so pytest can check counters."""
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(__file__))
from addon_lib import args, assign, base_scene, check, cloud_material, done, read_png, render_to  # noqa

mode, outdir = args()[:2]
s = base_scene(40, 30)
cube = bpy.data.objects["Cube"]
s.world.color = (0.0, 0.0, 0.0)

if mode == "types":
    for mtype in ("NORMAL", "HALO", "CLOUD"):
        if mtype == "CLOUD":
            m = cloud_material("M_CLOUD", density=3.0, step=0.05)
        else:
            m = bpy.data.materials.new(f"M_{mtype}")
            m.bi_clouds.type = mtype
            m.diffuse_color = (1, 1, 1, 1)
            m.bi_clouds.halo_size = 0.6
        assign(cube, m)
        path = os.path.join(outdir, f"type_{mtype}.png")
        render_to(path)
        px = read_png(path)
        c = px[15, 20, :3].mean()
        corner = px[1, 1, :3].mean()
        print(f"PIXELS {mtype} centre {c:.4f} corner {corner:.4f} alpha {px[15, 20, 3]:.3f}")
elif mode == "exr":
    s.render.image_settings.file_format = "OPEN_EXR_MULTILAYER"
    s.render.image_settings.color_depth = "32"
    s.view_layers[0].use_pass_z = True
    render_to(os.path.join(outdir, "passes.exr"))
    from bi_clouds import engine
    print("EXTRA_PASSES", ";".join(f"{n}:{c}" for n, _, c, _ in engine.extra_passes()))
done()
