# SPDX-License-Identifier: GPL-2.0-or-later
"""tools/bench_cycles: BI Clouds against Cycles on one scene made in Blender.

1. Blender (tools/cycles/scene.py) builds the scene, exports it for BI Clouds
   and renders Cycles at 1, 2, 4, ... samples, twice (seeds 1 and 2), timed.
2. BI Clouds renders the exported scene in-process at a converged step and at
   falling SampStep = ShadStep, timed (best of --repeats); then with the
   light cache at a fine SampStep and rising cache resolution.
3. Agreement: the converged BI Clouds RGB / (4 pi) (the single-scattering
   radiance, issue 5) against Cycles' pair at the most samples, with the
   noise term removed (metrics.py); alpha against alpha.
4. Each renderer's time to reach TARGET relative RMSE against its OWN
   converged image: Cycles' error from its seed pairs, BI Clouds' against its
   converged step; crossings on the log-log curves; the ratio of the times.
   Times are wall-clock and, less disturbed by other jobs on the machine,
   CPU (all threads of the rendering process).
With --vdb FILE the medium is a Volume object of that OpenVDB file (grid
"density") instead of the procedural cube (scene.py, issue 19).
"""

import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile

import numpy as np

from . import metrics
from .bi import ADDON, LIB, ROOT, BIClouds, frame_time

BLENDER = os.environ.get("BLENDER", "blender")
SCENE_SCRIPT = os.path.join(ROOT, "tools", "cycles", "scene.py")
TARGET = 0.005  # the accuracy: 0.5 % RMSE relative to the mean
FOUR_PI = 4.0 * math.pi  # BI Clouds' phase is normalised to mean 1, Cycles' to integral 1
BLOCK = 8  # block size of the noise-averaged comparison, pixels
TAIL = 4  # points of the Cycles error curve the extrapolation line is fitted to
FIT_FROM = 8  # fewest samples of the renders Cycles' linear time model is fitted to

# The scene (Blender units): cube +-1, density 4 (optical depth 4 through the
# centre), a warm albedo so each channel checks the albedo, sun energy 3 from
# the upper left front, so the right of the cloud is in its own shadow.
SCENE = {
    "camera_location": [2.67, -2.85, 1.84], "camera_target": [0.0, 0.0, -0.05], "lens": 50.0,
    "sun_direction": [0.55, 0.45, -0.7], "sun_energy": 3.0,
    "density": 4.0, "albedo": [0.9, 0.75, 0.5],
    "cycles_volume_sampling": "MULTIPLE_IMPORTANCE",  # Cycles' default
}
# Cycles marches a procedural volume with steps of 0.1 x the object's size
# (here 0.2) x the volume step rate.  Rate 1 is Cycles' default and its
# cheapest samples, but its converged image is 1 % brighter than the solution
# on average, 2 % RMSE (its own step bias); at rate 0.25 it agrees with BI
# Clouds' within the target, so it is the one checked for agreement (the
# last rate listed).
# The light cache is swept on its own axis, its resolution, at a SampStep
# whose march error (0.1 %, 0.2 %) is well below the target: its error falls
# only about as 1 / resolution (measured), so tying its node spacing to the
# step would leave it far above the march's.
FULL = {"width": 160, "height": 120, "max_samples": 512, "cycles_rates": [1.0, 0.25],
        "bi_ref_step": 0.01, "bi_coarse_step": 0.4, "bi_fine_step": 0.05, "repeats": 3,
        "cache_step": 0.05, "cache_resolutions": [11, 16, 23, 32, 45, 64, 91, 128]}
QUICK = {"width": 64, "height": 48, "max_samples": 64, "cycles_rates": [0.25],
         "bi_ref_step": 0.02, "bi_coarse_step": 0.4, "bi_fine_step": 0.1, "repeats": 1,
         "cache_step": 0.0707, "cache_resolutions": [11, 16, 23, 32, 45, 64, 91]}



