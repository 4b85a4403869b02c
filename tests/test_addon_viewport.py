# SPDX-License-Identifier: GPL-2.0-or-later
"""The interactive preview (issue 21) in a real Blender window under Xvfb:
the 3D view's Rendered shading with BI Clouds (source/addon/bi_clouds/
preview.py) beside Cycles' on the same scene in the same run, and the
Material tab's preview icons rendered by BI Clouds.  Times are printed and
compared as ratios only (the machine is shared); docs/benchmarks.md keeps
the figures.  tests/blender/addon_viewport.py and addon_material_preview.py
are the Blender side.  BI_CLOUDS_UPDATE_DOCS=1 refreshes docs/viewport_*.png."""
import os
import re
import shutil
import subprocess
import sys

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "blender"))
import addon_runner as R  # noqa: E402

DEMOS = os.path.join(R.REPO, "demos")
# The UI timer may tick this much slower during BI Clouds' refinement than
# during Cycles' (both redraw the view with software GL, which is most of
# the main thread's time): noise of the shared machine.
TICK_NOISE = 1.5
DOC_WIDTH = 480
PREVIEW_LINE = "BI_CLOUDS: preview rendered "  # engine.py's line of a preview render  # the docs' screenshots are scaled to this width

needs_x = pytest.mark.skipif(shutil.which("xvfb-run") is None or shutil.which(R.BLENDER) is None,
                             reason="needs xvfb-run and blender")


def gui(tmp, blend, script, *script_args, timeout=300):
    cmd = ["xvfb-run", "-a", "-s", "-screen 0 1280x800x24", R.BLENDER, "--factory-startup",
           "--addons", "bi_clouds", str(blend), "--python",
           os.path.join(R.BLENDER_DIR, script), "--"] + [str(a) for a in script_args]
    p = subprocess.run(cmd, env=R.blender_env(tmp), stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True, timeout=timeout, cwd=str(tmp))
    out = p.stdout
    assert "Traceback" not in out and "BI_CLOUDS error" not in out, out[-3000:]
    return out


def values(out, prefix):
    lines = R.lines(out, prefix)
    assert lines, f"no {prefix!r} line:\n{out[-3000:]}"
    return lines[0][len(prefix):].split()


def tick_gaps(ticks, end):
    """Intervals of the UI timer's ticks up to `end` (seconds after the change)."""
    t = [0.0] + [v for v in ticks if v <= end]
    return [b - a for a, b in zip(t, t[1:])] or [end]


def screenshot_spread(path):
    info = subprocess.run(["oiiotool", "--info", "-v", "--stats", str(path)],
                          stdout=subprocess.PIPE, text=True, check=True).stdout
    return max(float(v) for v in re.search(r"Stats StdDev: (.*?) \(", info).group(1).split())


@needs_x
def test_viewport_refines_beside_cycles(tmp_path):
    """A change of the Cloud material (shadows off, demo_smoke): BI Clouds
    draws a coarse image, then refines to the full one; the UI timer ticks
    during the refinement no worse than during Cycles' (16 samples)."""
    blend = os.path.join(DEMOS, "demo_smoke.blend")
    res = {}
    for engine in ("BI_CLOUDS", "CYCLES"):
        shot = tmp_path / f"viewport_{engine}.png"
        out = gui(tmp_path, blend, "addon_viewport.py", "change", engine, shot)
        assert f"VP_SHOT {shot} True" in out, out[-3000:]
        draws = [float(v) for v in values(out, "VP_DRAWS ")]
        ticks = [float(v) for v in values(out, "VP_TICKS ")]
        log = [tuple(float(x) for x in v.split(":")) for v in R.lines(out, "VP_LOG ")[0].split()[1:]]
        res[engine] = {"draws": draws, "ticks": ticks, "log": log, "shot": shot}
    bi, cy = res["BI_CLOUDS"], res["CYCLES"]
    log = bi["log"]
    assert log and log[-1][2] == 1, f"no full image drawn: {log}"
    first, full = log[0][0], log[-1][0]
    assert log[0][1] > 1 and first < full, f"no coarse image before the full one: {log}"
    cy_full = cy["draws"][-1]  # Cycles draws until its last sample
    bi_gaps, cy_gaps = tick_gaps(bi["ticks"], full), tick_gaps(cy["ticks"], cy_full)
    bi_mean, cy_mean = sum(bi_gaps) / len(bi_gaps), sum(cy_gaps) / len(cy_gaps)
    print(f"\nBI Clouds viewport: first image 1/{int(log[0][1])} at {first:.3f} s, full at "
          f"{full:.3f} s ({len(log)} images); UI tick mean {bi_mean:.3f} s, max "
          f"{max(bi_gaps):.3f} s")
    print(f"Cycles viewport: first draw at {cy['draws'][0]:.3f} s, last (16 samples) at "
          f"{cy_full:.3f} s ({len(cy['draws'])} draws); UI tick mean {cy_mean:.3f} s, max "
          f"{max(cy_gaps):.3f} s")
    print(f"ratios BI / Cycles: full {full / cy_full:.2f}, tick mean {bi_mean / cy_mean:.2f}, "
          f"tick max {max(bi_gaps) / max(cy_gaps):.2f}")
    assert bi_mean <= TICK_NOISE * cy_mean, (bi_gaps, cy_gaps)
    assert screenshot_spread(bi["shot"]) > 0.05, "the rendered viewport is blank"


