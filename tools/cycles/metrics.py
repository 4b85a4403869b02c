# SPDX-License-Identifier: GPL-2.0-or-later
"""Image errors and log-log curves for tools/bench_cycles.

Errors are over all pixels and the R, G, B channels, relative to the mean of
the reference's R, G, B over the whole image:  rel_rmse = sqrt(mean((x - r)^2)) / mean(r).

A Monte Carlo render X_N with N samples is unbiased around its converged
image mu_N=inf with per-pixel variance v/N, so two renders A, B with
independent seeds give  E mean((A - B)^2) = 2 E mean((A - mu)^2):  the error of
one render against the renderer's own converged image is
sqrt(mean((A - B)^2) / 2), with no converged render needed.  Against another
image R (the other renderer's converged render), the pair's mean M = (A + B)/2
has  E mean((M - R)^2) = mean((mu - R)^2) + E mean((A - B)^2) / 4,  so the
systematic difference  sqrt(mean((mu - R)^2))  is estimated by subtracting the
noise term."""

import math

import numpy as np

# A curve whose log-log slope is flatter than this is not falling: extrapolating
# it to the target would be meaningless (or overflow).
MIN_FALL_SLOPE = 0.05


def rgb(img):
    return np.asarray(img, dtype=np.float64)[..., :3]


def mse(a, b):
    return float(np.mean((rgb(a) - rgb(b)) ** 2))


def rel_rmse(img, ref):
    return math.sqrt(mse(img, ref)) / float(np.mean(rgb(ref)))


def noise_rel_rmse(a, b, ref_mean):
    """Error of one of two independent-seed renders against their common
    converged image, relative to ref_mean."""
    return math.sqrt(mse(a, b) / 2.0) / ref_mean


def systematic_rel_rmse(a, b, ref):
    """(systematic, noise term) RMSE between the converged image of the pair
    A, B and `ref`, both relative to the mean of ref."""
    m = 0.5 * (rgb(a) + rgb(b))
    noise2 = mse(a, b) / 4.0
    sys2 = mse(m, ref) - noise2
    mean = float(np.mean(rgb(ref)))
    return math.sqrt(max(sys2, 0.0)) / mean, math.sqrt(noise2) / mean


def block_mean(img, k):
    """k x k block averages (edges cropped to a multiple of k)."""
    a = np.asarray(img, dtype=np.float64)
    h, w = (a.shape[0] // k) * k, (a.shape[1] // k) * k
    a = a[:h, :w]
    return a.reshape(h // k, k, w // k, k, -1).mean(axis=(1, 3))


def alpha_rmse(a, b):
    return math.sqrt(float(np.mean((np.asarray(a)[..., 3] - np.asarray(b)[..., 3]) ** 2)))


def loglog_at(xs, ys, x):
    """y at x by straight-line interpolation of log y against log x between
    the two measured points bracketing x (xs increasing); None outside."""
    lx = math.log(x)
    for i in range(len(xs) - 1):
        x0, x1 = xs[i], xs[i + 1]
        if x0 <= x <= x1:
            f = (lx - math.log(x0)) / (math.log(x1) - math.log(x0)) if x1 > x0 else 0.0
            return math.exp(math.log(ys[i]) + f * (math.log(ys[i + 1]) - math.log(ys[i])))
    return None


def loglog_fit(xs, ys):
    """(slope, intercept) of the least-squares line log y = s log x + c."""
    s, c = np.polyfit(np.log(xs), np.log(ys), 1)
    return float(s), float(c)


def crossing(xs, errs, target, tail):
    """Where the error curve errs(xs) (xs increasing, errors falling) reaches
    `target`: (x, how) with how "interpolated" between bracketing points on
    the log-log curve, or "extrapolated" along the least-squares log-log line
    of the last `tail` points, whose slope is returned too."""
    for i in range(len(xs) - 1):
        e0, e1 = errs[i], errs[i + 1]
        if e0 >= target >= e1 and e0 > e1:
            f = (math.log(e0) - math.log(target)) / (math.log(e0) - math.log(e1))
            x = math.exp(math.log(xs[i]) + f * (math.log(xs[i + 1]) - math.log(xs[i])))
            return x, "interpolated", None
    if errs[0] <= target:
        return xs[0], "reached at the first point", None
    s, c = loglog_fit(xs[-tail:], errs[-tail:])
    if s > -MIN_FALL_SLOPE:
        raise ValueError(f"error does not fall with x (log-log slope {s:.2f})")
    return math.exp((math.log(target) - c) / s), "extrapolated", s
