# SPDX-License-Identifier: GPL-2.0-or-later
"""The viewport's Rendered mode: BI Clouds rendering the 3D view live.

engine.py's view_update / view_draw call view_update / view_draw here.  One
ViewportSession per viewport engine owns a worker thread that renders the
view progressively (PASS_DIVISORS: a coarse image at 1/8 of the region's
resolution first, then finer ones, full resolution, then OSA when the scene
asks for it) with the C library, and publishes each image; the main thread
polls for new images with a bpy.app.timers timer, tags the engine for a
redraw, and draws the newest image as a texture through Blender's display
colour management (bind_display_space_shader).  A change of the view (the
region's matrices or size) or of the scene (a depsgraph update that is not
only the scene camera) posts a new request: the render in flight is
cancelled through the library's cancel callback and the worker starts over
with the new request.  Only data changes re-export the scene (on the main
thread: export reads bpy); view changes reuse the exported RE_Scene and
the light cache (RE_LightCacheStore: its key ignores the camera and the
resolution).  The worker never calls bpy.
"""

import collections
import ctypes
import math
import threading
import time

import bpy
import gpu
import mathutils
import numpy as np
from gpu_extras.presets import draw_texture_2d

from . import capi, export, export_cache

# Resolution divisors of the progressive passes: 1/8 of the region's
# resolution renders in about 1/64 of the full time, so the first image of a
# new view comes at once; each pass costs about 4x the one before, the whole
# series about 1.33x the full pass alone.  After the last (1), a pass with
# the scene's OSA if it is on.
PASS_DIVISORS = (8, 4, 2, 1)
# How often the main thread looks for a new image while the worker renders:
# a 50 Hz timer costs a few microseconds per tick and adds at most 20 ms to
# an image's way to the screen.
REDRAW_POLL_SECONDS = 0.02
# Each redraw of the view costs Blender's main thread its drawing (about
# 0.3 s for the whole window with software GL on a loaded machine: far more
# than the image's upload); after one, the next image of the same request
# waits REDRAW_IDLE_RATIO times that long, so the UI keeps at least half the
# main thread while the view refines.  A request's first image (the coarse
# one after a change) never waits.
REDRAW_IDLE_RATIO = 1.0
# The view's draw right after a change waits this long at most for the new
# request's first (coarse) image, which takes about 10-50 ms at 1/8: else
# that draw shows the old image and the coarse one waits for the next
# redraw, a few hundred ms away with software GL.
COARSE_WAIT_SECONDS = 0.06
# A pass that runs longer than this shows its finished tiles over the last
# image this often (the full-resolution passes of slow scenes: shadows).
PARTIAL_IMAGE_SECONDS = 0.25
# The library's near clip must be positive; Blender's orthographic viewport
# clips from -clip_end / 2 (behind the view point): the view camera is moved
# back along its axis so that its near clip lies this far ahead of it.
ORTHO_CLIP_START = 1e-3
# Any sensor width: the lens is derived from the projection to match it.
SENSOR_WIDTH = 36.0

# (perf_counter, divisor, final, request generation) of every image drawn:
# tests read it to time the refinement (tests/test_addon_viewport.py).
draw_log = collections.deque(maxlen=512)


