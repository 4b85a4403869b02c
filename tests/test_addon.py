# SPDX-License-Identifier: GPL-2.0-or-later
"""The bi_clouds add-on inside Blender 3.4.1: registration, defaults, export
against Blender's data, renders per material type, passes, error paths.
Each test runs `blender -b --factory-startup --addons bi_clouds` with the
add-on linked into a temporary BLENDER_USER_SCRIPTS folder."""
import os
import re
import shutil
import subprocess
import sys

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "blender"))
import addon_runner as R  # noqa: E402

pytestmark = [
    pytest.mark.skipif(shutil.which(R.BLENDER) is None, reason="blender not installed"),
    pytest.mark.skipif(not os.path.exists(R.LIB), reason="library not built (scons -Q -j2)"),
]


def stats(out):
    """Counters of each 'BI_CLOUDS stats:' line, as dicts."""
    res = []
    for line in R.lines(out, "BI_CLOUDS stats: "):
        d = {}
        for part in line[len("BI_CLOUDS stats: "):].split(", "):
            k, v = part.rsplit(" ", 1) if not part.endswith(" s") else (
                part[:-2].rsplit(" ", 1))
            d[k] = float(v)
        res.append(d)
    return res


def test_registration_and_defaults(tmp_path):
    rc, out = R.script("addon_registration.py", tmp_path)
    assert "ADDON_TEST OK" in out


def test_export_matches_blender(tmp_path):
    rc, out = R.script("addon_export.py", tmp_path)
    assert "ADDON_TEST OK" in out
    assert len(re.findall(r"camera .*: projection error", out)) == 4


