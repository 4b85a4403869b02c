# SPDX-License-Identifier: GPL-2.0-or-later
"""tools/bench_cycles --quick: Cycles, an independent renderer, checks BI
Clouds' convention (issue 5: RGB / (4 pi) is the single-scattering radiance,
alpha is 1 - transmittance) on one scene made in Blender, and the benchmark
prints its figures (issue 8).  No timing is asserted.  Also the estimators
the benchmark relies on, against closed forms."""
import math
import os
import re
import shutil
import subprocess
import sys

import numpy as np
import pytest

import relib

sys.path.insert(0, os.path.join(relib.ROOT, "tools"))
from cycles import metrics  # noqa: E402

TOOL = os.path.join(relib.ROOT, "tools", "bench_cycles")
RATE = "0.25"  # the Cycles step rate whose converged image is within the target (bench.py)
# Agreement of the converged images.  Measured (64x48, 64 samples x 2 seeds):
# means within 0.2 %, systematic RMSE 0.1-0.7 % (its estimate has about
# +-0.5 % of noise), 8x8 blocks 0.5 %, alpha 0.06 %.  A wrong convention
# (4 pi, albedo, shadow density, phase) is off by 10 % or far more.
MEAN_TOL = 0.01
SYSTEMATIC_TOL = 0.02
BLOCK_TOL = 0.015
ALPHA_MEAN_TOL = 0.005
ALPHA_RMSE_TOL = 0.005

NUM = r"([0-9.]+)"


@pytest.fixture(scope="module")
def quick():
    if shutil.which(os.environ.get("BLENDER", "blender")) is None:
        pytest.skip("blender not installed")
    if not os.path.exists(relib.LIB):
        pytest.skip("library not built (tools/build)")
    p = subprocess.run([sys.executable, TOOL, "--quick"], capture_output=True, text=True,
                       timeout=600)
    print(p.stdout)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    return p.stdout


def test_converged_images_agree(quick):
    m = re.search(rf"AGREE rate {RATE}: .* mean ratio Cycles/BI R {NUM} G {NUM} B {NUM} "
                  rf"alpha {NUM}", quick)
    assert m, quick
    r, g, b, alpha = map(float, m.groups())
    for v in (r, g, b):
        assert abs(v - 1) < MEAN_TOL, m.group(0)
    assert abs(alpha - 1) < ALPHA_MEAN_TOL, m.group(0)
    m = re.search(rf"AGREE rate {RATE}: RMSE relative to the BI mean: systematic {NUM} "
                  rf"\(Cycles noise {NUM} removed; raw {NUM}\); 8x8 blocks {NUM}; alpha RMSE "
                  rf"systematic {NUM}", quick)
    assert m, quick
    systematic, noise, raw, block, alpha_rmse = map(float, m.groups())
    assert systematic < SYSTEMATIC_TOL and block < BLOCK_TOL, m.group(0)
    assert alpha_rmse < ALPHA_RMSE_TOL, m.group(0)
    assert raw >= systematic and noise > 0, m.group(0)


def test_error_curves_fall_and_figures_are_printed(quick):
    bi = [(float(m.group(1)), float(m.group(3))) for m in re.finditer(
        rf"^BI march step {NUM} time +{NUM} s .*error {NUM}", quick, re.M)]
    assert len(bi) >= 4, quick
    assert all(e1 < e0 for (_, e0), (_, e1) in zip(bi, bi[1:])), bi
    lc = [float(m.group(1)) for m in re.finditer(
        rf"^BI light cache step {NUM} resolution +\d+ time .*error {NUM}", quick, re.M)]
    assert len(lc) >= 4, quick
    cy = [(int(m.group(1)), float(m.group(4))) for m in re.finditer(
        rf"^CYCLES rate {RATE} samples +(\d+) time +{NUM} s \(CPU +{NUM} s\) error {NUM}",
        quick, re.M)]
    assert [n for n, _ in cy] == [1, 2, 4, 8, 16, 32, 64], cy
    assert cy[-1][1] < cy[0][1] / 4, cy  # at least N^-1/3 over 64x the samples
    assert re.search(rf"^BI march: 0.5% at step {NUM} \(interpolated\); time {NUM} s, CPU {NUM} s",
                     quick, re.M), quick
    assert re.search(rf"^BI light cache: 0.5% at step {NUM} resolution \d+ "
                     r"\((interpolated|extrapolated)", quick, re.M), quick
    assert re.search(rf"^CYCLES rate {RATE}: 0.5% at \d+ samples \((interpolated|extrapolated)",
                     quick, re.M), quick
    m = re.search(rf"^RESULT rate {RATE}: time to 0.5% RMSE .*: Cycles {NUM} s \(CPU {NUM} s\); "
                  rf"BI Clouds {NUM} s \(CPU {NUM} s\): ratio {NUM}x \(CPU {NUM}x\); "
                  rf"BI Clouds with light cache {NUM} s \(CPU {NUM} s\): ratio {NUM}x",
                  quick, re.M)
    assert m, quick
    t_cy, c_cy, t_bi, c_bi, ratio, cpu_ratio, t_lc, c_lc, lc_ratio = map(float, m.groups())
    assert min(t_cy, c_cy, t_bi, c_bi, t_lc, c_lc) > 0
    assert ratio == pytest.approx(t_cy / t_bi, rel=0.02)
    assert cpu_ratio == pytest.approx(c_cy / c_bi, rel=0.02)
    assert lc_ratio == pytest.approx(t_cy / t_lc, rel=0.02)


