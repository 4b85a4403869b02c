# SPDX-License-Identifier: GPL-2.0-or-later
"""biclouds_bench_rays prints what docs/benchmarks.md quotes: primary and
face-list rays per second, and face lists of a camera grid one by one against
packets of 16, which must find the same crossings."""
import os
import re
import subprocess

import relib

NUM = r"([0-9]+(?:\.[0-9]+)?)"


def test_bench_rays_packets_find_the_same_crossings():
    exe = os.path.join(relib.BIN, "biclouds_bench_rays")
    p = subprocess.run([exe, "0.01", "20000"], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stdout + p.stderr
    assert re.search(r"^scene: \d+ triangles", p.stdout, re.M), p.stdout
    grid = re.findall(r"^threads (\d+): camera grid (\d+)x\2, face-list one by one " + NUM +
                      r" Mrays/s \(" + NUM + r" crossings/ray\) \| in packets of 16 " + NUM +
                      r" Mrays/s \(" + NUM + r" crossings/ray\) \| packets / one by one " + NUM +
                      r" \(median of 5 pairs\)$", p.stdout, re.M)
    assert len(grid) == 2, p.stdout
    for threads, side, single, cs, packed, cp, ratio in grid:
        assert int(side) == 141
        assert float(cs) == float(cp) > 1.0  # the same face lists, through the spheres
        assert float(single) > 0 and float(packed) > 0 and float(ratio) > 0
