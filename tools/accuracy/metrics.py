# SPDX-License-Identifier: GPL-2.0-or-later
"""Image errors, the Pareto front of (time, error) points and the convergence
order of error against step."""

import math

import numpy as np

# PSNR peak: 1.0 is display white of a float image (values above it are HDR).
PSNR_PEAK = 1.0


def rmse(a, b):
    """Root mean square difference over every pixel and channel:
    sqrt(sum((a - b)^2) / n)."""
    d = np.asarray(a, np.float64) - np.asarray(b, np.float64)
    return float(math.sqrt(np.mean(d * d))) if d.size else 0.0


def max_error(a, b):
    """Largest absolute difference of any channel of any pixel."""
    d = np.abs(np.asarray(a, np.float64) - np.asarray(b, np.float64))
    return float(d.max()) if d.size else 0.0


def psnr(a, b, peak=PSNR_PEAK):
    """10 log10(peak^2 / MSE) in dB; infinite for identical images."""
    e = rmse(a, b)
    if e == 0.0:
        return math.inf
    return 20.0 * math.log10(peak / e)


def pareto_front(points):
    """Mask of the points (time, error) no other point beats: a point is
    dominated when another has time <= and error <= with one of them <.
    Duplicated points are all kept."""
    pts = [(float(t), float(e)) for t, e in points]
    mask = []
    for i, (t, e) in enumerate(pts):
        dominated = any((t2 <= t and e2 <= e and (t2 < t or e2 < e))
                        for j, (t2, e2) in enumerate(pts) if j != i)
        mask.append(not dominated)
    return mask


def convergence_order(steps, errors):
    """Least-squares fit of log(error) = log(C) + p log(step) over the points
    with error > 0.  Returns (p, C, r2, n) or None with fewer than 2 points or
    one step only."""
    pairs = [(float(h), float(e)) for h, e in zip(steps, errors) if h > 0 and e > 0]
    if len(pairs) < 2 or len({h for h, _ in pairs}) < 2:
        return None
    x = np.log([h for h, _ in pairs])
    y = np.log([e for _, e in pairs])
    A = np.vstack([x, np.ones_like(x)]).T
    (p, logc), *_ = np.linalg.lstsq(A, y, rcond=None)
    fit = A @ np.array([p, logc])
    ss_res = float(np.sum((y - fit) ** 2))
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    r2 = 1.0 - ss_res / ss_tot if ss_tot > 0 else 1.0
    return float(p), float(math.exp(logc)), r2, len(pairs)
