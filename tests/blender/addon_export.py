# SPDX-License-Identifier: GPL-2.0-or-later
"""Export against Blender's own data: counts, matrices, instances sharing a
mesh, per-face materials, orco texture space, lamps, world, frame, and the
camera (world_to_camera_view vs RE_render_world_to_camera_view, and the
camera ray of every pixel centre landing on that pixel)."""
import ctypes
import os
import random
import sys

import bpy
import numpy as np
from bpy_extras.object_utils import world_to_camera_view
from mathutils import Vector

sys.path.insert(0, os.path.dirname(__file__))
from addon_lib import base_scene, capi, check, done, export  # noqa: E402

s = base_scene(64, 48)
s.frame_current = 7
cube = bpy.data.objects["Cube"]
cube.location = (0.3, -0.2, 0.1)
cube.rotation_euler = (0.3, 0.2, 0.9)
cube.scale = (1.0, 2.0, 0.5)
cube.modifiers.new("sub", "SUBSURF").levels = 1
m1, m2 = bpy.data.materials.new("Red"), bpy.data.materials.new("Blue")
cube.data.materials.clear()
cube.data.materials.append(m1)
cube.data.materials.append(m2)
for p in cube.data.polygons:
    p.material_index = p.index % 2
m2.bi_clouds.type = "CLOUD"
m2.bi_clouds.density = 3.5
m2.bi_clouds.samp_step = 0.02
# A collection of one icosphere instanced three times.
coll = bpy.data.collections.new("Inst")
bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=2, radius=0.5, location=(0, 0, 0))
ico = bpy.context.active_object
for c in ico.users_collection:
    c.objects.unlink(ico)
coll.objects.link(ico)
for k in range(3):
    e = bpy.data.objects.new(f"Holder{k}", None)
    e.instance_type = "COLLECTION"
    e.instance_collection = coll
    e.location = (k * 1.5 - 1.5, 2.0, 0.0)
    e.rotation_euler = (0, 0, k * 0.7)
    s.collection.objects.link(e)
light = bpy.data.objects["Light"]
light.data.energy = 300.0  # W: BI energy 3 (Blender 2.80: BI energy x 100)
light.data.color = (1.0, 0.9, 0.8)
light.data.shadow_soft_size = 0.7
light.data.bi_clouds.shadow_ray_samples = 4
s.world.color = (0.1, 0.2, 0.3)
s.world.bi_clouds.zenith = (0.4, 0.5, 0.6)
s.world.mist_settings.start = 3.0
s.bi_clouds.use_osa = True
s.bi_clouds.osa_samples = "11"

dg = bpy.context.evaluated_depsgraph_get()
sc, info = export.export_scene(dg)
L = sc.L
print("export info", info)
O, ME = capi.OBJECT, capi.MESH

def cobj(name):
    i = sc.find(O, name)
    check(i >= 0, f"object {name} not exported")
    return i

def same(a, b, tol=1e-5, what=""):
    a, b = np.asarray(a, float).ravel(), np.asarray(b, float).ravel()
    check(a.shape == b.shape and np.allclose(a, b, atol=tol), f"{what}: {a} != {b}")

