# SPDX-License-Identifier: GPL-2.0-or-later
"""Scene file: round trip, and every kind of bad input gets a message naming
the JSON path and the field, exit status 2 and no output file."""
import json
import os

import pytest

import relib


def test_round_trip_is_stable(tmp_path):
    scene = relib.two_quads_scene(osa=8, filter="MITCH")
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    src = relib.write_json(scene, str(tmp_path / "src.json"))
    relib.run_biclouds(["-b", src, "--write-scene", str(a)], check=0)
    relib.run_biclouds(["-b", str(a), "--write-scene", str(b)], check=0)
    assert a.read_text() == b.read_text()
    data = json.loads(a.read_text())
    assert data["biclouds"] == 1
    assert data["settings"]["osa"] == 8 and data["settings"]["filter"] == "MITCH"
    # every field is written, so the file does not depend on defaults
    assert data["materials"][0]["hard"] == 50 and data["camera"]["lens"] == 35.0
    assert data["objects"][0]["materials"] == ["Red"]
    assert len(data["meshes"][0]["vertices"]) == 12


def test_written_scene_renders_the_same(tmp_path):
    scene = relib.two_quads_scene(osa=5)
    src = relib.write_json(scene, str(tmp_path / "src.json"))
    relib.run_biclouds(["-b", src, "--write-scene", str(tmp_path / "w.json")], check=0)
    a = relib.render(scene)
    b = relib.render(json.loads((tmp_path / "w.json").read_text()))
    assert (a.rgba == b.rgba).all()


def bad(mutate):
    s = relib.two_quads_scene()
    mutate(s)
    return s


def set_(path, value):
    def f(s):
        d = s
        for k in path[:-1]:
            d = d[k]
        d[path[-1]] = value
    return f


