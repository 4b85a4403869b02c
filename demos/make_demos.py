# SPDX-License-Identifier: GPL-2.0-or-later
"""Build the thesis's demo scenes (appendices 2 and 3) as .blend files, through
the bi_clouds add-on's properties, so they are reproducible and reviewable:

  demo_clouds.blend         a sky of clouds from three textures: layout, frayed
                            structure, a shape densest at the bottom; sun, blend sky
  demo_smoke.blend          a smoke column casting a soft shadow (8 QMC samples)
                            on the ground
  demo_smoke_control.blend  smoke shaped by four Blend (Sphere) textures mapped
                            through four Empties (Object coordinates), structure
                            from a fifth texture
  demo_dust.blend           objects casting shadows into dust: light shafts
  demo_clouds_ms.blend      demo_clouds with multiple scattering (Scattering: Octaves)
  demo_smoke_sim.blend      a Mantaflow smoke plume with fire (baked by this script
                            into demo_smoke_sim_cache/, only the rendered frame
                            kept): the domain's density grid is the medium, its
                            flame grid drives Emit through a colour ramp

All at 640x480, OSA off (as the thesis's pictures), view transform Standard,
engine BI_CLOUDS; render output under <repo>/out/demos/.  Run from the
repository (the add-on linked into the user scripts, as tools/install_addon
does, or in a scratch folder as the tests do):

  tools/install_addon
  blender -b --factory-startup --addons bi_clouds --python demos/make_demos.py
  blender -b --factory-startup --addons bi_clouds --python demos/make_demos.py -- OUTDIR [NAME ...]

(default OUTDIR: the folder of this script; NAME: clouds, clouds_ms, smoke,
smoke_control, dust, smoke_sim; default all.)  Then e.g. `blender -b demos/demo_clouds.blend -f 1`,
`blender -b demos/demo_smoke_sim.blend -f 36` (SMOKE_SIM_FRAME).
"""
import math
import os
import shutil
import sys

import bpy
from mathutils import Vector

WIDTH, HEIGHT = 640, 480


# -- helpers -------------------------------------------------------------------

def new_file():
    """An empty file with the add-on's engine and BI's look."""
    bpy.ops.wm.read_homefile(use_empty=True)
    s = bpy.context.scene
    s.render.engine = "BI_CLOUDS"
    s.render.resolution_x, s.render.resolution_y = WIDTH, HEIGHT
    s.render.resolution_percentage = 100
    s.render.image_settings.file_format = "PNG"
    s.render.image_settings.color_mode = "RGB"
    s.view_settings.view_transform = "Standard"
    s.view_settings.look = "None"
    s.frame_start = s.frame_end = s.frame_current = 1
    s.bi_clouds.use_osa = False
    s.bi_clouds.alpha_mode = "SKY"
    s.world = bpy.data.worlds.new("World")
    return s


def link(ob):
    bpy.context.scene.collection.objects.link(ob)
    return ob


def look_at(ob, target):
    """Point the object's -Z axis at target, +Y up (cameras, lamps)."""
    d = Vector(target) - ob.location
    ob.rotation_euler = d.to_track_quat("-Z", "Y").to_euler()


