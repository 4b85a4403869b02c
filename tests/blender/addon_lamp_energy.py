# SPDX-License-Identifier: GPL-2.0-or-later
"""Lamp energy (issue 17 item 1a): Blender's Watts (a Sun's W/m^2) reach the
library as BI energy by the inverse of Blender 2.80's conversion of BI lamps
(versioning_cycles.c, light_emission_unify: x100 for every type but the Sun),
and a light in BI Energy mode passes its BI Energy field as is."""
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(__file__))
from addon_lib import base_scene, capi, check, done, export  # noqa: E402

s = base_scene()
# (name, Blender type, hemi, Blender energy, mode, BI field, expected BI energy)
CASES = [
    ("Point", "POINT", False, 1000.0, "WATTS", 7.0, 10.0),
    ("Spot", "SPOT", False, 250.0, "WATTS", 7.0, 2.5),
    ("Area", "AREA", False, 40.0, "WATTS", 7.0, 0.4),
    ("Sun", "SUN", False, 3.0, "WATTS", 7.0, 3.0),
    ("Hemi", "SUN", True, 0.6, "WATTS", 7.0, 0.6),
    ("PointBI", "POINT", False, 1000.0, "BI", 1.5, 1.5),
    ("SunBI", "SUN", False, 3.0, "BI", 0.25, 0.25),
]
for name, kind, hemi, watts, mode, bi, _ in CASES:
    la = bpy.data.lights.new(name, kind)
    la.energy = watts
    la.bi_clouds.use_hemi = hemi
    la.bi_clouds.energy_mode = mode
    la.bi_clouds.bi_energy = bi
    s.collection.objects.link(bpy.data.objects.new(name, la))
check(bpy.data.lights.new("Fresh", "POINT").bi_clouds.energy_mode == "WATTS",
      "Watts is the default energy mode")

sc, info = export.export_scene(bpy.context.evaluated_depsgraph_get())
try:
    for name, kind, hemi, watts, mode, bi, want in CASES:
        got = sc.get(capi.LAMP, sc.find(capi.LAMP, name), "energy")
        check(abs(got - want) < 1e-6 * want, f"{name}: {kind} {watts} {mode}: BI energy {got}, "
              f"expected {want}")
        check(abs(export.bi_lamp_energy(bpy.data.lights[name]) - want) < 1e-6 * want, name)
        print(f"LAMP {name} {kind}{' hemi' if hemi else ''} {watts} {mode} -> {got}")
    # The factory lamp: 1000 W, BI energy 10.
    got = sc.get(capi.LAMP, sc.find(capi.LAMP, "Light"), "energy")
    check(abs(got - 10.0) < 1e-6, f"factory lamp BI energy {got}")
finally:
    sc.free()
done()
