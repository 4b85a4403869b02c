# SPDX-License-Identifier: GPL-2.0-or-later
"""tools/install_addon: links the add-on into BLENDER_USER_SCRIPTS/addons,
enables it in the saved preferences (BLENDER_USER_CONFIG), is idempotent,
and afterwards a plain `blender -b file.blend -f 1` renders with BI Clouds."""
import os
import shutil
import subprocess
import sys

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "blender"))
import addon_runner as R  # noqa: E402

TOOL = os.path.join(R.REPO, "tools", "install_addon")


@pytest.mark.skipif(shutil.which(R.BLENDER) is None, reason="blender not installed")
def test_install_then_plain_render(tmp_path):
    env = dict(os.environ)
    env.pop("BI_CLOUDS_LIB", None)
    env["BLENDER_USER_SCRIPTS"] = str(tmp_path / "scripts")
    env["BLENDER_USER_CONFIG"] = str(tmp_path / "config")
    for _ in range(2):  # idempotent
        p = subprocess.run([TOOL], env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                           text=True, timeout=120)
        assert p.returncode == 0, p.stdout[-2000:]
        assert "BI_CLOUDS install: linked" in p.stdout
    link = tmp_path / "scripts" / "addons" / "bi_clouds"
    assert link.is_symlink() and os.path.realpath(link) == os.path.realpath(R.ADDON)
    assert (tmp_path / "config" / "userpref.blend").exists()
    blend = tmp_path / "scene.blend"
    # Saved by a session using the installed preferences (no --addons).
    p = subprocess.run([R.BLENDER, "-b", "--python-exit-code", "1", "--python-expr",
                        "import bpy; s=bpy.context.scene; s.render.engine='BI_CLOUDS'; "
                        "s.render.resolution_x=32; s.render.resolution_y=24; "
                        f"bpy.ops.wm.save_as_mainfile(filepath={str(blend)!r})"],
                       env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                       timeout=120)
    assert p.returncode == 0, p.stdout[-2000:]
    p = subprocess.run([R.BLENDER, "-b", str(blend), "-o", str(tmp_path / "out_#"), "-f", "1"],
                       env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                       timeout=120)
    assert p.returncode == 0, p.stdout[-2000:]
    assert R.lines(p.stdout, "BI_CLOUDS: rendered 32x24 in "), p.stdout[-2000:]
    assert (tmp_path / "out_1.png").exists()
    p = subprocess.run([TOOL, "--remove"], env=env, stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True, timeout=120)
    assert p.returncode == 0 and not link.exists(), p.stdout[-2000:]
