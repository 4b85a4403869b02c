# SPDX-License-Identifier: GPL-2.0-or-later
"""Outputs of a sweep: results.csv, results.md, error_vs_time.png (Pareto
front marked) and contact_sheet.png."""

import csv
import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib import transforms  # noqa: E402

CSV_FIELDS = ("axis", "value", "label", "own", "time_s", "time_min_s", "time_max_s",
              "prepare_s", "runs", "x_scene_time", "rmse", "max_error", "psnr_db",
              "rmse_vs_axis_finest", "pareto", "repeatable", "cached_time", "camera_samples",
              "volume_samples", "shadow_rays", "shadow_march_samples", "light_cache_bytes")


def _num(x, fmt=".4g"):
    if x is None:
        return ""
    if isinstance(x, float) and math.isinf(x):
        return "inf"
    return format(x, fmt)


def row_dict(r, base_time):
    p = r.point
    st = p.stats or {}
    return {"axis": r.axis, "value": r.value, "label": r.label, "own": int(r.own),
            "time_s": f"{p.time:.6f}", "time_min_s": f"{min(p.times):.6f}",
            "time_max_s": f"{max(p.times):.6f}",
            "prepare_s": f"{sorted(p.prepares)[len(p.prepares) // 2]:.6f}",
            "runs": len(p.times), "x_scene_time": f"{p.time / base_time:.4f}",
            "rmse": f"{p.rmse:.6g}", "max_error": f"{p.max_error:.6g}",
            "psnr_db": _num(p.psnr, ".3f"), "rmse_vs_axis_finest": _num(r.rmse_axis, ".6g"),
            "pareto": int(p.pareto), "repeatable": int(p.repeatable),
            "cached_time": int(p.cached_time),
            **{k: st.get(k, "") for k in ("camera_samples", "volume_samples", "shadow_rays",
                                          "shadow_march_samples", "light_cache_bytes")}}


def write_csv(path, res):
    base = res.rows[0].point.time
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, CSV_FIELDS)
        w.writeheader()
        for r in res.rows:
            w.writerow(row_dict(r, base))


def order_lines(res):
    """One sentence per fitted axis."""
    out = []
    for name, o in res.orders.items():
        iso, ref = o["isolated"], o["reference"]
        f = ", ".join(f"{v:g}" for v in o["factors"])
        if iso is None:
            out.append(f"{name}: no order: the error does not change with the step "
                       f"(factors {f})")
            continue
        s = (f"{name}: order p = {iso[0]:.2f} (R^2 {iso[2]:.3f}, {iso[3]} points, factors {f}, "
             f"error against {name} x{o['finest']:g} with the other settings as the scene's)")
        if ref is not None:
            s += f"; against the converged reference p = {ref[0]:.2f} (R^2 {ref[2]:.3f})"
        out.append(s)
    return out


def table(res, axis=None):
    """Markdown table of the rows of `axis` (all rows when None)."""
    base = res.rows[0].point.time
    hdr = ("| axis | value | time (s) | x scene | RMSE | max error | PSNR (dB) | Pareto "
           "| RMSE vs axis finest |\n|---|---|---:|---:|---:|---:|---:|:---:|---:|\n")
    lines = []
    for r in res.rows:
        if axis is not None and r.axis != axis:
            continue
        p = r.point
        t = f"{p.time:.3f}" + (" (cached)" if p.cached_time else "")
        lab = f"**{r.label}**" if r.own and r.axis != "scene" else r.label
        lines.append(f"| {r.axis} | {lab} | {t} | {p.time / base:.3g} | {p.rmse:.3g} | "
                     f"{p.max_error:.3g} | {_num(p.psnr, '.1f')} | {'*' if p.pareto else ''} | "
                     f"{_num(r.rmse_axis, '.3g')} |")
    return hdr + "\n".join(lines) + "\n"


def markdown(res, meta):
    out = [f"# What accuracy costs in time: {meta['scene_name']}", ""]
    out += [f"Command: `{meta['command']}`", ""]
    out += [f"- scene: `{meta['scene_path']}`, {meta['width']}x{meta['height']} pixels, "
            f"threads {meta['threads']}",
            f"- library {meta['library']}; {meta['date']}; {meta['cpus']} CPUs, load average "
            f"{meta['load_start']:.2f} at the start and {meta['load_end']:.2f} at the end",
            f"- machine control (tools/accuracy/control.py: a fixed 64 x 48 cloud on one "
            f"thread, median of {meta['control_runs']}): {meta['control_start'] * 1e3:.1f} ms "
            f"at the start, {meta['control_end'] * 1e3:.1f} ms at the end; compare times "
            f"taken at the same control",
            f"- time: median of {meta['runs']} runs (in rounds) of the library's frame time "
            f"(RE_Stats time_prepare + time_render, what biclouds prints as `Time:`)",
            "- error: RMSE, maximum and PSNR (peak 1) over the RGBA float image against the "
            "converged reference: " + ", ".join(f"{a} {v}" for a, v in res.reference_settings)
            + (" (reused from the cache)" if res.reference_hit else ""),
            "- one axis at a time, the others at the scene's own values (bold); "
            "`*`: on the Pareto front of error against time over all settings",
            f"- sweep wall time {res.wall:.1f} s", ""]
    for name, reason in res.skipped:
        out.append(f"- {name} not swept: {reason}")
    if res.skipped:
        out.append("")
    out += ["## All settings", "", table(res)]
    if res.orders:
        out += ["## Convergence order", ""]
        out += [f"- {line}" for line in order_lines(res)] + [""]
    if res.notes:
        out += ["## Notes", ""] + [f"- {n}" for n in res.notes] + [""]
    out += ["![error against time](error_vs_time.png)", "",
            "![contact sheet](contact_sheet.png)", ""]
    return "\n".join(out)


