# SPDX-License-Identifier: GPL-2.0-or-later
"""Conservative Alpha bounds of the texture stack (issue 8): the C program
tests/c/test_texture_bounds.c checks tex_stack_alpha_bounds against
tex_stack_eval on random stacks, boxes and points, and the bounds' tightness;
run in release and, when built, under AddressSanitizer + UBSan."""
import os
import re
import subprocess

import pytest

import relib

PROGRAM = "test_texture_bounds"
VARIANTS = [v for v in ("release", "asan")
            if os.path.exists(os.path.join(relib.ROOT, "build", v, "bin", PROGRAM))]


@pytest.mark.parametrize("variant", VARIANTS)
def test_texture_bounds(variant):
    exe = os.path.join(relib.ROOT, "build", variant, "bin", PROGRAM)
    p = subprocess.run([exe], capture_output=True, text=True, timeout=600)
    print(p.stdout)
    m = re.search(r"(\d+) passed, (\d+) failed", p.stdout)
    assert m, f"no summary line\n{p.stdout}\n{p.stderr}"
    assert p.returncode == 0 and m.group(2) == "0", p.stdout + p.stderr
    assert int(m.group(1)) > 1000
    # the soundness summary: no evaluated alpha outside its bounds, none
    # nonzero where the upper bound is 0
    m = re.search(r"\((\d+) NaN skipped\): (\d+) outside, (\d+) nonzero under hi == 0",
                  p.stdout)
    assert m and m.group(2) == "0" and m.group(3) == "0", p.stdout
    assert re.search(r"smoke control: \d+ of \d+ cells .* provably empty", p.stdout), p.stdout
