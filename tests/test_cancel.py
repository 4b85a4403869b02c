# SPDX-License-Identifier: GPL-2.0-or-later
"""A cancel stops any render within half a second (issue 22, item 2): the
stop request is read inside the camera and shadow marches, not only between
rows of pixels, so the slowest cloud the panel allows stops as fast as an
empty frame.  Measured from the moment the cancel callback first says stop
(in-process) or from SIGINT (the command line)."""

import ctypes
import os
import re
import signal
import subprocess
import time

import pytest

import relib
from test_clouds import cloud_scene, textured

CANCEL_AFTER = 0.3  # seconds of rendering before the cancel
LATENCY = 0.5       # the bound the user waits at most


def read_scene(L, scene):
    """The library's scene of the scene dict (RE_scenefile_read of its JSON)."""
    path = relib.write_json(scene)
    sp = ctypes.c_void_p()
    err = ctypes.create_string_buffer(2048)
    st = L.RE_scenefile_read(path.encode(), ctypes.byref(sp), err, len(err))
    os.unlink(path)
    assert st == 0, err.value
    return sp


def cancel_after(c, after):
    """(callbacks whose cancel says stop from `after` seconds on, a list that
    gets the perf_counter time of its first stop)."""
    asked = []
    t0 = time.perf_counter()

    def cancel(_user):
        now = time.perf_counter()
        if now - t0 < after:
            return 0
        if not asked:
            asked.append(now)
        return 1

    # the Structure keeps the ctypes function alive (its _objects)
    return c.Callbacks(cancel=c.CancelFn(cancel)), asked


def slowest_scene(w=64, h=48):
    """The slowest cloud settings the panel allows: SampStep and ShadStep at
    their minimum (1e-6, widened at prepare to 10000 samples a cloud
    extent), a Clouds texture on Alpha (a stack evaluation per sample), a
    soft shadowing point lamp of 8 x 8 shadow samples, no light cache."""
    s = textured(cloud_scene(w, h, step=1e-6, shad_step=1e-6, ortho=False),
                 {"name": "Puff", "type": "CLOUDS"})
    s["camera"] = {"matrix": relib.look_at((0, -5, 1), (0, 0, 0)), "lens": 35}
    s["lamps"] = [{"name": "Lamp", "type": "LOCAL", "energy": 2, "use_shadow": True,
                   "shadow_soft_size": 0.5, "shadow_ray_samples": 8,
                   "matrix": relib.translate(2, -2, 4)}]
    return s


def test_a_cancel_stops_the_slowest_cloud_within_half_a_second():
    """The callback starts saying stop after 0.3 s; RE_render_frame returns
    RE_ERROR_CANCELLED within 0.5 s of it (before: 6-28 s, one packet row
    of such samples at a time)."""
    c = relib.capi()
    L = c.lib(("scene", "render", "file"))
    sp = read_scene(L, slowest_scene())
    r = L.RE_render_new(sp, None)
    assert r, L.RE_scene_error(sp)
    t0 = time.perf_counter()
    cb, asked = cancel_after(c, CANCEL_AFTER)
    try:
        st = L.RE_render_frame(r, ctypes.byref(cb))
        t_end = time.perf_counter()
        stats = c.Stats()
        L.RE_render_stats(r, ctypes.byref(stats))
    finally:
        L.RE_render_free(r)
        L.RE_scene_free(sp)
    assert asked, f"the render finished in {t_end - t0:.2f} s, before the cancel: not slow"
    assert st == c.ERROR_CANCELLED, st
    latency = t_end - asked[0]
    print(f"cancel latency {latency:.3f} s, {stats.volume_samples} volume samples, "
          f"{stats.shadow_march_samples} shadow march samples")
    assert latency < LATENCY, f"cancel took {latency:.3f} s"
    assert stats.tiles == 0  # the one tile was cancelled: nothing reported finished