# Cube: matrix, triangles of the evaluated mesh, materials, texture space.
cube_e = cube.evaluated_get(dg)
ci = cobj("Cube")
same(sc.get(O, ci, "matrix"), [v for r in cube_e.matrix_world for v in r], what="cube matrix")
me = cube_e.to_mesh()
me.calc_loop_triangles()
nt, nv = len(me.loop_triangles), len(me.vertices)
tri_b = np.array([i for t in me.loop_triangles for i in t.vertices])
mat_b = np.array([t.material_index for t in me.loop_triangles])
co_b = np.array([c for v in me.vertices for c in v.co])
cube_e.to_mesh_clear()
mesh_name = sc.get(O, ci, "mesh")
mi = sc.find(ME, mesh_name)
gv, gco, gt, gtris, gmi = sc.get_mesh(mi)
check((gv, gt) == (nv, nt), f"cube counts {gv},{gt} != Blender {nv},{nt}")
check(nt == 6 * 4 * 2, f"subsurf level 1 cube should have 48 triangles, has {nt}")
same(np.ctypeslib.as_array(gtris, (gt * 3,)), tri_b, 0, "triangles")
same(np.ctypeslib.as_array(gco, (gv * 3,)), co_b, 1e-6, "vertices")
same(np.ctypeslib.as_array(gmi, (gt,)), mat_b, 0, "material indices")
check(set(mat_b) == {0, 1}, "both materials used")
check(sc.object_materials(ci) == ["Red", "Blue"], f"materials {sc.object_materials(ci)}")
check(sc.get(ME, mi, "auto_texspace") == 0, "auto_texspace off")
same(sc.get(ME, mi, "texspace_location"), cube.data.texspace_location, what="texspace loc")
same(sc.get(ME, mi, "texspace_size"), cube.data.texspace_size, what="texspace size")
bi = sc.find(capi.MATERIAL, "Blue")
check(sc.get(capi.MATERIAL, bi, "type") == "CLOUD", "cloud type")
same(sc.get(capi.MATERIAL, bi, "density"), 3.5, what="density")
same(sc.get(capi.MATERIAL, bi, "samp_step"), 0.02, what="samp_step")

# Instances: three objects, one shared mesh, matrices of the instances.
inst = [(i.object.name, i.matrix_world.copy()) for i in dg.object_instances if i.is_instance]
check(len(inst) == 3 and info["instances"] == 3, f"instances {len(inst)} {info}")
names = [sc.L.RE_scene_name(sc.ptr, O, k).decode() for k in range(sc.count(O))]
inames = [n for n in names if ">" in n]
check(len(inames) == 3, f"instance objects {names}")
check(len({sc.get(O, sc.find(O, n), "mesh") for n in inames}) == 1, "instances share a mesh")
check(info["meshes"] == 2, f"meshes exported {info['meshes']} (cube + one icosphere)")
exp_m = sorted(tuple(round(v, 5) for r in m for v in r) for _, m in inst)
got_m = sorted(tuple(round(v, 5) for v in sc.get(O, sc.find(O, n), "matrix")) for n in inames)
same(exp_m, got_m, 1e-4, "instance matrices")

# Lamp, world, settings.
li = sc.find(capi.LAMP, "Light")
check(sc.get(capi.LAMP, li, "type") == "LOCAL", "point lamp is LOCAL")
same(sc.get(capi.LAMP, li, "energy"), 3.0, what="energy (300 W)")
same(sc.get(capi.LAMP, li, "color"), (1.0, 0.9, 0.8), what="lamp colour")
same(sc.get(capi.LAMP, li, "shadow_soft_size"), 0.7, what="soft")
same(sc.get(capi.LAMP, li, "shadow_ray_samples"), 4, what="samples")
same(sc.get(capi.LAMP, li, "matrix"), [v for r in light.matrix_world for v in r], what="lamp m")
same(sc.get(capi.WORLD, 0, "horizon"), (0.1, 0.2, 0.3), what="horizon")
same(sc.get(capi.WORLD, 0, "zenith"), (0.4, 0.5, 0.6), what="zenith")
same(sc.get(capi.WORLD, 0, "mist_start"), 3.0, what="mist start")
same(sc.get(capi.SETTINGS, 0, "frame"), 7, what="frame")
same(sc.get(capi.SETTINGS, 0, "osa"), 11, what="osa")
same(sc.get(capi.SETTINGS, 0, "resolution_x"), 64, what="resx")
sc.free()

