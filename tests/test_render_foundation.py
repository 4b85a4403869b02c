# SPDX-License-Identifier: GPL-2.0-or-later
"""The tile loop: invariance to tiles and threads, OSA and filters, ZTransp
compositing, alpha modes, EXR and PNG output read back with OIIO, and a
reference image compared with idiff."""
import os
import shutil
import subprocess

import numpy as np
import pytest

import relib


def scene_for_invariance():
    s = relib.two_quads_scene(width=97, height=61, osa=8, filter="CATROM")
    s["meshes"].append(relib.uv_sphere_mesh("Ball", 0.8, 16, 8))
    s["materials"].append({"name": "Blue", "color": [0.1, 0.3, 1.0], "ztransp": True,
                           "alpha": 0.7, "shadeless": True})
    s["objects"].append({"name": "Ball", "mesh": "Ball", "materials": ["Blue"],
                         "matrix": relib.translate(0.7, -0.3, 0.5)})
    return s


def cloud_for_invariance():
    """A textured cloud with sun shadows in perspective: the march starts where
    each camera ray crosses the mesh, so a crossing's t must not depend on the
    packet of rays it was traced in (the packets follow the tiles)."""
    from test_packets import perspective_cloud
    s = perspective_cloud()
    s["settings"].update(resolution_x=83, resolution_y=57)
    return s


@pytest.mark.parametrize("osa,scene", [(0, "quads"), (8, "quads"), (0, "cloud"), (8, "cloud")])
def test_tiles_and_threads_do_not_change_the_image(osa, scene):
    base = scene_for_invariance() if scene == "quads" else cloud_for_invariance()
    base["settings"]["osa"] = osa
    ref = relib.render(relib.variant(base, settings={"tile_x": 64, "tile_y": 64, "threads": 1}))
    for tx, ty, th in [(8, 8, 2), (13, 29, 2), (97, 61, 1), (200, 8, 3), (16, 16, 7)]:
        r = relib.render(relib.variant(base, settings={"tile_x": tx, "tile_y": ty, "threads": th}))
        assert r.rgba.tobytes() == ref.rgba.tobytes(), f"tiles {tx}x{ty}, {th} threads"
        assert r.passes["Depth"].tobytes() == ref.passes["Depth"].tobytes()
        assert r.passes["Cloud"].tobytes() == ref.passes["Cloud"].tobytes()
    assert ref.stats["tiles"] == 2


@pytest.mark.parametrize("osa", [0, 8])
def test_a_frame_of_one_tile_keeps_every_thread_busy(osa):
    """Without OSA a tile is cut into bands of 8 rows that any thread takes,
    so a frame of one tile (a small preview) renders on both threads, with
    the same bits and one tile reported; with OSA a tile filters over a
    border of samples around it and stays whole, on one thread."""
    base = cloud_for_invariance()
    base["settings"].update(osa=osa, tile_x=128, tile_y=128)
    one = relib.render(relib.variant(base, settings={"threads": 1}))
    two = relib.render(relib.variant(base, settings={"threads": 2}))
    for name in one.passes:
        assert two.passes[name].tobytes() == one.passes[name].tobytes(), name
    assert one.stats["tiles"] == two.stats["tiles"] == 1
    assert two.stats["threads"] == (2 if osa == 0 else 1)
    assert two.rgba[..., 3].max() > 0.1  # the cloud is there


