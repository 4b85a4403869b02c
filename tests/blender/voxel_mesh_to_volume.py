# SPDX-License-Identifier: GPL-2.0-or-later
"""A Volume object made by Blender's Mesh to Volume modifier (grids in
memory, no file: Python cannot read their voxels) renders through its
evaluated grids saved as OpenVDB (VolumeGrids.save) and read by the library;
the temporary file is gone after the export; the scene-file export keeps
the grids beside the JSON.  Prints M2V lines for tests/test_voxel_blender.py."""
import glob
import os
import sys
import tempfile

import bpy

sys.path.insert(0, os.path.dirname(__file__))
from addon_lib import args, base_scene, check, cloud_material, done, export, render_to  # noqa: E402
from bi_clouds import capi  # noqa: E402

tmp = args()[0]
s = base_scene(40, 30)
s.render.film_transparent = True
s.bi_clouds.alpha_mode = "PREMUL"
cube = bpy.data.objects["Cube"]
cube.hide_render = cube.hide_viewport = True  # only the volume made from it renders
vo = bpy.data.objects.new("Fog", bpy.data.volumes.new("FogData"))
s.collection.objects.link(vo)
md = vo.modifiers.new("m2v", "MESH_TO_VOLUME")
md.object = cube
md.use_fill_volume = True
md.density = 1.0
md.resolution_mode = "VOXEL_SIZE"
md.voxel_size = 0.1
vo.data.materials.append(cloud_material("Fog", density=2.0, step=0.05))

before = set(glob.glob(os.path.join(tempfile.gettempdir(), "bi_clouds_*.vdb")))
warns = []
sc, info = export.export_scene(bpy.context.evaluated_depsgraph_get(), warns.append)
vid = sc.find(capi.VOXEL, "FogData.density")
res, channels, nbytes = sc.voxel_info(vid)
print(f"M2V voxels {res[0]} {res[1]} {res[2]} channels {channels} bytes {nbytes:.0f}", flush=True)
check(min(res) > 10 and channels == 1, f"the cube's grid of 0.1 voxels: {res}")
check(not warns, warns)
sc.free()
after = set(glob.glob(os.path.join(tempfile.gettempdir(), "bi_clouds_*.vdb")))
check(after <= before, f"temporary grids left behind: {sorted(after - before)}")
render_to(os.path.join(tmp, "m2v.png"))
bpy.ops.export_scene.bi_clouds(filepath=os.path.join(tmp, "m2v.json"))
saved = glob.glob(os.path.join(tmp, "*.vdb"))
print(f"M2V saved {[os.path.basename(p) for p in saved]}", flush=True)
check(len(saved) == 1, f"the scene file's grids beside it: {saved}")
done()
