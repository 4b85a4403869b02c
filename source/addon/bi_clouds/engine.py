# SPDX-License-Identifier: GPL-2.0-or-later
"""The BI_CLOUDS RenderEngine: export, render tile by tile, passes, stats.

Every render prints exactly one of
    BI_CLOUDS: rendered <w>x<h> in <t> s
                (a material preview or icon: "BI_CLOUDS: preview rendered ...")
    BI_CLOUDS error: <message>
    BI_CLOUDS: cancelled after <t> s
and, when the library rendered, a line "BI_CLOUDS stats: ...".  Because
Blender silently falls back to EEVEE when the engine is missing, tests look
for these lines.  Errors never escape: they are reported and the render
result is still begun and ended (Blender 3.4.1 crashes saving EXR otherwise).
"""

import collections
import ctypes
import time
import traceback

import bpy
import numpy as np

from . import capi, export, preview

ENGINE_ID = "BI_CLOUDS"
# Passes every render has (RE_render.h), then the library's extra passes.
BASE_PASSES = [("Combined", 4, "RGBA", "COLOR"), ("Depth", 1, "Z", "VALUE")]
# Used for update_render_passes when the library cannot be asked (not built
# yet): the passes the render library is specified to add (issue 6).
FALLBACK_EXTRA_PASSES = [("Cloud", 4, "RGBA", "COLOR"), ("Shadow", 3, "RGB", "COLOR")]

# In Blender's window the tile workers run this much nicer than Blender's own
# threads (RenderSettings.thread_nice): the UI and its software GL drawing
# then get the CPU they ask for while the render uses what is left, so the
# window stays as responsive as during a Cycles render and Esc is seen
# promptly (tests/test_addon_gui.py; measured in docs/benchmarks.md).  A
# background render (blender -b) keeps the workers at full priority.
GUI_THREAD_NICE = 10