# ---------------------------------------------------------------- estimators

def test_crossing_interpolates_and_extrapolates_a_power_law():
    xs = [1, 2, 4, 8, 16]
    errs = [0.4 * x ** -0.5 for x in xs]
    x, how, _ = metrics.crossing(xs, errs, 0.15, tail=3)  # bracketed: 0.4/0.15 squared
    assert how == "interpolated" and x == pytest.approx((0.4 / 0.15) ** 2, rel=1e-9)
    x, how, slope = metrics.crossing(xs, errs, 0.01, tail=3)
    assert how == "extrapolated" and slope == pytest.approx(-0.5)
    assert x == pytest.approx(1600.0, rel=1e-9)
    assert metrics.loglog_at(xs, [3 * x ** 2 for x in xs], 3.0) == pytest.approx(27.0)
    with pytest.raises(ValueError):
        metrics.crossing(xs, [0.1] * 5, 0.01, tail=3)


def test_noise_and_systematic_estimators_recover_known_values():
    """Two noisy renders of a known image with a known 3 % offset: the pair
    estimator finds the noise of one render and the offset, not their sum."""
    rng = np.random.default_rng(5)
    truth = rng.uniform(0.5, 1.5, (120, 160, 4))
    other = truth * 1.03  # the "other renderer": 3 % systematic difference
    sigma = 0.05
    a = truth + rng.normal(0, sigma, truth.shape)
    b = truth + rng.normal(0, sigma, truth.shape)
    mean = float(truth[..., :3].mean())
    assert metrics.noise_rel_rmse(a, b, mean) == pytest.approx(sigma / mean, rel=0.02)
    sys_rel, noise = metrics.systematic_rel_rmse(a, b, other)
    exact = math.sqrt(np.mean((truth[..., :3] * 0.03) ** 2)) / float(other[..., :3].mean())
    assert sys_rel == pytest.approx(exact, rel=0.05)
    assert noise == pytest.approx(sigma / math.sqrt(2) / float(other[..., :3].mean()), rel=0.02)
    # the raw RMSE of the pair's mean holds both: sqrt(systematic^2 + noise^2)
    assert metrics.rel_rmse((a + b) / 2, other) == pytest.approx(math.hypot(exact, noise),
                                                                rel=0.02)


# ------------------------------------------- the textured cloud (bench_cycles_ms --textured)

MS_TOOL = os.path.join(relib.ROOT, "tools", "bench_cycles_ms")
VDB_TOOL = os.path.join(relib.ROOT, "build", "release", "bin", "biclouds_vdb_write")


