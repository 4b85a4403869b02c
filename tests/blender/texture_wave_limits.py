# SPDX-License-Identifier: GPL-2.0-or-later
# Runs inside Blender 3.4:
#   blender -b --factory-startup --python tests/blender/texture_wave_limits.py -- out.json
# Wood with the Saw wave (Bands: saw(10 (x + y + z)), Rings: saw(20 |p|)) evaluated with
# Texture.evaluate where a / 2pi leaves int (|a| >= 2^31 2pi, about 1.35e10), at the
# infinities and at NaN: the values Blender's tex_saw gives through its (int) cast on
# x86-64.  Writes {"configs": [{"name", "type", "props", "points", "values"}]}; numbers that
# JSON cannot hold are the strings "nan", "inf", "-inf".
# tests/c/test_texture_limits.c evaluates the same through RE_texture_evaluate.
import json
import math
import sys

import bpy

LIMIT = 2.0 ** 31 * 2.0 * math.pi  # a at which a / 2pi reaches 2^31


def coords():
    out = []
    for a in (1.0e3, 1.0e9, 0.99 * LIMIT, 1.01 * LIMIT, 2.0 * LIMIT, 1.0e12, 1.0e20, 1.0e36):
        for s in (1.0, -1.0):
            out.append([s * a / 10.0, 0.0, 0.0])          # Bands: a = 10 x
            out.append([s * a / 30.0] * 3)                # Bands: a = 10 (x + y + z)
            out.append([0.0, s * a / 20.0, 0.0])          # Rings: a = 20 |p|
    for v in (math.inf, -math.inf, math.nan):
        out.append([v, 0.0, 0.0])
        out.append([0.0, 0.0, v])
    return out


def enc(v):
    if math.isnan(v):
        return "nan"
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    return v


def main():
    argv = sys.argv[sys.argv.index('--') + 1:]
    res = []
    for wt in ('BANDS', 'RINGS'):
        for clamp in (False, True):
            name = f"wood_{wt}_SAW_{'clamp' if clamp else 'noclamp'}"
            props = {"wood_type": wt, "noise_basis_2": 'SAW', "use_clamp": clamp}
            tex = bpy.data.textures.new(name, 'WOOD')
            for k, v in props.items():
                setattr(tex, k, v)
            pts = coords()
            vals = [[enc(x) for x in tex.evaluate(p)] for p in pts]
            res.append({"name": name, "type": 'WOOD', "props": props,
                        "points": [[enc(x) for x in p] for p in pts], "values": vals})
            bpy.data.textures.remove(tex)
    with open(argv[0], "w") as f:
        json.dump({"configs": res}, f, allow_nan=False)


main()
