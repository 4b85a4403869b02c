# SPDX-License-Identifier: GPL-2.0-or-later
"""BI's Image texture (texture_image.c).

Parity: tests/blender/texture_image_parity.py makes three small images in Blender 3.4 (float
RGBA, byte sRGB with alpha, byte with alpha ignored) and ~60 Image texture configurations
(every extension, interpolation on / off, repeat, mirror, crop, flip, checker, the alpha
options, BRICONT, a ramp), each evaluated with Texture.evaluate at 164 points; the same
images and fields go through the RE_scene API and RE_texture_evaluate here.
Closed forms: the bilinear weights, Clip's zero, Repeat's period, Extend's edge, and the
stack's slot mapping f = size (f - 0.5) + ofs + 0.5 of BI 2.79's texco_mapping."""
import ctypes
import json
import os
import re
import subprocess

import numpy as np
import pytest

import relib
from test_textures import _blender_json

# float images: the same float arithmetic, a few ulps apart at most
TOL_FLOAT = 2e-5
# sRGB byte images: Blender converts with its OCIO look-up table, we with the sRGB formula
TOL_SRGB = 2e-3


def image_scene(images):
    """A capi.Scene with the parity file's images; returns (scene, {name: info})."""
    c = relib.capi()
    sc = c.Scene(c.lib(("scene",)))
    info = {}
    for im in images:
        i = sc.add(c.IMAGE, im["name"])
        px = np.array(im["pixels"], np.float32).reshape(im["height"], im["width"], im["channels"])
        sc.set_image(i, np.ascontiguousarray(px), im["is_float"])
        sc.set(c.IMAGE, i, "colorspace", "SRGB" if im["colorspace"] == "sRGB" else "LINEAR")
        sc.set(c.IMAGE, i, "use_alpha", 0.0 if im["alpha_mode"] == "NONE" else 1.0)
        info[im["name"]] = im
    return sc, info


def set_texture(sc, name, image, props, ramp):
    c = relib.capi()
    t = sc.add(c.TEXTURE, name)
    sc.set(c.TEXTURE, t, "type", "IMAGE")
    sc.set(c.TEXTURE, t, "image", image)
    for k, v in props.items():
        if k == "use_flip_axis":
            v = "VERTICAL" if v else "HORIZONTAL"
        sc.set(c.TEXTURE, t, k, float(v) if isinstance(v, bool) else v)
    if ramp:
        sc.set(c.TEXTURE, t, "color_ramp_interpolation", ramp["interpolation"])
        sc.set(c.TEXTURE, t, "color_ramp_positions", [e[0] for e in ramp["elements"]])
        sc.set(c.TEXTURE, t, "color_ramp_colors", [v for e in ramp["elements"] for v in e[1]])
    return t


@pytest.fixture(scope="module")
def parity():
    with open(_blender_json("texture_image_parity.py", "texture_image_parity")) as f:
        ref = json.load(f)
    sc, info = image_scene(ref["images"])
    results = []
    for cfg in ref["configs"]:
        t = set_texture(sc, cfg["name"], cfg["image"], cfg["props"], cfg["ramp"])
        ours = np.array([sc.evaluate_texture(t, p) for p in cfg["points"]])
        results.append((cfg, ours, np.array(cfg["values"])))
    return results, info


def _check(results, info, select):
    chosen = [r for r in results if select(r[0])]
    assert chosen, "no configuration selected"
    bad = []
    for cfg, ours, ref in chosen:
        srgb = info[cfg["image"]]["colorspace"] == "sRGB"
        tol = np.array([TOL_SRGB if srgb else TOL_FLOAT] * 3 + [TOL_FLOAT])
        err = np.abs(ours - ref) / np.maximum(1.0, np.abs(ref))
        for i in np.nonzero((err > tol).any(axis=1))[0][:3]:
            bad.append(f"{cfg['name']} at {cfg['points'][i]}: ours {ours[i].round(6).tolist()} "
                       f"Blender {ref[i].round(6).tolist()}")
    assert not bad, f"{len(bad)} mismatches:\n" + "\n".join(bad)


