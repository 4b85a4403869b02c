# SPDX-License-Identifier: GPL-2.0-or-later
"""The foundation's C test programs (face lists, OSA, clouds, the batch exp), in
release and, when built, under AddressSanitizer + UBSan."""
import os
import re
import subprocess

import pytest

import relib

PROGRAMS = ["test_facelist", "test_osa", "test_clouds", "test_math_exp", "test_cloud_cell",
            "test_task_pool"]
VARIANTS = [v for v in ("release", "asan")
            if os.path.exists(os.path.join(relib.ROOT, "build", v, "bin", "test_osa"))]


@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize("program", PROGRAMS)
def test_c_program(program, variant):
    exe = os.path.join(relib.ROOT, "build", variant, "bin", program)
    p = subprocess.run([exe], capture_output=True, text=True, timeout=300)
    m = re.search(r"(\d+) passed, (\d+) failed", p.stdout)
    assert m, f"no summary line\n{p.stdout}\n{p.stderr}"
    assert p.returncode == 0 and m.group(2) == "0", p.stdout + p.stderr
    assert int(m.group(1)) > 10
