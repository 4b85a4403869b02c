# SPDX-License-Identifier: GPL-2.0-or-later
"""The batch texture evaluation (issue 8, "Vectorised stack"): the C program
tests/c/test_texture_simd.c checks tex_stack_eval_n, tex_turbulence_n and
tex_noise_generic_n bit for bit against the scalar code on random stacks and
points, with the AVX2 kernels and with the forced fallback; run in release
and, when built, under AddressSanitizer + UBSan.  Renders of cloud scenes with
the kernels and without are compared pass by pass, bit for bit; the benchmark
mode runs and prints its figures (never asserted)."""
import os
import re
import subprocess

import pytest

import relib

PROGRAM = "test_texture_simd"
VARIANTS = [v for v in ("release", "asan")
            if os.path.exists(os.path.join(relib.ROOT, "build", v, "bin", PROGRAM))]
RELEASE = os.path.join(relib.ROOT, "build", "release", "bin", PROGRAM)
NUM = r"([0-9.]+(?:e[+-]?\d+)?)"


def cpu_has_avx2():
    with open("/proc/cpuinfo") as f:
        for line in f:
            if line.startswith("flags"):
                return "avx2" in line.split()
    return False


def run(args, timeout=600):
    p = subprocess.run(args, capture_output=True, text=True, timeout=timeout)
    print(p.stdout)
    return p


def check_summary(p, min_passed):
    m = re.search(r"(\d+) passed, (\d+) failed", p.stdout)
    assert m, f"no summary line\n{p.stdout}\n{p.stderr}"
    assert p.returncode == 0 and m.group(2) == "0", p.stdout + p.stderr
    assert int(m.group(1)) >= min_passed


@pytest.mark.parametrize("variant", VARIANTS)
def test_batch_is_bitwise_scalar(variant):
    exe = os.path.join(relib.ROOT, "build", variant, "bin", PROGRAM)
    p = run([exe, "3000" if variant == "release" else "1500"])
    check_summary(p, 7)
    want = "avx2" if cpu_has_avx2() else "scalar"
    assert f"kernels: {want} " in p.stdout, p.stdout
    lines = re.findall(r"^(noise|stacks) \((run-time kernels|forced fallback)\): (?:\d+ stacks, )?"
                       r"(\d+) points, (\d+) mismatches(?:, \d+ groups of 8 in one cell)?$",
                       p.stdout, re.M)
    assert len(lines) == 4, p.stdout
    for kind, mode, points, bad in lines:
        assert bad == "0", (kind, mode)
        assert int(points) >= (50000 if mode == "run-time kernels" else 20000), (kind, mode, points)


def test_the_test_hook_forces_the_fallback():
    """tex_simd_set_mode (texture.h), a test hook: the library reads no
    environment, the program forces the fallback before anything runs."""
    p = run([RELEASE, "300", "--scalar"])
    check_summary(p, 8)
    assert "kernels: scalar " in p.stdout and ", forced scalar)" in p.stdout, p.stdout


