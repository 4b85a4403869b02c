# SPDX-License-Identifier: GPL-2.0-or-later
"""Command line of tools/accuracy_cost (see docs/accuracy_cost.md)."""

import argparse
import json
import os
import shlex
import sys
import tempfile
import time

from . import axes as A
from . import control
from . import engine as E
from . import report
from .sweep import ReferenceCache, run_sweep

QUICK_WIDTH = 48  # --quick renders at most this many pixels wide (tests)
TILE_MIN = 8      # the library's smallest tile side (props_scene.c)
DEFAULT_CACHE = os.path.join(os.environ.get("XDG_CACHE_HOME", os.path.expanduser("~/.cache")),
                             "biclouds", "accuracy_cost")


def parse(argv):
    ap = argparse.ArgumentParser(
        prog="accuracy_cost",
        description="Sweep a scene's quality settings one axis at a time; render time "
                    "against error from a converged render.")
    ap.add_argument("scene", nargs="?", help="scene file (.json) or .blend (exported with "
                    "the add-on in blender -b)")
    ap.add_argument("--out", help="output folder (default out/accuracy_cost/<scene name>)")
    ap.add_argument("--runs", type=int, default=3, help="timed runs per setting (median; >= 3)")
    ap.add_argument("--reference-runs", type=int, default=1,
                    help="timed runs of the converged setting (default 1: it is the slowest)")
    ap.add_argument("--axes", help="comma list of axes (default: "
                    + ",".join(a.name for a in A.AXES if a.default) + ")")
    ap.add_argument("--ref", default="", metavar="AXIS=VALUE,...",
                    help="reference values other than the finest of the table, for scenes "
                    "whose converged render is too slow, e.g. osa=8,samp_step=1/4 (step "
                    "axes take factors); 'scene' first sets every axis to the scene's own "
                    "value; no axis is swept beyond its reference value")
    ap.add_argument("--base", default="", metavar="AXIS=VALUE,...",
                    help="set axes of the scene before the sweep (e.g. light_cache=64): "
                         "its own values, around which the others are swept")
    ap.add_argument("--size", type=int, help="render percentage for every render")
    ap.add_argument("--threads", type=int, help="worker threads (0 = all cores; default: "
                    "the scene's)")
    ap.add_argument("--quick", action="store_true", help="small images, fewer values per "
                    "axis, the converged setting re-rendered and checked (tests)")
    ap.add_argument("--cache", default=DEFAULT_CACHE, help="converged reference cache folder "
                    "(default %(default)s)")
    ap.add_argument("--no-cache", action="store_true", help="neither read nor write the cache")
    ap.add_argument("--verify-reference", action="store_true",
                    help="re-render the converged setting even when its reference is cached")
    ap.add_argument("--refresh-reference", action="store_true",
                    help="render the converged reference again and replace the cached one")
    ap.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    ap.add_argument("--lib", default=E.DEFAULT_LIB, help="libbiclouds.so to load")
    ap.add_argument("--list-axes", action="store_true", help="print the axes and exit")
    a = ap.parse_args(argv)
    if not a.list_axes and not a.scene:
        ap.error("a scene is needed")
    if a.runs < 1 or a.reference_runs < 1:
        ap.error("--runs and --reference-runs must be >= 1")
    return a


def list_axes():
    for ax in A.AXES:
        v = ax.values if not callable(ax.values) else "depends on the lamps"
        kind = "factor on the own value" if ax.scale else "value"
        print(f"{ax.name:20s} {ax.doc}; {kind}s {v}; converged {ax.finest}"
              + ("" if ax.default else " (not swept unless named)"))


def resize(st, percentage):
    """Render at `percentage`, with the tiles scaled alike so that a reduced
    render is split into as many tiles as the scene's own (one 64-pixel tile
    would leave all but one thread idle); tiles do not change the image."""
    f = percentage / st["percentage"]
    st["tile_x"] = max(TILE_MIN, round(st["tile_x"] * f))
    st["tile_y"] = max(TILE_MIN, round(st["tile_y"] * f))
    st["percentage"] = percentage