@pytest.fixture(scope="module")
def type_renders(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("types")
    rc, out = R.script("addon_render.py", tmp, "types", tmp)
    return out


def test_engine_line_in_every_render(type_renders):
    out = type_renders
    assert len(R.lines(out, R.ENGINE_LINE)) == 3, out[-3000:]
    assert all(re.fullmatch(r"BI_CLOUDS: rendered 40x30 in [0-9.]+ s", l)
               for l in R.lines(out, R.ENGINE_LINE))
    assert len(stats(out)) == 3
    assert "Rendering" not in out.replace("BI Clouds: rendering", "")  # no EEVEE samples


@pytest.mark.parametrize("index,mtype,counters", [
    (0, "NORMAL", ("surface_shades",)),
    (1, "HALO", ("halo_shades",)),
    (2, "CLOUD", ("cloud_segments", "volume_samples", "lit_samples", "shadow_rays",
                  "shadow_march_samples", "texture_evals"))])
def test_render_per_material_type(type_renders, index, mtype, counters):
    """The cube as each material type, over a transparent sky (Premul): the
    type's counters are nonzero, the centre shows the object (not the sky)
    and its alpha is positive where the corner's is 0."""
    st = stats(type_renders)[index]
    assert st["camera_samples"] == 40 * 30
    for counter in counters:
        assert st[counter] > 0, (counter, st)
    m = re.search(rf"PIXELS {mtype} centre ([0-9.]+) corner ([0-9.]+) alpha ([0-9.]+) "
                  r"corner_alpha ([0-9.]+)", type_renders)
    centre, corner, alpha, corner_alpha = map(float, m.groups())
    assert centre > corner and alpha > 0.0 and corner_alpha == 0.0, m.group(0)


def test_light_cache_switch(tmp_path):
    """Render > BI Clouds > Light Cache: off, cloud samples march shadow rays;
    on, they look the grid up instead (the library's counters)."""
    rc, out = R.script("addon_render.py", tmp_path, "light_cache", tmp_path)
    off, on = stats(out)
    assert off["light_cache_nodes"] == 0 and off["light_cache_lookups"] == 0, off
    assert on["light_cache_nodes"] > 0 and on["light_cache_lookups"] > 0, on
    assert on["shadow_march_samples"] < off["shadow_march_samples"], (off, on)


def test_tiles_handed_over_live_with_progress(tmp_path):
    """40x30 with 16x16 tiles: six tile results covering the image once, the
    progress rising to 1, and the same picture as one 40x30 tile."""
    rc, out = R.script("addon_render.py", tmp_path, "tiles", tmp_path)
    assert len(R.lines(out, R.ENGINE_LINE)) == 2, out[-3000:]
    assert stats(out)[1]["tiles"] == 6
    rects = [tuple(map(int, r.split(","))) for r in R.lines(out, "TILES")[0].split()[1:]]
    assert len(rects) == 6, rects
    covered = [[0] * 40 for _ in range(30)]
    for x, y, w, h in rects:
        for yy in range(y, y + h):
            for xx in range(x, x + w):
                covered[yy][xx] += 1
    assert all(c == 1 for row in covered for c in row), rects
    fr = [float(v) for v in R.lines(out, "PROGRESS")[0].split()[1:]]
    assert fr and fr == sorted(fr) and abs(fr[-1] - 1.0) < 1e-6 and fr[0] < 1.0, fr
    assert float(R.lines(out, "TILED_VS_ONE max")[0].split()[-1]) == 0.0


def channel_stats(path):
    """{channel: (min, max)} of an image, from oiiotool --stats."""
    info = subprocess.run(["oiiotool", "--info", "-v", "--stats", str(path)],
                          stdout=subprocess.PIPE, text=True, check=True).stdout
    chans = re.search(r"channel list: (.*)", info).group(1).split(", ")
    lo = [float(v) for v in re.search(r"Stats Min: (.*?) \(", info).group(1).split()]
    hi = [float(v) for v in re.search(r"Stats Max: (.*?) \(", info).group(1).split()]
    return {c: (a, b) for c, a, b in zip(chans, lo, hi)}


def test_multilayer_exr_passes(tmp_path):
    rc, out = R.script("addon_render.py", tmp_path, "exr", tmp_path)
    assert R.lines(out, R.ENGINE_LINE)
    info = subprocess.run(["oiiotool", "--info", "-v", str(tmp_path / "passes.exr")],
                          stdout=subprocess.PIPE, text=True, check=True).stdout
    chans = re.search(r"channel list: (.*)", info).group(1).split(", ")
    for c in ("Combined.R", "Combined.G", "Combined.B", "Combined.A", "Depth.Z"):
        assert f"ViewLayer.{c}" in chans, chans
    single = subprocess.run(["oiiotool", "--info", "-v", str(tmp_path / "single.exr")],
                            stdout=subprocess.PIPE, text=True, check=True).stdout
    assert re.search(r"channel list: R, G, B, A, Z\b", single), single
    assert (tmp_path / "plain.png").stat().st_size > 0
    extra = R.lines(out, "EXTRA_PASSES")[0].split(" ", 1)[1]
    # the library lists the Cloud and Shadow passes (RE_render.h) and each
    # of its passes reaches the file
    assert {"Cloud:RGBA", "Shadow:RGB"} <= set(extra.split(";")), extra
    for item in extra.split(";"):
        name, letters = item.split(":")
        for ch in letters:
            assert f"ViewLayer.{name}.{ch}" in chans, (item, chans)
    st = channel_stats(tmp_path / "passes.exr")
    # the cloud cube covers part of the image: Cloud alpha 0 (sky, plane) .. > 0.5
    assert st["ViewLayer.Cloud.A"][0] == 0.0 and st["ViewLayer.Cloud.A"][1] > 0.5, st
    # its shadow on the plane: some light fraction well below 1, the rest 1
    assert st["ViewLayer.Shadow.R"][0] < 0.5 and st["ViewLayer.Shadow.R"][1] == 1.0, st


def _cases(out):
    cases, cur = {}, None
    for line in out.splitlines():
        if line.startswith("CASE "):
            cur = line[5:].strip()
            cases[cur] = []
        elif cur:
            cases[cur].append(line)
    return {k: "\n".join(v) for k, v in cases.items()}


def test_error_paths_reported_without_crash(tmp_path):
    # Blender ends with status 1 after a render reported an error: not a crash.
    rc, out = R.script("addon_errors.py", tmp_path, tmp_path, check=False)
    assert rc in (0, 1) and "ADDON_TEST OK" in out, out[-3000:]
    c = _cases(out)
    build = "scons -Q -j2"
    assert "BI_CLOUDS error: BI Clouds render library not found" in c["missing_lib"]
    assert build in c["missing_lib"] and "BI_CLOUDS_LIB" in c["missing_lib"]
    assert "lacks RE_scene_new" in c["not_biclouds"] and build in c["not_biclouds"]
    assert "expects 9.9.9" in c["stale"] and build in c["stale"]
    assert 'warning: material "Slotty" texture slot 1 has no texture' in c["empty_slot"]
    assert R.ENGINE_LINE in c["empty_slot"]
    assert 'warning: object "Cube" has zero scale' in c["zero_scale"]
    assert R.ENGINE_LINE in c["zero_scale"]
    assert re.search(r'BI_CLOUDS error: object "Cube".*not finite', c["nan"])
    assert re.search(r"BI_CLOUDS error: material \"Bad\", setting 'samp_step'", c["bad_value"])
    assert ('warning: material "Bad" texture slot 1: UV coordinates are not defined '
            'inside a cloud' in c["cloud_uv"]) and R.ENGINE_LINE in c["cloud_uv"]
    for k in ("missing_lib", "not_biclouds", "stale", "nan", "bad_value"):
        assert "OPERATOR" in c[k] and R.ENGINE_LINE not in c[k], k


def test_missing_library_command_line_exr(tmp_path):
    """`blender -b file -F OPEN_EXR -f 1` with no library: reported, the result
    still begun and ended, and Blender ends with its render-failed status 1
    (no signal, no segfault)."""
    blend = tmp_path / "scene.blend"
    R.run(["-b", "--factory-startup", "--addons", "bi_clouds", "--python-expr",
           "import bpy; s=bpy.context.scene; s.render.engine='BI_CLOUDS'; "
           "s.render.resolution_x=32; s.render.resolution_y=24; "
           f"bpy.ops.wm.save_as_mainfile(filepath={str(blend)!r})"], tmp_path)
    rc, out = R.run(["-b", "--factory-startup", "--addons", "bi_clouds", str(blend),
                     "-o", str(tmp_path / "out_#"), "-F", "OPEN_EXR", "-f", "1"], tmp_path,
                    env_extra={"BI_CLOUDS_LIB": str(tmp_path / "nope.so")}, check=False)
    assert rc == 1, out[-3000:]
    assert "BI_CLOUDS error: BI Clouds render library not found" in out
    assert "not available" not in out  # the add-on was enabled before the file loaded
    assert "Segmentation" not in out


@pytest.mark.parametrize("mode,stage", [("tiles", "BI Clouds: rendering"),
                                        ("cache", "BI Clouds: preparing"),
                                        ("slowcloud", "BI Clouds: rendering")])
def test_cancel_stops_within_half_a_second(tmp_path, mode, stage):
    """SIGINT is Blender's Esc in background mode (test_break); the engine
    polls it through the library's cancel callback, in the tiles and while
    the light cache is built (RE_render_new with a cancel callback)."""
    import signal
    import time
    size = "800" if mode == "tiles" else "64"  # slowcloud: 64 x 64, one tile
    args = [R.BLENDER, "-b", "--factory-startup", "--addons", "bi_clouds",
            "--python-exit-code", "1", "--python",
            os.path.join(R.BLENDER_DIR, "addon_cancel.py"), "--", size, mode]
    p = subprocess.Popen(args, env=R.blender_env(tmp_path), stdout=subprocess.PIPE,
                         stderr=subprocess.STDOUT, text=True, bufsize=1, cwd=str(tmp_path))
    out, t_sig, t_done = [], None, None
    try:
        for line in p.stdout:
            out.append(line)
            if t_sig is None and stage in line:
                time.sleep(1.0)
                t_sig = time.perf_counter()
                p.send_signal(signal.SIGINT)
            if line.startswith("BI_CLOUDS: cancelled after"):
                t_done = time.perf_counter()
            if line.startswith(R.ENGINE_LINE):
                break
        p.wait(timeout=60)
    finally:
        if p.poll() is None:
            p.kill()
    text = "".join(out)
    assert t_sig is not None, text[-3000:]
    assert t_done is not None, "render was not cancelled:\n" + text[-3000:]
    print(f"cancel latency {t_done - t_sig:.3f} s")
    assert t_done - t_sig < 0.5, f"cancel took {t_done - t_sig:.3f} s"
    if mode != "cache":
        assert R.lines(text, "BI_CLOUDS stats: ")
    else:  # stopped before any tile: nothing rendered, nothing counted
        assert not R.lines(text, "BI_CLOUDS stats: ") and "BI_CLOUDS error" not in text


# Smallest per-pixel change between two frames of the animated Empty scene
# that counts as "the texture moved" (8-bit PNG steps are 1/255).
ANIM_MIN_DIFF = 0.05


def _make_blend(tmp, mode):
    path = tmp / f"{mode}.blend"
    R.script("addon_make_blend.py", tmp, mode, path)
    return path


def _render_anim(tmp, blend, out_prefix, env_extra=None):
    return ["-b", "--factory-startup", "--addons", "bi_clouds", str(blend),
            "-o", str(out_prefix), "-F", "PNG", "-a"]


def test_animation_moving_empty_gives_different_images(tmp_path):
    """Object mapping follows an animated Empty: the texture on the cube's
    faces moves, so frames 1-3 differ (by more than PNG rounding)."""
    import numpy as np
    from PIL import Image
    blend = _make_blend(tmp_path, "anim")
    rc, out = R.run(_render_anim(tmp_path, blend, tmp_path / "anim_###"), tmp_path)
    assert len(R.lines(out, R.ENGINE_LINE)) == 3, out[-3000:]
    st = stats(out)
    assert len(st) == 3 and all(s["texture_evals"] > 0 for s in st), st
    frames = [np.asarray(Image.open(tmp_path / f"anim_{f:03d}.png"), dtype=np.float32) / 255
              for f in (1, 2, 3)]
    # Measured: the Empty's 0.6 BU steps change cube pixels by 0.12-0.15;
    # a texture that stayed put would differ by 0.
    for a, b in ((0, 1), (1, 2), (0, 2)):
        d = np.abs(frames[a] - frames[b]).max()
        assert d > ANIM_MIN_DIFF, f"frames {a + 1} and {b + 1} differ by only {d:.4f}"


def test_light_cache_kept_across_frames(tmp_path):
    """With the light cache on, an animation where only the camera moves
    builds the cache once and reuses it for frames 2 and 3."""
    blend = _make_blend(tmp_path, "cache_anim")
    rc, out = R.run(_render_anim(tmp_path, blend, tmp_path / "cache_###"), tmp_path)
    st = stats(out)
    assert len(st) == 3, out[-3000:]
    assert [s["light_cache_reused"] for s in st] == [0, 1, 1], st
    # built once (nodes counts what was built), read on every frame
    assert [s["light_cache_nodes"] > 0 for s in st] == [True, False, False], st
    assert all(s["light_cache_lookups"] > 0 for s in st), st


def test_two_processes_share_frames_exactly_once(tmp_path):
    """Two concurrent `blender -b ... -a` with Placeholders and No Overwrite on
    one output folder render each frame once, between them."""
    blend = _make_blend(tmp_path, "farm")
    outdir = tmp_path / "frames"
    outdir.mkdir()
    args = [R.BLENDER] + _render_anim(tmp_path, blend, outdir / "f_###")
    env = R.blender_env(tmp_path)
    procs = []
    for k in range(2):
        procs.append(subprocess.Popen(args, env=env, stdout=subprocess.PIPE,
                                      stderr=subprocess.STDOUT, text=True, cwd=str(tmp_path)))
        # Let the first process claim frame 1 before the second starts looking.
        if k == 0:
            import time
            time.sleep(0.5)
    outs = [p.communicate(timeout=600)[0] for p in procs]
    assert all(p.returncode == 0 for p in procs), outs[0][-2000:] + outs[1][-2000:]
    rendered = [R.lines(o, R.ENGINE_LINE) for o in outs]
    print("frames per process:", [len(r) for r in rendered])
    assert sum(len(r) for r in rendered) == 6, outs
    assert all(len(r) > 0 for r in rendered), "one process rendered nothing"
    files = sorted(p.name for p in outdir.iterdir())
    assert files == [f"f_{f:03d}.png" for f in range(1, 7)], files
    assert all((outdir / f).stat().st_size > 0 for f in files), "placeholder left behind"


def test_export_benchmark_exports_every_triangle(tmp_path):
    """Benchmark (docs/benchmarks.md, "Add-on export"): prints the rate, which
    is a figure for the docs, not a pass mark (a shared machine's speed is
    not the exporter's); checks that all 2 M triangles went through."""
    rc, out = R.script("addon_bench_export.py", tmp_path)
    line = R.lines(out, "EXPORT_BENCH")[0]
    print(line)
    assert int(re.search(r"triangles (\d+)", line).group(1)) == 2000000, line
    assert float(re.search(r"rate (\d+)", line).group(1)) > 0, line


def test_viewport_export_rereads_only_what_changed(tmp_path):
    """The viewport's incremental export (export_cache.DataCache, issue 21):
    after a material setting or a move nothing is read from Blender again,
    after a mesh edit, a new modifier or new pixels only that datablock, and
    every cached export writes the same scene file as a fresh one."""
    rc, out = R.script("addon_export_cache.py", tmp_path, tmp_path)
    assert "ADDON_TEST OK" in out, out[-3000:]
    assert len(re.findall(r"^EXPORT_CACHE ", out, re.M)) == 6
