# SPDX-License-Identifier: GPL-2.0-or-later
"""The viewport's incremental export (export_cache.DataCache): after each
change, the depsgraph's updates (seen by a depsgraph_update_post handler, as
view_update sees them) drop the geometry that changed, the next export
re-reads only that, and the exported scene file is byte for byte the one a
fresh export writes (image pixels included: they are always read)."""
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(__file__))
from addon_lib import args, assign, base_scene, check, cloud_material, done, export  # noqa: E402
from bi_clouds import export_cache  # noqa: E402

tmp = args()[0]
s = base_scene(32, 24)
cloud = bpy.data.objects["Cube"]
mat = cloud_material("Cloud")
assign(cloud, mat)
bpy.ops.mesh.primitive_uv_sphere_add(radius=0.5, location=(2.0, 0.0, 0.0))
ball = bpy.context.active_object
img = bpy.data.images.new("Pic", 4, 4)
img.pixels.foreach_set([0.5] * 64)
tex = bpy.data.textures.new("PicTex", "IMAGE")
tex.image = img
mat.bi_clouds.texture_slots.add().texture = tex

cache = export_cache.DataCache()
seen = []


def on_update(scene, depsgraph):
    cache.forget_updated(depsgraph)
    seen.append(len(depsgraph.updates))


bpy.app.handlers.depsgraph_update_post.append(on_update)


def export_both(label):
    """Export with the cache and without; the two scene files must be equal.
    Returns (reads, reuses) of this export."""
    bpy.context.view_layer.update()
    dg = bpy.context.evaluated_depsgraph_get()
    r0, u0 = cache.reads, cache.reuses
    ex = export.Exporter(dg, lambda m: None, data_cache=cache)
    sc = ex.run()
    fresh, _info = export.export_scene(dg, lambda m: None)
    a, b = os.path.join(tmp, f"{label}_cached.json"), os.path.join(tmp, f"{label}_fresh.json")
    sc.write(a)
    fresh.write(b)
    sc.free()
    fresh.free()
    with open(a, "rb") as fa, open(b, "rb") as fb:
        check(fa.read() == fb.read(), f"{label}: the cached export differs from a fresh one")
    got = (cache.reads - r0, cache.reuses - u0)
    print(f"EXPORT_CACHE {label}: reads {got[0]} reuses {got[1]}", flush=True)
    return got


check(export_both("first") == (2, 0), "first export: two meshes read")
mat.bi_clouds.density = 7.0
check(export_both("density") == (0, 2), "a material setting re-read nothing")
cloud.location.x += 0.25
check(export_both("move") == (0, 2), "moving an object re-read nothing")
ball.data.vertices[0].co.z += 0.2
ball.data.update()
check(export_both("edit") == (1, 1), "editing one mesh re-read that mesh only")
cloud.modifiers.new("sub", "SUBSURF").levels = 1
check(export_both("modifier") == (1, 1), "a new modifier re-read its object only")
img.pixels.foreach_set([0.25] * 64)
img.update()
check(export_both("pixels") == (0, 2), "new pixels re-read no mesh, and are exported")
check(seen, "the depsgraph handler ran")
done()