@pytest.mark.parametrize("ext", ["EXTEND", "CLIP", "CLIP_CUBE", "REPEAT", "CHECKER"])
@pytest.mark.parametrize("interp", ["interp", "nearest"])
def test_parity_extension(parity, ext, interp):
    results, info = parity
    _check(results, info, lambda c: c["name"].endswith(f"_{ext}_{interp}"))


@pytest.mark.parametrize("family", ["repeat3x2", "mirror", "crop", "flip", "checker_even",
                                    "checker_both", "alpha", "bricont", "filter_min", "ramp"])
def test_parity_options(parity, family):
    results, info = parity
    _check(results, info, lambda c: family in c["name"])


def test_parity_covers_everything(parity):
    """Every configuration of the Blender script belongs to a test above."""
    results, _ = parity
    fams = ["repeat3x2", "mirror", "crop", "flip", "checker_even", "checker_both", "alpha",
            "bricont", "filter_min", "ramp"]
    exts = [f"_{e}_{i}" for e in ("EXTEND", "CLIP", "CLIP_CUBE", "REPEAT", "CHECKER")
            for i in ("interp", "nearest")]
    for cfg, _, ref in results:
        assert any(f in cfg["name"] for f in fams) or any(cfg["name"].endswith(e) for e in exts), \
            cfg["name"]
        assert np.isfinite(ref).all()
    # the comparison is not vacuous: the images vary across the points
    spread = [np.ptp(ref[:, :3]) for _, _, ref in results]
    assert min(spread) > 0.1


# ------------------------------------------------------------- closed forms

def _grid_scene(interp=True, ext="REPEAT"):
    """A 2 x 2 image R G / B W (rows bottom first) and a texture on it."""
    c = relib.capi()
    sc = c.Scene(c.lib(("scene",)))
    i = sc.add(c.IMAGE, "grid")
    px = np.array([[[1, 0, 0, 1], [0, 1, 0, 1]], [[0, 0, 1, 1], [1, 1, 1, 1]]], np.float32)
    sc.set_image(i, px, True)
    t = set_texture(sc, "T", "grid", {"extension": ext, "use_interpolation": interp}, None)
    return sc, t, px


def test_bilinear_closed_form():
    """At filter size 1 the box average is the bilinear interpolation of the pixel centres:
    at image coordinates (u, v) the weights are those of (u w - 0.5, v h - 0.5)."""
    sc, t, px = _grid_scene()
    rng = np.random.default_rng(3)
    for u, v in rng.uniform(0.25, 0.75, (40, 2)):  # inside the centres: no wrap involved
        x, y = u * 2 - 0.5, v * 2 - 0.5
        want = ((1 - x) * (1 - y) * px[0, 0] + x * (1 - y) * px[0, 1] + (1 - x) * y * px[1, 0]
                + x * y * px[1, 1])
        got = sc.evaluate_texture(t, (2 * u - 1, 2 * v - 1, 0))
        assert np.allclose(got[:3], want[:3], atol=1e-6), (u, v, got, want)
        assert got[3] == pytest.approx(1.0)


def test_nearest_picks_the_pixel():
    sc, t, px = _grid_scene(interp=False)
    for (u, v), (row, col) in {(0.2, 0.3): (0, 0), (0.8, 0.1): (0, 1), (0.1, 0.9): (1, 0),
                               (0.7, 0.6): (1, 1)}.items():
        got = sc.evaluate_texture(t, (2 * u - 1, 2 * v - 1, 0))
        assert got[:3] == pytest.approx(px[row, col, :3].tolist())


