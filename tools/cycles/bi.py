# SPDX-License-Identifier: GPL-2.0-or-later
"""BI Clouds renders in-process through the add-on's ctypes binding
(source/addon/bi_clouds/capi.py, no Blender needed).  The time of a render is
the library's own clock, RE_Stats.time_prepare + time_render: the "Time:"
total `biclouds` prints (reading the scene file and Python's work excluded).
Its CPU time (stats "cpu") is the process's, all threads, over the same part
(RE_render_new and RE_render_frame)."""

import ctypes
import importlib.util
import json
import os
import tempfile
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
ADDON = os.path.join(ROOT, "source", "addon", "bi_clouds")
LIB = os.path.join(ROOT, "build", "release", "lib", "libbiclouds.so")


class BIClouds:
    def __init__(self, lib_path=LIB):
        if not os.path.exists(lib_path):
            raise RuntimeError(f"{lib_path} is missing: build the library with tools/build")
        os.environ["BI_CLOUDS_LIB"] = lib_path
        spec = importlib.util.spec_from_file_location("bi_clouds_capi",
                                                      os.path.join(ADDON, "capi.py"))
        self.capi = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(self.capi)
        self.L = self.capi.lib(("scene", "render", "file"))

    def render(self, scene):
        """(RGBA float32 image, rows bottom first; stats dict with "cpu") of a
        scene dict."""
        c, L = self.capi, self.L
        fd, path = tempfile.mkstemp(suffix=".json")
        sp = ctypes.c_void_p()
        err = ctypes.create_string_buffer(4096)
        try:
            with os.fdopen(fd, "w") as f:
                json.dump(scene, f)
            if L.RE_scenefile_read(path.encode(), ctypes.byref(sp), err, len(err)) != 0:
                raise RuntimeError(err.value.decode())
        finally:
            os.unlink(path)
        try:
            c0 = time.process_time()
            r = L.RE_render_new(sp, None)
            if not r:
                raise RuntimeError(L.RE_scene_error(sp).decode())
            try:
                if L.RE_render_frame(r, ctypes.byref(c.Callbacks())) != 0:
                    raise RuntimeError(L.RE_render_error(r).decode())
                cpu = time.process_time() - c0
                w, h = L.RE_render_width(r), L.RE_render_height(r)
                ch = ctypes.c_int()
                ptr = L.RE_render_pass(r, b"Combined", ctypes.byref(ch))
                img = np.ctypeslib.as_array(ptr, shape=(h, w, ch.value)).copy()
                st = c.Stats()
                L.RE_render_stats(r, ctypes.byref(st))
                return img, dict(st.as_dict(), cpu=cpu)
            finally:
                L.RE_render_free(r)
        finally:
            L.RE_scene_free(sp)


def frame_time(stats):
    return stats["time_prepare"] + stats["time_render"]