def _axis_names(res):
    names = []
    for r in res.rows:
        if r.axis not in names and r.axis not in ("scene", "converged"):
            names.append(r.axis)
    return names


def _series(ax, res, error, floor):
    """One line per axis of (time, error(row)), errors of 0 drawn at floor."""
    markers = "osD^v<>ph"
    for i, name in enumerate(_axis_names(res)):
        rs = [r for r in res.rows if r.axis == name]
        xs = [r.point.time for r in rs]
        ys = [max(error(r), floor) for r in rs]
        ax.plot(xs, ys, marker=markers[i % len(markers)], ls="-", lw=0.8, ms=5, label=name)
        for r, x, y in zip(rs, xs, ys):
            ax.annotate(r.label.split(" (")[0], (x, y), fontsize=6, xytext=(3, 3),
                        textcoords="offset points")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("render time (s, median)")
    ax.grid(True, which="both", alpha=0.3)


def _floor(values):
    pos = [v for v in values if v and v > 0]
    return min(pos) / 3 if pos else 1e-6


def plot(path, res, title):
    """Left: RMSE against the converged render, the Pareto front marked.
    Right: each axis's own error (against its finest value), the others at
    the scene's values."""
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(13, 5.5), dpi=100)
    floor = _floor([p.rmse for p in res.points])
    _series(ax, res, lambda r: r.point.rmse, floor)
    base = res.rows[0].point
    ax.plot([base.time], [max(base.rmse, floor)], "k*", ms=12, label="scene as is")
    conv = res.rows[-1].point
    ax.axvline(conv.time, color="grey", ls=":", lw=1)
    ax.text(conv.time, 0.5, "converged (error 0) ", fontsize=7, rotation=90, ha="right",
            va="center", color="grey",
            transform=transforms.blended_transform_factory(ax.transData, ax.transAxes))
    front = sorted((p.time, p.rmse) for p in res.points if p.pareto and p.rmse > 0)
    if front:
        fx, fy = zip(*front)
        ax.step(fx, fy, where="post", color="k", lw=1.5, alpha=0.5, label="Pareto front")
        ax.plot(fx, fy, "o", mfc="none", mec="k", ms=10)
    ax.set_ylabel("RMSE against the converged render")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=7)
    if any(p.rmse == 0 for p in res.points if p is not conv):
        ax.text(0.01, 0.01, f"error 0 drawn at {floor:.2g}", transform=ax.transAxes, fontsize=6)
    floor2 = _floor([r.rmse_axis for r in res.rows])
    _series(ax2, res, lambda r: r.rmse_axis or 0.0, floor2)
    ax2.set_ylabel("RMSE against the axis's finest value (its own error)")
    ax2.set_title(f"each axis alone; its finest value drawn at {floor2:.2g}", fontsize=10)
    ax2.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def contact_sheet(path, res):
    """One row per axis (first row: the scene and the converged render)."""
    groups = [[r for r in res.rows if r.axis in ("scene", "converged")]]
    groups += [[r for r in res.rows if r.axis == n] for n in _axis_names(res)]
    ncol = max(len(g) for g in groups)
    th = res.rows[0].point.thumb
    aspect = th.shape[0] / th.shape[1]
    cw = 1.9
    fig, axs = plt.subplots(len(groups), ncol, figsize=(cw * ncol, (cw * aspect + 0.5) *
                                                        len(groups)), dpi=100, squeeze=False)
    for gi, g in enumerate(groups):
        for ci in range(ncol):
            a = axs[gi][ci]
            a.axis("off")
            if ci >= len(g):
                continue
            r = g[ci]
            a.imshow(r.point.thumb, interpolation="nearest")
            a.set_title(f"{r.axis} {r.label.split(' (')[0]}\n{r.point.time:.3g} s  "
                        f"RMSE {r.point.rmse:.2g}", fontsize=6.5,
                        fontweight="bold" if r.own else "normal")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