# (perf_counter, width, height) of every preview render (material, light or
# world preview, icons) that finished: tests read it to wait for a preview
# and to prove BI Clouds rendered it (tests/test_addon_world_preview.py).
preview_log = collections.deque(maxlen=256)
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
            r = L.RE_render_new(sc.ptr, None)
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
    # the Material / Light tab's preview renders with BI Clouds (render() is
    # given Blender's preview scene: is_preview)
    bl_use_preview = True
    bl_use_postprocess = True
    # Material Preview shading stays EEVEE's; Rendered shading is view_draw
    bl_use_eevee_viewport = True
    bl_use_shading_nodes_custom = False

    # -- the viewport's Rendered mode (preview.py) ------------------------------
    def view_update(self, context, depsgraph):
        preview.view_update(self, context, depsgraph)

    def view_draw(self, context, depsgraph):
        preview.view_draw(self, context, depsgraph)

    def __del__(self):
        try:
            preview.free(self)
        except Exception:
            pass

    def update_render_passes(self, scene=None, renderlayer=None):
        for name, n, chans, ptype in BASE_PASSES + extra_passes():
            self.register_pass(scene, renderlayer, name, n, chans, ptype)

    # -- helpers -------------------------------------------------------------
    def _error(self, msg):
        print(f"BI_CLOUDS error: {msg}", flush=True)
        self.report({"ERROR"}, msg)

    def _warn(self, msg):
        print(f"BI_CLOUDS warning: {msg}", flush=True)
        if not self.is_preview:  # the preview scene's own objects would warn each time
            self.report({"WARNING"}, msg)

    def render(self, depsgraph):
        scene = depsgraph.scene
        pct = scene.render.resolution_percentage / 100.0
        self._w = max(1, int(scene.render.resolution_x * pct))
        self._h = max(1, int(scene.render.resolution_y * pct))
        self._layer = depsgraph.view_layer.name
        self._begun = False
        self._callback_error = None
        self._break_seen = False
        self._timeline = {}  # perf_counter of the cancel's steps (CANCEL_STEPS)
        t0 = time.perf_counter()
        sc = None
        r = None
        try:
            L = capi.lib()
            sc, info = export.export_scene(depsgraph, warn=self._warn, L=L)
            if self.is_preview:
                preview.adapt_preview_scene(sc)
            sc.set(capi.SETTINGS, 0, "thread_nice", 0 if bpy.app.background else GUI_THREAD_NICE)
            # Blender gets only the tiles reported done (ResultUpdates): after
            # Esc the library need not clear the rest of the passes first
            sc.set(capi.SETTINGS, 0, "clear_unfinished", 0)
            if self.test_break():
                self._finish_blank()
                print(f"BI_CLOUDS: cancelled after {time.perf_counter() - t0:.3f} s")
                return
            self.update_stats("", "BI Clouds: preparing")
            r = _render_new(L, sc, scene, self._cancel_callbacks(), not self.is_preview)
            if not r and sc.error() == capi.CANCELLED_MESSAGE:
                self._finish_blank()
                print(f"BI_CLOUDS: cancelled after {time.perf_counter() - t0:.3f} s", flush=True)
                return
            if not r:
                raise export.ExportError(sc.error() or "preparing the render failed")
            for wmsg in sc.warnings():
                self._warn(wmsg)
            status = self._render_frame(L, r)
            st = capi.stats_type(L)()
            L.RE_render_stats(r, ctypes.byref(st))
            if self._callback_error:
                # where it happened: the message alone did not say (issue 17, item 6)
                print("BI_CLOUDS: writing the render result failed:\n" + "".join(
                    traceback.format_exception(self._callback_error)), end="", flush=True)
                raise self._callback_error
            dt = time.perf_counter() - t0
            if status == capi.ERROR_CANCELLED:
                print(f"BI_CLOUDS: cancelled after {dt:.3f} s", flush=True)
            elif status != capi.OK:
                raise export.ExportError(f"render failed: {L.RE_render_error(r).decode()}")
            else:
                w, h = L.RE_render_width(r), L.RE_render_height(r)
                what = "preview rendered" if self.is_preview else "rendered"
                if self.is_preview:
                    preview_log.append((time.perf_counter(), w, h))
                print(f"BI_CLOUDS: {what} {w}x{h} in {dt:.3f} s", flush=True)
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
            if self._break_seen:
                self._timeline["returned"] = time.perf_counter()
                print_cancel_timeline(self._timeline)

    def _cancel(self, _user):
        """The library's cancel callback: Esc (test_break)."""
        try:
            if not self.test_break():
                return 0
            if not self._break_seen:
                self._break_seen = True
                # perf_counter (CLOCK_MONOTONIC): tests time Esc against it
                self._timeline["seen"] = time.perf_counter()
                print(f"BI_CLOUDS: cancel seen at {self._timeline['seen']:.4f}", flush=True)
            return 1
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
        updates = ResultUpdates(self, passes, time.perf_counter())

        def tile_done(_user, x, y, w, h):
            updates.tiles.append((x, y, w, h))

        def progress(_user, fraction):  # called right after each tile_done
            updates.fraction = float(fraction)
            updates.poll()

        def cancel(user):
            if self._cancel(user):
                return 1
            updates.poll()  # asked every 0.05 s (render.c): pending tiles go out on time
            return 0

        self._cbs = capi.Callbacks(capi.TileDoneFn(tile_done), capi.ProgressFn(progress),
                                   capi.CancelFn(cancel), None)
        self.update_stats("", "BI Clouds: rendering")
        try:
            return L.RE_render_frame(r, ctypes.byref(self._cbs))
        finally:
            self._timeline["frame_returned"] = time.perf_counter()
            updates.flush()  # every finished tile reaches Blender, cancelled or not
            self._timeline["flushed"] = time.perf_counter()


