# SPDX-License-Identifier: GPL-2.0-or-later
"""Hard cases of the Cloud material as small regression renders (issue 7),
each built here through the add-on's properties (helpers of
demos/make_demos.py) and rendered with BI Clouds:

  camera_inside     the camera inside a textured cloud, an opaque box in it
  overlapping       two overlapping homogeneous spheres, red and blue
  opaque_inside     an opaque sphere inside a textured cloud
  ztransp           ZTransp planes through and behind a cloud
  open_mesh         a Cloud material on a box without its top (warning)
  extreme_density   Density and ShadDensity 1e8: a solid silhouette and shadow
  tiny_step         SampStep and ShadStep 1e-6 (capped, with a warning)
  huge_step         SampStep and ShadStep 100 (one sample per segment)
  ten_slots         ten texture slots of as many types; a full shadow
  anim_1..anim_3    Object mapping through an Empty moving over frames 1-3

`-- OUTDIR [CASE ...]` writes OUTDIR/hard_<case>.png (the regression image)
and OUTDIR/hard_<case>.exr (multilayer, every pass: checked for NaN / Inf),
printing "CASE <name>" before each render's BI_CLOUDS lines.
`-- OUTDIR --export [CASE ...]` writes each case's scene file
OUTDIR/hard_<case>.json instead (the add-on's export; no render), for
tests/test_light_cache_hard_cases.py."""
import math
import os
import sys

import bpy
import bmesh

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(REPO, "demos"))
from make_demos import (camera, cloud, lamp, mesh_object, new_file, sky, slot,  # noqa: E402
                        surface, texture)

W, H = 80, 60


def base(cam=(0.0, -6.0, 1.5), target=(0.0, 0.0, 0.3), ground=True, w=W, h=H):
    s = new_file()
    s.render.resolution_x, s.render.resolution_y = w, h
    sky((0.55, 0.65, 0.85), (0.15, 0.3, 0.65), ambient=(0.2, 0.2, 0.25))
    camera(cam, target, lens=35.0)
    lamp("SUN", (-4.0, -3.0, 8.0), (0.0, 0.0, 0.0), energy=1.0)
    if ground:
        mesh_object("plane", "Ground", location=(0.0, 0.0, -1.0), size=20.0,
                    material=surface("Ground", (0.8, 0.8, 0.8)))
    return s


def puff_material(name="Puff", density=3.0, step=0.05, color=(1.0, 1.0, 1.0)):
    m = cloud(name, color, density=density, samp_step=step, shad_density=density,
              shad_step=step, depth_cutoff=0.0)
    slot(m, texture(f"{name}Tex", "CLOUDS", noise_scale=0.4, noise_depth=2), coords="GLOBAL")
    return m


def camera_inside():
    base(cam=(0.0, -1.0, 0.3), target=(0.0, 3.0, 0.3))
    fog = cloud("Fog", (1.0, 1.0, 1.0), density=0.6, samp_step=0.1, shad_density=0.6,
                shad_step=0.4, depth_cutoff=0.0)
    slot(fog, texture("FogTex", "CLOUDS", noise_scale=0.4, noise_depth=2), coords="GLOBAL")
    mesh_object("cube", "Fog", scale=(4.0, 5.0, 2.0), material=fog)
    mesh_object("cube", "Box", location=(0.6, 3.0, 0.0), scale=(0.5, 0.5, 0.5),
                material=surface("Box", (0.9, 0.4, 0.1)))


def overlapping():
    base()
    for name, x, col in (("Red", -0.45, (1.0, 0.2, 0.2)), ("Blue", 0.45, (0.2, 0.3, 1.0))):
        m = cloud(name, col, density=1.5, samp_step=0.05, shad_density=1.5, shad_step=0.05)
        mesh_object("uv_sphere", name, location=(x, 0.0, 0.3), radius=0.9, segments=24,
                    ring_count=12, material=m)


def opaque_inside():
    base()
    mesh_object("cube", "Cloud", location=(0.0, 0.0, 0.3), scale=(1.2, 1.2, 1.2),
                material=puff_material(density=1.5))
    mesh_object("uv_sphere", "Core", location=(0.0, 0.0, 0.3), radius=0.6, segments=24,
                ring_count=12, material=surface("Core", (0.2, 0.8, 0.3)))


def ztransp():
    base()
    mesh_object("cube", "Cloud", location=(0.0, 0.0, 0.3), scale=(1.0, 1.0, 1.0),
                material=puff_material(density=2.0))
    # half in, half out of the cloud: the part outside shows the plane's own look
    for name, x, y, col in (("Through", 0.9, 0.0, (1.0, 0.1, 0.05)),
                            ("Behind", -0.9, 2.0, (0.05, 0.2, 1.0))):
        m = surface(name, col)
        m.bi_clouds.ztransp = True
        m.bi_clouds.alpha = 0.6
        mesh_object("plane", name, location=(x, y, 0.3), size=1.6,
                    rotation=(math.radians(90), 0.0, 0.0), material=m)


