# SPDX-License-Identifier: GPL-2.0-or-later
"""BI procedural textures and the MTex stack.

Parity: tests/blender/texture_parity.py evaluates ~270 texture configurations with
Blender 3.4.1's own Texture.evaluate (every type and noise basis, depths 0-6, sizes,
hard/soft, BRICONT, ramps with alpha and every interpolation, flips, every Voronoi
metric and colour mode, Musgrave types and parameters, Distorted Noise) at ~220 points
each, from -1000 to 1000; tests/c/test_texture_parity.c sets the same fields through
the RE_scene API and compares: max abs difference 1e-5 on r, g, b and intensity.
The Blender output is cached in tests/out/ keyed by the script's hash.

Stack semantics (closed forms) and Blender's texture space: tests/c/test_texture_stack.c.
"""

import hashlib
import json
import os
import shutil
import subprocess

import pytest

import relib

TOL = 1e-5
BLENDER = shutil.which("blender")
HERE = os.path.dirname(os.path.abspath(__file__))


def _blender_json(script, name):
    """Run a tests/blender script once per content hash; returns the output path."""
    path = os.path.join(HERE, "blender", script)
    with open(path, "rb") as f:
        digest = hashlib.sha1(f.read()).hexdigest()[:12]
    out = os.path.join(relib.OUT, f"{name}_{digest}.json")
    if not os.path.exists(out):
        if BLENDER is None:
            pytest.skip("blender not installed")
        tmp = out + ".tmp"
        p = subprocess.run([BLENDER, "-b", "--factory-startup", "--python-exit-code", "1",
                            "--python", path, "--", tmp],
                           capture_output=True, text=True, timeout=600)
        assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
        os.replace(tmp, out)
    return out


def _exe(name):
    exe = os.path.join(relib.BIN, name)
    assert os.path.exists(exe), f"{exe} missing: build first (scons -Q -j2)"
    return exe


@pytest.fixture(scope="module")
def parity():
    ref = _blender_json("texture_parity.py", "texture_parity")
    p = subprocess.run([_exe("test_texture_parity"), ref], capture_output=True, text=True,
                       timeout=600)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    lines = [json.loads(line) for line in p.stdout.splitlines() if line.strip()]
    with open(ref) as f:
        blender = json.load(f)
    return {"configs": [x for x in lines if "name" in x],
            "noise": next(x["noise"] for x in lines if "noise" in x),
            "blender_noise": blender["noise"]}


def _check(results, what):
    assert results, f"no configurations for {what}"
    bad = sorted((r for r in results if not r["maxdiff"] <= TOL), key=lambda r: -r["maxdiff"])
    worst = max(r["maxdiff"] for r in results)
    print(f"{what}: {len(results)} configurations, worst difference {worst:.3g}")
    if bad:
        msg = "\n".join(f"  {r['name']}: {r['maxdiff']:.3g} at {r['worst']['co']}: ours "
                        f"{r['worst']['ours']} blender {r['worst']['blender']}" for r in bad[:15])
        pytest.fail(f"{len(bad)} of {len(results)} {what} configurations differ from "
                    f"Blender by more than {TOL}:\n{msg}")


TYPES = ["clouds", "blend", "wood", "marble", "magic", "stucci", "musgrave", "voronoi",
         "distnoise", "ramp", "random", "huge"]
BASES = ["BLENDER_ORIGINAL", "ORIGINAL_PERLIN", "IMPROVED_PERLIN", "VORONOI_F1", "VORONOI_F2",
         "VORONOI_F3", "VORONOI_F4", "VORONOI_F2_F1", "VORONOI_CRACKLE", "CELL_NOISE"]


@pytest.mark.parametrize("family", TYPES)
def test_parity_type(parity, family):
    _check([r for r in parity["configs"] if r["name"].startswith(family)], family)


@pytest.mark.parametrize("basis", BASES)
def test_parity_noise_basis(parity, basis):
    def uses(name):
        # e.g. clouds_VORONOI_F2_d3 uses VORONOI_F2, not VORONOI_F2_F1
        i = name.find(basis)
        if i < 0:
            return False
        rest = name[i + len(basis):]
        return rest == "" or (rest.startswith("_") and not rest.startswith("_F1"))
    _check([r for r in parity["configs"] if uses(r["name"])], basis)