# Textures: every C texture field with a Blender attribute of that name is
# exported with Blender's value; the colour ramp through the floats fields.
tex = bpy.data.textures.new("Puff", "CLOUDS")
tex.noise_scale, tex.noise_depth, tex.noise_basis = 0.7, 4, "IMPROVED_PERLIN"
tex.contrast, tex.intensity = 1.3, 0.9
tex.use_color_ramp = True
tex.color_ramp.elements.new(0.4).color = (0.2, 0.3, 0.4, 0.5)
tex.color_ramp.color_mode, tex.color_ramp.hue_interpolation = "HSL", "CW"
slot = m2.bi_clouds.texture_slots.add()
slot.texture = tex
slot.texture_coords = "OBJECT"
slot.object = bpy.data.objects["Holder1"]
slot.map_alpha = "NEGATIVE"
slot.alpha_factor = 0.25
slot.scale = (2, 3, 4)
m2.update_tag()
dg = bpy.context.evaluated_depsgraph_get()
warnings2 = []
sc2, info2 = export.export_scene(dg, warn=warnings2.append)
check(not [w for w in warnings2 if "Puff" in w], f"texture warnings: {warnings2}")
ti = sc2.find(capi.TEXTURE, "Puff")
check(ti >= 0 and info2["textures"] == 1, "texture exported")
compared = 0
for field, (kind, doc) in sc2.fields(capi.TEXTURE).items():
    if field.startswith("color_ramp_") or not hasattr(tex, field):
        continue
    v, c = getattr(tex, field), sc2.get(capi.TEXTURE, ti, field)
    if isinstance(v, str):
        check(v == c, f"texture {field}: {v} != {c}")
    else:
        same(c, float(v), 1e-6, f"texture {field}")
    compared += 1
check(compared >= 8, f"only {compared} texture fields compared")
n = len(tex.color_ramp.elements)
same(sc2.get(capi.TEXTURE, ti, "color_ramp_positions", n), [e.position for e in tex.color_ramp.elements], 1e-6, "ramp positions")
same(sc2.get(capi.TEXTURE, ti, "color_ramp_colors", 4 * n), [c for e in tex.color_ramp.elements for c in e.color], 1e-6, "ramp colours")
check(sc2.get(capi.TEXTURE, ti, "color_ramp_interpolation") == tex.color_ramp.interpolation, "ramp interp")
check(sc2.get(capi.TEXTURE, ti, "color_ramp_color_mode") == "HSL", "ramp colour mode")
check(sc2.get(capi.TEXTURE, ti, "color_ramp_hue_interpolation") == "CW", "ramp hue path")
mt = sc2.find(capi.MATERIAL, "Blue") * capi.MAX_MTEX
check(sc2.get(capi.MTEX, mt, "texture") == "Puff", "slot texture")
check(sc2.get(capi.MTEX, mt, "texture_coords") == "OBJECT", "slot texco")
check(sc2.get(capi.MTEX, mt, "object") == "Holder1", "slot object")
# Non-geometry objects are exported only when Object mapping names them
# (the referenced Empty with its matrix, invisible; not the camera).
hi = sc2.find(O, "Holder1")
check(hi >= 0 and sc2.get(O, hi, "visible") == 0.0, "referenced Empty exported, invisible")
same(sc2.get(O, hi, "matrix"), [v for row in bpy.data.objects["Holder1"].matrix_world
                               for v in row], 1e-6, "referenced Empty matrix")
check(sc2.find(O, "Camera") < 0 and sc2.find(O, "Holder0") < 0, "unreferenced non-geometry")
same(sc2.get(capi.MTEX, mt, "map_alpha"), -1, what="map_alpha negative")
same(sc2.get(capi.MTEX, mt, "alpha_factor"), 0.25, what="alpha factor")
same(sc2.get(capi.MTEX, mt, "scale"), (2, 3, 4), what="slot size")
print(f"texture fields compared: {compared}")
sc2.free()
# A Blender setting the library does not implement warns, naming texture and field:
# texture nodes in use; a Stucci texture's settings are all implemented (no warning).
tex.use_nodes = True
nslots = len(m2.bi_clouds.texture_slots)
for t in ("STUCCI", "MUSGRAVE", "VORONOI", "DISTORTED_NOISE", "MAGIC", "WOOD", "MARBLE",
          "BLEND", "NOISE"):
    extra = bpy.data.textures.new(f"Extra{t}", t)
    m2.bi_clouds.texture_slots.add().texture = extra
m2.update_tag()
dg = bpy.context.evaluated_depsgraph_get()
warnings3 = []
sc3, _ = export.export_scene(dg, warn=warnings3.append)
sc3.free()
check(any('texture "Puff"' in w and "'use_nodes'" in w for w in warnings3),
      f"no warning for texture nodes: {warnings3}")