def open_mesh():
    base()
    ob = mesh_object("cube", "OpenBox", location=(0.0, 0.0, 0.3), material=puff_material())
    bm = bmesh.new()
    bm.from_mesh(ob.data)
    top = [f for f in bm.faces if f.normal.z > 0.9]
    bmesh.ops.delete(bm, geom=top, context="FACES_ONLY")
    bm.to_mesh(ob.data)
    bm.free()


def extreme_density():
    base()
    mesh_object("cube", "Solid", location=(0.0, 0.0, 0.3),
                material=puff_material(density=1e8, step=0.05))


def tiny_step():
    # homogeneous, 40x30: the capped march is 10000 samples per segment
    base(w=40, h=30)
    m = cloud("Tiny", (1.0, 1.0, 1.0), density=1.0, samp_step=1e-6, shad_density=1.0,
              shad_step=1e-6)
    mesh_object("cube", "Cloud", location=(0.0, 0.0, 0.3), scale=(0.8, 0.8, 0.8), material=m)


def huge_step():
    base()
    mesh_object("cube", "Cloud", location=(0.0, 0.0, 0.3),
                material=puff_material(density=2.0, step=100.0))


def ten_slots():
    """Ten slots added up (Add): alpha reaches 1 nearly everywhere, and with
    ShadDensity 30 over 2 BU the shadow is full (exp(-60))."""
    base()
    m = cloud("Ten", (0.9, 0.9, 0.9), density=4.0, samp_step=0.05, shad_density=30.0,
              shad_step=0.05, alpha=0.0, depth_cutoff=0.0)
    kinds = [("CLOUDS", {}), ("BLEND", {"progression": "SPHERICAL"}), ("WOOD", {}),
             ("MARBLE", {}), ("MAGIC", {}), ("STUCCI", {}), ("MUSGRAVE", {}),
             ("VORONOI", {}), ("DISTORTED_NOISE", {}), ("CLOUDS", {"noise_scale": 0.1})]
    for k, (kind, settings) in enumerate(kinds):
        slot(m, texture(f"T{k}_{kind}", kind, **settings), coords="ORCO", blend="ADD")
    mesh_object("cube", "Cloud", location=(0.0, 0.0, 0.3), material=m)


def animated():
    """A Blend Sphere texture Object-mapped through an Empty keyed at frames
    1-3: the puff moves from left to right."""
    s = base()
    e = bpy.data.objects.new("Mover", None)
    s.collection.objects.link(e)
    for f, x in ((1, -0.8), (2, 0.0), (3, 0.8)):
        e.location = (x, 0.0, 0.3)
        e.keyframe_insert("location", frame=f)
    m = cloud("Moving", (1.0, 1.0, 1.0), density=6.0, samp_step=0.05, shad_density=6.0,
              shad_step=0.05, alpha=0.0)
    slot(m, texture("Ball", "BLEND", progression="SPHERICAL"), coords="OBJECT", ob=e,
         blend="ADD")
    mesh_object("cube", "Domain", location=(0.0, 0.0, 0.3), scale=(1.8, 1.0, 1.0), material=m)
    s.frame_start, s.frame_end = 1, 3


CASES = {"camera_inside": camera_inside, "overlapping": overlapping,
         "opaque_inside": opaque_inside, "ztransp": ztransp, "open_mesh": open_mesh,
         "extreme_density": extreme_density, "tiny_step": tiny_step, "huge_step": huge_step,
         "ten_slots": ten_slots}


EXPORT = "--export" in sys.argv


def render(outdir, name):
    s = bpy.context.scene
    print(f"CASE {name}", flush=True)
    if EXPORT:
        r = bpy.ops.export_scene.bi_clouds(filepath=os.path.join(outdir, f"hard_{name}.json"))
        assert r == {"FINISHED"}, r
        return
    bpy.ops.render.render()
    img = bpy.data.images["Render Result"]
    st = s.render.image_settings
    st.file_format, st.color_mode = "PNG", "RGB"
    img.save_render(os.path.join(outdir, f"hard_{name}.png"), scene=s)
    st.file_format, st.color_depth, st.color_mode = "OPEN_EXR_MULTILAYER", "32", "RGBA"
    img.save_render(os.path.join(outdir, f"hard_{name}.exr"), scene=s)


def main():
    argv = sys.argv[sys.argv.index("--") + 1:]
    argv = [a for a in argv if a != "--export"]
    outdir, names = argv[0], argv[1:] or list(CASES) + ["anim"]
    os.makedirs(outdir, exist_ok=True)
    for name in names:
        if name == "anim":
            animated()
            for f in (1, 2, 3):
                bpy.context.scene.frame_set(f)
                render(outdir, f"anim_{f}")
        else:
            CASES[name]()
            render(outdir, name)
    print("HARD_CASES done", flush=True)


main()
