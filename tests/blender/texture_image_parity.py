# SPDX-License-Identifier: GPL-2.0-or-later
# Runs inside Blender 3.4:
#   blender -b --factory-startup --python tests/blender/texture_image_parity.py -- out.json
# Makes small images (a float RGBA one, a byte sRGB one with alpha, a byte one whose alpha is
# ignored), Image textures over them in many configurations (every extension, interpolation on
# and off, repeat, mirror, crop, flip, checker, the alpha options, BRICONT, a ramp), evaluates
# each with Texture.evaluate at points on and around the image and writes
#   {"images": [{"name", "width", "height", "pixels", "is_float", "colorspace", "alpha_mode"}],
#    "configs": [{"name", "image", "props", "ramp", "points", "values"}]}
# tests/test_texture_image.py sets the same through the RE_scene API and compares.
import json
import random
import sys

import bpy

rnd = random.Random(17)


def make_image(name, w, h, is_float, alpha_mode="STRAIGHT"):
    im = bpy.data.images.new(name, w, h, alpha=True, float_buffer=is_float)
    im.alpha_mode = alpha_mode
    px = []
    for _ in range(w * h):
        a = rnd.choice([1.0, rnd.uniform(0.3, 1.0)])
        c = [rnd.uniform(0.0, 1.0) for _ in range(3)]
        if is_float:
            px += [v * a for v in c] + [a]  # float buffers hold premultiplied colour
        else:
            px += [round(v * 255) / 255 for v in c + [a]]
    im.pixels = px
    return im


def points(n=120):
    pts = [[rnd.uniform(-1.6, 1.6), rnd.uniform(-1.6, 1.6), rnd.uniform(-1.5, 1.5)]
           for _ in range(n)]
    pts += [[rnd.uniform(-4, 4), rnd.uniform(-4, 4), 0.0] for _ in range(40)]
    pts += [[0.0, 0.0, 0.0], [0.999, -0.999, 0.2], [-1.0, 1.0, 0.0], [1.02, 0.3, 0.0]]
    return pts


def configs():
    out = []

    def add(name, image, props, ramp=None):
        p = {"filter_type": "BOX"}
        p.update(props)
        out.append({"name": name, "image": image, "props": p, "ramp": ramp})

    for image in ("float", "byte", "noalpha"):
        for ext in ("EXTEND", "CLIP", "CLIP_CUBE", "REPEAT", "CHECKER"):
            for interp in (True, False):
                add(f"{image}_{ext}_{'interp' if interp else 'nearest'}", image,
                    {"extension": ext, "use_interpolation": interp})
    for interp in (True, False):
        tag = "interp" if interp else "nearest"
        add(f"float_repeat3x2_{tag}", "float", {"extension": "REPEAT", "repeat_x": 3,
                                                 "repeat_y": 2, "use_interpolation": interp})
        add(f"float_mirror_{tag}", "float", {"extension": "REPEAT", "repeat_x": 3, "repeat_y": 2,
                                              "use_mirror_x": True, "use_mirror_y": True,
                                              "use_interpolation": interp})
        add(f"byte_mirror_x_{tag}", "byte", {"extension": "REPEAT", "repeat_x": 2,
                                              "use_mirror_x": True, "use_interpolation": interp})
        add(f"float_crop_{tag}", "float", {"extension": "CLIP", "crop_min_x": 0.2,
                                            "crop_max_x": 0.7, "crop_min_y": -0.3,
                                            "crop_max_y": 1.4, "use_interpolation": interp})
        add(f"byte_flip_{tag}", "byte", {"use_flip_axis": True, "extension": "EXTEND",
                                          "use_interpolation": interp})
        add(f"float_checker_even_{tag}", "float", {"extension": "CHECKER",
                                                    "use_checker_odd": False,
                                                    "use_checker_even": True,
                                                    "checker_distance": 0.2,
                                                    "use_interpolation": interp})
        add(f"byte_checker_both_{tag}", "byte", {"extension": "CHECKER", "use_checker_odd": True,
                                                  "use_checker_even": True,
                                                  "checker_distance": 0.35,
                                                  "use_interpolation": interp})
    add("byte_no_alpha", "byte", {"use_alpha": False})
    add("byte_calc_alpha", "byte", {"use_calculate_alpha": True})
    add("float_calc_alpha_invert", "float", {"use_calculate_alpha": True, "invert_alpha": True})
    add("byte_invert_alpha", "byte", {"invert_alpha": True, "extension": "CLIP"})
    add("float_bricont", "float", {"intensity": 1.3, "contrast": 1.7, "saturation": 0.6,
                                   "factor_red": 0.8, "factor_blue": 1.2})
    add("byte_bricont_noclamp", "byte", {"intensity": 0.6, "contrast": 2.5, "use_clamp": False})
    add("float_filter_min", "float", {"use_filter_size_min": True, "filter_size": 2.0})
    ramp = {"interpolation": "LINEAR",
            "elements": [[0.0, [0.1, 0.2, 0.9, 0.0]], [0.6, [1.0, 0.5, 0.0, 0.7]],
                         [1.0, [0.0, 1.0, 0.3, 1.0]]]}
    add("float_ramp", "float", {"use_color_ramp": True}, ramp)
    add("byte_ramp", "byte", {"use_color_ramp": True, "extension": "CLIP"}, ramp)
    return out


def main():
    path = sys.argv[sys.argv.index("--") + 1]
    images = {"float": make_image("float", 7, 5, True),
              "byte": make_image("byte", 6, 4, False),
              "noalpha": make_image("noalpha", 5, 3, False, "NONE")}
    res = {"images": [], "configs": []}
    for name, im in images.items():
        res["images"].append({"name": name, "width": im.size[0], "height": im.size[1],
                              "pixels": list(im.pixels), "is_float": im.is_float,
                              "colorspace": im.colorspace_settings.name,
                              "alpha_mode": im.alpha_mode, "channels": im.channels})
    for cfg in configs():
        tex = bpy.data.textures.new(cfg["name"], "IMAGE")
        tex.image = images[cfg["image"]]
        for k, v in cfg["props"].items():
            setattr(tex, k, v)
        if cfg["ramp"]:
            cr = tex.color_ramp
            cr.interpolation = cfg["ramp"]["interpolation"]
            els = cfg["ramp"]["elements"]
            while len(cr.elements) < len(els):
                cr.elements.new(0.5)
            for e, (pos, col) in zip(cr.elements, els):
                e.position = pos
                e.color = col
        pts = points()
        cfg["points"] = pts
        cfg["values"] = [list(tex.evaluate(p)) for p in pts]
        res["configs"].append(cfg)
    with open(path, "w") as f:
        json.dump(res, f)


main()
