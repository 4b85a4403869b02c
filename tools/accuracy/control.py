# SPDX-License-Identifier: GPL-2.0-or-later
"""The machine control of a sweep: one fixed small render, timed before and
after the sweep, so tables measured at different times on a machine whose
speed drifts (a virtual machine's host) can be told apart from the settings
they compare.  The scene is built here, not read: a cube filling the view
holds a cloud textured by Blender Original noise (the kind of work the demos'
frames are made of), 64 x 48 pixels, one thread, no shadow: about 10 ms.  The
same build reads the same time on the same machine at the same speed; a
longer one at the end than at the start says the machine slowed meanwhile."""

import statistics

from . import engine as E

CONTROL_RUNS = 7  # medians of 7: one frame is short enough to be caught by a hiccup


def cube_mesh(name="Cube", size=1.0):
    """A closed cube of half-size `size`, faces outward and counter-clockwise
    (a scene file's mesh; the tests build theirs with it too)."""
    s = size
    v = [(-s, -s, -s), (s, -s, -s), (s, s, -s), (-s, s, -s),
         (-s, -s, s), (s, -s, s), (s, s, s), (-s, s, s)]
    quads = [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7)]
    tris = []
    for a, b, c, d in quads:
        tris += [a, b, c, a, c, d]
    return {"name": name, "vertices": [x for p in v for x in p], "triangles": tris}


def scene():
    """The control's scene dict (the scene file's format)."""
    return {
        "biclouds": 1,
        "settings": {"resolution_x": 64, "resolution_y": 48, "osa": 0, "threads": 1,
                     "use_shadows": False},
        "camera": {"lens": 35.0, "matrix": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 3.2],
                                            [0, 0, 0, 1]]},
        "world": {"horizon": [0.0, 0.0, 0.0]},
        "textures": [{"name": "ControlNoise", "type": "CLOUDS", "noise_scale": 0.3,
                      "noise_depth": 4}],
        "materials": [{"name": "ControlCloud", "type": "CLOUD", "density": 2.0,
                       "samp_step": 0.02, "alpha": 0.0,
                       "mtex": [{"texture": "ControlNoise", "map_alpha": 1, "map_color": 0}]}],
        "meshes": [cube_mesh("ControlCube")],
        "objects": [{"name": "ControlCube", "mesh": "ControlCube",
                     "materials": ["ControlCloud"]}],
        "lamps": [{"name": "ControlSun", "type": "SUN", "energy": 1.0,
                   "matrix": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 5], [0, 0, 0, 1]]}],
    }


def measure(engine, runs=CONTROL_RUNS):
    """Median frame time (seconds, the library's clock) of the control scene."""
    sc = scene()
    times = []
    for _ in range(runs):
        _, stats, _ = engine.render(sc)
        times.append(E.frame_time(stats))
    return statistics.median(times)