def test_clip_extend_repeat_outside():
    """Outside 0..1: Clip gives 0 (intensity too), Extend the edge pixel, Repeat the point one
    period back."""
    pt, back = (1.6, -0.5, 0), (-0.4, -0.5, 0)  # u = 1.3 and 0.3
    sc, t, px = _grid_scene(interp=False, ext="CLIP")
    assert sc.evaluate_texture(t, pt) == [0.0, 0.0, 0.0, 0.0]
    sc, t, px = _grid_scene(interp=False, ext="EXTEND")
    assert sc.evaluate_texture(t, pt)[:3] == pytest.approx(px[0, 1, :3].tolist())
    sc, t, px = _grid_scene(interp=True, ext="REPEAT")
    assert sc.evaluate_texture(t, pt) == pytest.approx(sc.evaluate_texture(t, back), abs=1e-6)


def test_bad_pixels_refused():
    c = relib.capi()
    sc = c.Scene(c.lib(("scene",)))
    i = sc.add(c.IMAGE, "bad")
    px = np.ones((2, 3, 4), np.float32)
    px[1, 2, 1] = np.nan
    with pytest.raises(c.SceneError, match=r"image 'bad': field 'pixels'\[21\] \(pixel 5, "
                                           r"channel 1\) is not finite"):
        sc.set_image(i, px, True)
    with pytest.raises(c.SceneError, match=r"image 'bad': 2 channels"):
        sc.set_image(i, np.ones((2, 2, 2), np.float32), True)


def test_stack_slot_mapping():
    """A material slot maps an image as BI 2.79's texco_mapping: f = (co + 1) / 2 first, then
    size (f - 0.5) + ofs + 0.5; with Orco coordinates, scale 3 and offset 0.25 the colour at
    Orco x is the texture's at image u = 3 ((x + 1) / 2 - 0.5) + 0.75 (the procedural
    mapping, (3 (x + 0.25) + 1) / 2, would be 0.125 further right)."""
    c = relib.capi()
    sc, t, px = _grid_scene(interp=True, ext="EXTEND")
    m = sc.add(c.MATERIAL, "M")
    slot = m * c.MAX_MTEX
    sc.set(c.MTEX, slot, "texture", "T")
    sc.set(c.MTEX, slot, "scale", [3.0, 1.0, 1.0])
    sc.set(c.MTEX, slot, "offset", [0.25, 0.0, 0.0])
    for x in (-0.45, -0.3, -0.1, 0.1):
        ch = _stack_eval(sc, m, (x, -0.5, 0.0))
        u = 3.0 * ((x + 1) / 2 - 0.5) + 0.25 + 0.5
        want = sc.evaluate_texture(t, (2 * u - 1, -0.5, 0.0))
        assert list(ch.col) == pytest.approx(want[:3], abs=1e-6), x


def _stack_eval(sc, m, orco, alpha=1.0):
    c = relib.capi()

    class TexPoint(ctypes.Structure):
        _fields_ = [("glob", ctypes.c_float * 3), ("orco", ctypes.c_float * 3),
                    ("normal", ctypes.c_float * 3), ("uv", ctypes.c_float * 2),
                    ("window", ctypes.c_float * 2)]

    class Channels(ctypes.Structure):
        _fields_ = [("col", ctypes.c_float * 3)] + [(n, ctypes.c_float) for n in
                                                    ("alpha", "emit", "ref", "spec", "hard",
                                                     "amb")]
    fn = sc.L.cdll.RE_texture_stack_evaluate
    fn.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.POINTER(TexPoint),
                   ctypes.POINTER(Channels)]
    pt = TexPoint()
    pt.orco[:] = list(orco)
    ch = Channels()
    ch.alpha = alpha
    assert fn(sc.ptr, m, ctypes.byref(pt), ctypes.byref(ch)) == c.OK, sc.error()
    return ch


