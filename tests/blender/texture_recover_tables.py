# SPDX-License-Identifier: GPL-2.0-or-later
# Recovers the lattice tables of Blender's noise bases by evaluating Blender 3.4.1 itself
# (Texture.evaluate), and prints them as the C arrays of texture_noise.c.
#   blender -b --factory-startup --python tests/blender/texture_recover_tables.py -- tables.inc
# Not part of the test suite (it documents where the tables come from; ~30 s).
#
# 1. Blender Original noise at lattice point L has value 0.5 and gradient
#    grad[hash[Lz + hash[Ly + hash[Lx]]]] (lattice of the texture coordinate + 1); along a
#    lattice edge it is an exact cubic in the two end gradients, so two evaluations per edge
#    give both.  A z-run of 256 lattice points shows every gradient once (a permutation);
#    labelling gradients by that run turns the other runs into offsets, from which the
#    permutation follows up to two unknowns found by exhaustive search.
# 2. Gradients refined by least squares over 31 samples per edge, for Blender Original and
#    for Original Perlin (which uses the same gradients, indexed by the lattice sum, with the
#    lattice shifted by 10000 mod 256 = 16), averaged, rounded to six decimals.
# 3. Voronoi feature points: squared-distance F1 = |p - f|^2 is fitted by least squares
#    around each feature (cells found through the same hash), rounded to six decimals.
import itertools
import sys

import bpy
import numpy as np


def evaluator(ttype, **props):
    tex = bpy.data.textures.new("probe", ttype)
    for k, v in props.items():
        setattr(tex, k, v)
    return lambda pts: np.array([tex.evaluate(tuple(p))[3] for p in pts])


def cubic(u):
    return 1 - 3 * u * u + 2 * u * u * u


def scurve(u):
    return u * u * (3 - 2 * u)


def edge_gradients(ev, lattice, weights, T):
    """Per lattice point and axis, least-squares (near, far) gradient components."""
    A = np.c_[weights[0](T), weights[1](T)]
    pts = []
    for L in lattice:
        for ax in range(3):
            for t in T:
                q = [float(c) for c in L]
                q[ax] += t
                pts.append(q)
    v = ev(pts).reshape(len(lattice), 3, len(T)) - 0.5
    return {L: np.array([np.linalg.lstsq(A, v[i, ax], rcond=None)[0][0] for ax in range(3)])
            for i, L in enumerate(lattice)}


