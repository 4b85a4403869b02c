# SPDX-License-Identifier: GPL-2.0-or-later
"""tools/pair_times: two builds side by side (here one build against itself and against
a build that renders differently)."""
import os
import re
import subprocess
import sys

import relib
import test_clouds as tc

TOOL = os.path.join(relib.ROOT, "tools", "pair_times")


def run(*args):
    return subprocess.run([sys.executable, TOOL] + list(args), capture_output=True, text=True,
                          timeout=300)


def scene_file():
    # large enough that its frame time prints above 0.000 s
    return relib.write_json(tc.cloud_scene(w=128, h=96, step=0.01))


def test_same_build_pairs_and_identical_images():
    p = run("--old", relib.BICLOUDS, "--new", relib.BICLOUDS, "--pairs", "3", scene_file())
    assert p.returncode == 0, p.stdout + p.stderr
    pairs = re.findall(r"^\S+\.json pair (\d): old ([0-9.]+) s, new ([0-9.]+) s$", p.stdout, re.M)
    assert [int(i) for i, _, _ in pairs] == [1, 2, 3], p.stdout
    ratios = sorted(float(n) / float(o) for _, o, n in pairs)
    m = re.search(r"^\S+\.json: new / old median of 3 pairs ([0-9.]+) \(x([0-9.]+)\); "
                  r"images identical: yes$", p.stdout, re.M)
    assert m, p.stdout
    # the median printed is that of the pairs printed (times rounded to 3 digits)
    assert abs(float(m.group(1)) - ratios[1]) < 0.02 * ratios[1] + 0.01, (m.group(0), ratios)


def test_a_different_image_is_reported(tmp_path):
    # a "build" that renders with one thread (the tiles on one worker)
    other = tmp_path / "other_biclouds"
    other.write_text("#!/bin/sh\nexec \"%s\" \"$@\" -t 1\n" % relib.BICLOUDS)
    other.chmod(0o755)
    s = tc.cloud_scene(w=96, h=72, step=0.01)
    a = relib.write_json(s)
    p = run("--old", relib.BICLOUDS, "--new", str(other), "--pairs", "1", a)
    assert p.returncode == 0, p.stdout + p.stderr
    # the image does not depend on the thread count: still identical
    assert "images identical: yes" in p.stdout, p.stdout
    # a wrapper that renders a denser cloud instead: different bytes
    shifted = tmp_path / "shifted_biclouds"
    b = relib.write_json(tc.cloud_scene(w=96, h=72, step=0.01, density=2 * tc.SIGMA))
    shifted.write_text("#!/bin/sh\nshift 2\nexec \"%s\" -b \"%s\" \"$@\"\n" % (relib.BICLOUDS, b))
    shifted.chmod(0o755)
    p = run("--old", relib.BICLOUDS, "--new", str(shifted), "--pairs", "1", a)
    assert p.returncode == 0, p.stdout + p.stderr
    assert "images identical: no" in p.stdout, p.stdout


def test_failing_build_is_an_error(tmp_path):
    bad = tmp_path / "bad"
    bad.write_text("#!/bin/sh\necho broken >&2\nexit 3\n")
    bad.chmod(0o755)
    p = run("--old", relib.BICLOUDS, "--new", str(bad), "--pairs", "1", scene_file())
    assert p.returncode != 0 and "exit 3" in p.stdout + p.stderr, p.stdout + p.stderr