def test_sigint_stops_the_command_line_within_half_a_second(tmp_path):
    """biclouds turns SIGINT into the library's cancel: the slowest cloud's
    process ends (by the signal, nothing written) within 0.5 s."""
    src = relib.write_json(slowest_scene(), str(tmp_path / "slow.json"))
    p = subprocess.Popen([relib.BICLOUDS, "-b", src, "-o", str(tmp_path / "f_"), "-q"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(1.0)  # prepared, and marching
    assert p.poll() is None, "finished before the signal: not slow"
    t_sig = time.perf_counter()
    p.send_signal(signal.SIGINT)
    p.wait(timeout=60)
    latency = time.perf_counter() - t_sig
    err = p.stderr.read()
    print(f"SIGINT latency {latency:.3f} s")
    assert p.returncode == -signal.SIGINT, (p.returncode, err)
    assert "SIGINT while rendering: nothing written" in err, err
    assert latency < LATENCY, f"SIGINT took {latency:.3f} s"
    assert not list(tmp_path.glob("f_*"))


# ---- item 3: the time is predictable ----

def prepared(scene):
    """(warnings, stats) of RE_render_new alone (no frame rendered)."""
    c = relib.capi()
    L = c.lib(("scene", "render", "file"))
    sp = read_scene(L, scene)
    try:
        r = L.RE_render_new(sp, None)
        assert r, L.RE_scene_error(sp)
        st = c.Stats()
        L.RE_render_stats(r, ctypes.byref(st))
        L.RE_render_free(r)
        return [L.RE_scene_warning(sp, i).decode() for i in range(L.RE_scene_warning_count(sp))], st
    finally:
        L.RE_scene_free(sp)


def estimate_cases():
    thin = dict(density=0.05)
    return {"homogeneous": cloud_scene(**thin),
            "textured, sun": textured(cloud_scene(sun=1, **thin)),
            "64x48 ortho": textured(cloud_scene(64, 48, sun=1, **thin)),
            "64x48 perspective": textured(cloud_scene(64, 48, sun=1, ortho=False, **thin)),
            "OSA 8": textured(relib.variant(cloud_scene(32, 24, sun=1, **thin),
                                            settings={"osa": 8}))}


def test_the_prepare_estimates_the_samples():
    """RE_render_new estimates the frame's volume + shadow march samples
    from the clouds' projected boxes, mean chords (Cauchy: 4 V / S) and
    steps: within a factor 1.5 of what the render then counts, for thin
    clouds (no early stop)."""
    for name, s in estimate_cases().items():
        r = relib.render(s)
        est = r.stats["samples_estimated"]
        got = r.stats["volume_samples"] + r.stats["shadow_march_samples"]
        print(f"{name}: estimated {est}, marched {got}")
        assert got > 0 and got / 1.5 <= est <= got * 1.5, (name, est, got)


def test_a_slow_cloud_is_warned_about_naming_the_material():
    """The slowest settings estimate ~1e12 samples: the prepare warns, naming
    the material and its object, above 1e9; the default cloud does not."""
    warnings, st = prepared(slowest_scene())
    slow = [w for w in warnings if "samples to march" in w]
    assert len(slow) == 1 and "material 'C' on object 'Cloud'" in slow[0], warnings
    assert st.samples_estimated > 1e9
    warnings, st = prepared(textured(cloud_scene(64, 48, sun=1)))
    assert not [w for w in warnings if "samples to march" in w], warnings
    assert 0 < st.samples_estimated < 1e9


def test_the_progress_moves_within_the_first_second():
    """With one tile of the slowest cloud, the progress callback reports a
    growing fraction within the first second (it runs against the sample
    estimate, not only per tile), then the render is cancelled."""
    c = relib.capi()
    L = c.lib(("scene", "render", "file"))
    sp = read_scene(L, slowest_scene())
    r = L.RE_render_new(sp, None)
    assert r, L.RE_scene_error(sp)
    calls = []
    t0 = time.perf_counter()
    cb = c.Callbacks(progress=c.ProgressFn(lambda u, f: calls.append((time.perf_counter() - t0, f))),
                     cancel=c.CancelFn(lambda u: int(time.perf_counter() - t0 > 1.5)))
    try:
        st = L.RE_render_frame(r, ctypes.byref(cb))
    finally:
        L.RE_render_free(r)
        L.RE_scene_free(sp)
    assert st == c.ERROR_CANCELLED
    early = [f for t, f in calls if t < 1.0 and f > 0]
    assert early, f"no progress within 1 s: {calls[:5]}"
    fr = [f for _, f in calls]
    assert fr == sorted(fr) and max(fr) < 1.0, fr


# ------------------------------------------------- the light cache's build
# A cancel during RE_render_new's light cache build (the render's cancel
# callback in RE_RenderOptions): the build stops within LATENCY of the
# callback's first stop, RE_render_new returns NULL with "render cancelled".
MS_SOURCE = os.path.join(relib.ROOT, "source", "render", "intern", "source",
                         "light_cache_ms.c")


def ms_stop_check_walks():
    """MS_STOP_CHECK_WALKS as light_cache_ms.c defines it."""
    with open(MS_SOURCE) as f:
        m = re.search(r"#define MS_STOP_CHECK_WALKS (\d+)", f.read())
    assert m, "MS_STOP_CHECK_WALKS not found"
    return int(m.group(1))


def thick_paths_box(walks):
    """A white (non-absorbing) box of optical half size 300 with scattering
    PATHS on a 3^3 radiance grid: each walk diffuses through about 170
    vertices on average, so a node of 65536 walks (the panel's most) takes
    seconds and a row of 3 nodes several (uncancelled, the build runs
    about a minute)."""
    from test_multiscatter import paths
    s = cloud_scene(16, 12, density=300.0, color=(1, 1, 1), sun=2.0)
    return paths(s, walks=walks, res=3, lc_res=16)


def soft_sun_cache():
    """A soft sun's cache at resolution 256: 16 sweeps of 17 M nodes
    (test_light_cache.py, about 10 s uncancelled)."""
    from test_light_cache import cached, noisy_cloud
    s = cached(noisy_cloud(w=16, h=12), res=256)
    s["lamps"][0].update(shadow_soft_size=0.3, shadow_ray_samples=4)
    return s


def prepare_cancelled(scene, after):
    """RE_render_new on `scene` with a cancel callback that says stop from
    `after` seconds on: (render or None, the library's error, seconds from
    the first stop to the return or None when it never said stop)."""
    c = relib.capi()
    L = c.lib(("scene", "render", "file"))
    sp = read_scene(L, scene)
    cb, asked = cancel_after(c, after)
    opt = c.RenderOptions(store=None, callbacks=ctypes.pointer(cb))
    try:
        r = L.RE_render_new(sp, ctypes.byref(opt))
        t_end = time.perf_counter()
        error = L.RE_scene_error(sp).decode()
        if r:
            L.RE_render_free(r)
    finally:
        L.RE_scene_free(sp)
    return r, error, (t_end - asked[0]) if asked else None


@pytest.mark.parametrize("case", ["paths_walks", "soft_sun_cache"])
def test_a_cancel_stops_the_light_cache_build_within_half_a_second(case):
    """Stopped 0.3 s into the build: the PATHS walks of a thick white box
    (65536 walks a node: before the walks read the stop request, 0.6-1.5 s
    after the stop, the rest of the caller's row of nodes), and a soft sun's
    sweeps."""
    scene = thick_paths_box(65536) if case == "paths_walks" else soft_sun_cache()
    r, error, latency = prepare_cancelled(scene, CANCEL_AFTER)
    assert latency is not None and not r, f"the build ended before the cancel: not slow ({case})"
    assert error == "render cancelled", error
    print(f"{case}: cancel latency {latency:.3f} s")
    assert latency < LATENCY, f"the build took {latency:.3f} s to stop"


def test_the_walks_read_the_stop_request_every_interval():
    """Uncancelled, each node's walks check the stop request once per
    MS_STOP_CHECK_WALKS walks from its first (RE_Stats.ms_stop_checks), and
    runs all its walks: the same box with fewer and more walks than one
    interval.  (That the checks change no picture: /tmp/bi/cmp.sh and the
    PATHS scenes, docs/benchmarks.md.)"""
    every = ms_stop_check_walks()
    for walks in (every // 2, every, every + 1, 3 * every):
        st = relib.render(thick_paths_box(walks)).stats
        per_node = -(-walks // every)
        assert st["ms_nodes"] > 0 and st["ms_walks"] == walks * st["ms_nodes"], st
        assert st["ms_stop_checks"] == per_node * st["ms_nodes"], (walks, st["ms_stop_checks"])


def cancelled_depth(clear_unfinished):
    """The Depth pass of the slowest cloud cancelled at the first poll (no
    tile finished), with RenderSettings.clear_unfinished as given, and the
    frame's reported tiles."""
    import numpy as np
    c = relib.capi()
    L = c.lib(("scene", "render", "file"))
    s = slowest_scene()
    s["settings"].update({"clear_unfinished": bool(clear_unfinished), "threads": 2})
    sp = read_scene(L, s)
    r = L.RE_render_new(sp, None)
    assert r, L.RE_scene_error(sp)
    cb = c.Callbacks(cancel=c.CancelFn(lambda _u: 1))
    try:
        st = L.RE_render_frame(r, ctypes.byref(cb))
        stats = c.Stats()
        L.RE_render_stats(r, ctypes.byref(stats))
        n = ctypes.c_int()
        ptr = L.RE_render_pass(r, b"Depth", ctypes.byref(n))
        depth = np.ctypeslib.as_array(ptr, shape=(64 * 48 * n.value,)).copy()
    finally:
        L.RE_render_free(r)
        L.RE_scene_free(sp)
    assert st == c.ERROR_CANCELLED, st
    return depth, stats.tiles


def test_a_cancelled_frame_clears_its_unfinished_tiles_unless_told_not_to():
    """By default the tiles a cancel left hold the empty values (Depth 1e10,
    the sky's); with clear_unfinished 0 (the add-on: Blender gets only the
    finished tiles, and the clear was 0.1-0.15 s of Esc at 1920x1080) the
    frame returns without writing them: a first frame's passes stay the
    zero pages they were, but what cancelled packets stored."""
    depth, tiles = cancelled_depth(True)
    assert tiles == 0
    assert (depth == 1e10).all(), depth[depth != 1e10][:8]
    depth, tiles = cancelled_depth(False)
    assert tiles == 0
    assert (depth == 0).mean() > 0.5, (depth == 0).mean()