def view_camera(window_matrix, view_matrix):
    """The C camera fields (a dict) and the vertical extent over the
    horizontal one (`aspect`) that reproduce a viewport's projection
    (RegionView3D.window_matrix, OpenGL style) and view (view_matrix, world
    to view).  The projection alone decides the frame: the lens from its
    horizontal scale, the shift from its off-centre terms (camera view
    with a lens shift or a panned frame), the clips from its depth terms."""
    P = [list(r) for r in window_matrix]
    cam = view_matrix.inverted()
    ortho = abs(P[3][3] - 1.0) < 1e-6 and abs(P[3][2]) < 1e-6
    fields = {"type": "ORTHO" if ortho else "PERSP", "sensor_fit": "HORIZONTAL",
              "sensor_width": SENSOR_WIDTH}
    if ortho:
        # x_ndc = P00 x + P03: the frame spans 2 / P00 centred at -P03 / P00
        fields["ortho_scale"] = 2.0 / P[0][0]
        fields["shift_x"] = -P[0][3] / 2.0
        fields["shift_y"] = -P[1][3] * P[0][0] / (2.0 * P[1][1])
        near, far = (P[2][3] + 1.0) / P[2][2], (P[2][3] - 1.0) / P[2][2]
        back = max(0.0, ORTHO_CLIP_START - near)
        if back > 0.0:
            offset = cam.to_3x3() @ mathutils.Vector((0.0, 0.0, back))
            cam.translation = cam.translation + offset
        near, far = near + back, far + back
    else:
        # x_ndc = (P00 x + P02 z) / -z: half width 1 / P00 on the plane z = -1,
        # centred at P02 / P00; lens / (sensor / 2) = P00
        fields["lens"] = P[0][0] * SENSOR_WIDTH / 2.0
        fields["shift_x"] = P[0][2] / 2.0
        fields["shift_y"] = P[1][2] * P[0][0] / (2.0 * P[1][1])
        near, far = P[2][3] / (P[2][2] - 1.0), P[2][3] / (P[2][2] + 1.0)
    fields["clip_start"] = max(near, ORTHO_CLIP_START if ortho else 1e-6)
    fields["clip_end"] = max(far, fields["clip_start"] * 2.0)
    fields["matrix"] = [v for row in cam for v in row]
    return fields, P[0][0] / P[1][1]


def pass_settings(width, height, aspect, divisor, osa):
    """The C render settings of one pass over a width x height region at
    1/divisor of its resolution: pixel aspects that keep the frame's
    vertical extent `aspect` times its horizontal one at any rounding."""
    w, h = max(1, math.ceil(width / divisor)), max(1, math.ceil(height / divisor))
    ycor = aspect * w / h  # the library's pixel_aspect_y / pixel_aspect_x
    return {"resolution_x": w, "resolution_y": h, "percentage": 100, "osa": osa,
            "pixel_aspect_x": 1.0 / ycor if ycor < 1.0 else 1.0,
            "pixel_aspect_y": ycor if ycor >= 1.0 else 1.0}


# Blender's material preview scene (render() with is_preview): its floor
# under this material is meant to be invisible (EEVEE and Cycles hold it
# out); its area lights are sized and placed for Watts, 1 to 2 units from
# the previewed object at the origin, with the light's default Distance 25:
# BI's area lamp multiplies its energy by Distance^2 / (size x size_y)
# (lamp.c), thousands of times too bright there.  adapt_preview_scene gives
# each lamp its distance to the origin instead, so it lights the object with
# its BI energy as a BI lamp placed at its Distance would.
PREVIEW_HIDDEN_MATERIAL = "FloorHidden"
PREVIEW_MIN_LAMP_DISTANCE = 0.1  # a lamp at the origin keeps a finite Distance


def adapt_preview_scene(sc):
    """Adapt an exported material preview scene (see above)."""
    for i in range(sc.count(capi.LAMP)):
        m = sc.get(capi.LAMP, i, "matrix")
        d = math.sqrt(m[3] ** 2 + m[7] ** 2 + m[11] ** 2)  # row-major: the translation
        sc.set(capi.LAMP, i, "distance", max(PREVIEW_MIN_LAMP_DISTANCE, d))
    for i in range(sc.count(capi.OBJECT)):
        if PREVIEW_HIDDEN_MATERIAL in sc.object_materials(i):
            sc.set(capi.OBJECT, i, "visible", 0.0)


class ViewportExporter(export.Exporter):
    """The scene without the scene camera: each pass sets the view's."""

    def export_camera(self):
        pass


def only_camera_updates(depsgraph):
    """Whether every update of `depsgraph` is of a camera (its object or
    data): the viewport's image does not depend on the scene camera (the
    camera view is seen through the view's own matrices)."""
    for u in depsgraph.updates:
        idb = u.id
        if isinstance(idb, bpy.types.Camera):
            continue
        if isinstance(idb, bpy.types.Object) and idb.type == "CAMERA":
            continue
        return False
    return True


class Image:
    """One published image: Combined (h, w, 4) float32, the pass it came
    from, and whether it is the last of its request."""

    def __init__(self, gen, seq, pixels, divisor, final, seconds):
        self.gen, self.seq, self.pixels = gen, seq, pixels
        self.divisor, self.final, self.seconds = divisor, final, seconds