# OpenVDB (and BI Clouds, voxel_vdb.cc) put voxel (i, j, k)'s value at index
# coordinates (i, j, k); Blender 3.4's Cycles samples the grid (trilinear, the
# material's Interpolation Linear) as if it sat at (i, j, k) + 0.5, so Cycles'
# field is BI's moved by half a voxel along each index axis.  Measured on the
# 32^3 sphere (--quick): unshifted, 19.9 % systematic RMSE and 4.2 % alpha RMSE;
# Cycles' object moved by -0.5 voxel, 0.0 % (under its noise), means within
# 0.13 %.  The benchmark compares the same field, so it moves Cycles' object.
CYCLES_VOXEL_SHIFT = -0.5
RESULT_DIGITS = 4  # significant digits of a printed time: the ratios beside it stay checkable


def sig(x):
    """x in fixed notation with RESULT_DIGITS significant digits (0.01923, 12.35, 1235)."""
    if not (x > 0 and math.isfinite(x)):
        return f"{x:g}"
    return f"{x:.{max(0, RESULT_DIGITS - 1 - math.floor(math.log10(x)))}f}"


def parse(argv):
    p = argparse.ArgumentParser(prog="tools/bench_cycles", description=__doc__.split("\n")[0])
    p.add_argument("--quick", action="store_true", help="small image, few samples (for the test)")
    p.add_argument("--width", type=int)
    p.add_argument("--height", type=int)
    p.add_argument("--max-samples", type=int, help="most Cycles samples (a power of 2)")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--repeats", type=int, help="BI Clouds timings per step (best is kept)")
    p.add_argument("--out", help="keep the images and scene here (default: a temporary folder)")
    p.add_argument("--vdb", help="an OpenVDB file: render its grid \"density\" as a Volume "
                   "object instead of the procedural cube")
    p.add_argument("--cycles-shift", type=float, default=CYCLES_VOXEL_SHIFT,
                   help="--vdb: move Cycles' Volume object by this many voxels along each "
                   f"index axis (default {CYCLES_VOXEL_SHIFT:g}: Cycles' voxel centres; 0 "
                   "shows the half-voxel mismatch)")
    a = p.parse_args(argv)
    cfg = dict(QUICK if a.quick else FULL)
    cfg["vdb"] = os.path.abspath(a.vdb) if a.vdb else None
    cfg["cycles_shift"] = a.cycles_shift
    for k in ("width", "height", "max_samples", "repeats"):
        if getattr(a, k) is not None:
            cfg[k] = getattr(a, k)
    cfg["threads"] = a.threads
    return a, cfg


def blender_env(tmp):
    addons = os.path.join(tmp, "scripts", "addons")
    os.makedirs(addons, exist_ok=True)
    os.symlink(ADDON, os.path.join(addons, "bi_clouds"))
    os.makedirs(os.path.join(tmp, "config"), exist_ok=True)
    return dict(os.environ, BLENDER_USER_SCRIPTS=os.path.join(tmp, "scripts"),
                BLENDER_USER_CONFIG=os.path.join(tmp, "config"), BI_CLOUDS_LIB=LIB,
                PYTHONDONTWRITEBYTECODE="1")


def run_blender(cfg, out):
    samples = [2 ** k for k in range(int(math.log2(cfg["max_samples"])) + 1)]
    args = dict(SCENE, out=out, width=cfg["width"], height=cfg["height"], vdb=cfg["vdb"],
                cycles_shift=cfg.get("cycles_shift", 0.0),
                threads=cfg["threads"], samp_step=cfg["bi_ref_step"],
                shad_step=cfg["bi_ref_step"],
                cycles_renders=[[rate, n, seed] for rate in cfg["cycles_rates"]
                                for n in samples for seed in (1, 2)])
    path = os.path.join(out, "args.json")
    with open(path, "w") as f:
        json.dump(args, f)
    tmp = tempfile.mkdtemp(prefix="bench_cycles_blender_")
    try:
        p = subprocess.run([BLENDER, "-b", "--factory-startup", "--addons", "bi_clouds",
                            "--python-exit-code", "1", "--python", SCENE_SCRIPT, "--", path],
                           env=blender_env(tmp), cwd=tmp, stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, text=True, timeout=3600)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    if p.returncode != 0 or "CYCLES_DONE" not in p.stdout or "BI_CLOUDS: exported" not in p.stdout:
        raise RuntimeError(f"blender failed (exit {p.returncode}):\n{p.stdout[-4000:]}")
    times = {}
    for line in p.stdout.splitlines():
        if line.startswith("CYCLES rate "):
            w = line.split()
            times[(float(w[2]), int(w[4]), int(w[6]))] = (float(w[8]), float(w[10]))
    return samples, times


