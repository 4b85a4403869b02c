# SPDX-License-Identifier: GPL-2.0-or-later
"""Test helpers: paths, the biclouds command line, in-process renders through
the add-on's ctypes binding (source/addon/bi_clouds/capi.py, which needs no
Blender), and small scene builders (plain dicts in the scene-file format)."""

import copy
import ctypes
import importlib.util
import json
import math
import os
import subprocess
import sys
import tempfile

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
VARIANT = os.environ.get("BI_CLOUDS_VARIANT", "release")
BUILD = os.path.join(ROOT, "build", VARIANT)
BIN = os.path.join(BUILD, "bin")
LIB = os.path.join(BUILD, "lib", "libbiclouds.so")
BICLOUDS = os.path.join(BIN, "biclouds")
OUT = os.path.join(ROOT, "tests", "out")
if os.path.join(ROOT, "tools") not in sys.path:
    sys.path.insert(0, os.path.join(ROOT, "tools"))  # tools/accuracy: the scene builders shared
os.makedirs(OUT, exist_ok=True)

_capi = None


def capi():
    """The add-on's ctypes binding, bound to this build's library."""
    global _capi
    if _capi is None:
        os.environ["BI_CLOUDS_LIB"] = LIB
        spec = importlib.util.spec_from_file_location(
            "bi_clouds_capi", os.path.join(ROOT, "source", "addon", "bi_clouds", "capi.py"))
        _capi = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(_capi)
    return _capi


NONFINITE_CLI = "non-finite replaced "


def assert_no_nonfinite(count, where):
    """Every test fails when the renderer's guard replaced a NaN or Inf pass
    value (RE_Stats.nonfinite_replaced): the guard keeps files clean for
    users, it must never hide a bug from the tests (issue 22, item 6)."""
    assert count == 0, f"{where}: {count} non-finite pass values were replaced"


def cli_nonfinite(stdout):
    """The non-finite counter of a biclouds run's Samples line, or None when
    it printed no stats (nothing rendered)."""
    for line in stdout.splitlines():
        if line.startswith("Samples: "):
            assert NONFINITE_CLI in line, f"stats line without the non-finite counter: {line}"
            return int(line.split(NONFINITE_CLI)[1].split()[0])
    return None


def run_biclouds(args, check=None, allow_nonfinite=False, **kw):
    """Run the command line; returns CompletedProcess (text).  A run that
    rendered must report 0 non-finite values replaced (allow_nonfinite: a
    test of the counter itself)."""
    p = subprocess.run([BICLOUDS] + list(args), capture_output=True, text=True, timeout=600, **kw)
    if check is not None:
        assert p.returncode == check, f"exit {p.returncode}\nstdout:{p.stdout}\nstderr:{p.stderr}"
    if "Saved: " in p.stdout:
        n = cli_nonfinite(p.stdout)
        assert n is not None, f"biclouds saved an image but printed no stats:\n{p.stdout}"
        if not allow_nonfinite:
            assert_no_nonfinite(n, "biclouds " + " ".join(map(str, args)))
    return p


def write_json(scene, path=None):
    if path is None:
        fd, path = tempfile.mkstemp(suffix=".json", dir=OUT)
        os.close(fd)
    with open(path, "w") as f:
        json.dump(scene, f)
    return path


class Rendered:
    """A finished in-process render: passes as numpy arrays (rows bottom first)."""

    def __init__(self, passes, stats, width, height, warnings):
        self.passes, self.stats, self.width, self.height = passes, stats, width, height
        self.warnings = warnings

    @property
    def rgba(self):
        return self.passes["Combined"]


def render(scene, callbacks=None, probe=None, allow_nonfinite=False):
    """Render a scene dict in-process; raises RuntimeError with the library's
    message on failure.  probe(render_handle), when given, is called before
    the render is freed; its result is Rendered.probe.  The render must have
    replaced no non-finite value (allow_nonfinite: a test of the counter)."""
    c = capi()
    L = c.lib(("scene", "render", "file"))
    path = write_json(scene)
    sp = ctypes.c_void_p()
    err = ctypes.create_string_buffer(2048)
    try:
        st = L.RE_scenefile_read(path.encode(), ctypes.byref(sp), err, len(err))
    finally:
        os.unlink(path)
    if st != 0:
        raise RuntimeError(err.value.decode())
    try:
        warnings = []
        r = L.RE_render_new(sp, None)
        warnings = [L.RE_scene_warning(sp, i).decode() for i in range(L.RE_scene_warning_count(sp))]
        if not r:
            raise RuntimeError(L.RE_scene_error(sp).decode())
        try:
            cb = callbacks or c.Callbacks()
            st = L.RE_render_frame(r, ctypes.byref(cb))
            if st != 0:
                raise RuntimeError(L.RE_render_error(r).decode())
            w, h = L.RE_render_width(r), L.RE_render_height(r)
            passes = {}
            for i in range(L.RE_render_pass_count(r)):
                name = L.RE_render_pass_name(r, i).decode()
                ch = ctypes.c_int()
                ptr = L.RE_render_pass(r, name.encode(), ctypes.byref(ch))
                arr = np.ctypeslib.as_array(ptr, shape=(h, w, ch.value)).copy()
                passes[name] = arr
            s = c.Stats()
            L.RE_render_stats(r, ctypes.byref(s))
            out = Rendered(passes, s.as_dict(), w, h, warnings)
            if not allow_nonfinite:
                assert_no_nonfinite(out.stats["nonfinite_replaced"], "render")
                assert out.stats["nonfinite_march"] == 0, (
                    f"render: {out.stats['nonfinite_march']} non-finite march values taken as 0")
            out.probe = probe(r) if probe else None
            return out
        finally:
            L.RE_render_free(r)
    finally:
        L.RE_scene_free(sp)


