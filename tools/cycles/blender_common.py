# SPDX-License-Identifier: GPL-2.0-or-later
"""What the benchmark scenes run inside Blender share (tools/cycles/scene.py,
scene_ms.py): the film and output settings of both renderers, Cycles'
settings of a pixel-centre comparison, one timed Cycles render saved as
float32 .npy (RGBA, rows bottom first), and a Volume object of an OpenVDB
file with Cycles' half-voxel correction."""
import os
import time

import bpy
import numpy as np
from mathutils import Vector


def film_settings(s, width, height, threads):
    """Resolution, fixed threads, transparent film (alpha = 1 -
    transmittance), the Standard view, 32-bit RGBA EXR; BI Clouds without
    OSA and with premultiplied alpha, as Cycles writes it."""
    r = s.render
    r.resolution_x, r.resolution_y = width, height
    r.resolution_percentage = 100
    r.threads_mode = "FIXED"
    r.threads = threads
    r.film_transparent = True
    s.view_settings.view_transform = "Standard"
    s.view_settings.look = "None"
    r.image_settings.file_format = "OPEN_EXR"
    r.image_settings.color_depth = "32"
    r.image_settings.color_mode = "RGBA"
    s.bi_clouds.use_osa = False
    s.bi_clouds.alpha_mode = "PREMUL"


def cycles_settings(s, volume_bounces, pixel_filter):
    """Cycles on the CPU, no adaptive sampling, no denoising, fixed seeds,
    only volume bounces (0: single scattering), the pixel filter 0.01 px wide
    (pixel centres), no caustics, no persistent data."""
    s.render.engine = "CYCLES"
    cy = s.cycles
    cy.device = "CPU"
    cy.use_adaptive_sampling = False
    cy.use_denoising = False
    cy.use_animated_seed = False
    cy.max_bounces = volume_bounces
    cy.diffuse_bounces = cy.glossy_bounces = cy.transmission_bounces = 0
    cy.volume_bounces = volume_bounces
    cy.transparent_max_bounces = 8
    cy.pixel_filter_type = pixel_filter
    cy.filter_width = 0.01
    cy.caustics_reflective = cy.caustics_refractive = False
    s.render.use_persistent_data = False
    return cy


def render_npy(s, out, stem):
    """Render Cycles once (timed: wall and CPU seconds), save the image as
    out/stem.npy; returns (wall, cpu)."""
    r = s.render
    t0, c0 = time.perf_counter(), time.process_time()
    bpy.ops.render.render()
    dt, dc = time.perf_counter() - t0, time.process_time() - c0
    path = os.path.join(out, f"{stem}.exr")
    bpy.data.images["Render Result"].save_render(path)
    img = bpy.data.images.load(path, check_existing=False)
    px = np.empty(img.size[0] * img.size[1] * 4, dtype=np.float32)
    img.pixels.foreach_get(px)
    bpy.data.images.remove(img)
    np.save(path[:-4] + ".npy", px.reshape(r.resolution_y, r.resolution_x, 4))
    os.unlink(path)
    return dt, dc


def volume_object(s, path, mat):
    """A Volume object at the origin loading the OpenVDB file `path` (full
    float precision in Cycles, object space) with material `mat`."""
    data = bpy.data.volumes.new("Grid")
    data.filepath = path
    data.render.precision = "FULL"
    data.render.space = "OBJECT"
    data.materials.append(mat)
    ob = bpy.data.objects.new("Grid", data)
    s.collection.objects.link(ob)
    return ob


def shift_for_cycles(ob, voxels):
    """Move the Volume object by `voxels` of its grid's index space (Cycles
    only: export the scene file for BI Clouds before; tools/cycles/bench.py,
    CYCLES_VOXEL_SHIFT, says why)."""
    data = ob.data
    data.grids.load()
    index_to_object = data.grids[0].matrix_object.to_3x3()
    ob.location = ob.matrix_world.to_3x3() @ (index_to_object @ Vector((voxels,) * 3))
    print(f"CYCLES_SHIFT {tuple(round(v, 6) for v in ob.location)}", flush=True)
