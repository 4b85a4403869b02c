# SPDX-License-Identifier: GPL-2.0-or-later
# Runs inside Blender 3.4:  blender -b --factory-startup --python tests/blender/texture_parity.py -- out.json
# Creates many BI texture configurations with bpy.data.textures.new, evaluates each with
# Texture.evaluate at a fixed set of points (negative and large coordinates included) and
# writes {"configs": [{"name", "type", "props", "ramp", "points", "values"}]} as JSON.
# The C program tests/c/test_texture_parity.c sets the same configurations through the
# RE_scene API and compares.
import json
import math
import random
import sys

import bpy

BASES = ['BLENDER_ORIGINAL', 'ORIGINAL_PERLIN', 'IMPROVED_PERLIN', 'VORONOI_F1', 'VORONOI_F2',
         'VORONOI_F3', 'VORONOI_F4', 'VORONOI_F2_F1', 'VORONOI_CRACKLE', 'CELL_NOISE']


def points(seed, n_small=150, n_mid=40, n_large=30):
    rnd = random.Random(seed)
    pts = [[rnd.uniform(-2, 2) for _ in range(3)] for _ in range(n_small)]
    pts += [[rnd.uniform(-20, 20) for _ in range(3)] for _ in range(n_mid)]
    pts += [[rnd.uniform(-1000, 1000) for _ in range(3)] for _ in range(n_large)]
    pts += [[0.0, 0.0, 0.0], [1.0, -1.0, 0.5], [-0.75, 0.25, 2.0]]
    return pts