@needs_x
@pytest.mark.parametrize("demo", ["demo_clouds", "demo_smoke", "demo_smoke_control", "demo_dust"])
def test_viewport_demo_screenshot(tmp_path, demo):
    """Each demo through its camera in Rendered shading: the last image is
    drawn and the view is not blank."""
    shot = tmp_path / f"viewport_{demo}.png"
    out = gui(tmp_path, os.path.join(DEMOS, f"{demo}.blend"), "addon_viewport.py", "shot",
              "BI_CLOUDS", shot)
    assert f"VP_SHOT {shot} True" in out, out[-3000:]
    assert screenshot_spread(shot) > 0.05, "the rendered viewport is blank"
    if os.environ.get("BI_CLOUDS_UPDATE_DOCS"):
        subprocess.run(["oiiotool", str(shot), "--resize", f"{DOC_WIDTH}x0", "-o",
                        os.path.join(R.REPO, "docs", f"viewport_{demo}.png")], check=True)


@needs_x
def test_material_preview_icons(tmp_path):
    """The Material tab's icons of a Cloud and of a surface material are
    rendered by BI Clouds, the cloud one soft (a smaller spread of grey
    levels than the surface ball's hard outline), both brighter at the
    centre (the ball) than at the corners (the preview's world)."""
    out = gui(tmp_path, os.path.join(DEMOS, "demo_smoke.blend"), "addon_material_preview.py")
    assert "PREVIEW_DONE" in out, out[-3000:]
    icons = {}
    for line in R.lines(out, "PREVIEW_ICON "):
        name, mtype, w, h, mean, std, centre, corner = line.split()[1:]
        icons[mtype] = (int(w), int(h), float(std), float(centre), float(corner))
    rendered = R.lines(out, PREVIEW_LINE)
    assert len(rendered) >= 2, out[-3000:]
    for mtype in ("CLOUD", "NORMAL"):
        w, h, std, centre, corner = icons[mtype]
        assert f"{PREVIEW_LINE}{w}x{h} " in out, (mtype, out[-2000:])
        assert centre > corner + 0.05, (mtype, icons)
    assert icons["CLOUD"][2] < icons["NORMAL"][2], icons


def test_view_camera_matches_projection(tmp_path):
    """The viewport's projection mapped to the library's camera fields
    (preview.view_camera): points land where the projection puts them, to a
    thirtieth of a pixel of a 300 px wide view (float32 world points up to
    100 units away)."""
    if shutil.which(R.BLENDER) is None:
        pytest.skip("needs blender")
    _, out = R.script("addon_view_camera.py", tmp_path)
    cases = {l.split()[1]: float(l.split()[2]) for l in R.lines(out, "VIEW_CAMERA ")}
    assert set(cases) == {"persp", "persp_offcentre", "ortho"}, out[-2000:]
    assert all(err < 0.03 / 300 for err in cases.values()), cases
