# SPDX-License-Identifier: GPL-2.0-or-later
"""Run inside `blender -b --factory-startup --addons bi_clouds --python scene.py -- ARGS.json`.

Builds ONE scene for both renderers from the factory startup file:
- the default cube (vertices at +-1, so Orco = Object coordinates = local
  coordinates) holds a cloud of density  sigma_t(x) = D * max(0, 1 - |x|)
  (BI's Blend texture, Sphere progression, BI_FACTS.md / texture_procedural.c);
  - BI Clouds: a Cloud material, alpha 0, one Orco slot Map To Alpha with the
    Blend Sphere texture, so A = tin (DVar 1 blended by tin) and sigma_t = D A;
  - Cycles: the same material's node tree, Texture Coordinate Object ->
    Length -> 1 - length -> max(., 0) -> * D -> Principled Volume Density,
    Color = albedo c, Absorption Color black, Anisotropy 0.  Cycles' Principled
    Volume then has sigma_s = c D and sigma_t = (c + (1 - c)(1 - 0)) D = D
    (svm_node_principled_volume), i.e. extinction D A and albedo c as in BI;
- a sun lamp of angle 0 (a delta direction, as BI's sun), energy E, white:
  Blender's sun strength is the irradiance (W/m^2) in Cycles, and the add-on
  exports it as BI Clouds' Energy, so BI's RGB / (4 pi) is Cycles' radiance
  (BI's isotropic phase is 1, Cycles' 1 / (4 pi));
- a black world, no ambient; Cycles: volume bounces 0 and all other bounces 0
  (single scattering: direct light at the scatter point only), transparent
  film (alpha = 1 - transmittance), Box pixel filter 0.01 px wide (samples at
  the pixel centre, as BI with OSA off), no adaptive sampling, no denoising,
  a fixed seed.

Cycles marches a procedural volume with steps of 0.1 x the object's bounds
size (the cube: 0.2) x the scene's volume step rate, set per render.

With "vdb" in ARGS (tools/bench_cycles --vdb FILE, issue 19) the cube gives
way to a Volume object loading that OpenVDB file (grid "density", full float
precision in Cycles): BI Clouds' Cloud material has no texture slots, the
grid is its Alpha (sigma_t = D A); Cycles' Principled Volume reads the same
grid through its Density Attribute times Density D (linear interpolation);
Cycles marches it with steps of one voxel x the volume step rate.

Then exports the scene with the add-on's File > Export operator (for the BI
Clouds side, rendered outside Blender by tools/bench_cycles) and renders
Cycles for each requested (volume step rate, samples, seed), timing each
bpy.ops.render.render with time.perf_counter and time.process_time (the CPU time of all of
Blender's threads; Blender start-up and image saving excluded; the
first render, which loads the kernels, is a discarded warm-up).  Each image is
written as float32 .npy (RGBA, rows bottom first).  Prints
"CYCLES rate R samples N seed S time T cpu C" per render and "CYCLES_DONE" at the end."""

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
    """Euler rotation pointing local -Z (cameras, lamps) along `direction`, +Y up."""
    return direction.to_track_quat("-Z", "Y").to_euler()


# -- scene -----------------------------------------------------------------------
cube = bpy.data.objects["Cube"]
bpy.data.objects.remove(bpy.data.objects["Light"])
cam = bpy.data.objects["Camera"]
cam.location = args["camera_location"]
cam.rotation_euler = look_along(Vector(args["camera_target"]) - cam.location)
cam.data.lens = args["lens"]

sun_data = bpy.data.lights.new("Sun", "SUN")
sun_data.energy = args["sun_energy"]
sun_data.color = (1.0, 1.0, 1.0)
sun_data.angle = 0.0
sun = bpy.data.objects.new("Sun", sun_data)
s.collection.objects.link(sun)
sun.location = (0.0, 0.0, 5.0)  # a sun's position does not matter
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