def cycles_image(out, rate, n, seed):
    return np.load(os.path.join(out, f"cycles_{rate:g}_{n}_{seed}.npy"))


def bi_steps(cfg):
    """SampStep = ShadStep from coarse to fine, each sqrt(2) finer."""
    steps, h = [], cfg["bi_coarse_step"]
    while h >= cfg["bi_fine_step"] * (1 - 1e-6):
        steps.append(h)
        h /= math.sqrt(2.0)
    return steps


def bi_variant(scene, step, cache_resolution=None):
    """The exported scene with SampStep = ShadStep = step, and the light cache
    at that resolution (nodes along the clouds' longest axis) if given."""
    s = json.loads(json.dumps(scene))
    for m in s["materials"]:
        if m.get("type") == "CLOUD":
            m["samp_step"] = m["shad_step"] = step
    s["settings"]["use_light_cache"] = cache_resolution is not None
    if cache_resolution is not None:
        s["settings"]["light_cache_resolution"] = cache_resolution
    return s


def run_bi(bi, ref, variants, repeats):
    """variants: [(x, label, scene)] with the error falling as x grows.  Per
    variant: dict of x, label, best wall time (and its render part), best CPU
    time, error against the converged image, counters."""
    rows = []
    for x, label, scene in variants:
        runs = [bi.render(scene) for _ in range(repeats)]
        img, st = min(runs, key=lambda r: frame_time(r[1]))
        rows.append({"x": x, "label": label, "wall": frame_time(st), "render": st["time_render"],
                     "cpu": min(r[1]["cpu"] for r in runs), "error": metrics.rel_rmse(img, ref),
                     "volume_samples": st["volume_samples"],
                     "shadow_march_samples": st["shadow_march_samples"],
                     "cache_nodes": st.get("light_cache_nodes", 0)})
    return rows


def bi_time_to_target(name, rows, x_name, x_to_label):
    """(wall, CPU) time of BI Clouds where its error is TARGET, on the
    log-log curves of error and time against x."""
    for r in rows:
        print(f"BI {name} {r['label']} time {r['wall']:8.3f} s (render {r['render']:.3f} s, CPU "
              f"{r['cpu']:.3f} s) error {r['error']:.5f} volume samples {r['volume_samples']} "
              f"shadow-march samples {r['shadow_march_samples']} cache nodes {r['cache_nodes']}")
    xs = [r["x"] for r in rows]
    x_star, how, slope = metrics.crossing(xs, [r["error"] for r in rows], TARGET, 3)
    times = []
    for key in ("wall", "cpu"):
        ts = [r[key] for r in rows]
        t = metrics.loglog_at(xs, ts, x_star)
        if t is None:  # beyond the measured points: along the last two points' log-log line
            t = math.exp(math.log(ts[-1]) + math.log(x_star / xs[-1]) *
                         math.log(ts[-1] / ts[-2]) / math.log(xs[-1] / xs[-2]))
        times.append(t)
    ext = f", slope {slope:.3f} against {x_name}" if slope is not None else ""
    print(f"BI {name}: {TARGET:.1%} at {x_to_label(x_star)} ({how}{ext}); time {times[0]:.3f} s, "
          f"CPU {times[1]:.3f} s")
    return times