def cloud_scene():
    """A cube of Cloud material with a stack of vectorised textures (Clouds on
    Blender Original, Improved Perlin and Original Perlin, Marble, Stucci, Blend
    Spherical) and one that is not (Voronoi to colour), lit by a sun with
    self-shadowing; Orco and Global coordinates.  Outside the sphere the Alpha
    is provably 0, so the empty-space skip takes part too."""
    s = relib.base_scene(40, 30, alpha_mode="PREMUL", light_cache_resolution=24)
    s["camera"] = {"matrix": relib.look_at((3.5, -4.5, 3.0), (0, 0, 0)), "lens": 35}
    s["world"] = {"horizon": [0.05, 0.05, 0.1], "ambient": [0.1, 0.1, 0.1]}
    s["textures"] = [
        {"name": "Sphere", "type": "BLEND", "progression": "SPHERICAL"},
        {"name": "Layout", "type": "CLOUDS", "noise_scale": 0.6, "noise_depth": 2},
        {"name": "Detail", "type": "CLOUDS", "noise_basis": "IMPROVED_PERLIN",
         "noise_scale": 0.2, "noise_depth": 4, "noise_type": "HARD_NOISE"},
        {"name": "Swirl", "type": "MARBLE", "noise_basis": "ORIGINAL_PERLIN", "turbulence": 3},
        {"name": "Grain", "type": "STUCCI", "noise_scale": 0.3},
        {"name": "Cells", "type": "VORONOI", "noise_scale": 0.5, "color_mode": "POSITION"},
    ]
    slot = {"map_alpha": 1, "map_color": 0}
    mtex = [dict(slot, texture="Sphere", blend_type="MIX"),
            dict(slot, texture="Layout", blend_type="MULTIPLY"),
            dict(slot, texture="Detail", blend_type="MULTIPLY", texture_coords="GLOBAL"),
            dict(slot, texture="Swirl", blend_type="MULTIPLY", alpha_factor=0.4),
            {"texture": "Grain", "map_emit": 1, "map_color": 0, "blend_type": "ADD"},
            {"texture": "Cells", "map_color": 1, "color_factor": 0.7, "blend_type": "MIX"}]
    s["materials"] = [{"name": "C", "type": "CLOUD", "density": 10.0, "shad_density": 10.0,
                       "samp_step": 0.05, "shad_step": 0.08, "alpha": 0.0,
                       "color": [1, 0.9, 0.8], "emission": 0.3, "mtex": mtex}]
    s["meshes"] = [relib.cube_mesh(size=1.0)]
    s["objects"] = [{"name": "Cloud", "mesh": "Cube", "materials": ["C"],
                     "matrix": relib.translate(0, 0, 0)}]
    s["lamps"] = [{"name": "Sun", "type": "SUN", "energy": 2.0, "use_shadow": True,
                   "matrix": relib.look_at((2, 1, 5), (0, 0, 0))}]
    return s


def test_renders_identical_with_and_without_kernels(tmp_path):
    path = relib.write_json(cloud_scene(), str(tmp_path / "simd_cloud.json"))
    p = run([RELEASE, "--bench-render", "--rounds", "1", "--threads", "2", path,
             "--light-cache", path])
    assert p.returncode == 0, p.stdout + p.stderr
    lines = re.findall(r"^render (simd_cloud.json(?: \(light cache\))?) 40x30 threads 2: .* images "
                       r"identical: (\S+) \(4 passes\) \| texture evals (\d+)$", p.stdout, re.M)
    assert len(lines) == 2, p.stdout
    for name, same, evals in lines:
        assert same == "yes" and int(evals) > 10000, (name, same, evals)


def test_benchmark_prints_figures():
    p = run([RELEASE, "--bench-quick"], timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    rows = re.findall(r"^(.+?): scalar " + NUM + r" evals/s((?: \| batch \d+ " + NUM +
                      r" \(x" + NUM + r"\))+) \| fallback batch 16 " + NUM + r" \(x" + NUM + r"\)",
                      p.stdout, re.M)
    assert len(rows) == 9, p.stdout
    turb = re.findall(r"^turbulence (.+): scalar " + NUM + r" ns per point and octave \| batch of "
                      r"64 " + NUM + r" ns \(x" + NUM + r"\)", p.stdout, re.M)
    assert [t[0] for t in turb] == ["Blender Original", "Original Perlin", "Improved Perlin"]
    assert all(float(v) > 0 for t in turb for v in t[1:]), turb
    for row in rows:
        batches = re.findall(r"batch (\d+) " + NUM + r" \(x" + NUM + r"\)", row[2])
        assert [int(b[0]) for b in batches] == [1, 2, 3, 4, 8, 16, 64], row
        assert all(float(v) > 0 for b in batches for v in b[1:]), row