def configs():
    out = []

    def add(name, ttype, props=None, ramp=None):
        out.append({"name": name, "type": ttype, "props": props or {}, "ramp": ramp})

    for b in BASES:
        for d in (0, 1, 2, 3, 6):
            add(f"clouds_{b}_d{d}", 'CLOUDS', {"noise_basis": b, "noise_depth": d})
        add(f"clouds_{b}_hard", 'CLOUDS', {"noise_basis": b, "noise_type": 'HARD_NOISE',
                                           "noise_depth": 2})
        add(f"clouds_{b}_size1.3", 'CLOUDS', {"noise_basis": b, "noise_scale": 1.3,
                                              "noise_depth": 1})
        add(f"clouds_{b}_color", 'CLOUDS', {"noise_basis": b, "cloud_type": 'COLOR',
                                            "noise_depth": 2, "saturation": 1.4,
                                            "factor_red": 0.7, "factor_blue": 1.3})
        add(f"wood_{b}", 'WOOD', {"noise_basis": b, "wood_type": 'RINGNOISE', "turbulence": 3.0})
        add(f"marble_{b}", 'MARBLE', {"noise_basis": b, "noise_depth": 3})
        add(f"stucci_{b}", 'STUCCI', {"noise_basis": b, "stucci_type": 'WALL_IN'})
        add(f"musgrave_fbm_{b}", 'MUSGRAVE', {"noise_basis": b, "musgrave_type": 'FBM',
                                              "octaves": 3.5})
        add(f"distnoise_{b}", 'DISTORTED_NOISE', {"noise_basis": b,
                                                   "noise_distortion": 'IMPROVED_PERLIN',
                                                   "distortion": 2.0})
        add(f"distnoise_dist_{b}", 'DISTORTED_NOISE', {"noise_distortion": b,
                                                        "distortion": 1.5})
    for s in (0.05, 0.25, 1.0, 2.0):
        add(f"clouds_size{s}", 'CLOUDS', {"noise_scale": s, "noise_basis": 'IMPROVED_PERLIN'})
    for bri, con in ((1.2, 1.0), (0.7, 2.5), (1.0, 0.3), (1.5, 4.0)):
        add(f"clouds_bricont_{bri}_{con}", 'CLOUDS', {"intensity": bri, "contrast": con})
        add(f"clouds_bricont_noclamp_{bri}_{con}", 'CLOUDS',
            {"intensity": bri, "contrast": con, "use_clamp": False})
    for prog in ('LINEAR', 'QUADRATIC', 'EASING', 'DIAGONAL', 'SPHERICAL', 'QUADRATIC_SPHERE',
                 'RADIAL'):
        for flip in ('HORIZONTAL', 'VERTICAL'):
            add(f"blend_{prog}_{flip}", 'BLEND', {"progression": prog, "use_flip_axis": flip})
    for wt in ('BANDS', 'RINGS', 'BANDNOISE', 'RINGNOISE'):
        for w in ('SIN', 'SAW', 'TRI'):
            add(f"wood_{wt}_{w}", 'WOOD', {"wood_type": wt, "noise_basis_2": w})
    add("wood_hard", 'WOOD', {"wood_type": 'BANDNOISE', "noise_type": 'HARD_NOISE'})
    for mt in ('SOFT', 'SHARP', 'SHARPER'):
        for w in ('SIN', 'SAW', 'TRI'):
            add(f"marble_{mt}_{w}", 'MARBLE', {"marble_type": mt, "noise_basis_2": w})
    add("marble_hard", 'MARBLE', {"noise_type": 'HARD_NOISE', "turbulence": 8.0})
    for d in range(0, 11):
        add(f"magic_d{d}", 'MAGIC', {"noise_depth": d, "turbulence": 3.0 + d})
    add("magic_bricont", 'MAGIC', {"intensity": 1.3, "contrast": 0.6, "saturation": 0.5})
    for st in ('PLASTIC', 'WALL_IN', 'WALL_OUT'):
        add(f"stucci_{st}", 'STUCCI', {"stucci_type": st})
        add(f"stucci_{st}_hard", 'STUCCI', {"stucci_type": st, "noise_type": 'HARD_NOISE',
                                            "turbulence": 20.0})
    add("stucci_bricont", 'STUCCI', {"intensity": 1.3, "contrast": 2.0})
    add("stucci_bricont_noclamp", 'STUCCI', {"intensity": 1.3, "contrast": 2.0,
                                             "use_clamp": False})
    for mg in ('MULTIFRACTAL', 'RIDGED_MULTIFRACTAL', 'HYBRID_MULTIFRACTAL', 'FBM',
               'HETERO_TERRAIN'):
        add(f"musgrave_{mg}", 'MUSGRAVE', {"musgrave_type": mg})
        add(f"musgrave_{mg}_params", 'MUSGRAVE',
            {"musgrave_type": mg, "dimension_max": 0.6, "lacunarity": 2.5, "octaves": 4.3,
             "offset": 0.8, "gain": 1.7, "noise_intensity": 0.8, "noise_basis": 'IMPROVED_PERLIN'})
        add(f"musgrave_{mg}_noclamp", 'MUSGRAVE',
            {"musgrave_type": mg, "octaves": 5.0, "use_clamp": False})
    for metric in ('DISTANCE', 'DISTANCE_SQUARED', 'MANHATTAN', 'CHEBYCHEV', 'MINKOVSKY_HALF',
                   'MINKOVSKY_FOUR', 'MINKOVSKY'):
        for cm in ('INTENSITY', 'POSITION', 'POSITION_OUTLINE', 'POSITION_OUTLINE_INTENSITY'):
            add(f"voronoi_{metric}_{cm}", 'VORONOI',
                {"distance_metric": metric, "color_mode": cm, "weight_1": 0.8,
                 "weight_2": -0.4, "weight_3": 0.3, "weight_4": 0.1,
                 "minkovsky_exponent": 1.7})
    add("voronoi_default", 'VORONOI', {})
    add("voronoi_scaled", 'VORONOI', {"noise_scale": 0.7, "noise_intensity": 1.5,
                                      "use_clamp": False})
    ramp_elems = [[0.1, 1.0, 0.0, 0.0, 0.2], [0.35, 0.0, 1.0, 0.0, 1.0],
                  [0.6, 0.0, 0.0, 1.0, 0.5], [0.9, 1.0, 1.0, 0.0, 0.9]]
    for ip in ('LINEAR', 'EASE', 'B_SPLINE', 'CARDINAL', 'CONSTANT'):
        add(f"ramp_{ip}", 'CLOUDS', {"noise_basis": 'IMPROVED_PERLIN', "noise_scale": 0.6,
                                     "contrast": 2.0},
            {"interpolation": ip, "elements": ramp_elems})
        add(f"ramp2_{ip}", 'BLEND', {}, {"interpolation": ip,
                                         "elements": [[0.3, 0.2, 0.4, 0.6, 0.0],
                                                      [0.7, 0.9, 0.1, 0.3, 1.0]]})
        add(f"ramp1_{ip}", 'BLEND', {"progression": 'EASING'},
            {"interpolation": ip, "elements": [[0.5, 0.2, 0.4, 0.6, 0.7]]})
    add("ramp_default", 'MARBLE', {}, {"interpolation": 'LINEAR', "elements": None})
    for ip in ('LINEAR', 'EASE', 'B_SPLINE', 'CARDINAL', 'CONSTANT'):
        # unclamped input outside 0..1, unsorted positions given in creation order
        add(f"ramp_unclamped_{ip}", 'CLOUDS', {"use_clamp": False, "contrast": 3.0,
                                               "intensity": 1.2},
            {"interpolation": ip, "elements": [[0.8, 0.9, 0.9, 0.1, 1.0],
                                               [0.05, 0.1, 0.0, 0.4, 0.3],
                                               [0.5, 0.5, 0.2, 0.7, 0.6]]})
    for mg in ('MULTIFRACTAL', 'RIDGED_MULTIFRACTAL', 'HYBRID_MULTIFRACTAL', 'HETERO_TERRAIN'):
        for b in BASES:
            add(f"musgrave_{mg}_{b}", 'MUSGRAVE', {"musgrave_type": mg, "noise_basis": b,
                                                  "octaves": 3.3, "use_clamp": False})
    # random combinations of everything
    rnd = random.Random(4)
    for k in range(60):
        t = rnd.choice(['CLOUDS', 'WOOD', 'MARBLE', 'STUCCI', 'MUSGRAVE', 'VORONOI',
                        'DISTORTED_NOISE', 'MAGIC', 'BLEND'])
        pr = {"intensity": rnd.uniform(0.5, 1.5), "contrast": rnd.uniform(0.3, 3),
              "use_clamp": rnd.random() < 0.7}
        if t in ('CLOUDS', 'WOOD', 'MARBLE', 'STUCCI', 'MUSGRAVE', 'DISTORTED_NOISE'):
            pr["noise_basis"] = rnd.choice(BASES)
            pr["noise_scale"] = rnd.uniform(0.1, 2.0)
        if t in ('CLOUDS', 'MARBLE', 'MAGIC'):
            pr["noise_depth"] = rnd.randint(0, 6)
        if t in ('CLOUDS', 'WOOD', 'MARBLE', 'STUCCI'):
            pr["noise_type"] = rnd.choice(['SOFT_NOISE', 'HARD_NOISE'])
        if t in ('WOOD', 'MARBLE', 'STUCCI', 'MAGIC'):
            pr["turbulence"] = rnd.uniform(0.5, 20)
        if t == 'CLOUDS':
            pr["cloud_type"] = rnd.choice(['GRAYSCALE', 'COLOR'])
        if t == 'WOOD':
            pr["wood_type"] = rnd.choice(['BANDS', 'RINGS', 'BANDNOISE', 'RINGNOISE'])
            pr["noise_basis_2"] = rnd.choice(['SIN', 'SAW', 'TRI'])
        if t == 'MARBLE':
            pr["marble_type"] = rnd.choice(['SOFT', 'SHARP', 'SHARPER'])
            pr["noise_basis_2"] = rnd.choice(['SIN', 'SAW', 'TRI'])
        if t == 'STUCCI':
            pr["stucci_type"] = rnd.choice(['PLASTIC', 'WALL_IN', 'WALL_OUT'])
        if t == 'MUSGRAVE':
            pr.update(musgrave_type=rnd.choice(['MULTIFRACTAL', 'RIDGED_MULTIFRACTAL',
                                                'HYBRID_MULTIFRACTAL', 'FBM', 'HETERO_TERRAIN']),
                      dimension_max=rnd.uniform(0.1, 2), lacunarity=rnd.uniform(1.2, 4),
                      octaves=rnd.uniform(0, 8), offset=rnd.uniform(0, 2),
                      gain=rnd.uniform(0, 3), noise_intensity=rnd.uniform(0.2, 2))
        if t == 'VORONOI':
            pr.update(distance_metric=rnd.choice(['DISTANCE', 'DISTANCE_SQUARED', 'MANHATTAN',
                                                  'CHEBYCHEV', 'MINKOVSKY_HALF',
                                                  'MINKOVSKY_FOUR', 'MINKOVSKY']),
                      color_mode=rnd.choice(['INTENSITY', 'POSITION', 'POSITION_OUTLINE',
                                             'POSITION_OUTLINE_INTENSITY']),
                      minkovsky_exponent=rnd.uniform(0.3, 5), noise_scale=rnd.uniform(0.1, 2),
                      noise_intensity=rnd.uniform(0.2, 3),
                      **{f"weight_{i}": rnd.uniform(-2, 2) for i in range(1, 5)})
        if t == 'DISTORTED_NOISE':
            pr["noise_distortion"] = rnd.choice(BASES)
            pr["distortion"] = rnd.uniform(0, 10)
        if t == 'BLEND':
            pr["progression"] = rnd.choice(['LINEAR', 'QUADRATIC', 'EASING', 'DIAGONAL',
                                            'SPHERICAL', 'QUADRATIC_SPHERE', 'RADIAL'])
            pr["use_flip_axis"] = rnd.choice(['HORIZONTAL', 'VERTICAL'])
        if rnd.random() < 0.3:
            pr.update(saturation=rnd.uniform(0, 2), factor_red=rnd.uniform(0, 2),
                      factor_green=rnd.uniform(0, 2), factor_blue=rnd.uniform(0, 2))
        ramp = None
        if rnd.random() < 0.3:
            n = rnd.randint(1, 5)
            ramp = {"interpolation": rnd.choice(['LINEAR', 'EASE', 'B_SPLINE', 'CARDINAL',
                                                 'CONSTANT']),
                    "elements": [[rnd.random()] + [rnd.random() for _ in range(4)]
                                 for _ in range(n)]}
        add(f"random{k}_{t}", t, pr, ramp)
    add("ramp_voronoi_col", 'VORONOI', {"color_mode": 'POSITION'},
        {"interpolation": 'LINEAR', "elements": ramp_elems})
    # Issue 16: noise coordinates beyond 2^31 (Blender's floor() gives a fraction 0 there),
    # reached with ordinary settings; "points" below picks the distances per configuration.
    for b in BASES:
        add(f"huge_clouds_d30_{b}", 'CLOUDS', {"noise_basis": b, "noise_depth": 30})
        add(f"huge_clouds_d24_far_{b}", 'CLOUDS', {"noise_basis": b, "noise_depth": 24})
        add(f"huge_size1e-4_{b}", 'CLOUDS', {"noise_basis": b, "noise_scale": 0.0001,
                                             "noise_depth": 0, "use_clamp": False})
        add(f"huge_size1e-4_marble_{b}", 'MARBLE', {"noise_basis": b, "noise_scale": 0.0001})
        add(f"huge_direct_{b}", 'CLOUDS', {"noise_basis": b, "noise_scale": 1.0,
                                           "noise_depth": 0, "use_clamp": False})
        add(f"huge_distnoise_{b}", 'DISTORTED_NOISE', {"noise_basis": b, "noise_scale": 0.0001,
                                                       "noise_distortion": b,
                                                       "use_clamp": False})
    for mg in ('MULTIFRACTAL', 'RIDGED_MULTIFRACTAL', 'HYBRID_MULTIFRACTAL', 'FBM',
               'HETERO_TERRAIN'):
        for b in ('BLENDER_ORIGINAL', 'ORIGINAL_PERLIN', 'IMPROVED_PERLIN', 'VORONOI_F1',
                  'CELL_NOISE'):
            add(f"huge_musgrave_lac6_{mg}_{b}", 'MUSGRAVE',
                {"musgrave_type": mg, "noise_basis": b, "lacunarity": 6.0, "octaves": 8.0,
                 "use_clamp": False})
    for metric in ('DISTANCE', 'MANHATTAN', 'MINKOVSKY'):
        add(f"huge_voronoi_{metric}", 'VORONOI', {"distance_metric": metric,
                                                   "noise_scale": 0.0001, "use_clamp": False})
    return out