check(not [w for w in warnings3 if "Extra" in w], f"warnings for implemented types: {warnings3}")
tex.use_nodes = False
while len(m2.bi_clouds.texture_slots) > nslots:
    m2.bi_clouds.texture_slots.remove(nslots)
m2.update_tag()


def camera_check(label, w, h, cam_setup, asp=(1, 1)):
    s.render.resolution_x, s.render.resolution_y = w, h
    s.render.pixel_aspect_x, s.render.pixel_aspect_y = asp
    cam_ob = s.camera
    cam_setup(cam_ob.data)
    dg = bpy.context.evaluated_depsgraph_get()
    sc, _ = export.export_scene(dg)
    r = L.RE_render_new(sc.ptr, None)
    check(bool(r), f"{label}: RE_render_new failed: {sc.error()}")
    rnd = random.Random(1)
    out = (ctypes.c_float * 3)()
    worst = 0.0
    for _ in range(200):
        p = Vector((rnd.uniform(-3, 3), rnd.uniform(-3, 3), rnd.uniform(-2, 2)))
        ref = world_to_camera_view(s, cam_ob, p)
        L.RE_render_world_to_camera_view(r, (ctypes.c_float * 3)(*p), out)
        if ref.z > 0.2:
            worst = max(worst, abs(ref.x - out[0]), abs(ref.y - out[1]))
            check(abs(ref.z - out[2]) < 1e-4 * max(1, abs(ref.z)), f"{label}: depth {ref.z} {out[2]}")
    check(worst < 1e-5, f"{label}: world_to_camera_view differs by {worst}")
    # The camera ray of each pixel centre projects back onto that pixel.
    W, H = L.RE_render_width(r), L.RE_render_height(r)
    o, d = (ctypes.c_float * 3)(), (ctypes.c_float * 3)()
    worst_px = 0.0
    for py in range(0, H, 3):
        for px in range(0, W, 3):
            L.RE_render_camera_ray(r, px + 0.5, py + 0.5, o, d)
            q = Vector(o) + 5.0 * Vector(d)
            ref = world_to_camera_view(s, cam_ob, q)
            worst_px = max(worst_px, abs(ref.x * W - (px + 0.5)), abs(ref.y * H - (py + 0.5)))
    check(worst_px < 1e-3, f"{label}: camera ray misses its pixel by {worst_px} px")
    print(f"camera {label}: projection error {worst:.2e}, ray error {worst_px:.2e} px")
    L.RE_render_free(r)
    sc.free()


def persp(c):
    c.type = "PERSP"
    c.lens, c.sensor_fit, c.shift_x, c.shift_y = 50, "AUTO", 0, 0


def shifted(c):
    c.type = "PERSP"
    c.lens, c.sensor_fit, c.sensor_height, c.shift_x, c.shift_y = 35, "VERTICAL", 20, 0.1, -0.2


def ortho(c):
    c.type = "ORTHO"
    c.ortho_scale, c.sensor_fit, c.shift_x, c.shift_y = 5.0, "HORIZONTAL", 0.05, 0


# File > Export > BI Clouds scene: the file reads back with the same content.
path = os.path.join(bpy.app.tempdir or "/tmp", "bi_clouds_export_test.json")
check(bpy.ops.export_scene.bi_clouds(filepath=path) == {"FINISHED"}, "export operator")
rs = ctypes.c_void_p()
err = ctypes.create_string_buffer(512)
check(L.RE_scenefile_read(path.encode(), ctypes.byref(rs), err, 512) == capi.OK,
      f"scene file does not read back: {err.value}")
# Cube, the 3 instances, Holder1 (named by Object mapping)
check(L.RE_scene_count(rs, O) == 5 and L.RE_scene_count(rs, capi.TEXTURE) == 1,
      f"scene file object/texture counts {L.RE_scene_count(rs, O)}")
check(L.RE_scene_find(rs, capi.MATERIAL, b"Blue") >= 0, "scene file material")
L.RE_scene_free(rs)
os.remove(path)
print("export operator: scene file read back")

camera_check("persp 64x48", 64, 48, persp)
camera_check("persp portrait", 30, 50, persp)
camera_check("vertical fit + shift, aspect 2:1", 60, 40, shifted, (2, 1))
camera_check("ortho", 50, 40, ortho)
done()
