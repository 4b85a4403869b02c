# SPDX-License-Identifier: GPL-2.0-or-later
"""docs/scene_format.md is generated from the field tables and must be current."""
import os
import subprocess
import sys

import relib


def test_scene_format_doc_is_current():
    p = subprocess.run([sys.executable, os.path.join(relib.ROOT, "tools", "gen_scene_doc"), "--check"],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stdout + p.stderr