# Finished tiles reach Blender's render result in batches.  Every batch makes
# Blender's window redraw the render view, which with software GL at
# 1920x1080 on a loaded machine takes the main thread about a second; tile by
# tile (several a second) kept the window busy the whole render and Esc
# waited behind the redraws (issue 17).  So a batch waits until the view has
# drawn the previous one (a draw handler of the Image editor notes when) and
# then RESULT_UPDATE_IDLE_RATIO times as long as that took, at least
# RESULT_UPDATE_MIN_SECONDS: the main thread spends at most about a quarter
# of its time on the render's updates, a fast machine still sees tiles a few
# times a second.  Without a view that draws (none open, minimised), a batch
# goes after RESULT_UPDATE_NO_DRAW_SECONDS.  Measured against Cycles in
# tests/test_addon_gui.py and docs/benchmarks.md.
RESULT_UPDATE_MIN_SECONDS = 0.25
RESULT_UPDATE_IDLE_RATIO = 3.0
RESULT_UPDATE_NO_DRAW_SECONDS = 2.0

_last_view_draw = [0.0]  # perf_counter of the Image editor's last draw (main thread)
_draw_handle = None


def _note_view_draw():
    _last_view_draw[0] = time.perf_counter()


def row_runs(tiles):
    """Rectangles covering exactly the given tiles (x, y, w, h): side by side
    tiles of one row (same y and h, touching in x) become one, so a batch of
    a hundred tiles is a few calls of begin_result/end_result (each costs
    Blender a merge and a display update, under the GIL) instead of a hundred."""
    out = []
    for x, y, w, h in sorted(tiles, key=lambda t: (t[1], t[3], t[0])):
        if out and out[-1][1] == y and out[-1][3] == h and out[-1][0] + out[-1][2] == x:
            out[-1][2] += w
        else:
            out.append([x, y, w, h])
    return [tuple(r) for r in out]


class ResultUpdates:
    """Finished tiles waiting to be written to Blender's render result, and
    the progress to report with them; called on the render thread only."""

    def __init__(self, engine, passes, t0):
        self.engine = engine
        self.passes = passes
        self.t0 = t0
        self.last = None  # time of the last batch
        self.tiles = []   # (x, y, w, h) not yet written
        self.fraction = 0.0

    def due(self, now):
        """Whether the pending tiles may go now."""
        if self.last is None:
            return True
        drawn = _last_view_draw[0]
        if drawn > self.last:  # the view showed the last batch: it took drawn - last
            wait = max(RESULT_UPDATE_MIN_SECONDS, RESULT_UPDATE_IDLE_RATIO * (drawn - self.last))
            return now >= drawn + wait
        return now - self.last >= RESULT_UPDATE_NO_DRAW_SECONDS

    def poll(self):
        """Write the pending tiles if they are due."""
        if self.tiles and self.due(time.perf_counter()):
            self.flush()

    def flush(self):
        tiles, self.tiles = self.tiles, []
        self.last = time.perf_counter()
        for x, y, w, h in row_runs(tiles):
            self.write_tile(x, y, w, h)
        if tiles:
            try:
                self.engine.update_progress(self.fraction)
            except Exception:
                pass

    def write_tile(self, x, y, w, h):
        eng = self.engine
        try:
            result = eng.begin_result(x, y, w, h, layer=eng._layer)
            eng._begun = True
            try:
                layer = result.layers[0]
                for name, img in self.passes:
                    # foreach_set takes the (pixels, channels) shape of rect:
                    # a copy of the tile rows, C-contiguous float32.
                    tile = np.empty((h, w, img.shape[2]), dtype=np.float32)
                    tile[...] = img[y:y + h, x:x + w, :]
                    set_pass_rect(layer, name, tile.reshape(w * h, -1))
            finally:
                eng.end_result(result)
        except Exception as e:
            eng._callback_error = eng._callback_error or e


def find_pass(layer, name):
    """The RenderPass `name` of a result layer, or None."""
    passes = layer.passes
    rp = passes.find_by_name(name, "") if hasattr(passes, "find_by_name") else None
    return passes.get(name) if rp is None else rp


