# SPDX-License-Identifier: GPL-2.0-or-later
"""The BI_CLOUDS RenderEngine: export, render tile by tile, passes, stats.

Every render prints exactly one of
    BI_CLOUDS: rendered <w>x<h> in <t> s
    BI_CLOUDS error: <message>
    BI_CLOUDS: cancelled after <t> s
and, when the library rendered, a line "BI_CLOUDS stats: ...".  Because
Blender silently falls back to EEVEE when the engine is missing, tests look
for these lines.  Errors never escape: they are reported and the render
result is still begun and ended (Blender 3.4.1 crashes saving EXR otherwise).
"""

import ctypes
import time

import bpy
import numpy as np

from . import capi, export

ENGINE_ID = "BI_CLOUDS"
# Passes every render has (RE_render.h), then the library's extra passes.
BASE_PASSES = [("Combined", 4, "RGBA", "COLOR"), ("Depth", 1, "Z", "VALUE")]
# Used for update_render_passes when the library cannot be asked (not built
# yet): the passes the render library is specified to add (issue 6).
FALLBACK_EXTRA_PASSES = [("Cloud", 4, "RGBA", "COLOR"), ("Shadow", 3, "RGB", "COLOR")]

_extra_passes = None  # cached [(name, channels, chan_letters, type)] from the library
# The light cache kept across renders of this Blender session (frames of an
# animation): the library reuses it when only camera, world or frame changed.
# Blender renders one frame at a time, as the store requires.
_store = None


def _pass_type(letters):
    return "VALUE" if len(letters) == 1 else "VECTOR" if letters in ("XYZ", "XYZW") else "COLOR"


def extra_passes():
    """The library's passes beyond Combined and Depth, asked once from a 1x1
    empty render; the fallback list if the library is unusable."""
    global _extra_passes
    if _extra_passes is not None:
        return _extra_passes
    try:
        L = capi.lib()
        sc = capi.Scene(L)
        try:
            sc.set(capi.SETTINGS, 0, "resolution_x", 8)
            sc.set(capi.SETTINGS, 0, "resolution_y", 8)
            r = L.RE_render_new(sc.ptr)
            if not r:
                raise capi.LibraryError(sc.error())
            try:
                out = []
                for i in range(L.RE_render_pass_count(r)):
                    name = L.RE_render_pass_name(r, i).decode()
                    chans = L.RE_render_pass_channels(r, i).decode()
                    if name not in ("Combined", "Depth"):
                        out.append((name, len(chans), chans, _pass_type(chans)))
                _extra_passes = out
            finally:
                L.RE_render_free(r)
        finally:
            sc.free()
    except Exception as e:  # library missing or stale: still register passes
        print(f"BI_CLOUDS: pass list from the library unavailable ({e}); using defaults")
        return FALLBACK_EXTRA_PASSES
    return _extra_passes


def format_stats(st, info):
    d = st.as_dict()
    parts = [f"prepare {d.pop('time_prepare'):.3f} s", f"render {d.pop('time_render'):.3f} s"]
    parts += [f"{k} {v}" for k, v in d.items()]
    parts += [f"export {info['time']:.3f} s", f"export_triangles {info['triangles']}"]
    return ", ".join(parts)