class ViewportSession:
    """The worker thread of one viewport engine and what it shares with the
    main thread (under `cond`): the pending request, the newest image."""

    def __init__(self, thread_nice):
        self.thread_nice = thread_nice
        self.cond = threading.Condition()
        self.gen = 0           # request generation; a render of an older one cancels
        self.pending = None    # {"scene": RE scene wrapper or None, "view": (...)}
        self.image = None      # newest Image
        self.error = None      # message of the last render failure (worker)
        self.export_error = None  # main thread: the last export's failure
        self.exported = False  # main thread: a scene was exported once
        self.busy = False      # the worker renders
        self.stopping = False
        self.seq = 0
        self.view_key = None   # main thread: the view last posted
        self.drawn_seq = -1    # main thread: the image last drawn
        self.texture = None    # main thread: its GPUTexture
        self.polling = False   # main thread: the redraw timer runs
        self.drawn_gen = -1    # main thread: the request of the image last drawn
        self.draw_started = None  # main thread: when view_draw last drew a new image
        self.next_redraw = 0.0  # main thread: no refinement redraw before this
        self.engine = None
        self.warned = set()
        # main thread: geometry and pixels kept between exports (re-read only
        # what the depsgraph says changed)
        self.data_cache = export_cache.DataCache()
        self.thread = threading.Thread(target=self._run, name="BI Clouds viewport",
                                       daemon=True)
        self.thread.start()

    # -- main thread --------------------------------------------------------
    def post(self, scene=None, view=None):
        """A new request: the scene (a freshly exported RE scene) and / or
        the view changed.  Cancels the render in flight."""
        with self.cond:
            old = self.pending or {}
            if scene is not None and old.get("scene") is not None:
                old["scene"].free()  # superseded before the worker took it
            self.pending = {"scene": scene if scene is not None else old.get("scene"),
                            "view": view if view is not None else old.get("view")}
            self.gen += 1
            self.busy = True
            self.cond.notify_all()
        self._start_polling()

    def _start_polling(self):
        if not self.polling:
            self.polling = True
            bpy.app.timers.register(self._poll, first_interval=REDRAW_POLL_SECONDS)

    def _poll(self):
        """The redraw timer: tags the engine when an image waits to be drawn."""
        img = self.image
        now = time.perf_counter()
        if self.draw_started is not None:  # the first tick after a redraw: it took this
            self.next_redraw = now + REDRAW_IDLE_RATIO * (now - self.draw_started)
            self.draw_started = None
        try:
            if img is not None and img.seq != self.drawn_seq and self.engine is not None and (
                    img.gen != self.drawn_gen or now >= self.next_redraw):
                self.engine.tag_redraw()
        except ReferenceError:  # the engine was freed (viewport closed, mode changed)
            self.engine = None
            self.stop()
        idle = not self.busy or not self.thread.is_alive()  # a dead worker (no library)
        if self.stopping or (idle and (img is None or img.seq == self.drawn_seq)):
            self.polling = False
            return None
        return REDRAW_POLL_SECONDS

    def stop(self):
        with self.cond:
            self.stopping = True
            self.gen += 1
            self.cond.notify_all()

    # -- worker thread --------------------------------------------------------
    def _run(self):
        state = {"scene": None, "view": None, "osa": 0, "store": None}
        try:
            L = capi.lib()
            while True:
                with self.cond:
                    while self.pending is None and not self.stopping:
                        self.busy = False
                        self.cond.wait()
                    if self.stopping:
                        break
                    req, self.pending, gen = self.pending, None, self.gen
                self._take(L, state, req)
                self._render_passes(L, state, gen)
        except Exception as e:  # never let the worker die silently
            self.error = f"viewport render failed: {e}"
            print(f"BI_CLOUDS error: {self.error}", flush=True)
        finally:
            self.busy = False
            self._free(state)

    def _take(self, L, state, req):
        if req["scene"] is not None and req["scene"] is not state["scene"]:
            if state["scene"] is not None:
                state["scene"].free()
            state["scene"] = req["scene"]
            state["osa"] = int(state["scene"].get(capi.SETTINGS, 0, "osa"))
            if state["store"] is None and not L.missing.get("store"):
                state["store"] = L.RE_light_cache_store_new()
        if req["view"] is not None:
            state["view"] = req["view"]

    def _free(self, state):
        with self.cond:
            pending, self.pending = self.pending, None
        for sc in (state["scene"], (pending or {}).get("scene")):
            if sc is not None:
                sc.free()
        if state["store"]:
            capi.lib(("store",)).RE_light_cache_store_free(state["store"])

    def _render_passes(self, L, state, gen):
        if state["scene"] is None or state["view"] is None:
            return
        (width, height), fields, aspect = state["view"]
        passes = [(d, 0) for d in PASS_DIVISORS]
        if state["osa"]:
            passes.append((1, state["osa"]))
        t0 = time.perf_counter()
        for k, (divisor, osa) in enumerate(passes):
            if self.gen != gen:
                return
            sc = state["scene"]
            try:
                for name, value in pass_settings(width, height, aspect, divisor, osa).items():
                    sc.set(capi.SETTINGS, 0, name, value)
                for name, value in fields.items():
                    sc.set(capi.CAMERA, 0, name, value)
                sc.set(capi.SETTINGS, 0, "thread_nice", self.thread_nice)
            except capi.SceneError as e:
                self.error = str(e)
                return
            if not self._render_pass(L, state, gen, divisor, k == len(passes) - 1, t0):
                return
        self.error = None

    def _render_pass(self, L, state, gen, divisor, final, t0):
        """One pass; False when cancelled or failed (self.error says which)."""
        sc = state["scene"]
        cancel = capi.CancelFn(lambda _u: 1 if self.gen != gen else 0)
        prep = capi.Callbacks(cancel=cancel)
        opt = capi.RenderOptions(state["store"], ctypes.pointer(prep))
        r = L.RE_render_new(sc.ptr, ctypes.byref(opt))
        if not r:
            if self.gen == gen:
                self.error = sc.error() or "preparing the render failed"
            return False
        try:
            W, H = L.RE_render_width(r), L.RE_render_height(r)
            n = ctypes.c_int()
            ptr = L.RE_render_pass(r, b"Combined", ctypes.byref(n))
            img = np.ctypeslib.as_array(ptr, shape=(H, W, n.value))
            partial = PartialImage(self, gen, divisor, img, t0)
            cbs = capi.Callbacks(capi.TileDoneFn(partial.tile_done),
                                 capi.ProgressFn(partial.progress), cancel, None)
            status = L.RE_render_frame(r, ctypes.byref(cbs))
            if status == capi.OK and self.gen == gen:
                self.publish(gen, img.copy(), divisor, final, time.perf_counter() - t0)
                return True
            if status not in (capi.OK, capi.ERROR_CANCELLED):
                self.error = f"render failed: {L.RE_render_error(r).decode()}"
            return False
        finally:
            L.RE_render_free(r)

    def publish(self, gen, pixels, divisor, final, seconds):
        with self.cond:
            self.seq += 1
            self.image = Image(gen, self.seq, pixels, divisor, final, seconds)
            self.cond.notify_all()

    def wait_first_image(self):
        """Main thread: wait up to COARSE_WAIT_SECONDS for the newest
        request's first image (see there)."""
        with self.cond:
            self.cond.wait_for(lambda: not self.busy or (
                self.image is not None and self.image.gen == self.gen), COARSE_WAIT_SECONDS)