def camera(location, target, lens=35.0):
    cam = link(bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera")))
    cam.location = location
    cam.data.lens = lens
    cam.data.clip_end = 500.0
    look_at(cam, target)
    bpy.context.scene.camera = cam
    return cam


def sky(horizon, zenith, ambient=(0.0, 0.0, 0.0)):
    w = bpy.context.scene.world
    w.color = horizon
    w.bi_clouds.zenith = zenith
    w.bi_clouds.ambient = ambient
    w.bi_clouds.sky_blend = True
    return w


def lamp(kind, location, target, energy, color=(1.0, 1.0, 1.0), samples=1, soft=0.0,
         method="ADAPTIVE_QMC"):
    """A lamp with BI's energy (Energy: BI Energy), Blender's own Power set to
    the same light in Watts (x100, a Sun's strength x1) for other engines."""
    la = bpy.data.lights.new(kind.title(), kind)
    la.bi_clouds.energy_mode = "BI"
    la.bi_clouds.bi_energy = energy
    la.energy = energy if kind == "SUN" else 100.0 * energy
    la.color = color
    la.use_shadow = True
    la.shadow_soft_size = soft
    la.bi_clouds.shadow_ray_samples = samples
    la.bi_clouds.shadow_ray_sample_method = method
    ob = link(bpy.data.objects.new(la.name, la))
    ob.location = location
    look_at(ob, target)
    return ob


def mesh_object(prim, name, location=(0, 0, 0), scale=(1, 1, 1), material=None, **kw):
    """A mesh primitive (bpy.ops.mesh.primitive_<prim>_add) with one material."""
    getattr(bpy.ops.mesh, f"primitive_{prim}_add")(location=location, **kw)
    ob = bpy.context.object
    ob.name = ob.data.name = name
    ob.scale = scale
    if material is not None:
        ob.data.materials.append(material)
    return ob


def surface(name, color, ref=0.8, spec=0.1):
    m = bpy.data.materials.new(name)
    m.diffuse_color = (*color, 1.0)
    m.bi_clouds.type = "NORMAL"
    m.bi_clouds.ref = ref
    m.bi_clouds.spec = spec
    return m


def cloud(name, color, density, samp_step, shad_density, shad_step, alpha=1.0,
          depth_cutoff=0.01):
    """A Cloud material (thesis appendix 3: Density, SampStep, ShadDensity,
    ShadStep); the medium's density is Density times the stack's alpha,
    which starts at `alpha`."""
    m = bpy.data.materials.new(name)
    m.diffuse_color = (*color, 1.0)
    bc = m.bi_clouds
    bc.type = "CLOUD"
    bc.alpha = alpha
    bc.density, bc.samp_step = density, samp_step
    bc.shad_density, bc.shad_step = shad_density, shad_step
    bc.depth_cutoff = depth_cutoff
    return m


def texture(name, kind, **settings):
    t = bpy.data.textures.new(name, kind)
    for k, v in settings.items():
        setattr(t, k, v)
    t.use_fake_user = True  # kept in the file even if a slot lets go of it
    return t


def slot(m, tex, coords="ORCO", blend="MULTIPLY", ob=None, scale=(1, 1, 1),
         offset=(0, 0, 0), mapping=("X", "Y", "Z"), invert=False):
    """A slot mapping tex to Alpha only (the medium's density).  Multiply:
    alpha *= tin; Add: alpha += tin; Mix: alpha = tin (DVar 1, BI_FACTS)."""
    s = m.bi_clouds.texture_slots.add()
    s.texture = tex
    s.texture_coords = coords
    s.object = ob
    s.blend_type = blend
    s.map_color, s.map_alpha = "OFF", "ON"
    s.scale, s.offset = scale, offset
    s.mapping_x, s.mapping_y, s.mapping_z = mapping
    s.invert = invert
    return s


def output(name):
    # `blender -b demos/X.blend -f 1` writes <repo>/out/demos/X_0001.png
    bpy.context.scene.render.filepath = f"//../out/demos/{name}_"


# -- the demos -----------------------------------------------------------------

def demo_clouds():
    """Appendix 2, "Jednoduché mraky": clouds from three textures:
    layout (which clouds exist), structure (frayed edges), shape (densest at
    the bottom, thinner upward)."""
    s = new_file()
    sky(horizon=(0.62, 0.74, 0.92), zenith=(0.12, 0.27, 0.62), ambient=(0.35, 0.4, 0.5))
    camera((0.0, -30.0, 1.5), (0.0, 0.0, 14.0), lens=24.0)
    lamp("SUN", (-15.0, -20.0, 25.0), (0.0, 0.0, 0.0), energy=1.2, color=(1.0, 0.97, 0.9))
    m = cloud("Clouds", (1.0, 1.0, 1.0), density=5.0, samp_step=0.2, shad_density=3.0,
              shad_step=0.3)
    slot(m, texture("Layout", "CLOUDS", noise_scale=6.0, noise_depth=1, contrast=3.0,
                    intensity=0.5), coords="GLOBAL")
    slot(m, texture("Structure", "CLOUDS", noise_scale=0.45, noise_depth=5,
                    noise_basis="IMPROVED_PERLIN", contrast=1.4), coords="GLOBAL")
    # Blend along the layer's own height (Orco z via mapping X <- Z), Neg:
    # 1 at the bottom, 0 at the top
    slot(m, texture("Shape", "BLEND", progression="QUADRATIC"), coords="ORCO",
         mapping=("Z", "NONE", "NONE"), invert=True)
    mesh_object("cube", "CloudLayer", location=(0.0, 60.0, 9.0), scale=(80.0, 80.0, 3.0),
                material=m)
    output("demo_clouds")
    return s


def demo_clouds_ms():
    """demo_clouds with multiple scattering (issue 20): the same sky, its
    Cloud material's Scattering set to Octaves (cloud_ms.h) at the defaults
    (8 octaves, a = b = c = 0.5): the thick clouds' soft glow.  The sun at
    half its energy: the octaves' weights sum to about 2 (sum of b^i), so the
    sky keeps the thesis's exposure instead of clipping to white."""
    s = demo_clouds()
    bpy.data.materials["Clouds"].bi_clouds.scattering = "OCTAVES"
    sun = bpy.data.lights["Sun"]
    sun.bi_clouds.bi_energy = 0.6
    sun.energy = 0.6
    output("demo_clouds_ms")
    return s


def demo_smoke():
    """Appendix 2, "Ukázky kouře": a smoke column casting a soft shadow
    (8 QMC samples) on the ground."""
    s = new_file()
    sky(horizon=(0.75, 0.78, 0.82), zenith=(0.35, 0.45, 0.65), ambient=(0.25, 0.25, 0.3))
    camera((5.0, -6.5, 2.2), (0.4, 0.0, 2.0), lens=35.0)
    lamp("SUN", (-6.0, -3.0, 6.0), (0.0, 0.0, 0.0), energy=1.0, samples=8, soft=0.12)
    ground = surface("Ground", (0.8, 0.78, 0.72))
    mesh_object("plane", "Ground", size=30.0, material=ground)
    m = cloud("Smoke", (0.8, 0.8, 0.8), density=10.0, samp_step=0.1, shad_density=10.0,
              shad_step=0.3)
    slot(m, texture("SmokeStructure", "CLOUDS", noise_scale=0.25, noise_depth=4,
                    contrast=2.2, intensity=0.9), coords="GLOBAL")
    # radial falloff: Blend Sphere of Orco x, y only (z dropped)
    slot(m, texture("Column", "BLEND", progression="SPHERICAL"), coords="ORCO",
         mapping=("X", "Y", "NONE"))
    slot(m, texture("Fade", "BLEND", progression="LINEAR"), coords="ORCO",
         mapping=("Z", "NONE", "NONE"), invert=True)
    mesh_object("cylinder", "SmokeColumn", location=(0.0, 0.0, 2.5), vertices=24, radius=0.8,
                depth=5.0, material=m)
    output("demo_smoke")
    return s


def demo_smoke_control():
    """Appendix 3, scene demo_smoke-controll: the smoke's shape from four
    Blend (Sphere) textures mapped through four Empties (Object coordinates:
    each Empty's location and size place one sphere of smoke), its
    structure from a fifth texture."""
    s = new_file()
    sky(horizon=(0.78, 0.8, 0.85), zenith=(0.3, 0.42, 0.7), ambient=(0.25, 0.25, 0.3))
    camera((1.5, -8.5, 2.4), (0.0, 0.0, 2.2), lens=35.0)
    lamp("SUN", (-5.0, -6.0, 9.0), (0.0, 0.0, 0.0), energy=1.0)
    ground = surface("Ground", (0.75, 0.75, 0.7))
    mesh_object("plane", "Ground", size=30.0, material=ground)
    # alpha starts at 0: the four spheres add up (Add), the structure multiplies
    m = cloud("ShapedSmoke", (0.6, 0.6, 0.6), density=6.0, samp_step=0.08, shad_density=4.0,
              shad_step=0.15, alpha=0.0)
    balls = [((0.0, 0.0, 0.8), 0.95), ((0.55, 0.0, 1.8), 0.8), ((0.25, 0.0, 2.8), 0.9),
             ((-0.45, 0.0, 3.6), 1.05)]
    for i, (loc, r) in enumerate(balls, 1):
        e = link(bpy.data.objects.new(f"Shape{i}", None))
        e.empty_display_type = "SPHERE"
        e.location, e.scale = loc, (r, r, r)
        slot(m, texture(f"Ball{i}", "BLEND", progression="SPHERICAL"), coords="OBJECT", ob=e,
             blend="ADD")
    slot(m, texture("Structure", "CLOUDS", noise_scale=0.3, noise_depth=3, contrast=1.5),
         coords="GLOBAL")
    mesh_object("cube", "SmokeDomain", location=(0.0, 0.0, 2.4), scale=(1.7, 1.3, 2.4),
                material=m)
    output("demo_smoke_control")
    return s


def demo_dust():
    """Appendix 2's last picture: shadows falling into a cloud of dust; the
    objects over the dust cut light shafts out of a spot lamp's cone."""
    s = new_file()
    sky(horizon=(0.02, 0.02, 0.03), zenith=(0.0, 0.0, 0.0), ambient=(0.05, 0.05, 0.06))
    camera((0.0, -14.0, 3.2), (0.0, 0.0, 3.2), lens=30.0)
    spot = lamp("SPOT", (2.0, 3.0, 11.0), (0.0, 0.0, 0.0), energy=12.0,
                color=(1.0, 0.93, 0.8))
    spot.data.spot_size = math.radians(50.0)
    spot.data.spot_blend = 0.2
    ground = surface("Floor", (0.6, 0.58, 0.55))
    mesh_object("plane", "Floor", size=30.0, material=ground)
    grey = surface("Objects", (0.7, 0.3, 0.2), spec=0.3)
    for k in range(5):  # a grate of bars under the lamp
        mesh_object("cube", f"Bar{k}", location=(-2.0 + k, 0.6, 6.2), scale=(0.14, 2.5, 0.14),
                    material=grey)
    mesh_object("uv_sphere", "Ball", location=(-1.2, -0.6, 4.0), radius=0.6, segments=24,
                ring_count=12, material=grey)
    mesh_object("torus", "Ring", location=(1.4, -0.8, 4.2), major_radius=0.6,
                minor_radius=0.18, rotation=(math.radians(70), 0.0, 0.0), material=grey)
    m = cloud("Dust", (0.9, 0.85, 0.75), density=0.35, samp_step=0.15, shad_density=0.1,
              shad_step=0.5)
    slot(m, texture("DustStructure", "CLOUDS", noise_scale=1.2, noise_depth=2,
                    contrast=0.8), coords="GLOBAL")
    slot(m, texture("DustFade", "BLEND", progression="LINEAR"), coords="ORCO",
         mapping=("Z", "NONE", "NONE"), invert=True)
    mesh_object("cube", "DustVolume", location=(0.0, 0.0, 3.5), scale=(6.0, 4.0, 3.5),
                material=m)
    output("demo_dust")
    return s


# The smoke simulation: a 48-cell (longest axis) Mantaflow gas domain baked from
# frame 1; at frame 36 the plume has reached the domain's top and spread under
# it, its fire burning at the bottom.  Only that frame's cache files are kept
# (about 0.6 MB).
SMOKE_SIM_RESOLUTION = 48
SMOKE_SIM_FRAME = 36
SMOKE_SIM_CACHE = "demo_smoke_sim_cache"
# Mantaflow (defaults 0, 0.75, 1): vorticity curls the plume, a faster burning
# rate keeps the flame low, more smoke from the burnt fuel darkens the plume.
SMOKE_SIM_VORTICITY = 0.35
SMOKE_SIM_BURNING_RATE = 1.6
SMOKE_SIM_FLAME_SMOKE = 1.5


def voxel_texture(name, domain, grid, **settings):
    """A Voxel Data texture (the add-on's setting on a texture of Blender type
    None: Blender 3.4 has no Voxel Data type) reading `grid` of a fluid domain."""
    t = texture(name, "NONE", **settings)
    v = t.bi_clouds
    v.use_voxel_data = True
    v.file_format = "NONE"  # the data of a smoke domain object
    v.domain_object, v.domain_grid = domain, grid
    v.interpolation = "TRILINEAR"
    return t


def fire_ramp(t):
    """Flame 0: no emission, the smoke's grey; rising through orange to a
    pale yellow core (the ramp's alpha is the Emit intensity)."""
    t.use_color_ramp = True
    el = t.color_ramp.elements
    el[0].position, el[0].color = 0.1, (0.25, 0.24, 0.23, 0.0)
    el[1].position, el[1].color = 0.55, (0.9, 0.3, 0.04, 0.6)
    e = el.new(0.8)
    e.color = (1.0, 0.62, 0.18, 1.0)
    e = el.new(0.97)
    e.color = (1.0, 0.8, 0.42, 1.0)


def smoke_domain(location, scale, resolution):
    """A Mantaflow gas domain (cube) with smoke and fire, noise off."""
    dom = mesh_object("cube", "SmokeDomain", location=location, scale=scale)
    md = dom.modifiers.new("Fluid", "FLUID")
    md.fluid_type = "DOMAIN"
    ds = md.domain_settings
    ds.domain_type = "GAS"
    ds.resolution_max = resolution
    ds.use_noise = False
    # curling smoke, a flame burning out in the plume's lower half
    ds.vorticity = SMOKE_SIM_VORTICITY
    ds.burning_rate = SMOKE_SIM_BURNING_RATE
    ds.flame_smoke = SMOKE_SIM_FLAME_SMOKE
    ds.cache_type = "ALL"
    ds.cache_data_format = "OPENVDB"
    ds.cache_frame_start, ds.cache_frame_end = 1, SMOKE_SIM_FRAME
    ds.cache_directory = "//" + SMOKE_SIM_CACHE
    return dom


def demo_smoke_sim():
    """Issue 19: a baked Mantaflow smoke plume with fire.  The domain's
    density grid is the medium (the object's volume); a Voxel Data slot on the
    flame grid maps to Col and Emit through a colour ramp (fire), a Clouds slot
    multiplies the density for detail finer than the grid's cells."""
    s = new_file()
    s.frame_start, s.frame_end = 1, SMOKE_SIM_FRAME
    s.frame_current = SMOKE_SIM_FRAME
    sky(horizon=(0.55, 0.6, 0.68), zenith=(0.18, 0.24, 0.4), ambient=(0.2, 0.2, 0.24))
    camera((4.2, -6.0, 2.2), (0.0, 0.0, 1.5), lens=45.0)
    lamp("SUN", (-5.0, -4.0, 8.0), (0.0, 0.0, 0.0), energy=1.0)
    mesh_object("plane", "Ground", size=30.0, material=surface("Ground", (0.45, 0.43, 0.4)))
    dom = smoke_domain((0.0, 0.0, 1.5), (1.0, 1.0, 1.5), SMOKE_SIM_RESOLUTION)
    flow = mesh_object("uv_sphere", "Burner", location=(0.0, 0.0, 0.3), scale=(1.0, 1.0, 0.5),
                       radius=0.42, segments=16, ring_count=8)
    flow.hide_render = True
    fm = flow.modifiers.new("Fluid", "FLUID")
    fm.fluid_type = "FLOW"
    fm.flow_settings.flow_type = "BOTH"
    fm.flow_settings.flow_behavior = "INFLOW"
    m = cloud("SmokeSim", (0.25, 0.24, 0.23), density=12.0, samp_step=0.03,
              shad_density=12.0, shad_step=0.06)
    m.bi_clouds.emission = 2.5
    fire = voxel_texture("Flame", dom, "FLAME")
    fire_ramp(fire)
    sl = slot(m, fire, coords="ORCO", blend="MIX")
    sl.map_alpha, sl.map_color, sl.map_emit = "OFF", "ON", "ON"
    slot(m, texture("SmokeDetail", "CLOUDS", noise_scale=0.15, noise_depth=2, contrast=1.2,
                    intensity=1.1), coords="GLOBAL", blend="MULTIPLY")
    dom.data.materials.append(m)
    output("demo_smoke_sim")
    return s


def bake_smoke_sim(path):
    """Bake the saved demo's domain (its cache path is relative to the .blend)
    and keep only the rendered frame's cache files."""
    s = bpy.context.scene
    dom = bpy.data.objects["SmokeDomain"]
    cache = os.path.join(os.path.dirname(path), SMOKE_SIM_CACHE)
    shutil.rmtree(cache, ignore_errors=True)
    with bpy.context.temp_override(object=dom, active_object=dom):
        if bpy.ops.fluid.bake_all() != {"FINISHED"}:
            raise SystemExit("make_demos: the smoke simulation did not bake")
    keep = f"_{SMOKE_SIM_FRAME:04d}."
    for root, _dirs, files in os.walk(cache):
        for f in files:
            if keep not in f:
                os.unlink(os.path.join(root, f))
    # the burner is needed by the bake only: hidden from the viewport depsgraph
    # too, which File > Export > BI Clouds scene reads
    bpy.data.objects["Burner"].hide_viewport = True
    s.frame_set(SMOKE_SIM_FRAME)


DEMOS = {"clouds": demo_clouds, "clouds_ms": demo_clouds_ms, "smoke": demo_smoke,
         "smoke_control": demo_smoke_control, "dust": demo_dust, "smoke_sim": demo_smoke_sim}
# Demos baked after their first save (their caches are relative to the file).
BAKES = {"smoke_sim": bake_smoke_sim}


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    outdir = os.path.abspath(argv[0]) if argv else os.path.dirname(os.path.abspath(__file__))
    names = argv[1:] or list(DEMOS)
    if not hasattr(bpy.types.Material, "bi_clouds"):
        raise SystemExit("make_demos: the bi_clouds add-on is not enabled "
                         "(run blender with --addons bi_clouds)")
    os.makedirs(outdir, exist_ok=True)
    bpy.context.preferences.filepaths.save_version = 0  # no .blend1 backups
    for name in names:
        DEMOS[name]()
        path = os.path.join(outdir, f"demo_{name}.blend")
        bpy.ops.wm.save_as_mainfile(filepath=path, compress=True)
        if name in BAKES:
            BAKES[name](path)
            bpy.ops.wm.save_as_mainfile(filepath=path, compress=True)
        print(f"MAKE_DEMOS: wrote {path}", flush=True)


if __name__ == "__main__":  # imported by tests/blender/demo_hard_cases.py for the helpers
    main()
