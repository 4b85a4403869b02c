# SPDX-License-Identifier: GPL-2.0-or-later
"""Issue 17 item 6, forced: a tile write whose foreach_set meets a str.

The error seen once in ~26 first renders of a session, "descriptor
'foreach_set' for 'bpy_prop_array' objects doesn't apply to a 'str' object",
is what bpy_prop_array's foreach_set says when the object it is called on is
a str.  Here the first call of a pass's foreach_set is made to happen that way
(the real method of a real bpy_prop_array, Image.pixels, called on a str), in
engine.ResultUpdates with a stand-in engine and render result; every other
call stores the rows.  Arguments: RETRIES (engine.WRITE_RETRIES for the run).
Prints WRITE_ERROR <repr or None>, WRITE_STORED <pass> <ok>.
"""
import sys
import time

import bpy
import numpy as np

from bi_clouds import engine

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from addon_lib import args  # noqa: E402

engine.WRITE_RETRIES = int(args()[0])
W, H = 8, 4
PIXELS = bpy.data.images.new("probe", 2, 2).pixels  # a real bpy_prop_array
calls = {"n": 0}


class Rect:
    def __init__(self, store):
        self.store = store

    def foreach_set(self, rows):
        calls["n"] += 1
        if calls["n"] == 1:  # the race: the method called on a str
            type(PIXELS).foreach_set("Combined", list(np.ravel(rows)))
        self.store[...] = rows


class Pass:
    def __init__(self, channels):
        self.store = np.zeros((W * H, channels), np.float32)

    @property
    def rect(self):
        return Rect(self.store)


class Passes(dict):
    def find_by_name(self, name, _view):
        return self.get(name)


class Layer:
    def __init__(self):
        self.passes = Passes(Combined=Pass(4), Depth=Pass(1))


class Result:
    def __init__(self):
        self.layers = [Layer()]


class Engine:
    _layer = "ViewLayer"
    _begun = False
    _callback_error = None

    def begin_result(self, x, y, w, h, layer=None):
        self.result = Result()
        return self.result

    def end_result(self, result):
        pass

    def update_progress(self, f):
        pass


eng = Engine()
img = {"Combined": np.random.default_rng(1).random((H, W, 4), np.float32),
       "Depth": np.random.default_rng(2).random((H, W, 1), np.float32)}
up = engine.ResultUpdates(eng, list(img.items()), time.perf_counter())
up.tiles.append((0, 0, W, H))
up.flush()
print(f"WRITE_ERROR {eng._callback_error!r}", flush=True)
for name, a in img.items():
    got = eng.result.layers[0].passes[name].store
    print(f"WRITE_STORED {name} {bool(np.array_equal(got, a.reshape(W * H, -1)))}", flush=True)
