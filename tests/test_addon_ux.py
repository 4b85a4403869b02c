# SPDX-License-Identifier: GPL-2.0-or-later
"""A new user's first hour (issue 17 items 1, 3, 5): the factory cube gives a
cloud on the first try (lamp Watts converted to BI energy, the Cloud button
setting the material up), every Cloud setting is in its panel, the panels'
layout, and warnings for the volume data Blender users have that BI Clouds
does not render.  Scripts in tests/blender/addon_{first_cloud,lamp_energy,
unsupported,layout}.py (background) and addon_walkthrough.py (a real window
under Xvfb; its screenshots are docs/walkthrough_*.png)."""
import json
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


def test_lamp_watts_converted_to_bi_energy(tmp_path):
    rc, out = R.script("addon_lamp_energy.py", tmp_path)
    assert "ADDON_TEST OK" in out, out[-3000:]
    assert len(R.lines(out, "LAMP ")) == 7


def test_factory_cube_cloud_on_first_try(tmp_path):
    """Factory scene (1000 W lamp, Filmic), engine chosen, the Cloud button:
    a cloud neither black nor clipped, with the texture's structure."""
    rc, out = R.script("addon_first_cloud.py", tmp_path, tmp_path)
    assert "ADDON_TEST OK" in out, out[-3000:]
    got = {l.split()[1]: json.loads(l.split(" ", 2)[2]) for l in R.lines(out, "FIRST ")}
    first, flat, old = got["first"], got["flat"], got["bi1000"]
    assert first["pixels"] > 0.1 * first["of"], first       # the cube is seen
    assert first["mean"] > first["background"] + 0.2, first  # not black
    assert first["clipped"] < 0.01, first                    # not clipped
    # the texture gives the density: far more fine structure than the same
    # cloud at Alpha 1 (where the texture changes nothing: a flat box)
    assert first["detail"] > 2.0 * flat["detail"], (first, flat)
    # and the check sees the old behaviour (energy 1000 passed as is) as clipped
    assert old["clipped"] > 0.5, old
    # Standard (BI's look) clips the factory lamp's lit side; 300 W does not
    # (docs/addon.md, step 8)
    assert got["standard"]["clipped"] > 0.1, got["standard"]
    assert got["standard300"]["clipped"] < 0.01, got["standard300"]
    # Alpha 1 with an Alpha texture warns at render, naming the material
    assert any('material "Material": Alpha is 1' in l
               for l in R.lines(out, "BI_CLOUDS warning: ")), out[-3000:]
    assert len(R.lines(out, R.ENGINE_LINE)) == 5


def test_unsupported_volumes_warn(tmp_path):
    rc, out = R.script("addon_unsupported.py", tmp_path, tmp_path)
    assert "ADDON_TEST OK" in out, out[-3000:]
    plain, unsupported = out.split("CASE unsupported")
    assert "CASE plain" in plain and R.ENGINE_LINE in plain
    assert not R.lines(plain.split("CASE plain")[1], "BI_CLOUDS warning: "), plain[-2000:]
    warns = R.lines(unsupported, "BI_CLOUDS warning: ")
    assert R.ENGINE_LINE in unsupported
    # issue 19: both are rendered now when their voxels can be read; here they cannot
    for words in (('object "Fog Volume"', 'Volume "FogData" has no file', "not rendered"),
                  ('object "Smoke Domain"', 'fluid domain (modifier "Fluid") is not baked '
                   "at frame 1", "not rendered"),
                  ('scene "Scene"', "Motion Blur")):
        assert [w for w in warns if all(x in w for x in words)], (words, warns)
    assert len(warns) == 3, warns


def test_panel_layout(tmp_path):
    """Every Cloud setting (docs/clouds.md's table) has its field in the Cloud
    panel; the Pipeline and Shadows toggles sit in one row under their label;
    no column heading outside a split layout."""
    rc, out = R.script("addon_layout.py", tmp_path,
                       os.path.join(R.REPO, "docs", "clouds.md"))
    assert "ADDON_TEST OK" in out, out[-3000:]


@pytest.mark.skipif(shutil.which("xvfb-run") is None, reason="needs xvfb-run")
def test_walkthrough_in_a_window(tmp_path):
    """docs/addon.md's ten steps from the factory cube, clicked through
    operators in a real window under Xvfb: a screenshot per step that shows
    a panel, the final render a cloud.  BI_CLOUDS_UPDATE_DOCS=1 copies the
    pictures to docs/walkthrough_*.png."""
    blend = tmp_path / "factory.blend"  # opening a file skips the splash screen
    R.run(["-b", "--factory-startup", "--python-expr",
           f"import bpy; bpy.ops.wm.save_as_mainfile(filepath={str(blend)!r})"], tmp_path)
    shots = tmp_path / "shots"
    shots.mkdir()
    cmd = ["xvfb-run", "-a", "-s", "-screen 0 1280x800x24", R.BLENDER, "--factory-startup",
           "--addons", "bi_clouds", str(blend), "--python",
           os.path.join(R.BLENDER_DIR, "addon_walkthrough.py"), "--", str(shots)]
    p = subprocess.run(cmd, env=R.blender_env(tmp_path), stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True, timeout=300)
    out = p.stdout
    assert "WALKTHROUGH DONE" in out and "Traceback" not in out, out[-4000:]
    names = [l.split()[1] for l in R.lines(out, "SHOT ")]
    assert len(names) >= 6, out[-3000:]
    for name in names:
        f = shots / f"walkthrough_{name}.png"
        info = subprocess.run(["oiiotool", "--info", "-v", "--stats", str(f)],
                              stdout=subprocess.PIPE, text=True, check=True).stdout
        w, h = map(int, re.search(r"(\d+) x\s+(\d+)", info).groups())
        assert w >= 300 and h >= 200, (name, info)
        stddev = [float(v) for v in re.search(r"Stats StdDev: (.*?) \(", info).group(1).split()]
        assert max(stddev) > 0.05, f"{name} is blank"
        assert os.path.getsize(f) < 200_000, f"{name} is not small"
    assert len(R.lines(out, R.ENGINE_LINE)) == 1, out[-3000:]
    render = json.loads(R.lines(out, "RENDER ")[0].split(" ", 1)[1])
    assert render["clipped"] < 0.01 and render["detail"] > 0.003, render
    if os.environ.get("BI_CLOUDS_UPDATE_DOCS"):
        for name in names:
            shutil.copy(shots / f"walkthrough_{name}.png",
                        os.path.join(R.REPO, "docs", f"walkthrough_{name}.png"))
