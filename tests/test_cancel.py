# SPDX-License-Identifier: GPL-2.0-or-later
"""A cancel stops any render within half a second (issue 22, item 2): the
stop request is read inside the camera and shadow marches, not only between
rows of pixels, so the slowest cloud the panel allows stops as fast as an
empty frame.  Measured from the moment the cancel callback first says stop
(in-process) or from SIGINT (the command line)."""

import ctypes
import signal
import subprocess
import time

import relib
from test_clouds import cloud_scene, textured

CANCEL_AFTER = 0.3  # seconds of rendering before the cancel
LATENCY = 0.5       # the bound the user waits at most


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
    path = relib.write_json(slowest_scene())
    sp = ctypes.c_void_p()
    err = ctypes.create_string_buffer(2048)
    assert L.RE_scenefile_read(path.encode(), ctypes.byref(sp), err, len(err)) == 0, err.value
    r = L.RE_render_new(sp)
    assert r, L.RE_scene_error(sp)
    asked = []
    t0 = time.perf_counter()

    def cancel(_user):
        now = time.perf_counter()
        if now - t0 < CANCEL_AFTER:
            return 0
        if not asked:
            asked.append(now)
        return 1

    cb = c.Callbacks(cancel=c.CancelFn(cancel))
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
