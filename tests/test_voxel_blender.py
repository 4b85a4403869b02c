# SPDX-License-Identifier: GPL-2.0-or-later
"""Issue 19, the Blender side: a Mantaflow smoke domain baked inside the test
(resolution 32, 3 frames, a temporary cache) rendered headless with
`blender -b smoke.blend -f N` as a Cloud medium; its scene-file export
(.bvox grids beside the JSON) rendered by `biclouds` the same; a Volume
object (a .vdb written by the library's tool) against Cycles single
scattering (tools/bench_cycles --quick --vdb)."""
import json
import os
import re
import shutil
import subprocess
import sys

import numpy as np
import pytest

import relib

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "blender"))
import addon_runner as R  # noqa: E402

pytestmark = [
    pytest.mark.skipif(shutil.which(R.BLENDER) is None, reason="blender not installed"),
    pytest.mark.skipif(not os.path.exists(R.LIB), reason="library not built (tools/build)"),
]

FRAMES = (2, 3)
# Outside the domain's projection no camera ray meets the medium: alpha is
# exactly 0 there (PNG 8 bit).  Inside, the plume covers at least this
# fraction of the rectangle with alpha over MIN_ALPHA (measured: about 20 %
# at frame 2, the plume rising from the burner at the domain's bottom).
MIN_ALPHA = 0.05
MIN_COVER = 0.03
# Pixels (0..1) by which frames 2 and 3 must differ somewhere: the plume rises.
FRAME_DIFF = 0.05
# The scene file rendered by biclouds against Blender's render of the same
# frame: PNG rounding (1/255) plus the .bvox float32 copy (bit-exact values).
EXPORT_TOL = 1.5 / 255


def png(path):
    from PIL import Image
    return np.asarray(Image.open(path).convert("RGBA"), dtype=np.float64) / 255.0


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("voxel_smoke")
    rc, out = R.script("voxel_smoke_scene.py", tmp, tmp, timeout=600)
    assert "VOXEL_SCENE done" in out, out[-3000:]
    box = [float(v) for v in R.lines(out, "DOMAIN_BOX ")[0].split()[1:]]
    renders = {}
    for f in FRAMES:
        rc, rout = R.run(["-b", str(tmp / "smoke.blend"), "--factory-startup", "--addons",
                          "bi_clouds", "-o", str(tmp / "frame_"), "-F", "PNG", "-f", str(f)],
                         tmp)
        assert R.lines(rout, R.ENGINE_LINE), rout[-3000:]
        assert "BI_CLOUDS warning" not in rout, rout[-3000:]
        renders[f] = png(tmp / f"frame_{f:04d}.png")
    return tmp, box, renders


def test_smoke_domain_renders_its_plume_inside_its_projection(smoke):
    _tmp, (x0, y0, x1, y1), renders = smoke
    for f, img in renders.items():
        a = img[..., 3]
        h, w = a.shape
        yy, xx = np.mgrid[0:h, 0:w] + 0.5
        inside = (xx > x0) & (xx < x1) & (yy > y0) & (yy < y1)
        assert inside.any() and (~inside).any()
        assert a[~inside].max() == 0.0, f"frame {f}: alpha outside the domain"
        cover = float((a[inside] > MIN_ALPHA).mean())
        assert cover > MIN_COVER, f"frame {f}: the plume covers {cover:.3f} of the domain"
    d = np.abs(renders[FRAMES[0]] - renders[FRAMES[1]]).max()
    assert d > FRAME_DIFF, f"frames {FRAMES} differ by only {d:.4f}: the grids do not follow"