class BIClouds_RenderEngine(bpy.types.RenderEngine):
    bl_idname = ENGINE_ID
    bl_label = "Blender Internal Clouds"
    bl_use_preview = False
    bl_use_postprocess = True
    bl_use_eevee_viewport = True
    bl_use_shading_nodes_custom = False

    def update_render_passes(self, scene=None, renderlayer=None):
        for name, n, chans, ptype in BASE_PASSES + extra_passes():
            self.register_pass(scene, renderlayer, name, n, chans, ptype)

    # -- helpers -------------------------------------------------------------
    def _error(self, msg):
        print(f"BI_CLOUDS error: {msg}", flush=True)
        self.report({"ERROR"}, msg)

    def _warn(self, msg):
        print(f"BI_CLOUDS warning: {msg}", flush=True)
        self.report({"WARNING"}, msg)

    def render(self, depsgraph):
        scene = depsgraph.scene
        pct = scene.render.resolution_percentage / 100.0
        self._w = max(1, int(scene.render.resolution_x * pct))
        self._h = max(1, int(scene.render.resolution_y * pct))
        self._layer = depsgraph.view_layer.name
        self._begun = False
        self._callback_error = None
        t0 = time.perf_counter()
        sc = None
        r = None
        try:
            L = capi.lib()
            sc, info = export.export_scene(depsgraph, warn=self._warn, L=L)
            if self.test_break():
                self._finish_blank()
                print(f"BI_CLOUDS: cancelled after {time.perf_counter() - t0:.3f} s")
                return
            self.update_stats("", "BI Clouds: preparing")
            r = _render_new(L, sc, scene, self._cancel_callbacks())
            if not r and sc.error() == capi.CANCELLED_MESSAGE:
                self._finish_blank()
                print(f"BI_CLOUDS: cancelled after {time.perf_counter() - t0:.3f} s", flush=True)
                return
            if not r:
                raise export.ExportError(sc.error() or "preparing the render failed")
            for wmsg in sc.warnings():
                self._warn(wmsg)
            status = self._render_frame(L, r)
            st = capi.Stats()
            L.RE_render_stats(r, ctypes.byref(st))
            if self._callback_error:
                raise self._callback_error
            dt = time.perf_counter() - t0
            if status == capi.ERROR_CANCELLED:
                print(f"BI_CLOUDS: cancelled after {dt:.3f} s", flush=True)
            elif status != capi.OK:
                raise export.ExportError(f"render failed: {L.RE_render_error(r).decode()}")
            else:
                w, h = L.RE_render_width(r), L.RE_render_height(r)
                print(f"BI_CLOUDS: rendered {w}x{h} in {dt:.3f} s", flush=True)
            print(f"BI_CLOUDS stats: {format_stats(st, info)}", flush=True)
            if st.nonfinite_replaced:
                self._warn(f"{st.nonfinite_replaced} pass values came out NaN or infinite and "
                           "were replaced (a bug: please report the scene)")
        except Exception as e:  # never let an error reach Blender unreported
            self._error(str(e) or type(e).__name__)
        finally:
            if not self._begun:
                self._finish_blank()
            if r:
                capi.lib(("scene",)).RE_render_free(r)
            if sc is not None:
                sc.free()

    def _cancel(self, _user):
        """The library's cancel callback: Esc (test_break)."""
        try:
            return 1 if self.test_break() else 0
        except Exception:
            return 1

    def _cancel_callbacks(self):
        """Callbacks with only the cancel, for the light cache build."""
        self._prep_cbs = capi.Callbacks(cancel=capi.CancelFn(self._cancel))
        return self._prep_cbs

    def _finish_blank(self):
        """Begin and end a (transparent black) result so Blender has one."""
        try:
            result = self.begin_result(0, 0, self._w, self._h, layer=self._layer)
            self.end_result(result)
            self._begun = True
        except Exception as e:
            print(f"BI_CLOUDS error: could not create the render result: {e}")

    def _render_frame(self, L, r):
        W, H = L.RE_render_width(r), L.RE_render_height(r)
        self._w, self._h = W, H
        passes = []  # (blender name, numpy view of the whole image (H, W, C))
        for i in range(L.RE_render_pass_count(r)):
            name = L.RE_render_pass_name(r, i).decode()
            n = ctypes.c_int()
            ptr = L.RE_render_pass(r, name.encode(), ctypes.byref(n))
            if ptr:
                arr = np.ctypeslib.as_array(ptr, shape=(H * W * n.value,))
                passes.append((name, arr.reshape(H, W, n.value)))

        def tile_done(_user, x, y, w, h):
            try:
                result = self.begin_result(x, y, w, h, layer=self._layer)
                self._begun = True
                try:
                    layer = result.layers[0]
                    for name, img in passes:
                        rp = layer.passes.find_by_name(name, "") if hasattr(
                            layer.passes, "find_by_name") else None
                        if rp is None:
                            rp = layer.passes.get(name)
                        if rp is None:
                            continue
                        # foreach_set takes the (pixels, channels) shape of rect:
                        # a copy of the tile rows, C-contiguous float32.
                        tile = np.empty((h, w, img.shape[2]), dtype=np.float32)
                        tile[...] = img[y:y + h, x:x + w, :]
                        rp.rect.foreach_set(tile.reshape(w * h, -1))
                finally:
                    self.end_result(result)
            except Exception as e:
                self._callback_error = self._callback_error or e

        def progress(_user, fraction):
            try:
                self.update_progress(float(fraction))
            except Exception:
                pass

        self._cbs = capi.Callbacks(capi.TileDoneFn(tile_done), capi.ProgressFn(progress),
                                   capi.CancelFn(self._cancel), None)
        self.update_stats("", "BI Clouds: rendering")
        return L.RE_render_frame(r, ctypes.byref(self._cbs))


def _render_new(L, sc, scene, cbs):
    """RE_render_new, with the session's light cache store when the scene
    uses the light cache, its build cancelled by Esc (cbs), when the library
    has stores."""
    global _store
    if L.missing.get("store"):
        return L.RE_render_new(sc.ptr)
    if not scene.bi_clouds.use_light_cache:
        return L.RE_render_new_cancellable(sc.ptr, None, ctypes.byref(cbs))
    if _store is None:
        _store = L.RE_light_cache_store_new()
    return L.RE_render_new_cancellable(sc.ptr, _store, ctypes.byref(cbs))


def free_store():
    global _store
    if _store is not None:
        capi.lib(("store",)).RE_light_cache_store_free(_store)
        _store = None


def get_panels():
    """Blender's panels shown for BI_CLOUDS: those written for the old
    BLENDER_RENDER engine, minus the ones the add-on replaces."""
    exclude = {"DATA_PT_light", "DATA_PT_spot", "DATA_PT_area", "DATA_PT_falloff_curve",
               "NODE_DATA_PT_light", "DATA_PT_preview", "MATERIAL_PT_preview",
               "DATA_PT_distance"}
    extra = {"EEVEE_MATERIAL_PT_context_material"}
    panels = []
    for name in dir(bpy.types):
        cls = getattr(bpy.types, name)
        ce = getattr(cls, "COMPAT_ENGINES", None)
        if ce is None or name in exclude:
            continue
        if "BLENDER_RENDER" in ce or name in extra:
            panels.append(cls)
    return panels


def register():
    bpy.utils.register_class(BIClouds_RenderEngine)
    for p in get_panels():
        p.COMPAT_ENGINES.add(ENGINE_ID)


def unregister():
    try:
        free_store()
    except capi.LibraryError:
        pass
    for p in get_panels():
        p.COMPAT_ENGINES.discard(ENGINE_ID)
    bpy.utils.unregister_class(BIClouds_RenderEngine)