def test_parity_huge_coordinates_bit_for_bit(parity):
    """Issue 16: noise coordinates beyond 2^31, reached with ordinary settings (Clouds depth
    30, depth 24 at 30-200 BU, noise size 1e-4 at 2e5 BU, Musgrave lacunarity 6 octaves 8 at
    ~2000 BU, every basis) agree with Texture.evaluate bit for bit: Blender's floor() gives
    a lattice fraction 0 there, its (int) casts x86-64's INT_MIN."""
    huge = [r for r in parity["configs"] if r["name"].startswith("huge")]
    assert len(huge) > 80
    bad = [r for r in huge if r["maxdiff"] != 0.0]
    msg = "\n".join(f"  {r['name']}: {r['maxdiff']:.3g} at {r['worst']['co']}: ours "
                    f"{r['worst']['ours']} blender {r['worst']['blender']}" for r in bad[:15])
    assert not bad, f"{len(bad)} of {len(huge)} configurations differ:\n{msg}"


def test_parity_covers_everything(parity):
    names = {r["name"] for r in parity["configs"]}
    assert len(names) > 350
    covered = [r for r in parity["configs"] if any(r["name"].startswith(f) for f in TYPES)]
    assert len(covered) == len(parity["configs"]), "a configuration belongs to no family"
    for d in (0, 1, 2, 3, 6):
        assert f"clouds_IMPROVED_PERLIN_d{d}" in names


def test_noise_statistics(parity):
    """The Noise type is random per call in Blender: BI multiplies depth+1 two-bit random
    groups, tin = prod / 3^(depth+1), so for depth 2 the mean is (1.5/3)^3 = 1/8, values lie on
    multiples of 1/27 within 0..1.  Ours is a hash of the point (reproducible)."""
    bl = parity["blender_noise"][0]
    vals = bl["values"]
    mean = sum(vals) / len(vals)
    assert abs(mean - 0.125) < 0.01, mean
    assert min(vals) == 0.0 and max(vals) == 1.0
    assert all(abs(v * 27 - round(v * 27)) < 1e-4 for v in vals)
    ours = parity["noise"]
    print("noise depth 2: blender mean", mean, "ours", ours)
    assert abs(ours["mean"] - mean) < 0.01
    assert ours["min"] == 0.0 and ours["max"] == 1.0


def test_stack_semantics():
    p = subprocess.run([_exe("test_texture_stack")], capture_output=True, text=True, timeout=120)
    print(p.stdout)
    assert p.returncode == 0, p.stdout + p.stderr


def test_texspace_matches_blender():
    ref = _blender_json("texture_texspace.py", "texture_texspace")
    p = subprocess.run([_exe("test_texture_stack"), "--texspace", ref], capture_output=True,
                       text=True, timeout=120)
    print(p.stdout)
    assert p.returncode == 0, p.stdout + p.stderr


def test_benchmark_runs():
    """Quick run of the benchmark program (figures: `test_bench_texture --bench`)."""
    p = subprocess.run([_exe("test_bench_texture")], capture_output=True, text=True,
                       timeout=120)
    print(p.stdout)
    assert p.returncode == 0 and "evaluations per CPU second" in p.stdout


def test_noise_tables_recovered_from_blender():
    """The lattice tables (texture_noise.c, texture_noise_tables.h) are exactly what
    tests/blender/texture_recover_tables.py recovers from Blender 3.4.1 (~5 s)."""
    ref = _blender_json("texture_recover_tables.py", "texture_tables")
    with open(ref) as f:
        recovered = f.read()
    text = ""
    for part in (("source", "texture_noise.c"), ("include", "texture_noise_tables.h")):
        with open(os.path.join(relib.ROOT, "source", "render", "intern", *part)) as f:
            text += f.read()
    for name in ("noise_hash", "noise_grad", "noise_cellpoint"):
        start = recovered.index(f" {name}[")
        block = recovered[start:recovered.index("};", start)]
        assert block in text, f"{name} differs from the recovered table"