# Issue 17 item 6: once in about 26 GUI renders, writing a tile failed with
# "descriptor 'foreach_set' for 'bpy_prop_array' objects doesn't apply to a
# 'str' object": the array had become a str.  The cause is Blender 3.4.1's:
# an operator called from Python inside a context override (as test scripts
# did, never this add-on) runs on the main thread with the GIL released and
# then allocates Python objects without it whenever another thread, this
# render, holds it (PyC_IsInterpreterActive asks whether any thread holds
# the GIL), and Python's heap is corrupted (docs/design.md, "The add-on's
# result writes").  The retry cannot mend a corrupted heap; it stays so that
# a recurrence is printed ("writing pass ... failed once") and the tile still
# has a chance: a recurrence means some script called an operator inside an
# override beside a render.
WRITE_RETRIES = 1


def set_pass_rect(layer, name, rows):
    """rows (pixels, channels) into pass `name` of `layer` (skipped if the
    layer has no such pass); a TypeError of the call is tried again
    WRITE_RETRIES times with the pass and its rect looked up afresh."""
    for attempt in range(WRITE_RETRIES + 1):
        rp = find_pass(layer, name)
        if rp is None:
            return
        rect = rp.rect
        try:
            rect.foreach_set(rows)
            return
        except TypeError as e:
            if attempt == WRITE_RETRIES:
                raise
            print(f"BI_CLOUDS: writing pass {name} failed once ({e}; a {type(rect).__name__}); "
                  "trying again", flush=True)


# The steps of a cancelled render, in order (perf_counter stamps of
# BIClouds_RenderEngine._timeline): the cancel callback first answering stop,
# RE_render_frame returning (the workers joined), the last tiles written to
# Blender's result, render() returning to Blender.  One line per cancelled
# render, "BI_CLOUDS: cancel timeline seen <t> frame_returned <t> ...", read by
# tests/test_addon_gui.py to say where the time from Esc to the job's end goes.
CANCEL_STEPS = ("seen", "frame_returned", "flushed", "returned")


def print_cancel_timeline(tl):
    print("BI_CLOUDS: cancel timeline " + " ".join(
        f"{k} {tl[k]:.4f}" for k in CANCEL_STEPS if k in tl), flush=True)


def _render_new(L, sc, scene, cbs, use_store=True):
    """RE_render_new, with the session's light cache store when the scene
    uses the light cache and use_store (not for material previews: they may
    run beside a render, and one render at a time may use a store), its
    build cancelled by Esc (cbs), when the library has stores."""
    global _store
    if L.missing.get("store"):
        return L.RE_render_new(sc.ptr, None)
    opt = capi.RenderOptions(None, ctypes.pointer(cbs))
    if scene.bi_clouds.use_light_cache and use_store:
        if _store is None:
            _store = L.RE_light_cache_store_new()
        opt.store = _store
    return L.RE_render_new(sc.ptr, ctypes.byref(opt))


def free_store():
    global _store
    if _store is not None:
        capi.lib(("store",)).RE_light_cache_store_free(_store)
        _store = None


def get_panels():
    """Blender's panels shown for BI_CLOUDS: those written for the old
    BLENDER_RENDER engine, minus the ones the add-on replaces."""
    exclude = {"DATA_PT_light", "DATA_PT_spot", "DATA_PT_area", "DATA_PT_falloff_curve",
               "NODE_DATA_PT_light", "DATA_PT_distance"}
    # the preview balls (bl_use_preview): BI Clouds renders them
    extra = {"EEVEE_MATERIAL_PT_context_material", "MATERIAL_PT_preview", "DATA_PT_preview"}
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
    global _draw_handle
    bpy.utils.register_class(BIClouds_RenderEngine)
    _draw_handle = bpy.types.SpaceImageEditor.draw_handler_add(
        _note_view_draw, (), "WINDOW", "POST_PIXEL")
    for p in get_panels():
        p.COMPAT_ENGINES.add(ENGINE_ID)


def unregister():
    global _draw_handle
    if _draw_handle is not None:
        bpy.types.SpaceImageEditor.draw_handler_remove(_draw_handle, "WINDOW")
        _draw_handle = None
    try:
        free_store()
    except capi.LibraryError:
        pass
    for p in get_panels():
        p.COMPAT_ENGINES.discard(ENGINE_ID)
    bpy.utils.unregister_class(BIClouds_RenderEngine)
