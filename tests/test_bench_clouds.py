# SPDX-License-Identifier: GPL-2.0-or-later
"""The Cloud benchmark program (source/bench/bench_clouds.c) in its quick mode:
every figure line is printed and parses, and the counters it prints agree with
each other and with the scenes it builds.  Timings are printed, never asserted."""
import math
import os
import re
import subprocess

import pytest

import relib

EXE = os.path.join(relib.BIN, "biclouds_bench_clouds")
NUM = r"([-+0-9.eE]+|nan|inf)"
# the quick mode's image sizes (bench_clouds.c main)
QUICK_CLOUD = (32, 24)
QUICK_SURFACE = (64, 48)
QUICK_OVERHEAD = (16, 12)


@pytest.fixture(scope="module")
def out(tmp_path_factory):
    assert os.path.exists(EXE), "build first: tools/build"
    prefix = str(tmp_path_factory.mktemp("bench_clouds") / "q_")
    p = subprocess.run([EXE, "--quick", "--images", prefix], capture_output=True, text=True,
                       timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    return p.stdout, prefix


def figures(text, pattern):
    m = re.search(pattern, text, re.M)
    assert m, f"no line matching {pattern!r} in\n{text}"
    vals = [float(g) for g in m.groups()]
    for v in vals:
        assert math.isfinite(v) and v >= 0, f"{pattern}: {vals}"
    return vals


def counters(text, what):
    m = re.search(r"^counters " + re.escape(what) + r": (.*)$", text, re.M)
    assert m, f"no counters line for {what}\n{text}"
    return {k: int(v) for k, v in re.findall(r"(\w+)=(\d+)", m.group(1))}


def test_figure_lines_parse(out):
    text, _ = out
    assert "warning" not in text, text
    ns = figures(text, r"^per volume sample: render " + NUM + r" ns wall .*?, " + NUM +
                 r" ns CPU \| bare stack " + NUM + r" ns wall, " + NUM + r" ns CPU per evaluation")
    assert all(v > 0 for v in ns)
    pairs = re.search(r"^overhead pairs: the same scene at (\d+)x(\d+) \((\d+) volume samples\), "
                      r"1 thread, pinned with the bare stack to one CPU, (\d+) pairs$", text, re.M)
    assert pairs, text
    assert (int(pairs.group(1)), int(pairs.group(2))) == QUICK_OVERHEAD
    assert int(pairs.group(3)) > 50 * QUICK_OVERHEAD[0] * QUICK_OVERHEAD[1]
    assert int(pairs.group(4)) == 24
    ovh = re.search(r"^renderer overhead over the bare stack: " + NUM + r" % wall, " + NUM +
                    r" % CPU \(goal <= 25 %: (met|NOT met)\); pairs' CPU overheads: quartiles " +
                    NUM + r" % / " + NUM + r" % / " + NUM + r" %; best CPU times: " + NUM + r" %$",
                    text, re.M)
    assert ovh, text
    # percentages over the bare stack: above -100 % (the render cannot take negative time)
    q1, q2, q3 = (float(ovh.group(i)) for i in (4, 5, 6))
    assert all(float(ovh.group(i)) > -100 for i in (1, 2, 4, 5, 6, 7))
    assert q1 <= q2 <= q3 and q2 == float(ovh.group(2))
    assert all(v > 0 for v in figures(
        text, r"^volume samples per second \(32x24\): threads 1: " + NUM + r" \(" + NUM +
        r" per CPU second\) \| threads \d+: " + NUM + r" \| speedup " + NUM + "$"))
    scal = re.search(r"^thread scaling: the cloud scene at 32x24 \((\d+) volume samples\), "
                     r"1 thread against (\d+), (\d+) pairs back to back: speedup " + NUM +
                     r" \(median of the pairs; quartiles " + NUM + " / " + NUM +
                     r"\); CPU time \d+ threads / 1 thread " + NUM + "$", text, re.M)
    assert scal, text
    assert int(scal.group(1)) > 0 and int(scal.group(2)) >= 1 and int(scal.group(3)) == 6
    lo, mid, hi = (float(scal.group(i)) for i in (5, 4, 6))
    assert 0 < lo <= mid <= hi and float(scal.group(7)) > 0
    ctl = re.search(r"^machine control: the bare stack over as many points, 1 thread against each "
                    r"of (\d+) threads doing as much, after each pair: speedup " + NUM +
                    r" \(quartiles " + NUM + " / " + NUM + r"\); CPU time per unit of work \d+ "
                    r"threads / 1 thread " + NUM + "$", text, re.M)
    assert ctl, text
    assert int(ctl.group(1)) == int(scal.group(2))
    lo, mid, hi = (float(ctl.group(i)) for i in (3, 2, 4))
    # each thread does the whole work again: the speedup is near the thread count
    assert 0 < lo <= mid <= hi <= 1.5 * int(ctl.group(1)) and float(ctl.group(5)) > 0
    assert all(v > 0 for v in figures(
        text, r"^shadows: threads 1: " + NUM + r" lit samples/s, " + NUM +
        r" shadow-march samples/s \(per CPU second: " + NUM + ", " + NUM + r"\) \| threads \d+: " +
        NUM + r" lit samples/s, " + NUM + " shadow-march samples/s$"))
    assert all(v > 0 for v in figures(
        text, r"^surface only: \(a\) use_clouds off " + NUM + r" s \| \(b\) .* " + NUM +
        r" s \| ratio b/a " + NUM + " wall, " + NUM + r" CPU \(3 triples\); best CPU times: " + NUM +
        "$"))
    assert all(v > 0 for v in figures(
        text, r"^surface control: \(c\) use_clouds off \+ the same Cloud object \| ratio c/a " + NUM +
        " CPU, b/c " + NUM + r" CPU \(3 triples\); best CPU times: c/a " + NUM + ", b/c " + NUM + "$"))
    figures(text, r"^machine: \d+ cpus, load average " + NUM)


def test_cloud_counters(out):
    text, _ = out
    c = counters(text, "cloud 1 thread")
    assert c["threads"] == 1
    assert c["camera_samples"] == QUICK_CLOUD[0] * QUICK_CLOUD[1]
    # the cube fills the view: one medium segment per camera ray
    assert c["cloud_segments"] == c["camera_samples"]
    assert c["volume_samples"] > 50 * c["camera_samples"]  # SampStep 0.02 across a cube of 2
    assert c["volume_samples"] == c["lit_samples"] + c["empty_samples_skipped"]
    # one cloud, no shadows: one stack evaluation per volume sample, nothing else
    assert c["texture_evals"] == c["volume_samples"]
    assert c["shadow_rays"] == 0 and c["shadow_march_samples"] == 0
    assert c["surface_shades"] == 0
    per_ray = figures(text, r", " + NUM + r" volume samples per camera ray$")
    assert per_ray[0] == pytest.approx(c["volume_samples"] / c["camera_samples"], abs=0.05)


def test_shadow_counters(out):
    text, _ = out
    s = counters(text, "shadows 1 thread")
    assert s["volume_samples"] == s["lit_samples"] + s["empty_samples_skipped"]
    # one sun with sharp shadows: one shadow ray per lit sample, each marching the cloud
    assert s["shadow_rays"] == s["lit_samples"] > 0
    assert s["shadow_march_samples"] > s["shadow_rays"]
    assert s["texture_evals"] == s["volume_samples"] + s["shadow_march_samples"]
    rays, march = figures(text, ", " + NUM + " shadow rays and " + NUM +
                          " shadow-march samples per lit sample$")
    assert rays == pytest.approx(1.0)
    assert march == pytest.approx(s["shadow_march_samples"] / s["lit_samples"], abs=0.05)


def test_surface_scene_does_no_cloud_work(out):
    text, _ = out
    a, b, c = (counters(text, "surface " + x) for x in "abc")
    cloud_keys = ("cloud_segments", "volume_samples", "lit_samples", "empty_samples_skipped",
                  "texture_evals", "shadow_march_samples")
    for k in cloud_keys:
        assert a[k] == b[k] == c[k] == 0, (k, a, b, c)
    assert a["camera_samples"] == b["camera_samples"] == c["camera_samples"] == \
        QUICK_SURFACE[0] * QUICK_SURFACE[1]
    assert a["surface_shades"] == b["surface_shades"] == c["surface_shades"] > 0
    assert a["shadow_rays"] == b["shadow_rays"] == c["shadow_rays"] > 0
    # the Cloud object is off every ray: the same image to the bit
    assert figures(text, r"^surface image max \|b - a\|: " + NUM + r", \|c - a\|: " + NUM +
                   "$") == [0.0, 0.0]


def test_images_written(out):
    _, prefix = out
    sizes = {"cloud": QUICK_CLOUD, "surface_a": QUICK_SURFACE, "surface_b": QUICK_SURFACE,
             "surface_c": QUICK_SURFACE}
    for name, (w, h) in sizes.items():
        with open(prefix + name + ".png", "rb") as f:
            head = f.read(24)
        assert head[:8] == b"\x89PNG\r\n\x1a\n"
        assert (int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")) == (w, h)


def test_profile_mode():
    """--profile N renders only the cloud scene N times (for perf) and prints
    its cost per sample beside the bare stack's."""
    p = subprocess.run([EXE, "--quick", "--profile", "2"], capture_output=True, text=True,
                       timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    ns = figures(p.stdout, r"^profile: 2 renders of the cloud scene, " + NUM +
                 r" ns CPU per volume sample; bare stack " + NUM + r" ns CPU$")
    assert all(v > 0 for v in ns)


def test_bad_argument():
    p = subprocess.run([EXE, "--bogus"], capture_output=True, text=True, timeout=60)
    assert p.returncode == 2 and "usage" in p.stderr
