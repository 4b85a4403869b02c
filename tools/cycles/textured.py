# SPDX-License-Identifier: GPL-2.0-or-later
"""The textured cloud of the multiple-scattering benchmark (issue 20, part 2;
tools/bench_cycles_ms --textured): a density both BI Clouds and Cycles read,
baked into an OpenVDB FloatGrid "density" because Cycles cannot evaluate BI's
legacy textures.

The density at a voxel centre x (object space, the grid spans -1..1, voxel
centres x = h (i - n / 2), h = 2 / n, as tests/test_voxel_blender.py's sphere):

    c(x)   = BI's Clouds texture (Blender Original soft noise, Noise Size
             NOISE_SIZE, Depth NOISE_DEPTH), evaluated by the library
             (RE_texture_evaluate), intensity 0..1 around 0.5
    n(x)   = clamp((c - NOISE_LOW) / (NOISE_HIGH - NOISE_LOW), 0, 1)
             (a contrast: gaps where c is low, so the cloud breaks into wisps)
    f(x)   = clamp((RADIUS + WISP (c - 0.5) - r) / EDGE, 0, 1)   (r = |x|)
             (a sphere-ish falloff whose radius the same noise pushes out
             and in: a lumpy outline rather than a ball)
    d(x)   = f(x) n(x) for r < R_MAX, else 0

so the core is dense with holes and the outer EDGE thins into wisps.  The Volume object's Density (the Principled Volume's Density, BI
Clouds' Density = ShadDensity) is the factor D that makes the mean optical
depth of the lines of sight through the central disk of radius CORE (along
the camera's axis, +y) equal to OPTICAL_SIZE: "optical size ~10 across"."""

import ctypes
import os
import subprocess

import numpy as np

NOISE_SIZE = 0.45       # Clouds' Noise Size in object units (the ball is 2 across): a few blobs
NOISE_DEPTH = 3         # Clouds' Depth: turbulence octaves above the first, for wisps
NOISE_LOW, NOISE_HIGH = 0.3, 0.65  # the contrast's range of c (gaps below 0.3)
RADIUS = 0.69           # where the falloff reaches 0 at c = 0.5
WISP = 0.6              # how far the noise moves that radius (c - 0.5 up to ~0.42: +-0.25)
EDGE = 0.4              # width of the falloff: where the cloud thins into wisps
R_MAX = 0.94            # nothing beyond: inside the grid's last voxel centre 1 - h (n >= 16)
CORE = 0.25             # lines of sight through this disk set the optical size
OPTICAL_SIZE = 10.0     # the textured cloud: optical depth ~10 across


def clouds_intensity(capi, points):
    """BI's Clouds texture (intensity) at `points` (k x 3, texture
    coordinates), evaluated by the library through the add-on's binding."""
    sc = capi.Scene(capi.lib(("scene", "texture")))
    t = sc.add(capi.TEXTURE, "Clouds")
    for field, value in (("type", "CLOUDS"), ("noise_scale", NOISE_SIZE),
                         ("noise_depth", NOISE_DEPTH), ("noise_type", "SOFT_NOISE"),
                         ("noise_basis", "BLENDER_ORIGINAL")):
        sc.set(capi.TEXTURE, t, field, value)
    L = capi.lib(("scene", "texture"))
    co, rgba = (ctypes.c_float * 3)(), (ctypes.c_float * 4)()
    out = np.empty(len(points))
    for i, p in enumerate(points.tolist()):
        co[:] = p
        if L.RE_texture_evaluate(sc.ptr, t, co, rgba) != 0:
            raise RuntimeError(f"evaluating the Clouds texture: {sc.error()}")
        out[i] = rgba[3]
    return out


def density(capi, n):
    """(d as an n^3 float32 array indexed [z, y, x], voxel size h)."""
    h = 2.0 / n
    c = (np.arange(n) - n // 2) * h
    z, y, x = np.meshgrid(c, c, c, indexing="ij")
    pts = np.stack([x.ravel(), y.ravel(), z.ravel()], axis=1)
    tex = clouds_intensity(capi, pts).reshape(x.shape)
    noise = np.clip((tex - NOISE_LOW) / (NOISE_HIGH - NOISE_LOW), 0.0, 1.0)
    r = np.sqrt(x * x + y * y + z * z)
    fall = np.clip((RADIUS + WISP * (tex - 0.5) - r) / EDGE, 0.0, 1.0)
    return np.where(r < R_MAX, fall * noise, 0.0).astype("<f4"), h


def density_factor(d, h):
    """D with mean optical depth OPTICAL_SIZE along +y through |(x, z)| < CORE."""
    n = d.shape[0]
    c = (np.arange(n) - n // 2) * h
    zz, xx = np.meshgrid(c, c, indexing="ij")
    core = zz * zz + xx * xx < CORE * CORE
    tau = d.sum(axis=1)[core] * h  # [z, y, x] summed over y: per (z, x) line
    return OPTICAL_SIZE / float(tau.mean())


def write_vdb(vdb_tool, path, d, h):
    """The grid as OpenVDB FloatGrid "density" at `path` (zeros inactive)."""
    n = d.shape[0]
    raw = str(path) + ".f32"
    d.tofile(raw)  # x fastest: the last axis of [z, y, x]
    try:
        subprocess.run([vdb_tool, str(path), "density", "float", str(n), str(n), str(n),
                        "--values", raw, "--origin", *[str(-(n // 2))] * 3, "--voxel-size",
                        repr(h)], check=True, timeout=120, capture_output=True)
    finally:
        os.unlink(raw)


def make(capi, vdb_tool, path, n):
    """Write the textured cloud's grid of n^3 voxels to `path`; returns
    (density factor D, voxel size h, active voxels)."""
    d, h = density(capi, n)
    write_vdb(vdb_tool, path, d, h)
    return density_factor(d, h), h, int(np.count_nonzero(d))