def load(path, lib, tmp):
    if path.endswith(".blend"):
        out = os.path.join(tmp, os.path.splitext(os.path.basename(path))[0] + ".json")
        print(f"exporting {path} with the add-on ...", file=sys.stderr)
        E.export_blend(path, out, lib)
        path = out
    with open(path) as f:
        return json.load(f)


def main(argv=None):
    a = parse(sys.argv[1:] if argv is None else argv)
    if a.list_axes:
        list_axes()
        return 0
    try:
        A.pick(a.axes)
        A.with_reference(a.ref)  # typos fail before the scene is loaded
        A.apply_base(a.base, None)
    except ValueError as e:
        print(f"accuracy_cost: {e}", file=sys.stderr)
        return 2
    name = os.path.splitext(os.path.basename(a.scene))[0]
    out = a.out or os.path.join(E.ROOT, "out", "accuracy_cost", name)
    os.makedirs(out, exist_ok=True)
    eng = E.Engine(a.lib)
    with tempfile.TemporaryDirectory(prefix="accuracy_cost_") as tmp:
        raw = load(a.scene, a.lib, tmp)
    if a.threads is not None:
        raw.setdefault("settings", {})["threads"] = a.threads
    scene, warnings = eng.normalise(raw)
    for w in warnings:
        print(f"accuracy_cost: scene warning: {w}", file=sys.stderr)
    try:
        scene = A.apply_base(a.base, scene)
    except ValueError as e:
        print(f"accuracy_cost: {e}", file=sys.stderr)
        return 2
    st = scene["settings"]
    size = a.size
    if a.quick and size is None and st["resolution_x"] * st["percentage"] // 100 > QUICK_WIDTH:
        size = max(1, QUICK_WIDTH * 100 // st["resolution_x"])
    if size is not None:
        resize(st, size)
    table = A.with_reference(a.ref, scene=scene)
    axis_list = A.pick(a.axes, table)
    load_start = os.getloadavg()[0]
    control_runs = 3 if a.quick else control.CONTROL_RUNS
    control_start = control.measure(eng, control_runs)
    cache = None if a.no_cache else ReferenceCache(a.cache)
    res = run_sweep(eng, scene, axis_list, runs=a.runs, reference_runs=a.reference_runs,
                    quick=a.quick, cache=cache, verify_reference=a.verify_reference,
                    refresh_reference=a.refresh_reference,
                    progress=not a.no_progress, log=lambda m: print(m, file=sys.stderr),
                    table=table)
    meta = {"scene_name": name, "scene_path": a.scene,
            "command": " ".join(shlex.quote(x) for x in ["tools/accuracy_cost"] + (
                sys.argv[1:] if argv is None else list(argv))),
            "width": st["resolution_x"] * st["percentage"] // 100,
            "height": st["resolution_y"] * st["percentage"] // 100,
            "threads": st["threads"] or f"all ({os.cpu_count()})", "library": eng.version,
            "date": time.strftime("%Y-%m-%d %H:%M"), "cpus": os.cpu_count(),
            "load_start": load_start, "load_end": os.getloadavg()[0], "runs": a.runs,
            "control_start": control_start, "control_end": control.measure(eng, control_runs),
            "control_runs": control_runs}
    report.write_csv(os.path.join(out, "results.csv"), res)
    md = report.markdown(res, meta)
    with open(os.path.join(out, "results.md"), "w") as f:
        f.write(md)
    report.plot(os.path.join(out, "error_vs_time.png"), res,
                f"{name}: error against time ({meta['width']}x{meta['height']})")
    report.contact_sheet(os.path.join(out, "contact_sheet.png"), res)
    print(report.table(res))
    print(f"machine control: {meta['control_start'] * 1e3:.1f} ms at the start, "
          f"{meta['control_end'] * 1e3:.1f} ms at the end")
    for line in report.order_lines(res):
        print(line)
    for n in res.notes:
        print(f"note: {n}")
    print(f"outputs in {out}: results.csv results.md error_vs_time.png contact_sheet.png")
    return 0
