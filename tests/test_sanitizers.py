# SPDX-License-Identifier: GPL-2.0-or-later
"""The clang-ubsan variant (scons_overrides/clang-ubsan.py: clang, AddressSanitizer and
UBSan with float-cast-overflow, which gcc's -fsanitize=undefined leaves out; every finding
fatal): the C test programs and a set of rendered scenes (the fuzz corpora, the foundation
demo, every texture type with every noise basis at high noise depth, far from the origin)
must run with no report and no NaN or infinite pass value (the render's nonfinite_replaced,
which biclouds prints as a warning).  tools/check builds the variant first
(tools/build clang-ubsan)."""
import glob
import json
import os
import re
import shutil
import subprocess

import pytest

import relib
from test_textures import _blender_json

VARIANT = "clang-ubsan"
BIN = os.path.join(relib.ROOT, "build", VARIANT, "bin")
BICLOUDS = os.path.join(BIN, "biclouds")
FUZZ = os.path.join(relib.ROOT, "tests", "fuzz")
ENV = dict(os.environ, ASAN_OPTIONS="detect_leaks=1",
           UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1")
REPORT = re.compile(r"runtime error:|ERROR: AddressSanitizer|ERROR: LeakSanitizer")


@pytest.fixture(scope="module", autouse=True)
def built():
    """The variant up to date (a no-op under tools/check, which builds it first)."""
    if not shutil.which("clang"):
        pytest.skip("clang is not installed (tools/bootstrap installs it)")
    relib.build_variant(VARIANT)


TYPES = ["CLOUDS", "BLEND", "WOOD", "MARBLE", "MAGIC", "STUCCI", "NOISE", "MUSGRAVE",
         "VORONOI", "DISTORTED_NOISE"]
BASES = ["BLENDER_ORIGINAL", "ORIGINAL_PERLIN", "IMPROVED_PERLIN", "VORONOI_F1", "VORONOI_F2",
         "VORONOI_F3", "VORONOI_F4", "VORONOI_F2_F1", "VORONOI_CRACKLE", "CELL_NOISE"]


def _clean(p, what):
    report = REPORT.search(p.stderr)
    assert not report, f"{what}: sanitizer report\n{p.stderr[-6000:]}"


def _c_runs():
    """(program, args) of every C test program: those needing Blender's output get it."""
    runs = []
    for src in sorted(glob.glob(os.path.join(relib.ROOT, "tests", "c", "test_*.c"))):
        name = os.path.basename(src)[:-2]
        if name == "test_texture_parity":
            runs.append((name, ("parity",)))
        elif name == "test_texture_limits":
            runs += [(name, ()), (name, ("wave_limits",))]
        elif name == "test_texture_stack":
            runs += [(name, ()), (name, ("--texspace", "texspace"))]
        else:
            runs.append((name, ()))
    return runs


REFS = {"parity": ("texture_parity.py", "texture_parity"),
        "wave_limits": ("texture_wave_limits.py", "texture_wave_limits"),
        "texspace": ("texture_texspace.py", "texture_texspace")}


@pytest.mark.parametrize("program,args", _c_runs(),
                         ids=lambda v: v if isinstance(v, str) else "-".join(v) or "plain")
def test_c_program(program, args):
    argv = [_blender_json(*REFS[a]) if a in REFS else a for a in args]
    p = subprocess.run([os.path.join(BIN, program)] + argv, capture_output=True, text=True,
                       timeout=900, env=ENV)
    _clean(p, program)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]


def _render(scene, tmp_path, name, expect_ok=True):
    path = tmp_path / f"{name}.json"
    path.write_text(json.dumps(scene) if isinstance(scene, dict) else scene)
    p = subprocess.run([BICLOUDS, "-b", str(path), "-o", str(tmp_path / f"{name}_#.exr"),
                        "-q", "-t", "2"], capture_output=True, text=True, timeout=900, env=ENV)
    _clean(p, name)
    assert "came out NaN or infinite" not in p.stderr, f"{name}: {p.stderr[-2000:]}"
    if expect_ok:
        assert p.returncode == 0, p.stdout[-2000:] + p.stderr[-2000:]
        assert os.path.exists(tmp_path / f"{name}_1.exr")
    else:
        assert p.returncode != 0 and p.stderr.strip(), p.stdout + p.stderr
    return p


