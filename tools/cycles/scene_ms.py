# SPDX-License-Identifier: GPL-2.0-or-later
"""Run inside `blender -b --factory-startup --addons bi_clouds --python scene_ms.py -- ARGS.json`
(tools/bench_cycles_ms).  The multiple-scattering benchmark's scene (issue 20,
part 2), ONE scene for both renderers from the factory startup file:
- a UV sphere of radius 1 (segments x rings from ARGS) holding a homogeneous
  medium of extinction D (optical radius D): BI Clouds a Cloud material
  without textures (alpha 1, Density = ShadDensity = D, albedo c, phase
  isotropic or Henyey-Greenstein g); Cycles the Principled Volume with
  Density D, Color c, Absorption Color black, Anisotropy g (sigma_s = c D,
  sigma_t = D, tools/cycles/scene.py), homogeneous;
- a sun of angle 0 (BI's delta sun), a black world; Cycles: volume bounces
  ARGS["bounces"] (128: converged), every other bounce 0, a Gaussian pixel
  filter 0.01 px wide (samples at the pixel centre), no adaptive sampling, no
  denoising, fixed seeds; film transparent (alpha = 1 - transmittance).
With "vdb" in ARGS (tools/bench_cycles_ms --textured) the sphere gives way to
a Volume object of that OpenVDB file (grid "density", tools/cycles/textured.py;
the Volume object of tools/cycles/scene.py --vdb): BI Clouds' Cloud material
takes the grid as its density (sigma_t = D grid), Cycles' Principled Volume
reads it through its Density Attribute times Density D (Interpolation Linear,
not homogeneous, marched with steps of one voxel x ARGS["cycles_step_rate"]);
after the export Cycles' object is moved by ARGS["cycles_shift"] voxels (its
voxel centres, tools/cycles/bench.py CYCLES_VOXEL_SHIFT).
Exports the scene with the add-on's operator (scene.json, rendered outside
Blender by tools/bench_cycles_ms) and renders Cycles for each requested
(samples, seed), timed as scene.py times its renders, each image saved as
float32 .npy (RGBA, rows bottom first).  Prints "CYCLES samples N seed S
time T cpu C" per render and "CYCLES_DONE"."""

import json
import os
import sys

import bpy
from mathutils import Vector

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from blender_common import (cycles_settings, film_settings, render_npy,  # noqa: E402
                            shift_for_cycles, volume_object)

with open(sys.argv[sys.argv.index("--") + 1]) as f:
    args = json.load(f)
out = args["out"]
os.makedirs(out, exist_ok=True)
s = bpy.context.scene


def look_along(direction):
    return direction.to_track_quat("-Z", "Y").to_euler()


for name in ("Cube", "Light"):
    bpy.data.objects.remove(bpy.data.objects[name])
if not args.get("vdb"):
    bpy.ops.mesh.primitive_uv_sphere_add(segments=args["segments"], ring_count=args["rings"],
                                         radius=1.0, location=(0.0, 0.0, 0.0))
    sphere = bpy.context.active_object
cam = bpy.data.objects["Camera"]
cam.location = args["camera_location"]
cam.rotation_euler = look_along(Vector((0.0, 0.0, 0.0)) - cam.location)
cam.data.lens = args["lens"]

sun_data = bpy.data.lights.new("Sun", "SUN")
sun_data.energy = args["sun_energy"]
sun_data.angle = 0.0
sun = bpy.data.objects.new("Sun", sun_data)
s.collection.objects.link(sun)
sun.rotation_euler = look_along(Vector(args["sun_direction"]))

world = bpy.data.worlds.new("Black")
world.color = (0.0, 0.0, 0.0)
world.bi_clouds.ambient = (0.0, 0.0, 0.0)
world.bi_clouds.zenith = (0.0, 0.0, 0.0)
world.use_nodes = True
bg = world.node_tree.nodes["Background"]
bg.inputs["Color"].default_value = (0.0, 0.0, 0.0, 1.0)
bg.inputs["Strength"].default_value = 0.0
s.world = world

D, albedo, g = args["density"], args["albedo"], args["g"]
mat = bpy.data.materials.new("Cloud")
mat.diffuse_color = (albedo, albedo, albedo, 1.0)
bc = mat.bi_clouds
bc.type = "CLOUD"
bc.density = D
bc.shad_density = D
bc.samp_step = args["samp_step"]
bc.shad_step = args["samp_step"]
bc.alpha = 1.0
bc.amb = 0.0
bc.phase = "HENYEY_GREENSTEIN" if g != 0.0 else "ISOTROPIC"
bc.asymmetry = g
bc.jitter = False
mat.use_nodes = True
nt = mat.node_tree
nt.nodes.clear()
node_out = nt.nodes.new("ShaderNodeOutputMaterial")
vol = nt.nodes.new("ShaderNodeVolumePrincipled")
vol.inputs["Color"].default_value = (albedo, albedo, albedo, 1.0)
vol.inputs["Density"].default_value = D
vol.inputs["Absorption Color"].default_value = (0.0, 0.0, 0.0, 1.0)
vol.inputs["Anisotropy"].default_value = g
vol.inputs["Emission Strength"].default_value = 0.0
vol.inputs["Blackbody Intensity"].default_value = 0.0
nt.links.new(vol.outputs["Volume"], node_out.inputs["Volume"])
if args.get("vdb"):
    bc.alpha = 0.0  # the grid is the density (docs/addon.md, Volume objects)
    vol.inputs["Density Attribute"].default_value = "density"
    mat.cycles.homogeneous_volume = False
    mat.cycles.volume_interpolation = "LINEAR"
    mat.cycles.volume_step_rate = 1.0
    grid = volume_object(s, args["vdb"], mat)
else:
    mat.cycles.homogeneous_volume = True
    sphere.data.materials.clear()
    sphere.data.materials.append(mat)

film_settings(s, args["width"], args["height"], args["threads"])

bpy.ops.export_scene.bi_clouds(filepath=os.path.join(out, "scene.json"))

if args.get("vdb") and args.get("cycles_shift"):
    shift_for_cycles(grid, args["cycles_shift"])
cy = cycles_settings(s, args["bounces"], "GAUSSIAN")
cy.sample_clamp_direct = cy.sample_clamp_indirect = 0.0
if args.get("vdb"):
    cy.volume_step_rate = args["cycles_step_rate"]
    cy.volume_max_steps = 1024


def render(samples, seed):
    cy.samples = samples
    cy.seed = seed
    return render_npy(s, out, f"cycles_{samples}_{seed}")


render(1, 0)  # warm-up: loads the kernels
for samples, seed in args["cycles_renders"]:
    dt, dc = render(samples, seed)
    print(f"CYCLES samples {samples} seed {seed} time {dt:.6f} cpu {dc:.6f}", flush=True)
print("CYCLES_DONE", flush=True)