@pytest.mark.parametrize("use_alpha", [True, False])
def test_stack_scalar_channel_is_image_alpha(use_alpha):
    """BI's imagewrap sets talpha when the image's alpha is used: a slot mapping Alpha (Mix,
    factor 1, DVar 1, starting from 0) gives the image's alpha; without use_alpha the
    texture is opaque and the value is the colour's luminance 0.35 R + 0.45 G + 0.2 B."""
    c = relib.capi()
    sc = c.Scene(c.lib(("scene",)))
    i = sc.add(c.IMAGE, "I")
    straight = np.array([0.2, 0.6, 0.9, 0.4], np.float32)
    sc.set_image(i, straight.reshape(1, 1, 4).copy(), False)
    t = set_texture(sc, "T", "I", {"use_alpha": use_alpha, "use_interpolation": False}, None)
    m = sc.add(c.MATERIAL, "M")
    sc.set(c.MTEX, m * c.MAX_MTEX, "texture", "T")
    sc.set(c.MTEX, m * c.MAX_MTEX, "map_alpha", 1.0)
    sc.set(c.MTEX, m * c.MAX_MTEX, "map_color", 0.0)
    ch = _stack_eval(sc, m, (0.1, 0.2, 0.0), alpha=0.0)
    # straight pixels are premultiplied when stored and divided back when sampled
    want = 0.4 if use_alpha else 0.35 * 0.2 * 0.4 + 0.45 * 0.6 * 0.4 + 0.2 * 0.9 * 0.4
    assert ch.alpha == pytest.approx(want, abs=1e-6)
    assert sc.evaluate_texture(t, (0.1, 0.2, 0))[3] == pytest.approx(0.4 if use_alpha else 1.0)


def _srgb_to_linear(c):
    """IEC 61966-2-1's inverse transfer function."""
    return c / 12.92 if c < 0.04045 else ((c + 0.055) / 1.055) ** 2.4


@pytest.mark.parametrize("use_alpha", [True, False])
def test_stack_linearises_only_the_colour(use_alpha):
    """BI 2.79's stack makes an sRGB image's colour linear where it blends into Col, and only
    there: Col (Mix from black, factor = the texture's alpha) gets alpha x linear(colour),
    while Spec takes the luminance of the colour as sampled (not linear)."""
    c = relib.capi()
    sc = c.Scene(c.lib(("scene",)))
    i = sc.add(c.IMAGE, "I")
    sc.set(c.IMAGE, i, "colorspace", "SRGB")
    straight = [0.2, 0.6, 0.9, 0.4]
    sc.set_image(i, np.array(straight, np.float32).reshape(1, 1, 4), False)
    set_texture(sc, "T", "I", {"use_alpha": use_alpha, "use_interpolation": False}, None)
    m = sc.add(c.MATERIAL, "M")
    sc.set(c.MTEX, m * c.MAX_MTEX, "texture", "T")
    sc.set(c.MTEX, m * c.MAX_MTEX, "map_spec", 1.0)
    ch = _stack_eval(sc, m, (0.1, 0.2, 0.0))
    a = straight[3]
    # sampled colour: de-premultiplied with alpha, else premultiplied with alpha 1
    col = straight[:3] if use_alpha else [v * a for v in straight[:3]]
    fac = a if use_alpha else 1.0
    # the channels started at 0 (col) and the C struct's 0 (spec)
    assert list(ch.col) == pytest.approx([fac * _srgb_to_linear(v) for v in col], abs=1e-6)
    lum = 0.35 * col[0] + 0.45 * col[1] + 0.2 * col[2]
    assert ch.spec == pytest.approx(a if use_alpha else lum, abs=1e-6)