HUGE_REACH = {"huge_clouds_d30": (0.5, 3.0), "huge_clouds_d24_far": (30.0, 200.0),
              "huge_size1e-4": (1.5e5, 4e5), "huge_direct": (3e9, 1e12),
              "huge_distnoise": (1.5e5, 4e5), "huge_musgrave": (1900.0, 6000.0),
              "huge_voronoi": (1.5e5, 4e5)}


def huge_points(name, seed):
    """Points at distances lo..hi on random axes and signs, some axes small."""
    lo, hi = next(v for k, v in HUGE_REACH.items() if name.startswith(k))
    rnd = random.Random(seed)
    pts = []
    for _ in range(60):
        p = []
        for _ in range(3):
            r = rnd.random()
            if r < 0.25:
                p.append(rnd.uniform(-1.5, 1.5))
            else:
                p.append(rnd.choice((-1, 1)) * rnd.uniform(lo, hi))
        pts.append(p)
    pts += [[lo, 0.25, 0.5], [-lo, -hi, 0.75], [-2147483648.0, 0.5, 0.5]]
    return pts


def apply(tex, c):
    for k, v in c["props"].items():
        setattr(tex, k, v)
    r = c["ramp"]
    if r is not None:
        tex.use_color_ramp = True
        cr = tex.color_ramp
        cr.interpolation = r["interpolation"]
        els = r["elements"]
        if els is not None:
            while len(cr.elements) > 1:
                cr.elements.remove(cr.elements[-1])
            cr.elements[0].position = els[0][0]
            cr.elements[0].color = els[0][1:]
            for e in els[1:]:
                ne = cr.elements.new(e[0])
                ne.color = e[1:]


def main():
    argv = sys.argv[sys.argv.index('--') + 1:]
    res = []
    for i, c in enumerate(configs()):
        tex = bpy.data.textures.new(c["name"], c["type"])
        apply(tex, c)
        pts = huge_points(c["name"], i) if c["name"].startswith("huge") else points(i)
        # non-finite values (Musgrave of Voronoi F1 at -2^31) as strings: JSON has no inf
        vals = [[v if math.isfinite(v) else repr(v) for v in tex.evaluate(p)] for p in pts]
        c["points"] = pts
        c["values"] = vals
        res.append(c)
        bpy.data.textures.remove(tex)
    # Noise: random per call; its statistics over many calls
    noise = []
    for d in (2,):  # NoiseTexture exposes no noise_depth: Blender's default 2
        tex = bpy.data.textures.new("noise", 'NOISE')
        vals = [tex.evaluate((0.1 * k, 0.3, -0.2))[3] for k in range(20000)]
        noise.append({"depth": d, "values": vals})
        bpy.data.textures.remove(tex)
    with open(argv[0], "w") as f:
        json.dump({"configs": res, "noise": noise}, f)


main()