# ---- scene builders ----

def translate(x, y, z, s=1.0):
    return [[s, 0, 0, x], [0, s, 0, y], [0, 0, s, z], [0, 0, 0, 1]]


def look_at(eye, target, up=(0, 0, 1)):
    """Camera/lamp matrix at `eye` looking at `target` (local -Z forward, +Y up)."""
    e, t, u = np.array(eye, float), np.array(target, float), np.array(up, float)
    f = t - e
    f /= np.linalg.norm(f)
    r = np.cross(f, u)
    if np.linalg.norm(r) < 1e-9:
        r = np.cross(f, [0, 1, 0])
    r /= np.linalg.norm(r)
    up2 = np.cross(r, f)
    m = np.identity(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = r, up2, -f, e
    return m.tolist()


def quad_mesh(name="Quad", size=1.0):
    s = size
    return {"name": name, "vertices": [-s, -s, 0, s, -s, 0, s, s, 0, -s, s, 0],
            "triangles": [0, 1, 2, 0, 2, 3]}


def cube_mesh(name="Cube", size=1.0):
    """Closed cube, outward counter-clockwise faces (the accuracy tool's)."""
    from accuracy import control
    return control.cube_mesh(name, size)


def uv_sphere_mesh(name="Sphere", radius=1.0, segments=24, rings=12):
    verts = [(0.0, 0.0, radius)]
    for i in range(1, rings):
        th = math.pi * i / rings
        for j in range(segments):
            ph = 2 * math.pi * j / segments
            verts.append((radius * math.sin(th) * math.cos(ph),
                          radius * math.sin(th) * math.sin(ph), radius * math.cos(th)))
    verts.append((0.0, 0.0, -radius))
    tris = []
    for j in range(segments):
        tris += [0, 1 + j, 1 + (j + 1) % segments]
    for i in range(rings - 2):
        a0, b0 = 1 + i * segments, 1 + (i + 1) * segments
        for j in range(segments):
            j1 = (j + 1) % segments
            tris += [a0 + j, b0 + j, b0 + j1, a0 + j, b0 + j1, a0 + j1]
    last, base = len(verts) - 1, 1 + (rings - 2) * segments
    for j in range(segments):
        tris += [base + j, last, base + (j + 1) % segments]
    return {"name": name, "vertices": [x for p in verts for x in p], "triangles": tris}


def base_scene(width=64, height=48, **settings):
    s = {"biclouds": 1,
         "settings": dict({"resolution_x": width, "resolution_y": height}, **settings),
         "camera": {"matrix": translate(0, 0, 6), "lens": 35},
         "world": {"horizon": [0.1, 0.2, 0.4]},
         "textures": [], "materials": [], "meshes": [], "objects": [], "lamps": []}
    return s


def two_quads_scene(**settings):
    """A red opaque quad behind a half-transparent green one (ZTransp)."""
    s = base_scene(**settings)
    s["materials"] = [{"name": "Red", "color": [1, 0.2, 0.1], "shadeless": True},
                      {"name": "Glass", "color": [0.2, 1, 0.2], "ztransp": True, "alpha": 0.5,
                       "shadeless": True}]
    s["meshes"] = [quad_mesh()]
    s["objects"] = [
        {"name": "Back", "mesh": "Quad", "materials": ["Red"],
         "matrix": [[1.5, 0, 0, 0.5], [0, 1.5, 0, 0], [0, 0, 1, -1], [0, 0, 0, 1]]},
        {"name": "Front", "mesh": "Quad", "materials": ["Glass"], "matrix": translate(-0.8, 0, 0)}]
    return s


def variant(scene, **changes):
    """A deep copy with top-level sections updated: variant(s, settings={...})."""
    s = copy.deepcopy(scene)
    for k, v in changes.items():
        if isinstance(v, dict):
            s.setdefault(k, {}).update(v)
        else:
            s[k] = v
    return s


def build_variant(name):
    """Bring build/<name> up to date (tools/build NAME: a no-op when it is, as under
    tools/check, which builds it first) and return its bin directory."""
    p = subprocess.run([os.path.join(ROOT, "tools", "build"), name], capture_output=True,
                       text=True, timeout=3600)
    assert p.returncode == 0, f"tools/build {name} failed\n{p.stdout[-3000:]}\n{p.stderr[-3000:]}"
    return os.path.join(ROOT, "build", name, "bin")