def test_scenefile_round_trip(tmp_path):
    """The scene file keeps an image's pixels (inline) and the texture's fields."""
    c = relib.capi()
    sc, t, px = _grid_scene(interp=False, ext="CLIP")
    path = str(tmp_path / "img.json")
    sc.write(path)
    with open(path) as f:
        doc = json.load(f)
    assert doc["images"][0]["pixels"] == px.reshape(-1).tolist()
    L = c.lib(("scene", "file"))
    p = ctypes.c_void_p()
    buf = ctypes.create_string_buffer(1024)
    assert L.RE_scenefile_read(path.encode(), ctypes.byref(p), buf, 1024) == c.OK, buf.value
    sc2 = c.Scene(L)
    L.RE_scene_free(sc2.ptr)
    sc2.ptr = p.value
    for co in [(-0.5, -0.5, 0), (0.5, 0.5, 0), (1.5, 0, 0)]:
        assert sc2.evaluate_texture(0, co) == sc.evaluate_texture(t, co)


VARIANTS = [v for v in ("release", "asan")
            if os.path.exists(os.path.join(relib.ROOT, "build", v, "bin", "test_texture_image"))]


@pytest.mark.parametrize("variant", VARIANTS)
def test_batch_bounds_and_memory(variant):
    """tests/c/test_texture_image.c: Image slots in the batch evaluation (bit for bit the
    scalar one), in the Alpha bounds (never empty, holding every point), finite everywhere;
    also under AddressSanitizer + UBSan."""
    exe = os.path.join(relib.ROOT, "build", variant, "bin", "test_texture_image")
    p = subprocess.run([exe], capture_output=True, text=True, timeout=300)
    m = re.search(r"(\d+) passed, (\d+) failed", p.stdout)
    assert m, p.stdout + p.stderr
    assert p.returncode == 0 and m.group(2) == "0", p.stdout + p.stderr
    assert int(m.group(1)) > 500


def test_scenefile_png_filepath(tmp_path):
    """An image may name a PNG file (relative to the scene file): 8-bit RGBA, straight, read
    as sRGB; rows bottom first as Image.pixels.  Nearest pixel at the image's four corners."""
    from PIL import Image as PILImage
    rgba = np.array([[[255, 0, 0, 255], [0, 255, 0, 128]],      # top row of the file
                     [[0, 0, 255, 255], [51, 102, 153, 255]]], np.uint8)
    PILImage.fromarray(rgba, "RGBA").save(tmp_path / "tex.png")
    scene = {"biclouds": 1,
             "images": [{"name": "P", "filepath": "tex.png"}],
             "textures": [{"name": "T", "type": "IMAGE", "image": "P", "extension": "EXTEND",
                           "use_interpolation": False, "filter_type": "BOX"}]}
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(scene))
    c = relib.capi()
    L = c.lib(("scene", "file"))
    p = ctypes.c_void_p()
    buf = ctypes.create_string_buffer(1024)
    assert L.RE_scenefile_read(str(path).encode(), ctypes.byref(p), buf, 1024) == c.OK, buf.value
    sc = c.Scene(L)
    L.RE_scene_free(sc.ptr)
    sc.ptr = p.value
    assert sc.get(c.IMAGE, 0, "colorspace") == "SRGB"
    # (u, v) -> file pixel (row from the top, column)
    for (u, v), (row, col) in {(0.25, 0.75): (0, 0), (0.75, 0.75): (0, 1), (0.25, 0.25): (1, 0),
                               (0.75, 0.25): (1, 1)}.items():
        got = sc.evaluate_texture(0, (2 * u - 1, 2 * v - 1, 0))
        px = rgba[row, col] / 255.0
        assert got[3] == pytest.approx(px[3], abs=1e-6)
        assert got[:3] == pytest.approx([_srgb_to_linear(x) for x in px[:3]], abs=1e-5)
    # a missing file: an error naming the JSON path and the file
    scene["images"][0]["filepath"] = "nope.png"
    path.write_text(json.dumps(scene))
    assert L.RE_scenefile_read(str(path).encode(), ctypes.byref(p), buf, 1024) == c.ERROR_IO
    assert b"images[0].filepath: cannot read" in buf.value and b"nope.png" in buf.value