BAD_CASES = {
    # name: (mutation, words the message must contain)
    "index out of range": (set_(["meshes", 0, "triangles"], [0, 1, 7, 0, 2, 3]),
                           ["meshes[0]", "Quad", "triangles", "7"]),
    # NaN is not JSON: the parser names the place
    "nan vertex": (set_(["meshes", 0, "vertices", 4], "nan"), ["bad.json", "NaN"]),
    "huge vertex": (set_(["meshes", 0, "vertices", 4], 1e39), ["Quad", "vertices", "not finite"]),
    "singular matrix": (set_(["objects", 0, "matrix"], [[1, 0, 0, 0], [0, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]),
                        ["Back", "matrix", "singular"]),
    "negative resolution": (set_(["settings", "resolution_x"], -5), ["settings.resolution_x", "outside"]),
    "huge resolution": (lambda s: s["settings"].update(percentage=20000),
                        ["percentage", "outside"]),
    "too many pixels": (lambda s: s["settings"].update(resolution_x=65536, resolution_y=65536),
                        ["resolution_x", "pixels"]),
    "unknown material": (set_(["objects", 1, "materials"], ["Nope"]), ["Front", "materials", "Nope"]),
    "unknown mesh": (set_(["objects", 1, "mesh"], "Nope"), ["Front", "mesh", "Nope"]),
    "texture slot to nothing": (set_(["materials", 0, "mtex"], [{"texture": "Ghost"}]),
                                ["Red", "slot 0", "texture", "Ghost"]),
    "wrong type": (set_(["materials", 0, "alpha"], "opaque"), ["materials[0].alpha", "number"]),
    "wrong bool": (set_(["materials", 1, "ztransp"], 1), ["materials[1].ztransp", "true or false"]),
    "bad enum": (set_(["settings", "filter"], "BLUR"), ["settings.filter", "BLUR", "GAUSS"]),
    "bad osa": (set_(["settings", "osa"], 7), ["osa", "7"]),
    "bad vector": (set_(["world", "horizon"], [1, 2]), ["world.horizon", "3 numbers"]),
    "duplicate name": (lambda s: s["materials"].append({"name": "Red"}), ["materials[2].name", "Red", "twice"]),
    "missing version": (lambda s: s.pop("biclouds"), ["biclouds", "version"]),
    "future version": (set_(["biclouds"], 99), ["version 99"]),
    "clip order": (set_(["camera", "clip_start"], 200.0), ["camera", "clip_start", "clip_end"]),
    "list expected": (set_(["objects"], {"name": "x"}), ["objects", "list"]),
    "material index": (set_(["meshes", 0, "material_index"], [0, 40]), ["material_index", "40"]),
    # Musgrave, Voronoi and Distorted Noise divide by the noise size: below Blender's hard
    # minimum 1e-4 (its RNA clamps there) it is refused, the texture and field named
    "noise size 0": (lambda s: s.setdefault("textures", []).append(
        {"name": "Puff", "type": "MUSGRAVE", "noise_scale": 0.0}),
        ["Puff", "noise_scale", "outside"]),
    "noise size below 1e-4": (lambda s: s.setdefault("textures", []).append(
        {"name": "Cells", "type": "VORONOI", "noise_scale": 5e-5}),
        ["Cells", "noise_scale", "outside"]),
}


@pytest.mark.parametrize("case", sorted(BAD_CASES))
def test_bad_input(case, tmp_path):
    mutate, words = BAD_CASES[case]
    scene = bad(mutate)
    src = tmp_path / "bad.json"
    text = json.dumps(scene).replace('"nan"', "NaN")
    src.write_text(text)
    out = tmp_path / "out_"
    p = relib.run_biclouds(["-b", str(src), "-o", str(out), "-F", "PNG", "-q"])
    assert p.returncode == 2, p.stdout + p.stderr
    for w in words:
        assert w in p.stderr, f"{w!r} not in message: {p.stderr}"
    assert not any(tmp_path.glob("out_*")), "partial output written"


def test_malformed_json(tmp_path):
    src = tmp_path / "broken.json"
    src.write_text('{"biclouds": 1, "settings": {')
    p = relib.run_biclouds(["-b", str(src), "-o", str(tmp_path / "x_"), "-q"])
    assert p.returncode == 2 and "broken.json" in p.stderr and "line" not in p.stdout
    assert not any(tmp_path.glob("x_*"))


def test_questionable_input_warns(tmp_path):
    s = relib.two_quads_scene()
    s["meshes"][0]["vertices"] += [0, 0, 0]
    s["meshes"][0]["triangles"] += [4, 4, 4]  # zero area
    s["settings"]["bogus_field"] = 3
    src = relib.write_json(s, str(tmp_path / "q.json"))
    p = relib.run_biclouds(["-b", src, "-o", str(tmp_path / "q_"), "-F", "PNG", "-q"], check=0)
    assert "warning" in p.stderr and "zero area" in p.stderr and "Quad" in p.stderr
    assert "settings.bogus_field" in p.stderr
    assert (tmp_path / "q_0001.png").exists()


def test_missing_file(tmp_path):
    p = relib.run_biclouds(["-b", str(tmp_path / "none.json")])
    assert p.returncode == 2 and "none.json" in p.stderr


def test_output_naming(tmp_path):
    src = relib.write_json(relib.two_quads_scene(), str(tmp_path / "s.json"))
    relib.run_biclouds(["-b", src, "-o", str(tmp_path / "f_###_x"), "-f", "7", "-F", "PNG"], check=0)
    assert (tmp_path / "f_007_x").exists()
    p = relib.run_biclouds(["-b", src, "-o", str(tmp_path / "g_"), "-f", "12"], check=0)
    assert (tmp_path / "g_0012.exr").exists() and "Saved" in p.stdout


def test_api_refuses_nan_vertices():
    import numpy as np
    c = relib.capi()
    sc = c.Scene(c.lib(("scene",)))
    m = sc.add(c.MESH, "Bad")
    co = np.array([[0, 0, 0], [1, 0, 0], [0, float("nan"), 0]], np.float32)
    tris = np.array([[0, 1, 2]], np.int32)
    with pytest.raises(c.SceneError) as e:
        sc.set_mesh(m, co, tris, None)
    assert "Bad" in str(e.value) and "vertices" in str(e.value) and "vertex 2" in str(e.value)
    ob = sc.add(c.OBJECT, "Flat")
    with pytest.raises(c.SceneError) as e:
        sc.set(c.OBJECT, ob, "matrix", [float("inf")] + [0.0] * 15)
    assert "Flat" in str(e.value) and "matrix" in str(e.value)


def test_float_bounds_compare_as_the_stored_float():
    """A client keeping float32 (Blender) may pass a bound as it rounds
    (1e-6 is 9.99999997e-07 in float32); values beyond the bound, or too
    large for a float, are refused with the field named."""
    import ctypes
    c = relib.capi()
    L = c.lib(("scene",))
    sc = L.RE_scene_new()
    try:
        m = L.RE_scene_add(sc, 4, b"M")
        assert L.RE_scene_set_float(sc, 4, m, b"samp_step", float(ctypes.c_float(1e-6).value)) == 0
        assert L.RE_scene_set_float(sc, 4, m, b"samp_step", 5e-7) != 0
        assert b"samp_step" in L.RE_scene_error(sc)
        assert L.RE_scene_set_float(sc, 4, m, b"density", 1e300) != 0
        assert b"density" in L.RE_scene_error(sc)
        # a texture's noise size: Blender's hard minimum float32(1e-4) is accepted, 0 not
        t = L.RE_scene_add(sc, 3, b"T")
        assert L.RE_scene_set_float(sc, 3, t, b"noise_scale", float(ctypes.c_float(1e-4).value)) == 0
        assert L.RE_scene_set_float(sc, 3, t, b"noise_scale", 0.0) != 0
        assert b"noise_scale" in L.RE_scene_error(sc) and b"T" in L.RE_scene_error(sc)
    finally:
        L.RE_scene_free(sc)