def _tiny(scene, w=16, h=12):
    scene["settings"].update(resolution_x=w, resolution_y=h, percentage=100)
    return scene


CORPUS = sorted(glob.glob(os.path.join(FUZZ, "corpus_render", "*.json"))
                + glob.glob(os.path.join(FUZZ, "corpus", "*.json")))


@pytest.mark.parametrize("path", CORPUS, ids=os.path.basename)
def test_render_corpus_scene(path, tmp_path):
    with open(path) as f:
        text = f.read()
    try:
        scene = json.loads(text)
        ok = "corpus_render" in path or os.path.basename(path) in ("cloud_cube.json",
                                                                   "two_quads.json")
    except ValueError:
        scene, ok = text, False
    _render(scene, tmp_path, os.path.basename(path)[:-5], expect_ok=ok)


def test_render_foundation_demo(tmp_path):
    with open(os.path.join(relib.ROOT, "demos", "foundation.json")) as f:
        scene = json.load(f)
    _render(_tiny(scene, 32, 18), tmp_path, "foundation")


def texture_scene(ttype, depth, scale, **props):
    """A cloud cube whose material has one slot per noise basis, all of `ttype` at noise
    depth `depth`, the cube's Orco (-1..1) times `scale` as texture coordinates, mapped to
    Col, Alpha and Emit with factor 0.5 (every slot is evaluated: Mix at 0.5 never makes
    Alpha 0)."""
    s = _tiny(relib.base_scene(), 12, 8)
    s["settings"].update(osa=5, use_light_cache=True, light_cache_resolution=8)
    s["textures"] = [dict({"name": b, "type": ttype, "noise_basis": b, "noise_depth": depth,
                           "noise_distortion": b, "noise_basis_2": "SAW",
                           "octaves": float(min(depth, 8))}, **props) for b in BASES]
    s["materials"] = [{"name": "M", "type": "CLOUD", "density": 1.0, "emission": 0.3,
                       "mtex": [{"texture": b, "map_color": 1, "map_alpha": 1, "map_emit": 1,
                                 "alpha_factor": 0.5, "scale": [scale] * 3} for b in BASES]}]
    s["meshes"] = [relib.cube_mesh()]
    s["objects"] = [{"name": "C", "mesh": "Cube", "materials": ["M"]}]
    s["lamps"] = [{"name": "Sun", "type": "SUN", "matrix": relib.look_at((2, 1, 4), (0, 0, 0))}]
    return s


@pytest.mark.parametrize("ttype", TYPES)
def test_render_texture_type_every_basis(ttype, tmp_path):
    """Every basis at depth 6 over coordinates -20..20: turbulence reaches 20 * 2^6 / size."""
    _render(texture_scene(ttype, 6, 20.0), tmp_path, f"{ttype}_d6")


@pytest.mark.parametrize("ttype", TYPES)
@pytest.mark.parametrize("depth,scale", [(2, 1e9), (30, 4.0), (12, 1e5)],
                         ids=["far", "deep", "far_deep"])
def test_render_texture_type_far_and_deep(ttype, depth, scale, tmp_path):
    """Large coordinates and high noise depth: noise lattice cells past 2^31."""
    _render(texture_scene(ttype, depth, scale), tmp_path, f"{ttype}_d{depth}_s{scale:g}")


@pytest.mark.parametrize("cache", [False, True], ids=["marched", "cached"])
def test_render_volume_objects(cache, tmp_path):
    """Volume objects (issue 19): a blob grid with a Clouds slot MULTIPLY, another grid
    whose box reaches past the first (two media overlapping, one per material variant),
    a sun, empty-space skipping, marched and with the light cache."""
    from test_voxel import _blob, _clouds_slot, _volume_scene
    vals, size = _blob(20)
    s = _clouds_slot(_volume_scene(vals, size, w=16, h=12, sun=2, use_light_cache=cache,
                                   light_cache_resolution=8, osa=5))
    s["voxels"].append({"name": "H", "size": [3, 2, 5], "values": [0.1 * i for i in range(30)],
                        "box_min": [0, -0.5, -0.5], "box_max": [1.8, 0.5, 1.5]})
    s["objects"].append({"name": "Vol2", "volume": "H", "materials": ["C"],
                         "matrix": relib.translate(0.3, 0, 0)})
    _render(s, tmp_path, "volume_" + ("cached" if cache else "marched"))
