# SPDX-License-Identifier: GPL-2.0-or-later
"""Dump the RNA of every BI Clouds property group as JSON to argv[0]: per
group and property its type, name, description, default, hard and soft
ranges, precision, subtype, unit and enum items, as Blender registered them
(tests/test_addon_props_from_c.py compares them with the C field table)."""
import json
import sys

sys.path.insert(0, __import__("os").path.dirname(__file__))
from addon_lib import args, done  # noqa: E402
from bi_clouds import properties  # noqa: E402

GROUPS = ("BIClouds_MaterialSettings", "BIClouds_TextureSlot", "BIClouds_LightSettings",
          "BIClouds_WorldSettings", "BIClouds_SceneSettings", "BIClouds_TextureSettings")


def prop_dump(p):
    d = {"type": p.type, "name": p.name, "description": p.description, "subtype": p.subtype}
    if p.type in ("FLOAT", "INT"):
        d.update(min=p.hard_min, max=p.hard_max, soft_min=p.soft_min, soft_max=p.soft_max,
                 size=p.array_length, step=p.step)
        d["default"] = list(p.default_array) if p.array_length else p.default
        if p.type == "FLOAT":
            d.update(precision=p.precision, unit=p.unit)
    elif p.type == "BOOLEAN":
        d["default"] = p.default
    elif p.type == "ENUM":
        d["default"] = p.default
        d["items"] = [[i.identifier, i.name, i.description, i.icon, i.value]
                      for i in p.enum_items]
    elif p.type == "STRING":
        d["default"] = p.default
    elif p.type in ("POINTER", "COLLECTION"):
        d["fixed_type"] = p.fixed_type.identifier
    return d


out = {}
for g in GROUPS:
    rna = getattr(properties, g).bl_rna
    out[g] = {p.identifier: prop_dump(p) for p in rna.properties if p.identifier != "rna_type"}
with open(args()[0], "w") as f:
    json.dump(out, f, indent=1, sort_keys=True)
done()