class PartialImage:
    """The finished tiles of a slow pass shown over the last image, every
    PARTIAL_IMAGE_SECONDS (the render thread's callbacks)."""

    def __init__(self, session, gen, divisor, img, t0):
        self.session, self.gen, self.divisor, self.img, self.t0 = session, gen, divisor, img, t0
        self.start = time.perf_counter()
        self.last = self.start
        self.tiles = []
        self.base = None

    def tile_done(self, _user, x, y, w, h):
        self.tiles.append((x, y, w, h))

    def progress(self, _user, _fraction):
        now = time.perf_counter()
        if now - self.last < PARTIAL_IMAGE_SECONDS or not self.tiles:
            return
        self.last = now
        if self.base is None:
            prev = self.session.image
            H, W = self.img.shape[:2]
            if prev is None or prev.gen != self.gen:
                self.base = np.zeros(self.img.shape, dtype=np.float32)
            else:  # the last image, nearest-neighbour scaled to this pass's size
                ph, pw = prev.pixels.shape[:2]
                rows = np.arange(H) * ph // H
                cols = np.arange(W) * pw // W
                self.base = prev.pixels[rows][:, cols]
        for x, y, w, h in self.tiles:
            self.base[y:y + h, x:x + w] = self.img[y:y + h, x:x + w]
        self.tiles = []
        if self.session.gen == self.gen:
            self.session.publish(self.gen, self.base.copy(), self.divisor, False,
                                 now - self.t0)