# -- the material: BI Clouds properties and Cycles nodes on one datablock ----------
D, albedo = args["density"], args["albedo"]
mat = bpy.data.materials.new("Cloud")
mat.diffuse_color = (*albedo, 1.0)
bc = mat.bi_clouds
bc.type = "CLOUD"
bc.density = D
bc.shad_density = D
bc.samp_step = args["samp_step"]
bc.shad_step = args["shad_step"]
bc.alpha = 0.0
bc.amb = 0.0
bc.phase = "ISOTROPIC"
bc.jitter = False
tex = bpy.data.textures.new("Sphere", "BLEND")
tex.progression = "SPHERICAL"
slot = bc.texture_slots.add()
slot.texture = tex
slot.texture_coords = "ORCO"
slot.map_color = "OFF"
slot.map_alpha = "ON"
slot.default_value = 1.0
slot.alpha_factor = 1.0

mat.use_nodes = True
nt = mat.node_tree
nt.nodes.clear()
node_out = nt.nodes.new("ShaderNodeOutputMaterial")
coords = nt.nodes.new("ShaderNodeTexCoord")
length = nt.nodes.new("ShaderNodeVectorMath")
length.operation = "LENGTH"
one_minus = nt.nodes.new("ShaderNodeMath")
one_minus.operation = "SUBTRACT"
one_minus.inputs[0].default_value = 1.0
clamp0 = nt.nodes.new("ShaderNodeMath")
clamp0.operation = "MAXIMUM"
clamp0.inputs[1].default_value = 0.0
times_d = nt.nodes.new("ShaderNodeMath")
times_d.operation = "MULTIPLY"
times_d.inputs[1].default_value = D
vol = nt.nodes.new("ShaderNodeVolumePrincipled")
vol.inputs["Color"].default_value = (*albedo, 1.0)
vol.inputs["Absorption Color"].default_value = (0.0, 0.0, 0.0, 1.0)
vol.inputs["Anisotropy"].default_value = 0.0
vol.inputs["Emission Strength"].default_value = 0.0
vol.inputs["Blackbody Intensity"].default_value = 0.0
nt.links.new(coords.outputs["Object"], length.inputs[0])
nt.links.new(length.outputs["Value"], one_minus.inputs[1])
nt.links.new(one_minus.outputs[0], clamp0.inputs[0])
nt.links.new(clamp0.outputs[0], times_d.inputs[0])
nt.links.new(times_d.outputs[0], vol.inputs["Density"])
nt.links.new(vol.outputs["Volume"], node_out.inputs["Volume"])
mat.cycles.volume_sampling = args["cycles_volume_sampling"]
mat.cycles.volume_interpolation = "LINEAR"
mat.cycles.homogeneous_volume = False
mat.cycles.volume_step_rate = 1.0
cube.data.materials.clear()
cube.data.materials.append(mat)


def use_volume_object(path):
    """Replace the cube by a Volume object of the OpenVDB file `path`: the
    grid "density" is the Alpha (BI: no slots) and Cycles' Density Attribute."""
    bc.texture_slots.clear()
    nt.links.remove(times_d.outputs[0].links[0])
    vol.inputs["Density"].default_value = D
    vol.inputs["Density Attribute"].default_value = "density"
    volume_object(s, path, mat)
    bpy.data.objects.remove(cube)


if args.get("vdb"):
    use_volume_object(args["vdb"])

# -- render settings shared by both ------------------------------------------------
film_settings(s, args["width"], args["height"], args["threads"])

bpy.ops.export_scene.bi_clouds(filepath=os.path.join(out, "scene.json"))


if args.get("vdb") and args.get("cycles_shift"):
    shift_for_cycles(bpy.data.objects["Grid"], args["cycles_shift"])

# -- Cycles ------------------------------------------------------------------------
cy = cycles_settings(s, 0, "BOX")
cy.volume_max_steps = 1024
cy.blur_glossy = 0.0


def render(rate, samples, seed):
    cy.volume_step_rate = rate
    cy.samples = samples
    cy.seed = seed
    return render_npy(s, out, f"cycles_{rate:g}_{samples}_{seed}")


render(1.0, 1, 0)  # warm-up: loads the kernels, builds shaders
for rate, samples, seed in args["cycles_renders"]:
    dt, dc = render(rate, samples, seed)
    print(f"CYCLES rate {rate:g} samples {samples} seed {seed} time {dt:.4f} cpu {dc:.4f}",
          flush=True)
print("CYCLES_DONE", flush=True)
