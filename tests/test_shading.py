# SPDX-License-Identifier: GPL-2.0-or-later
"""BI shading, lamps, QMC and ray shadows: the C test programs
(tests/c/test_shade_*.c, test_qmc.c) check shaders, lamps and QMC against
closed forms and shadows on small scenes; this file runs them."""

import os
import subprocess

import pytest

import relib

PROGRAMS = ["test_shade_shaders", "test_shade_lamps", "test_qmc", "test_shade_shadow",
            "test_shade_halo", "test_shade_surface"]


@pytest.mark.parametrize("name", PROGRAMS)
def test_c_program(name):
    exe = os.path.join(relib.BIN, name)
    assert os.path.exists(exe), f"{exe} missing: build first (scons -Q -j2)"
    p = subprocess.run([exe], capture_output=True, text=True, timeout=300)
    print(p.stdout)
    assert p.returncode == 0, p.stdout + p.stderr