def agreement(ref_bi, a, b):
    """Cycles' pair (a, b) against the converged BI Clouds image, RGB / 4 pi."""
    r = ref_bi.astype(np.float64).copy()
    r[..., :3] /= FOUR_PI
    m = 0.5 * (a.astype(np.float64) + b)
    means = [float(m[..., c].mean() / r[..., c].mean()) for c in range(4)]
    sys_rel, noise_rel = metrics.systematic_rel_rmse(a, b, r)
    am = m[..., 3] - r[..., 3]
    alpha_sys = math.sqrt(max(float(np.mean(am ** 2)) -
                              float(np.mean((a[..., 3] - b[..., 3]) ** 2)) / 4, 0.0))
    block = metrics.rel_rmse(metrics.block_mean(m, BLOCK), metrics.block_mean(r, BLOCK))
    return {"means": means, "systematic": sys_rel, "noise": noise_rel,
            "raw": metrics.rel_rmse(m, r), "block": block, "alpha_systematic": alpha_sys}


def cycles_curve(out, rate, samples, times):
    """Per sample count: (N, best wall time of the two seeds, best CPU time,
    error of one render against Cycles' converged image, relative to the
    pair's mean RGB)."""
    rows = []
    for n in samples:
        a, b = cycles_image(out, rate, n, 1), cycles_image(out, rate, n, 2)
        mean = float(np.mean(metrics.rgb(0.5 * (a.astype(np.float64) + b))))
        (w1, c1), (w2, c2) = times[(rate, n, 1)], times[(rate, n, 2)]
        rows.append((n, min(w1, w2), min(c1, c2), metrics.noise_rel_rmse(a, b, mean)))
    return rows


def cycles_time_at(ns, ts, n_star):
    """Cycles' time at n_star samples: log-log interpolation between measured
    points, or beyond them the least-squares line t = t0 + t1 N through the
    renders of at least FIT_FROM samples.  Returns (t, t0, t1)."""
    fit = [(n, t) for n, t in zip(ns, ts) if n >= min(FIT_FROM, ns[-1])]
    if len(fit) > 1:
        t1, t0 = np.polyfit([n for n, _ in fit], [t for _, t in fit], 1)
    else:
        t1, t0 = fit[0][1] / fit[0][0], 0.0
    t = metrics.loglog_at(ns, ts, n_star)
    if t is None:
        t = t0 + t1 * n_star
    return t, float(t0), float(t1)


def cycles_time_to_target(rate, rows):
    """(wall, CPU) time of Cycles at the sample count where its error is TARGET."""
    for n, w, c, e in rows:
        print(f"CYCLES rate {rate:g} samples {n:5d} time {w:8.3f} s (CPU {c:8.3f} s) "
              f"error {e:.5f}")
    ns, es = [r[0] for r in rows], [r[3] for r in rows]
    n_star, how, slope = metrics.crossing(ns, es, TARGET, TAIL)
    wall, w0, w1 = cycles_time_at(ns, [r[1] for r in rows], n_star)
    cpu, c0, c1 = cycles_time_at(ns, [r[2] for r in rows], n_star)
    ext = ""
    if slope is not None:
        # the Monte Carlo rate N^-1/2 from the last point, for comparison
        n_half = ns[-1] * (es[-1] / TARGET) ** 2
        ext = f", slope {slope:.3f} of the last {TAIL} points; at slope -0.5: {n_half:.0f} samples"
    print(f"CYCLES rate {rate:g}: {TARGET:.1%} at {n_star:.0f} samples ({how}{ext}); time "
          f"{wall:.2f} s (t = {w0:.3f} s + {w1 * 1000:.2f} ms x samples), CPU {cpu:.2f} s "
          f"({c0:.3f} s + {c1 * 1000:.2f} ms x samples)")
    return wall, cpu


def medium(cfg):
    if not cfg["vdb"]:
        return "procedural cube"
    return (f"Volume object {cfg['vdb']} (Cycles' object moved by {cfg['cycles_shift']:g} "
            "voxel along each index axis)")


def load():
    return "load average %.1f" % os.getloadavg()[0]


