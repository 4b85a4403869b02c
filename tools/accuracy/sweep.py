# SPDX-License-Identifier: GPL-2.0-or-later
"""The sweep: every point of every axis rendered `runs` times, in rounds (all
points once, then all again) so that a change of machine load during the run
spreads over every point instead of biasing one axis; the image of the first
round is compared with the converged reference."""

import hashlib
import json
import os
import random
import statistics
import time
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from . import axes as A
from . import metrics as M
from .engine import frame_time
from .progress import Progress

CACHE_FORMAT = 1      # part of the reference's cache key: bump when the cache layout changes
FIT_MIN_RATIO = 4.0   # order fit uses steps >= 4x the axis's finest: the finest's own error
                      # is then at most 1/4 of the point's (order 1), so it bends the fit little
THUMB_WIDTH = 160     # contact sheet thumbnail width in pixels


def scene_hash(scene):
    return hashlib.sha256(json.dumps(scene, sort_keys=True).encode()).hexdigest()


def reference_key(ref_scene):
    """Cache key of a converged reference: the reference scene, i.e. the scene
    with the reference settings applied, so both are in it.  The library build
    is not in the key (every rebuild would throw the reference away); it is
    kept in the metadata and a different one is reported."""
    blob = json.dumps({"format": CACHE_FORMAT, "scene": ref_scene}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:32]


class ReferenceCache:
    """<dir>/<key>.npy (RGBA float32, rows bottom first) and <key>.json (metadata)."""

    def __init__(self, directory):
        self.dir = directory

    def _paths(self, key):
        return os.path.join(self.dir, key + ".npy"), os.path.join(self.dir, key + ".json")

    def load(self, key):
        npy, meta = self._paths(key)
        if not (os.path.exists(npy) and os.path.exists(meta)):
            return None
        try:
            with open(meta) as f:
                return np.load(npy), json.load(f)
        except (OSError, ValueError):
            return None

    def store(self, key, img, meta):
        os.makedirs(self.dir, exist_ok=True)
        npy, mpath = self._paths(key)
        tmp = f"{npy}.{os.getpid()}.tmp.npy"
        np.save(tmp, img)
        os.replace(tmp, npy)
        with open(mpath + ".tmp", "w") as f:
            json.dump(meta, f, indent=1)
        os.replace(mpath + ".tmp", mpath)