def test_scene_file_export_writes_bvox_and_renders_the_same(smoke):
    tmp, _box, renders = smoke
    f = FRAMES[-1]
    json_path = tmp / "export" / "smoke.json"
    json_path.parent.mkdir(exist_ok=True)
    rc, out = R.run(["-b", str(tmp / "smoke.blend"), "--factory-startup", "--addons",
                     "bi_clouds", "--python-expr",
                     f"import bpy; bpy.context.scene.frame_set({f}); "
                     f"bpy.ops.export_scene.bi_clouds(filepath={str(json_path)!r})"], tmp)
    assert "BI_CLOUDS: exported" in out, out[-3000:]
    with open(json_path) as fh:
        scene = json.load(fh)
    vox = scene["voxels"]
    assert [v["file_format"] for v in vox] == ["BLENDER_VOXEL"], vox
    bvox = json_path.parent / vox[0]["filepath"]
    head = np.fromfile(bvox, dtype="<i4", count=4)
    assert list(head) == [32, 32, 32, 1] and os.path.getsize(bvox) == 16 + 4 * 32 ** 3
    [ob] = [o for o in scene["objects"] if o.get("volume")]
    assert ob["volume"] == vox[0]["name"] and not ob.get("mesh")
    p = subprocess.run([relib.BICLOUDS, "-b", str(json_path), "-o", str(tmp / "cli_"), "-F",
                        "PNG", "-q"], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    got = png(tmp / f"cli_{f:04d}.png")
    d = np.abs(got - renders[f]).max()
    assert d <= EXPORT_TOL, f"biclouds differs from Blender's render by {d:.4f}"


# -- a Volume object against Cycles ----------------------------------------------
# The library's tool writing an OpenVDB file: biclouds_vdb_write OUT NAME float
# NX NY NZ --values F32 --origin I J K --voxel-size S.  The sphere: voxel
# centres at index coordinates (OpenVDB's), h = 2 / SPHERE_N apart, value
# max(0, 1 - r) as the procedural benchmark's Blend Sphere.
VDB_TOOL = os.path.join(relib.BIN, "biclouds_vdb_write")
TOOL = os.path.join(relib.ROOT, "tools", "bench_cycles")
SPHERE_N = 32
# Issue 19: alpha within 0.002, RGB / (4 pi) within 0.5 % relative RMSE (Cycles'
# noise removed, tools/cycles/metrics.py) of the converged BI Clouds render;
# the means within 1 % (measured --quick: 0.13 %, alpha 0.08 %; Cycles' voxel
# centres half a voxel off BI's, uncorrected: 19.9 % RMSE, alpha 4.2 %).
ALPHA_TOL = 0.002
RGB_TOL = 0.005
MEAN_TOL = 0.01


def write_sphere_vdb(path, n=SPHERE_N):
    """A FloatGrid "density" of the sphere max(0, 1 - |x|) sampled at the
    voxel centres x = h (i - n / 2), h = 2 / n (zeros stay inactive)."""
    h = 2.0 / n
    c = (np.arange(n) - n // 2) * h
    z, y, x = np.meshgrid(c, c, c, indexing="ij")
    values = np.maximum(0.0, 1.0 - np.sqrt(x * x + y * y + z * z)).astype("<f4")
    raw = str(path) + ".f32"
    values.tofile(raw)  # x fastest: the last axis of (z, y, x)
    subprocess.run([VDB_TOOL, str(path), "density", "float", str(n), str(n), str(n),
                    "--values", raw, "--origin", *[str(-n // 2)] * 3, "--voxel-size",
                    repr(h)], check=True, timeout=60)


@pytest.mark.skipif(not os.path.exists(VDB_TOOL), reason="biclouds_vdb_write not built")
def test_volume_object_agrees_with_cycles(tmp_path):
    import re
    vdb = tmp_path / "sphere.vdb"
    write_sphere_vdb(vdb)
    p = subprocess.run([sys.executable, TOOL, "--quick", "--vdb", str(vdb)],
                       capture_output=True, text=True, timeout=1800)
    print(p.stdout)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    num = r"([0-9.]+)"
    m = re.search(rf"AGREE rate 0.25: .* mean ratio Cycles/BI R {num} G {num} B {num} "
                  rf"alpha {num}", p.stdout)
    assert m, p.stdout[-3000:]
    assert all(abs(float(v) - 1) < MEAN_TOL for v in m.groups()), m.group(0)
    m = re.search(rf"AGREE rate 0.25: RMSE relative to the BI mean: systematic {num} .* "
                  rf"alpha RMSE systematic {num}", p.stdout)
    assert m, p.stdout[-3000:]
    systematic, alpha = map(float, m.groups())
    assert systematic < RGB_TOL and alpha < ALPHA_TOL, m.group(0)


@pytest.mark.skipif(not os.path.exists(VDB_TOOL), reason="biclouds_vdb_write not built")
def test_volume_object_renders_in_blender(tmp_path):
    """A Volume object of a .vdb file renders as a Cloud medium inside its
    grid's box (alpha 0 outside: the box is the active voxels'); with a
    surface material it is left out with a warning naming it."""
    vdb = tmp_path / "sphere.vdb"
    write_sphere_vdb(vdb)
    rc, out = R.script("voxel_volume_scene.py", tmp_path, vdb, tmp_path)
    assert "VOLUME_SCENE done" in out, out[-3000:]
    x0, y0, x1, y1 = (float(v) for v in R.lines(out, "VOLUME_BOX ")[0].split()[1:])
    a = png(tmp_path / "volume.png")[..., 3]
    h, w = a.shape
    yy, xx = np.mgrid[0:h, 0:w] + 0.5
    inside = (xx > x0) & (xx < x1) & (yy > y0) & (yy < y1)
    assert a[~inside].max() == 0.0 and a[inside].max() > 0.5, (a.max(), (x0, y0, x1, y1))
    cy, cx = np.unravel_index(np.argmax(a), a.shape)
    assert inside[cy, cx]
    warned = [l for l in out.splitlines() if "BI_CLOUDS warning" in l]
    assert any('object "Sphere"' in l and "no Cloud material" in l for l in warned), warned
    assert png(tmp_path / "surface.png")[..., 3].max() == 0.0
    # the CLI renders the exported scene the same (it crashed in
    # openvdb::initialize before SConstruct's --exclude-libs)
    p = subprocess.run([relib.BICLOUDS, "-b", str(tmp_path / "volume.json"), "-o",
                        str(tmp_path / "cli_"), "-F", "PNG"], capture_output=True, text=True,
                       timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    assert re.search(r"^Voxels: grids 1 \| [0-9.]+ MiB", p.stdout, re.M), p.stdout
    d = np.abs(png(tmp_path / "cli_0001.png") - png(tmp_path / "volume.png")).max()
    assert d <= EXPORT_TOL, f"biclouds differs from Blender's render by {d:.4f}"


def test_voxel_data_frames_and_image_sequence(tmp_path):
    """BI's Voxel Data settings beyond the file: a .bvox follows the scene's
    frame (Still Frame Only holds one), an Image Sequence's slices stack
    along Z in frame order, and a missing slice is a warning naming the
    texture, the field and the file (tests/blender/voxel_texture_sources.py)."""
    rc, out = R.script("voxel_texture_sources.py", tmp_path, tmp_path)
    assert "ADDON_TEST OK" in out, out[-3000:]
    assert len(re.findall(r"^VOXEL_SOURCES slice \d", out, re.M)) == 3


def test_mesh_to_volume_renders_through_saved_grids(tmp_path):
    """Mesh to Volume (grids in memory) renders: its evaluated grids go to
    the library as OpenVDB; the cube's projection gets the medium, the rest
    stays empty; the exported scene file (grids beside it) renders the same
    in the CLI."""
    rc, out = R.script("voxel_mesh_to_volume.py", tmp_path, tmp_path)
    assert "ADDON_TEST OK" in out, out[-3000:]
    a = png(tmp_path / "m2v.png")[..., 3]
    assert a.max() > 0.5 and a.min() == 0.0, (a.max(), a.min())
    p = subprocess.run([relib.BICLOUDS, "-b", str(tmp_path / "m2v.json"), "-o",
                        str(tmp_path / "cli_"), "-F", "PNG"], capture_output=True, text=True,
                       timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    d = np.abs(png(tmp_path / "cli_0001.png") - png(tmp_path / "m2v.png")).max()
    assert d <= EXPORT_TOL, f"biclouds differs from Blender's render by {d:.4f}"