def main(argv=None):
    a, cfg = parse(sys.argv[1:] if argv is None else argv)
    out = a.out or tempfile.mkdtemp(prefix="bench_cycles_")
    os.makedirs(out, exist_ok=True)
    try:
        return report(cfg, out)
    finally:
        if not a.out:
            shutil.rmtree(out, ignore_errors=True)


def report(cfg, out):
    rates = cfg["cycles_rates"]
    print(f"bench_cycles: {cfg['width']}x{cfg['height']}, {cfg['threads']} threads; Cycles "
          f"volume step rate {', '.join(f'{r:g}' for r in rates)}, 1..{cfg['max_samples']} "
          f"samples x seeds 1, 2; BI Clouds SampStep = ShadStep {cfg['bi_coarse_step']}.."
          f"{cfg['bi_fine_step']}, converged {cfg['bi_ref_step']}; target {TARGET:.1%} RMSE "
          f"relative to the mean RGB of the image; medium "
          f"{medium(cfg)}; {load()}",
          flush=True)
    bi = BIClouds()
    samples, times = run_blender(cfg, out)
    print(f"Cycles done, {load()}", flush=True)
    with open(os.path.join(out, "scene.json")) as f:
        scene = json.load(f)
    ref, ref_stats = bi.render(bi_variant(scene, cfg["bi_ref_step"]))
    np.save(os.path.join(out, "bi_reference.npy"), ref)
    march = run_bi(bi, ref, [(1.0 / h, f"step {h:.4f}", bi_variant(scene, h))
                             for h in bi_steps(cfg)], cfg["repeats"])
    cs = cfg["cache_step"]
    cached = run_bi(bi, ref, [(n, f"step {cs} resolution {n:3d}", bi_variant(scene, cs, n))
                              for n in cfg["cache_resolutions"]], cfg["repeats"])
    print(f"BI Clouds done, {load()}", flush=True)

    nmax = samples[-1]
    for rate in rates:
        ag = agreement(ref, cycles_image(out, rate, nmax, 1), cycles_image(out, rate, nmax, 2))
        print(f"AGREE rate {rate:g}: converged BI Clouds RGB/(4 pi) vs Cycles {nmax} samples "
              f"x 2 seeds: mean ratio Cycles/BI R {ag['means'][0]:.4f} G {ag['means'][1]:.4f} "
              f"B {ag['means'][2]:.4f} alpha {ag['means'][3]:.4f}")
        print(f"AGREE rate {rate:g}: RMSE relative to the BI mean: systematic "
              f"{ag['systematic']:.4f} (Cycles noise {ag['noise']:.4f} removed; raw "
              f"{ag['raw']:.4f}); {BLOCK}x{BLOCK} blocks {ag['block']:.4f}; alpha RMSE "
              f"systematic {ag['alpha_systematic']:.4f}")

    print(f"BI converged step {cfg['bi_ref_step']} (march): time {frame_time(ref_stats):.3f} s")
    bi_march = bi_time_to_target("march", march, "1/step", lambda x: f"step {1 / x:.4f}")
    bi_cache = bi_time_to_target("light cache", cached, "resolution",
                                 lambda x: f"step {cs} resolution {x:.0f}")
    cy = [(rate, cycles_time_to_target(rate, cycles_curve(out, rate, samples, times)))
          for rate in rates]
    for rate, (wall, cpu) in cy:
        print(f"RESULT rate {rate:g}: time to {TARGET:.1%} RMSE against its own converged image: "
              f"Cycles {sig(wall)} s (CPU {sig(cpu)} s); BI Clouds {sig(bi_march[0])} s "
              f"(CPU {sig(bi_march[1])} s): ratio {wall / bi_march[0]:.1f}x (CPU "
              f"{cpu / bi_march[1]:.1f}x); BI Clouds with light cache {sig(bi_cache[0])} s "
              f"(CPU {sig(bi_cache[1])} s): ratio {wall / bi_cache[0]:.1f}x (CPU "
              f"{cpu / bi_cache[1]:.1f}x)")
    return 0
