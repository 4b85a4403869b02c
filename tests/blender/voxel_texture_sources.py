# SPDX-License-Identifier: GPL-2.0-or-later
"""The Voxel Data texture's frame and Image Sequence sources (issue 19),
exported and evaluated by the library (RE_texture_evaluate through capi):
- Blender Voxel: a three-frame .bvox whose frames hold 0.1, 0.2, 0.3: the
  scene's frame N reads frame N of the file; Still Frame Only reads the
  still frame whatever the scene's;
- Image Sequence: three PNG slices slice_001..003 of grey 0.2, 0.4, 0.6
  stacked along Z: 4 x 3 x 3 voxels, each slice's value at its centre, the
  slices' order that of their frame numbers; a missing slice is a warning
  naming the texture, the field and the file (the texture is left out, the
  render goes on)."""
import os
import struct
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from addon_lib import args, base_scene, check, cloud_material, done, export  # noqa: E402
from bi_clouds import capi  # noqa: E402

tmp = args()[0]
s = base_scene(16, 12)
mat = cloud_material("Cloud")
bpy.data.objects["Cube"].data.materials.append(mat)

# a 2 x 2 x 2 .bvox of three frames
bvox = os.path.join(tmp, "frames.bvox")
with open(bvox, "wb") as f:
    f.write(struct.pack("<4i", 2, 2, 2, 3))
    for v in (0.1, 0.2, 0.3):
        f.write(np.full(8, v, dtype="<f4").tobytes())
vt = bpy.data.textures.new("Frames", "CLOUDS")
vt.bi_clouds.use_voxel_data = True
vt.bi_clouds.file_format = "BLENDER_VOXEL"
vt.bi_clouds.filepath = bvox
vt.bi_clouds.interpolation = "NEREASTNEIGHBOR"
mat.bi_clouds.texture_slots.add().texture = vt

# three PNG slices of 4 x 3 pixels
for k, g in enumerate((0.2, 0.4, 0.6)):
    im = bpy.data.images.new(f"slice{k}", 4, 3)
    im.pixels.foreach_set([g, g, g, 1.0] * 12)
    im.filepath_raw = os.path.join(tmp, f"slice_{k + 1:03d}.png")
    im.file_format = "PNG"
    im.save()
st = bpy.data.textures.new("Slices", "CLOUDS")
st.bi_clouds.use_voxel_data = True
st.bi_clouds.file_format = "IMAGE_SEQUENCE"
st.bi_clouds.image = bpy.data.images.load(os.path.join(tmp, "slice_001.png"))
st.bi_clouds.slices = 3
st.bi_clouds.interpolation = "NEREASTNEIGHBOR"
mat.bi_clouds.texture_slots.add().texture = st


def evaluate(name, co):
    """(texture `name`'s intensity at co, the exported scene: free it)."""
    sc, _info = export.export_scene(bpy.context.evaluated_depsgraph_get(), lambda m: None)
    return sc.evaluate_texture(sc.find(capi.TEXTURE, name), co)[3], sc


def intensity(name, co):
    v, sc = evaluate(name, co)
    sc.free()
    return v


for frame, want in ((1, 0.1), (2, 0.2), (3, 0.3)):
    s.frame_set(frame)
    got = intensity("Frames", (0.0, 0.0, 0.0))
    print(f"VOXEL_SOURCES bvox frame {frame}: {got:.4f}", flush=True)
    check(abs(got - want) < 1e-6, f"scene frame {frame} reads the file's frame {frame}: {got}")
vt.bi_clouds.use_still_frame = True
vt.bi_clouds.still_frame = 3
s.frame_set(1)
check(abs(intensity("Frames", (0.0, 0.0, 0.0)) - 0.3) < 1e-6, "the still frame is read")

_v, sc = evaluate("Slices", (0.0, 0.0, 0.0))
vid = sc.find(capi.VOXEL, "Slices.slices")
res, channels, _bytes = sc.voxel_info(vid)
check(tuple(res) == (4, 3, 3) and channels == 1, f"4 x 3 pixels x 3 slices: {res} {channels}")
for k, g in enumerate((0.2, 0.4, 0.6)):
    z = -1.0 + (2 * k + 1) / 3.0  # the centre of slice k in the texture's -1..1
    got = sc.evaluate_texture(sc.find(capi.TEXTURE, "Slices"), (0.1, -0.2, z))[3]
    print(f"VOXEL_SOURCES slice {k}: {got:.4f}", flush=True)
    check(abs(got - g) <= 0.5 / 255 + 1e-6, f"slice {k}: {got} for {g}")
sc.free()
st.bi_clouds.slices = 4  # slice_004.png does not exist
warnings = []
sc, _info = export.export_scene(bpy.context.evaluated_depsgraph_get(), warnings.append)
sc.free()
print(f"VOXEL_SOURCES missing: {warnings}", flush=True)
check(any("Slices" in w and "'image'" in w and "slice_004" in w for w in warnings),
      f"a missing slice is a warning naming the texture, the field and the file: {warnings}")
done()