def test_ztransp_compositing_closed_form():
    """Shadeless green alpha 0.5 over opaque red: C = 0.5 G + 0.5 R."""
    r = relib.render(relib.two_quads_scene(width=64, height=48))
    h, w = r.height, r.width
    # pixel inside both quads: image x ~ 0.35 w (world x ~ -0.3), centre row
    px = r.rgba[h // 2, int(w * 0.45)]
    np.testing.assert_allclose(px[:3], 0.5 * np.array([0.2, 1, 0.2]) + 0.5 * np.array([1, 0.2, 0.1]),
                               atol=1e-6)
    assert px[3] == 1.0
    # sky pixel: horizon colour, alpha 1 in Sky mode
    np.testing.assert_allclose(r.rgba[1, 1], [0.1, 0.2, 0.4, 1.0], atol=1e-6)
    assert r.passes["Depth"][1, 1, 0] == pytest.approx(1e10)
    # depth of the front quad (z = 0, camera at z = 6) is 6 along the view axis
    assert r.passes["Depth"][h // 2, int(w * 0.45), 0] == pytest.approx(6.0, abs=1e-4)


def test_alpha_modes():
    s = relib.two_quads_scene(width=64, height=48)
    prem = relib.render(relib.variant(s, settings={"alpha_mode": "PREMUL"})).rgba
    key = relib.render(relib.variant(s, settings={"alpha_mode": "KEY"})).rgba
    assert prem[1, 1].tolist() == [0, 0, 0, 0]
    # the green quad alone (left part): alpha 0.5, premultiplied colour 0.5 * col
    x = 18  # world x ~ -1.3: the green quad alone
    np.testing.assert_allclose(prem[24, x], [0.1, 0.5, 0.1, 0.5], atol=1e-6)
    np.testing.assert_allclose(key[24, x], [0.2, 1.0, 0.2, 0.5], atol=1e-6)


def test_osa_antialiases_edges():
    s = relib.variant(relib.two_quads_scene(width=64, height=48), settings={"osa": 16, "filter": "BOX"})
    r = relib.render(s)
    no = relib.render(relib.variant(s, settings={"osa": 0}))
    row = r.rgba[24, :, 0]
    levels = np.unique(np.round(row, 4))
    assert len(levels) > len(np.unique(np.round(no.rgba[24, :, 0], 4)))
    assert r.stats["camera_samples"] == 16 * (64 + 2) * (48 + 2)
    assert no.stats["camera_samples"] == 64 * 48
    # box filter keeps the mean: the average over the image barely moves
    assert abs(r.rgba[..., :3].mean() - no.rgba[..., :3].mean()) < 0.01


def oiio_pixels(path):
    """Read an image with OIIO's oiiotool as float values (top row first)."""
    out = subprocess.run(["oiiotool", "--dumpdata", path], capture_output=True,
                         text=True, check=True).stdout
    vals = []
    for line in out.splitlines():
        if line.strip().startswith("Pixel ("):
            body = line.split(":", 1)[1]
            if "(" in body:  # integer formats print "89 (0.349)": keep the normalised value
                body = " ".join(part.split(")")[0] for part in body.split("(")[1:])
            vals.append([float(v) for v in body.split()])
    return np.array(vals)


def test_exr_and_png_round_trip(tmp_path):
    s = relib.two_quads_scene(width=24, height=16)
    src = relib.write_json(s, str(tmp_path / "s.json"))
    ref = relib.render(s)
    top_first = ref.rgba[::-1].reshape(-1, 4)
    depth = ref.passes["Depth"][::-1].reshape(-1)
    for fmt, tol in [("EXR", 1e-7), ("EXR_HALF", 2e-3)]:  # dumpdata prints 9 digits
        out = tmp_path / fmt
        relib.run_biclouds(["-b", src, "-o", str(out) + "_", "-F", fmt, "-q"], check=0)
        path = str(out) + "_0001.exr"
        info = subprocess.run(["oiiotool", "--info", "-v", path], capture_output=True, text=True).stdout
        assert "R, G, B, A, Z" in info, info
        px = oiio_pixels(path)
        names = [n.strip() for n in info.split("channel list:")[1].splitlines()[0].split(",")]
        col = {n: px[:, i] for i, n in enumerate(names)}
        got = np.stack([col["R"], col["G"], col["B"], col["A"]], axis=1)
        np.testing.assert_allclose(got, top_first, atol=tol, rtol=tol)
        np.testing.assert_allclose(col["Z"], np.minimum(depth, 65504 if fmt == "EXR_HALF" else 1e10), rtol=tol)
        assert np.isfinite(px).all()
    for fmt, scale in [("PNG", 255), ("PNG16", 65535)]:
        relib.run_biclouds(["-b", src, "-o", str(tmp_path / fmt) + "_", "-F", fmt, "-q"], check=0)
        px = oiio_pixels(str(tmp_path / fmt) + "_0001.png")
        lin = top_first[:, :3]
        srgb = np.where(lin <= 0.0031308, 12.92 * lin, 1.055 * np.power(np.clip(lin, 0, 1), 1 / 2.4) - 0.055)
        np.testing.assert_allclose(px[:, :3], np.round(srgb * scale) / scale, atol=0.5 / scale + 1e-6)


REF = os.path.join(relib.ROOT, "tests", "ref", "foundation_ztransp.png")


def render_reference_scene(path_prefix):
    s = scene_for_invariance()
    s["settings"].update(resolution_x=160, resolution_y=120, osa=8, filter="GAUSS")
    src = relib.write_json(s, path_prefix + ".json")
    relib.run_biclouds(["-b", src, "-o", path_prefix + "_", "-F", "PNG", "-q"], check=0)
    return path_prefix + "_0001.png"


def test_reference_image(tmp_path):
    """Compared with idiff; regenerate on purpose with
    BI_CLOUDS_UPDATE_REFS=1 /usr/bin/python3 -m pytest tests/test_render_foundation.py -k reference"""
    out = render_reference_scene(str(tmp_path / "ref"))
    if os.environ.get("BI_CLOUDS_UPDATE_REFS"):
        shutil.copy(out, REF)
    p = subprocess.run(["idiff", "-fail", "0.004", "-failpercent", "0.1", "-warn", "0.002",
                        "-abs", "-o", str(tmp_path / "diff.png"), REF, out],
                       capture_output=True, text=True)
    assert p.returncode in (0, 1), p.stdout + p.stderr  # 0 pass, 1 warn


def test_a_cancelled_frame_clears_the_tiles_it_left():
    """Passes are written tile by tile, never cleared up front: the tiles a
    cancel leaves get the empty values (Combined 0, Depth 1e10, Shadow 1),
    also over an earlier frame's pixels, and a pass read before any frame is 0."""
    import ctypes
    c = relib.capi()
    L = c.lib(("scene", "render", "file"))
    # 1200 tiles: the caller's thread asks to cancel after the first, long
    # before one worker has rendered them all
    scene = relib.two_quads_scene(width=320, height=240, osa=16, tile_x=8, tile_y=8, threads=1)
    path = relib.write_json(scene)
    sp = ctypes.c_void_p()
    err = ctypes.create_string_buffer(2048)
    assert L.RE_scenefile_read(path.encode(), ctypes.byref(sp), err, len(err)) == 0
    os.unlink(path)
    r = L.RE_render_new(sp, None)
    assert r

    def passes():
        w, h = L.RE_render_width(r), L.RE_render_height(r)
        out = {}
        for name in ("Combined", "Depth", "Shadow"):
            ch = ctypes.c_int()
            ptr = L.RE_render_pass(r, name.encode(), ctypes.byref(ch))
            out[name] = np.ctypeslib.as_array(ptr, shape=(h, w, ch.value)).copy()
        return out

    try:
        before = passes()
        for name, a in before.items():
            assert not a.any(), name  # zero before any frame, as calloc gave
        full = c.Callbacks()
        assert L.RE_render_frame(r, ctypes.byref(full)) == 0
        whole = passes()
        assert (whole["Combined"][..., 3] > 0).all()  # the quads and the sky everywhere
        tiles = []
        cb = c.Callbacks(tile_done=c.TileDoneFn(lambda u, x, y, w, h: tiles.append((x, y, w, h))),
                         cancel=c.CancelFn(lambda u: 1 if tiles else 0))
        assert L.RE_render_frame(r, ctypes.byref(cb)) != 0  # cancelled
        cut = passes()
    finally:
        L.RE_render_free(r)
        L.RE_scene_free(sp)
    done = np.zeros(cut["Combined"].shape[:2], bool)
    for x, y, w, h in tiles:
        done[y:y + h, x:x + w] = True
    assert 0 < done.sum() < done.size
    assert np.array_equal(cut["Combined"][done], whole["Combined"][done])
    assert not cut["Combined"][~done].any()
    assert (cut["Depth"][~done] == 1e10).all() and (cut["Shadow"][~done] == 1.0).all()
