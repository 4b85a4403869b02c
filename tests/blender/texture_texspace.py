# SPDX-License-Identifier: GPL-2.0-or-later
# Runs inside Blender 3.4:  blender -b --factory-startup --python tests/blender/texture_texspace.py -- out.json
# Blender's automatic texture space (mesh.texspace_location / texspace_size) of a few meshes,
# including flat and nearly flat ones, with their vertices: the reference for tex_mesh_texspace.
import json
import sys

import bpy

MESHES = {
    "flat_plane": [(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)],
    "offset_box": [(x, y, z) for x in (0.5, 3.5) for y in (-2.0, -1.0) for z in (1.0, 1.25)],
    "line_x": [(-2, 0.3, 0.7), (4, 0.3, 0.7)],
    "thin_z": [(-1, -1, 0), (1, -1, 0), (1, 1, 1e-7), (-1, 1, 0)],
    "thin_y": [(0, 0, 0), (1, 2e-5, 0), (1, 0, 1)],
    "single": [(0.25, -0.5, 2.0)],
}

out = {}
for name, verts in MESHES.items():
    me = bpy.data.meshes.new(name)
    me.from_pydata(verts, [], [])
    me.update()
    ob = bpy.data.objects.new(name, me)
    bpy.context.scene.collection.objects.link(ob)
    bpy.context.view_layer.update()
    dg = bpy.context.evaluated_depsgraph_get()
    mev = ob.evaluated_get(dg).data
    out[name] = {"verts": verts, "loc": list(mev.texspace_location),
                 "size": list(mev.texspace_size), "auto": mev.use_auto_texspace}
with open(sys.argv[sys.argv.index('--') + 1], "w") as f:
    json.dump(out, f, indent=1)