def test_textured_density_factor_is_the_optical_size_of_a_ball():
    """A uniform ball of radius R: the lines through the central disk of
    radius C have the mean chord (4 / (3 C^2)) (R^3 - (R^2 - C^2)^(3/2)), so
    D = OPTICAL_SIZE / that chord."""
    from cycles import textured
    n, R = 96, 0.8
    h = 2.0 / n
    c = (np.arange(n) - n // 2) * h
    z, y, x = np.meshgrid(c, c, c, indexing="ij")
    ball = (x * x + y * y + z * z < R * R).astype(np.float32)
    C = textured.CORE
    chord = 4.0 / (3.0 * C * C) * (R ** 3 - (R * R - C * C) ** 1.5)
    assert textured.density_factor(ball, h) == pytest.approx(textured.OPTICAL_SIZE / chord,
                                                               rel=0.02)
    # the lines run along +y (the camera's axis): a slab across y, 0.5 thick, gives 10 / 0.5
    slab = np.broadcast_to((np.abs(y) < 0.25).astype(np.float32), ball.shape)
    thick = float(np.count_nonzero(np.abs(c) < 0.25)) * h
    assert textured.density_factor(slab, h) == pytest.approx(textured.OPTICAL_SIZE / thick)
    # twice the density halves the factor: it is an optical size, not a bound on d
    assert textured.density_factor(2 * ball, h) == pytest.approx(
        textured.density_factor(ball, h) / 2, rel=1e-6)


@pytest.fixture(scope="module")
def capi():
    if not os.path.exists(relib.LIB):
        pytest.skip("library not built (tools/build)")
    from cycles.bi import BIClouds
    return BIClouds().capi


def test_textured_density_is_a_lumpy_ball_inside_the_grid(capi):
    """The grid's density: 0..1, nothing at or beyond R_MAX (inside the
    grid), a dense core, holes and a noisy outline (the Clouds texture, not a
    radial profile: the density on one shell varies)."""
    from cycles import textured
    n = 32
    d, h = textured.density(capi, n)
    assert d.shape == (n, n, n) and h == pytest.approx(2.0 / n)
    c = (np.arange(n) - n // 2) * h
    z, y, x = np.meshgrid(c, c, c, indexing="ij")
    r = np.sqrt(x * x + y * y + z * z)
    assert d.min() == 0.0 and d.max() == pytest.approx(1.0)
    assert not d[r >= textured.R_MAX].any()
    core = r < 0.3
    assert d[core].mean() > 0.3 and (d[core] == 0).mean() < 0.5
    shell = (r > 0.55) & (r < 0.65)
    assert d[shell].std() > 0.1 and (d[shell] == 0).any() and (d[shell] > 0.2).any()


NUM_F = r"([0-9.]+)"


def _ms_rows(out):
    rows = {}
    for m in re.finditer(rf"^BI g 0.0 (.+): rel RMSE vs Cycles {NUM_F}, mean BI/Cycles {NUM_F}, "
                         rf"time {NUM_F} s, Cycles to 1 % noise / BI (\d+)x", out, re.M):
        rows[m.group(1)] = tuple(float(v) for v in m.groups()[1:])
    return rows


def test_textured_option_runs_and_reuses_its_reference(tmp_path):
    """bench_cycles_ms --textured on a tiny image with a tiny real Cycles
    reference (4 samples), then BI's side alone with --reuse: the same
    variants, the same (deterministic) BI figures, the picture written; multiple
    scattering adds light (PATHS' mean above SINGLE's)."""
    if shutil.which(os.environ.get("BLENDER", "blender")) is None:
        pytest.skip("blender not installed")
    if not (os.path.exists(relib.LIB) and os.path.exists(VDB_TOOL)):
        pytest.skip("library or biclouds_vdb_write not built (tools/build)")
    out, pic = tmp_path / "ref", tmp_path / "side.png"
    common = ["--textured", "--grid", "16", "--size", "12x9", "--samples", "4",
              "--abc", "0.7,0.65,0.5,16", "--paths", "16,8,1,16"]
    runs = []
    for extra in (["--out", str(out)], ["--reuse", str(out), "--picture", str(pic)]):
        p = subprocess.run([sys.executable, MS_TOOL, *common, *extra], capture_output=True,
                           text=True, timeout=600)
        assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
        runs.append(p.stdout)
    assert re.search(r"^CYCLES textured cloud \(grid 16\^3, \d+ active voxels, D [0-9.]+, "
                     r"Cycles step rate 0.5\) g 0.0: 4 samples", runs[1], re.M), runs[1]
    first, again = _ms_rows(runs[0]), _ms_rows(runs[1])
    assert list(first) == ["SINGLE", "OCTAVES n 16 a 0.7 b 0.65 c 0.5",
                           "PATHS res 16 walks 8 order 1 lc 16"], runs[0]
    assert list(again) == list(first)
    for name in first:
        assert again[name][:2] == first[name][:2], name  # RMSE and mean: same images
    assert first["PATHS res 16 walks 8 order 1 lc 16"][1] > first["SINGLE"][1]
    for run in runs:  # the CPU-time ratio beside the wall-clock one, on every variant
        assert len(re.findall(r"; CPU: Cycles to 1 % noise / BI \d+x \(BI [0-9.]+ s\)$", run,
                              re.M)) == 3, run
    assert (out / "textured.vdb").exists() and (out / "scene.json").exists()
    assert pic.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
