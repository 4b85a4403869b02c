# SPDX-License-Identifier: GPL-2.0-or-later
"""RenderSettings.thread_nice: the tile workers run that many nice steps below
the caller's thread (Linux keeps a nice value per thread), the caller's thread
and the image stay as they were (issue 17: Blender's window keeps the CPU it
needs during a render)."""
import ctypes
import os
import sys
import threading

import numpy as np
import pytest

import relib

NICE = 4


def nices_during_render(thread_nice):
    """(nice values of this process's other threads seen while the tiles
    rendered, the caller's nice before and after, the Combined pass)."""
    c = relib.capi()
    me = threading.get_native_id()
    seen = set()

    def cancel(_user):  # the caller's thread, at the start and every 0.05 s
        for tid in os.listdir("/proc/self/task"):
            if int(tid) == me:
                continue
            try:
                with open(f"/proc/self/task/{tid}/stat") as f:
                    seen.add(int(f.read().rsplit(")", 1)[1].split()[16]))
            except (OSError, IndexError, ValueError):
                pass
        return 0

    cb = c.Callbacks(cancel=c.CancelFn(cancel))
    scene = relib.two_quads_scene(resolution_x=160, resolution_y=120, osa=16, tile_x=16,
                                  tile_y=16, threads=2, thread_nice=thread_nice)
    before = os.getpriority(os.PRIO_PROCESS, me)
    out = relib.render(scene, callbacks=cb)
    after = os.getpriority(os.PRIO_PROCESS, me)
    return seen, before, after, out.rgba


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="per-thread nice is Linux's")
def test_workers_run_nicer_and_the_caller_does_not():
    base = os.getpriority(os.PRIO_PROCESS, threading.get_native_id())
    if base + NICE > 19:
        pytest.skip(f"already at nice {base}: no room to go {NICE} lower")
    seen, before, after, img = nices_during_render(NICE)
    seen0, before0, after0, img0 = nices_during_render(0)
    assert base + NICE in seen, (base, seen)
    assert base + NICE not in seen0, (base, seen0)  # the control: nothing else is at that nice
    assert before == after == base and before0 == after0 == base
    assert np.array_equal(img, img0)  # the priority changes nothing in the picture