def thumbnail(img, width=THUMB_WIDTH):
    """Display image: top row first, premultiplied colour over a grey checker,
    clipped and sRGB encoded (Blender's Standard view), block-averaged down to
    at most `width` pixels."""
    h, w = img.shape[:2]
    k = max(1, -(-w // width))
    hh, ww = h // k * k, w // k * k
    im = img[:hh, :ww].astype(np.float64)
    if k > 1:
        im = im.reshape(hh // k, k, ww // k, k, -1).mean(axis=(1, 3))
    im = im[::-1]
    rgb, a = im[..., :3], im[..., 3:4] if im.shape[2] > 3 else np.ones(im.shape[:2] + (1,))
    yy, xx = np.mgrid[0:im.shape[0], 0:im.shape[1]]
    checker = np.where(((yy // 8) + (xx // 8)) % 2 == 0, 0.4, 0.6)[..., None]
    c = np.clip(rgb + (1.0 - np.clip(a, 0, 1)) * checker, 0.0, 1.0)
    srgb = np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.power(c, 1 / 2.4) - 0.055)
    return (srgb * 255 + 0.5).astype(np.uint8)


@dataclass
class Point:
    """One distinct scene variant (rows of different axes may share one)."""
    scene: dict
    label: str
    runs: int
    times: list = field(default_factory=list)
    prepares: list = field(default_factory=list)
    hashes: list = field(default_factory=list)
    stats: Optional[dict] = None
    thumb: Optional[np.ndarray] = None
    rmse: float = 0.0
    max_error: float = 0.0
    psnr: float = float("inf")
    cached_time: bool = False
    pareto: bool = False

    @property
    def time(self):
        return statistics.median(self.times)

    @property
    def repeatable(self):
        return len(set(self.hashes)) <= 1


@dataclass
class Row:
    axis: str
    value: object
    label: str
    own: bool
    point: Point
    rmse_axis: Optional[float] = None   # RMSE against this axis's finest point


@dataclass
class Result:
    scene: dict
    rows: list
    points: list
    orders: dict            # axis -> {"isolated": fit or None, "reference": fit or None, ...}
    skipped: list           # (axis, reason)
    reference_hit: bool
    reference_settings: list
    notes: list
    wall: float = 0.0


def _settle_errors(p, img, ref):
    p.rmse, p.max_error, p.psnr = M.rmse(img, ref), M.max_error(img, ref), M.psnr(img, ref)


def run_sweep(engine, scene, axis_list, runs=3, reference_runs=1, quick=False, cache=None,
              verify_reference=False, refresh_reference=False, progress=True, log=print,
              table=A.AXES):
    """Sweep `scene` (normalised) over `axis_list` (axes of `table`, whose
    finest values make the reference); returns a Result."""
    t_start = time.perf_counter()
    ref_scene, ref_settings = A.reference(scene, table)
    key = reference_key(ref_scene)
    points = {}

    def point(s, label, n):
        h = scene_hash(s)
        if h not in points:
            points[h] = Point(s, label, n)
        points[h].runs = max(points[h].runs, n)
        return points[h]

    base = point(scene, "scene as is", runs)
    rows = [Row("scene", "as is", "as is", True, base)]
    skipped, axis_rows = [], []
    for ax in axis_list:
        if not ax.select(scene):
            skipped.append((ax.name, "nothing in the scene uses it"))
            continue
        arows = []
        for v in ax.sweep_values(scene, quick):
            lab = ax.label(scene, v)
            p = point(ax.apply(scene, v), f"{ax.name} {lab}", runs)
            arows.append(Row(ax.name, v, lab, p is base, p))
        rows += arows
        axis_rows.append((ax, arows))
    conv_runs = 1 if quick else reference_runs
    conv = point(ref_scene, "converged", conv_runs)
    rows.append(Row("converged", "all finest", "all finest", conv is base, conv))

    hit = cache.load(key) if cache and not refresh_reference else None
    verify = verify_reference or quick
    total = sum(p.runs for p in points.values())
    if hit is not None and not verify:
        total -= 1  # the converged setting's first run is the cached one
    bar = Progress(total, enabled=progress)
    notes, seen_warnings = [], set()

    def render(p, round_):
        bar.start(f"{p.label} (run {round_ + 1}/{p.runs})")
        img, st, warnings = engine.render(p.scene, bar.render_progress)
        for w in warnings:
            if w not in seen_warnings:
                seen_warnings.add(w)
                notes.append(f"{p.label}: library warning: {w}")
        t = frame_time(st)
        p.times.append(t)
        p.prepares.append(st["time_prepare"])
        p.hashes.append(hashlib.sha1(img.tobytes()).hexdigest())
        if round_ == 0:
            p.stats = st
            p.thumb = thumbnail(img)
        bar.finish(f"{t:.3f} s")
        return img, st

    # the reference first
    images = {}  # id(point) -> round-1 image, while an axis still needs it
    if hit is not None:
        ref, meta = hit
        log(f"reference: reused {key} from {cache.dir} (rendered {meta.get('date', '?')} "
            f"in {meta.get('time', float('nan')):.3f} s)")
        if meta.get("library_sha256") != engine.lib_hash:
            notes.append(f"the reference was rendered on {meta.get('date', '?')} by another "
                         f"build of the library: --verify-reference compares it with this "
                         f"build's, --refresh-reference renders it again")
            log("reference: " + notes[-1])
        if not verify:
            conv.times, conv.prepares = [meta["time"]], [meta.get("time_prepare", 0.0)]
            conv.hashes = [meta.get("image_sha1", "")]
            conv.stats, conv.thumb, conv.cached_time = meta.get("stats"), thumbnail(ref), True
            images[id(conv)] = ref
    else:
        log("reference: rendering " + ", ".join(f"{a} {v}" for a, v in ref_settings))
        ref, st = render(conv, 0)
        images[id(conv)] = ref
        meta = {"date": time.strftime("%Y-%m-%d %H:%M:%S"), "time": frame_time(st),
                "time_prepare": st["time_prepare"], "stats": st, "library": engine.version,
                "image_sha1": conv.hashes[0], "reference_settings": ref_settings,
                "library_sha256": engine.lib_hash}
        if cache:
            cache.store(key, ref, meta)
        log(f"reference: rendered in {frame_time(st):.3f} s, stored as {key}"
            + (f" in {cache.dir}" if cache else ""))

    def first(p):
        """The round-1 image of p, rendering it (and its errors) if not done."""
        if id(p) not in images:
            assert not p.times, p.label  # images are kept while an axis needs them
            img, _ = render(p, 0)
            _settle_errors(p, img, ref)
            images[id(p)] = img
        return images[id(p)]

    # round 1, axis by axis: each axis's finest point first, so that every row
    # gets its error against it (the axis's own error, the others at the
    # scene's values); images are dropped once no axis left needs them
    pending = {}
    for _, arows in axis_rows:
        for pid in {id(r.point) for r in arows}:
            pending[pid] = pending.get(pid, 0) + 1
    first(base)
    for ax, arows in axis_rows:
        fimg = first(points[scene_hash(ax.apply(scene, ax.finest))])
        for r in arows:
            r.rmse_axis = M.rmse(first(r.point), fimg)
        for pid in {id(r.point) for r in arows}:
            pending[pid] -= 1
            if pending[pid] == 0 and pid not in (id(base), id(conv)):
                images.pop(pid, None)
    first(conv)
    images.clear()

    # later rounds in a shuffled order (seeded: reproducible), so that a render
    # slowed by the one before it (a big light cache freed, say) is not always
    # the same setting
    for round_ in range(1, max(p.runs for p in points.values())):
        order = list(points.values())
        random.Random(round_).shuffle(order)
        for p in order:
            if round_ < p.runs and len(p.times) == round_:
                render(p, round_)
    bar.close()

    for p in points.values():
        if not p.repeatable:
            notes.append(f"{p.label}: runs gave different images (the render is not "
                         f"deterministic); errors are of the first run")
    if conv.rmse != 0.0:
        notes.append(f"the converged setting rendered now differs from the cached reference "
                     f"(RMSE {conv.rmse:.3g}): the library changed (--refresh-reference) or "
                     f"the render is not deterministic")

    # Pareto front over distinct points
    plist = list(points.values())
    for p, on in zip(plist, M.pareto_front([(p.time, p.rmse) for p in plist])):
        p.pareto = on

    orders = {}
    for ax, arows in axis_rows:
        if not ax.fit_order:
            continue
        use = [r for r in arows if r.value >= FIT_MIN_RATIO * ax.finest]
        orders[ax.name] = {
            "isolated": M.convergence_order([r.value for r in use], [r.rmse_axis for r in use]),
            "reference": M.convergence_order([r.value for r in use], [r.point.rmse for r in use]),
            "factors": [r.value for r in use], "finest": ax.finest}
    return Result(scene, rows, plist, orders, skipped, hit is not None, ref_settings, notes,
                  time.perf_counter() - t_start)
