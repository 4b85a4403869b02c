# SPDX-License-Identifier: GPL-2.0-or-later
"""Screenshot of the Material tab on a Cloud material, in a real Blender
window under Xvfb with Mesa's software GL.  Set BI_CLOUDS_UPDATE_DOCS=1 to
refresh docs/material_panel.png with the picture."""
import os
import re
import shutil
import subprocess
import sys

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "blender"))
import addon_runner as R  # noqa: E402


@pytest.mark.skipif(shutil.which("xvfb-run") is None or shutil.which(R.BLENDER) is None,
                    reason="needs xvfb-run and blender")
def test_material_panel_screenshot(tmp_path):
    blend = tmp_path / "empty.blend"  # opening a file skips the splash screen
    R.run(["-b", "--factory-startup", "--python-expr",
           f"import bpy; bpy.ops.wm.save_as_mainfile(filepath={str(blend)!r})"], tmp_path)
    shot = tmp_path / "material_panel.png"
    cmd = ["xvfb-run", "-a", "-s", "-screen 0 1280x800x24", R.BLENDER, "--factory-startup",
           "--addons", "bi_clouds", str(blend), "--python",
           os.path.join(R.BLENDER_DIR, "addon_screenshot.py"), "--", str(shot)]
    p = subprocess.run(cmd, env=R.blender_env(tmp_path), stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True, timeout=180)
    assert f"SCREENSHOT {shot} True" in p.stdout, p.stdout[-3000:]
    info = subprocess.run(["oiiotool", "--info", "-v", "--stats", str(shot)],
                          stdout=subprocess.PIPE, text=True, check=True).stdout
    w, h = map(int, re.search(r"(\d+) x\s+(\d+)", info).groups())
    assert w >= 800 and h >= 500, info
    stddev = [float(v) for v in re.search(r"Stats StdDev: (.*?) \(", info).group(1).split()]
    assert max(stddev) > 0.05, "screenshot is blank"
    if os.environ.get("BI_CLOUDS_UPDATE_DOCS"):
        shutil.copy(shot, os.path.join(R.REPO, "docs", "material_panel.png"))


@pytest.mark.skipif(shutil.which("xvfb-run") is None or shutil.which(R.BLENDER) is None,
                    reason="needs xvfb-run and blender")
def test_every_panel_draws(tmp_path):
    """Every add-on panel drawn without an exception in a real window: each
    material type, the texture panel with every texture type (and an empty
    slot), the lamp panels for every light type."""
    blend = tmp_path / "empty.blend"
    R.run(["-b", "--factory-startup", "--python-expr",
           f"import bpy; bpy.ops.wm.save_as_mainfile(filepath={str(blend)!r})"], tmp_path)
    cmd = ["xvfb-run", "-a", "-s", "-screen 0 1280x800x24", R.BLENDER, "--factory-startup",
           "--addons", "bi_clouds", str(blend), "--python",
           os.path.join(R.BLENDER_DIR, "addon_panels.py")]
    p = subprocess.run(cmd, env=R.blender_env(tmp_path), stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True, timeout=180)
    out = p.stdout
    assert "PANEL_ERROR" not in out and "Traceback" not in out, out[-3000:]
    counts = dict(kv.split("=") for kv in R.lines(out, "PANELS ")[0].split()[1:])
    ntypes = len(R.lines(out, "TEXTURE_TYPES ")[0].split()) - 1
    assert ntypes >= 11, out[-2000:]
    assert len(counts) == 8 and all(int(v) >= 1 for v in counts.values()), counts
    # the slot panel drew for each texture type and the empty slot
    assert int(counts["MATERIAL_PT_bi_clouds_textures.draw"]) >= ntypes + 1, counts
    assert int(counts["DATA_PT_bi_clouds_lamp.draw"]) >= 4, counts