def _session(engine):
    s = getattr(engine, "_viewport", None)
    if s is None:
        from .engine import GUI_THREAD_NICE
        s = engine._viewport = ViewportSession(GUI_THREAD_NICE)
    s.engine = engine
    return s


def _warn_once(session, msg):
    if msg not in session.warned:
        session.warned.add(msg)
        print(f"BI_CLOUDS warning: {msg}", flush=True)


def view_update(engine, context, depsgraph):
    """RenderEngine.view_update: re-export when the data changed."""
    s = _session(engine)
    if s.exported and only_camera_updates(depsgraph):
        return
    s.exported = True
    s.data_cache.forget_updated(depsgraph)
    ex = ViewportExporter(depsgraph, lambda m: _warn_once(s, m), data_cache=s.data_cache)
    try:
        sc = ex.run()
    except Exception as e:  # export errors are shown in the view, never raised
        ex.sc.free()
        s.export_error = str(e) or type(e).__name__
        print(f"BI_CLOUDS error: {s.export_error}", flush=True)
        engine.tag_redraw()
        return
    s.export_error = None
    s.data_cache.retain(ex.mesh_ids)
    s.post(scene=sc)


def _view_of(context):
    region, rv3d = context.region, context.region_data
    fields, aspect = view_camera(rv3d.window_matrix, rv3d.view_matrix)
    return (region.width, region.height), fields, aspect


def _texture(pixels):
    h, w = pixels.shape[:2]
    buf = gpu.types.Buffer("FLOAT", w * h * 4, pixels.reshape(-1))
    return gpu.types.GPUTexture((w, h), format="RGBA16F", data=buf)


def view_draw(engine, context, depsgraph):
    """RenderEngine.view_draw: post the view if it changed, draw the newest image."""
    s = _session(engine)
    view = _view_of(context)
    key = (view[0], tuple(view[1]["matrix"]), tuple(sorted(
        (k, v) for k, v in view[1].items() if k != "matrix")))
    if key != s.view_key:
        s.view_key = key
        s.post(view=view)
    if s.busy and (s.image is None or s.image.gen != s.gen):
        s.wait_first_image()
    img = s.image
    if img is not None and img.seq != s.drawn_seq:
        s.texture = _texture(img.pixels)
        s.drawn_seq, s.drawn_gen = img.seq, img.gen
        s.draw_started = time.perf_counter()
        draw_log.append((time.perf_counter(), img.divisor, img.final, img.gen))
    region = context.region
    if s.texture is not None:
        gpu.state.blend_set("ALPHA_PREMULT")
        engine.bind_display_space_shader(depsgraph.scene)
        draw_texture_2d(s.texture, (0, 0), region.width, region.height)
        engine.unbind_display_space_shader()
        gpu.state.blend_set("NONE")
    engine.update_stats("", _status(s, img))


def _status(s, img):
    err = s.export_error or s.error
    if err:
        return f"BI Clouds error: {err}"
    if img is None:
        return "BI Clouds: preparing"
    what = "done" if img.final and not s.busy else f"1/{img.divisor}" if img.divisor > 1 \
        else "full resolution"
    return f"BI Clouds: {what}, {img.seconds:.2f} s"


def free(engine):
    """RenderEngine.__del__: stop the worker (it frees the scene and the store)."""
    s = getattr(engine, "_viewport", None)
    if s is not None:
        s.engine = None
        s.stop()