def main():
    out = sys.argv[sys.argv.index('--') + 1]
    org = evaluator('CLOUDS', noise_basis='BLENDER_ORIGINAL', noise_depth=0, noise_scale=1.0,
                    use_clamp=False)
    per = evaluator('CLOUDS', noise_basis='ORIGINAL_PERLIN', noise_depth=0, noise_scale=1.0,
                    use_clamp=False)
    w_org = (lambda T: cubic(T) * T, lambda T: cubic(1 - T) * (T - 1))
    w_per = (lambda T: 0.75 * (1 - scurve(T)) * T, lambda T: 0.75 * scurve(T) * (T - 1))
    # -- 1. the permutation
    lat = [(0, 0, z) for z in range(256)]
    lat += [(0, y, z) for y in range(1, 256) for z in range(4)]
    lat += [(x, 0, z) for x in range(1, 40) for z in range(4)]
    G = edge_gradients(org, lat, w_org, np.array([0.25, 0.75]))
    R = np.array([G[(0, 0, z)] for z in range(256)])

    def label(g):
        return int(np.linalg.norm(R - g, axis=1).argmin())

    def offset(x, y):
        ls = [label(G[(x, y, z)]) for z in range(4)]
        assert all((ls[0] + z) % 256 == ls[z] for z in range(4))
        return ls[0]
    P = [offset(0, y) for y in range(256)]
    E = [offset(x, 0) for x in range(1, 40)]
    sols = [(a, c) for a in range(256) for c in range(256)
            if (P[(-a) % 256] + c) % 256 == a
            and all(P[((P[(x - a) % 256] + c) % 256 - a) % 256] == E[x - 1] for x in range(1, 40))]
    assert len(sols) == 1, sols
    a, c = sols[0]
    H = [(P[(j - a) % 256] + c) % 256 for j in range(256)]   # H[j] = hash[j + 1]
    hsh = [H[(j - 1) % 256] for j in range(256)]
    # -- 2. gradients, refined
    T = np.arange(1, 32) / 32.0
    est = {}
    for ev, w, idx in (
            (org, w_org, lambda x, y, z: hsh[(z + 1 + hsh[(y + 1 + hsh[(x + 1) % 256]) % 256]) % 256]),
            (per, w_per, lambda x, y, z: (z + 16 + hsh[(y + 16 + hsh[(x + 16) % 256]) % 256]) % 256)):
        cand = {}
        for L in itertools.product(range(12), repeat=3):
            cand.setdefault(idx(*L), []).append(L)
        lat = [L for i in range(256) for L in cand[i][:3]]
        g = edge_gradients(ev, lat, w, T)
        acc = np.zeros((256, 3))
        n = np.zeros(256)
        for L in lat:
            acc[idx(*L)] += g[L]
            n[idx(*L)] += 1
        est[len(est)] = acc / n[:, None]
    grad = np.round((est[0] + est[1]) / 2, 6)
    # -- 3. Voronoi feature points
    vor = evaluator('VORONOI', distance_metric='DISTANCE_SQUARED', weight_1=1.0, weight_2=0.0,
                    weight_3=0.0, weight_4=0.0, noise_intensity=1.0, noise_scale=1.0,
                    use_clamp=False)

    def cidx(x, y, z):
        return hsh[(hsh[(hsh[z % 256] + y) % 256] + x) % 256]
    cells = {}
    for cc in sorted(itertools.product(range(-6, 7), repeat=3), key=lambda c: max(map(abs, c))):
        cells.setdefault(cidx(*cc), []).append(cc)
    h = 0.02
    coarse = np.zeros((256, 3))
    for i in range(256):
        found = None
        for cc in cells[i][:3]:
            for s in itertools.product((0.25, 0.75), repeat=3):
                q = np.array(cc, float) + s
                pts = [q] + [q + sg * h * np.eye(3)[ax] for ax in range(3) for sg in (1, -1)]
                d = vor(pts)
                f = np.array([q[ax] - (d[1 + 2 * ax] - d[2 + 2 * ax]) / (4 * h) for ax in range(3)])
                if abs(((q - f) ** 2).sum() - d[0]) < 2e-6 and tuple(np.floor(f).astype(int)) == cc:
                    found = f - np.array(cc)
                    break
            if found is not None:
                break
        assert found is not None, i
        coarse[i] = found
    rng = np.random.default_rng(1)
    point = np.zeros((256, 3))
    for i in range(256):
        ests = []
        for cc in cells[i][:8]:
            f = np.array(cc) + coarse[i]
            dirs = rng.normal(size=(24, 3))
            dirs /= np.linalg.norm(dirs, axis=1)[:, None]
            Pp = (f + dirs * rng.uniform(0.04, 0.08, size=(24, 1))).astype(np.float32).astype(float)
            d = vor(Pp)
            A = np.c_[-2 * Pp, np.ones(len(Pp))]
            b = d - (Pp ** 2).sum(1)
            sol = np.linalg.lstsq(A, b, rcond=None)[0]
            if np.abs(A @ sol - b).max() < 1e-5:
                ests.append((cc, sol[:3] - np.array(cc)))
        for ax in range(3):
            w = np.array([1.0 / (abs(e[0][ax]) + 1) ** 2 for e in ests])
            point[i, ax] = (w * np.array([e[1][ax] for e in ests])).sum() / w.sum()
    point = np.round(point, 6)
    with open(out, "w") as f:
        f.write("static const unsigned char noise_hash[256] = {\n")
        for i in range(0, 256, 16):
            f.write("    " + ", ".join("%3d" % v for v in hsh[i:i + 16]) + ",\n")
        f.write("};\n")
        for name, tab in (("noise_grad", grad), ("noise_cellpoint", point)):
            f.write("static const float %s[256][3] = {\n" % name)
            for r in tab:
                f.write("    {%sf, %sf, %sf},\n" % tuple("%.6f" % v for v in r))
            f.write("};\n")


main()
