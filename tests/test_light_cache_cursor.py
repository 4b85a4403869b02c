# SPDX-License-Identifier: GPL-2.0-or-later
"""The light cache's lookup cursor changes no bit (tests/c/test_light_cache_cursor.c:
lookups along rays through hand-made sun maps, with a cursor and without, compared
bit for bit), in release and, when built, under AddressSanitizer + UBSan."""
import os
import re
import subprocess

import pytest

import relib

PROGRAM = "test_light_cache_cursor"
VARIANTS = [v for v in ("release", "asan")
            if os.path.exists(os.path.join(relib.ROOT, "build", v, "bin", PROGRAM))]


@pytest.mark.parametrize("variant", VARIANTS)
def test_cursor_same_bits(variant):
    exe = os.path.join(relib.ROOT, "build", variant, "bin", PROGRAM)
    p = subprocess.run([exe], capture_output=True, text=True, timeout=300)
    m = re.search(r"(\d+) passed, (\d+) failed", p.stdout)
    assert m, f"no summary line\n{p.stdout}\n{p.stderr}"
    assert p.returncode == 0 and m.group(2) == "0", p.stdout + p.stderr
    assert int(m.group(1)) == 6  # two S layouts x (rays, two maps, NaN)


def test_release_built():
    assert "release" in VARIANTS, "build the release variant (tools/build) first"
