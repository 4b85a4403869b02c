# SPDX-License-Identifier: GPL-2.0-or-later
"""Renders in-process through the add-on's ctypes binding
(source/addon/bi_clouds/capi.py, which needs no Blender), the library's scene
normalisation, and the export of a .blend to a scene file through the add-on.

Times are the library's own: RE_Stats.time_prepare + time_render, the total
biclouds prints as "Time: T s".  Reading the scene file, writing images and
Python's work are left out; preparation is kept in because it is part of
every frame and settings may move work into it (a light cache built there)."""

import ctypes
import hashlib
import importlib.util
import json
import os
import shutil
import subprocess
import tempfile

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
ADDON = os.path.join(ROOT, "source", "addon", "bi_clouds")
DEFAULT_LIB = os.path.join(ROOT, "build", "release", "lib", "libbiclouds.so")
BLENDER = os.environ.get("BLENDER", "blender")
EXPORT_LINE = "BI_CLOUDS: exported "


class RenderError(RuntimeError):
    pass


class Engine:
    """The library, loaded once."""

    def __init__(self, lib_path=DEFAULT_LIB):
        if not os.path.exists(lib_path):
            raise RenderError(f"{lib_path} is missing: build the library with tools/build")
        self.lib_path = lib_path
        os.environ["BI_CLOUDS_LIB"] = lib_path
        spec = importlib.util.spec_from_file_location(
            "bi_clouds_capi", os.path.join(ADDON, "capi.py"))
        self.capi = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(self.capi)
        self.L = self.capi.lib(("scene", "render", "file"))
        self.version = self.L.version
        with open(lib_path, "rb") as f:
            self.lib_hash = hashlib.sha256(f.read()).hexdigest()

    def _read(self, scene):
        fd, path = tempfile.mkstemp(suffix=".json")
        try:
            with os.fdopen(fd, "w") as f:
                json.dump(scene, f)
            sp = ctypes.c_void_p()
            err = ctypes.create_string_buffer(4096)
            st = self.L.RE_scenefile_read(path.encode(), ctypes.byref(sp), err, len(err))
        finally:
            os.unlink(path)
        if st != 0:
            raise RenderError(err.value.decode())
        return sp

    def normalise(self, scene):
        """The scene as the library reads it, written back with every field
        (defaults filled in), as a dict; plus the library's warnings."""
        sp = self._read(scene)
        try:
            warnings = [self.L.RE_scene_warning(sp, i).decode()
                        for i in range(self.L.RE_scene_warning_count(sp))]
            fd, path = tempfile.mkstemp(suffix=".json")
            os.close(fd)
            try:
                err = ctypes.create_string_buffer(4096)
                if self.L.RE_scenefile_write(sp, path.encode(), err, len(err)) != 0:
                    raise RenderError(err.value.decode())
                with open(path) as f:
                    return json.load(f), warnings
            finally:
                os.unlink(path)
        finally:
            self.L.RE_scene_free(sp)

    def render(self, scene, progress=None):
        """Render a scene dict: (RGBA float32 array, rows bottom first; stats
        dict; the library's warnings).  `progress(fraction)` is called from the
        render's callbacks."""
        c, L = self.capi, self.L
        sp = self._read(scene)
        try:
            r = L.RE_render_new(sp, None)
            warnings = [L.RE_scene_warning(sp, i).decode()
                        for i in range(L.RE_scene_warning_count(sp))]
            if not r:
                raise RenderError(L.RE_scene_error(sp).decode())
            try:
                cb = c.Callbacks()
                if progress is not None:
                    cb.progress = c.ProgressFn(lambda user, f: progress(f))
                if L.RE_render_frame(r, ctypes.byref(cb)) != 0:
                    raise RenderError(L.RE_render_error(r).decode())
                w, h = L.RE_render_width(r), L.RE_render_height(r)
                ch = ctypes.c_int()
                ptr = L.RE_render_pass(r, b"Combined", ctypes.byref(ch))
                if not ptr:
                    raise RenderError("render has no Combined pass")
                img = np.ctypeslib.as_array(ptr, shape=(h, w, ch.value)).copy()
                s = c.Stats()
                L.RE_render_stats(r, ctypes.byref(s))
                return img, s.as_dict(), warnings
            finally:
                L.RE_render_free(r)
        finally:
            L.RE_scene_free(sp)


def frame_time(stats):
    """Seconds of one frame by the library's clock (see the module doc)."""
    return stats["time_prepare"] + stats["time_render"]


def export_blend(blend, json_path, lib_path=DEFAULT_LIB, timeout=600):
    """Export `blend` to a scene file with the add-on's export operator, in
    `blender -b` with the add-on linked into a temporary user scripts folder."""
    if shutil.which(BLENDER) is None:
        raise RenderError(f"{BLENDER} not found: needed to export {blend}")
    tmp = tempfile.mkdtemp(prefix="accuracy_cost_blender_")
    try:
        addons = os.path.join(tmp, "scripts", "addons")
        os.makedirs(addons)
        os.symlink(ADDON, os.path.join(addons, "bi_clouds"))
        os.makedirs(os.path.join(tmp, "config"))
        env = dict(os.environ, BLENDER_USER_SCRIPTS=os.path.join(tmp, "scripts"),
                   BLENDER_USER_CONFIG=os.path.join(tmp, "config"), BI_CLOUDS_LIB=lib_path,
                   PYTHONDONTWRITEBYTECODE="1")
        expr = ("import bpy\n"
                f"r = bpy.ops.export_scene.bi_clouds(filepath={os.path.abspath(json_path)!r})\n"
                "assert r == {'FINISHED'}, r\n")
        p = subprocess.run([BLENDER, "-b", os.path.abspath(blend), "--factory-startup",
                            "--addons", "bi_clouds", "--python-exit-code", "1",
                            "--python-expr", expr], env=env, cwd=tmp, timeout=timeout,
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    if p.returncode != 0 or EXPORT_LINE not in p.stdout or not os.path.exists(json_path):
        raise RenderError(f"exporting {blend} failed (exit {p.returncode}):\n{p.stdout[-3000:]}")
