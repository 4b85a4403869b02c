# SPDX-License-Identifier: GPL-2.0-or-later
"""Panel layout (issue 17 items 1b and 5), checked on what the panels' draw
functions build: they draw into a recorder standing in for Blender's
UILayout, which keeps the tree of columns, rows, labels and fields.
  - every setting of docs/clouds.md's Cloud table has a field in the Cloud
    panel (`-- docs/clouds.md`);
  - the Pipeline toggles (Render) and the Shadows toggles (Surface and Cloud
    materials) sit all in one row, right under their label;
  - no column or row heading outside a property-split layout (Blender draws
    such a heading inside the first row, between its buttons);
  - the Render panel shows the view transform, with a note unless Standard."""
import os
import re
import sys
from types import SimpleNamespace

import bpy

sys.path.insert(0, os.path.dirname(__file__))
from addon_lib import args, base_scene, check, cloud_material, done  # noqa: E402
from bi_clouds import ui  # noqa: E402


class Node:
    """One layout item: kind (column, row, label, prop, operator...), its
    arguments, its children in drawing order."""

    def __init__(self, kind, parent=None, a=(), kw=None):
        object.__setattr__(self, "kind", kind)
        object.__setattr__(self, "a", a)
        object.__setattr__(self, "kw", kw or {})
        object.__setattr__(self, "parent", parent)
        object.__setattr__(self, "children", [])
        object.__setattr__(self, "attrs", {})

    def __setattr__(self, k, v):  # use_property_split, active, alert, type...
        self.attrs[k] = v

    def __getattr__(self, kind):
        if kind.startswith("__"):
            raise AttributeError(kind)

        def add(*a, **kw):
            n = Node(kind, self, a, kw)
            self.children.append(n)
            return n
        return add

    def walk(self):
        yield self
        for c in self.children:
            yield from c.walk()

    def split_layout(self):
        n = self
        while n is not None:
            if n.attrs.get("use_property_split"):
                return True
            n = n.parent
        return False


def draw(panel, **ctx):
    root = Node("root")
    fake = SimpleNamespace(layout=root, draw_cloud=getattr(panel, "draw_cloud", None),
                           draw_normal=getattr(panel, "draw_normal", None))
    panel.draw(fake, SimpleNamespace(engine="BI_CLOUDS", **ctx))
    return root


def props(root):
    return [n.a[1] for n in root.walk() if n.kind == "prop"]


def check_toggle_row(root, label, names, what):
    rows = [n for n in root.walk() if n.kind == "row"
            and [c.a[1] for c in n.children if c.kind == "prop"] == list(names)]
    check(len(rows) == 1, f"{what}: no single row of {names}")
    row = rows[0]
    sib = row.parent.children
    i = sib.index(row)
    check(i > 0 and sib[i - 1].kind == "label" and sib[i - 1].kw.get("text") == label,
          f"{what}: the row of {names} is not right under a '{label}' label")
    check(all(c.kw.get("toggle") for c in row.children if c.kind == "prop"),
          f"{what}: not toggles")


def check_headings(root, what):
    for n in root.walk():
        if n.kw.get("heading"):
            check(n.split_layout(), f"{what}: heading {n.kw['heading']!r} outside a "
                  "property-split layout")


s = base_scene()
r = draw(ui.RENDER_PT_bi_clouds, scene=s)
check_toggle_row(r, "Pipeline", ("use_shadows", "use_raytrace", "use_clouds", "use_halo",
                                 "use_osa"), "Render > BI Clouds")
check_headings(r, "Render > BI Clouds")
vt = [n for n in r.walk() if n.kind == "prop" and n.a[1] == "view_transform"]
check(len(vt) == 1, "view transform shown in Render > BI Clouds")
notes = [n for n in r.walk() if n.kind == "label" and "Standard" in n.kw.get("text", "")]
check(not notes, "a note although the view transform is Standard")
s.view_settings.view_transform = "Filmic"
r = draw(ui.RENDER_PT_bi_clouds, scene=s)
notes = [n for n in r.walk() if n.kind == "label" and "Standard" in n.kw.get("text", "")]
check(len(notes) == 1, "no note that BI's look is Standard under Filmic")

surf = bpy.data.materials.new("Surf")
r = draw(ui.MATERIAL_PT_bi_clouds, material=surf)
check_toggle_row(r, "Shadows", ("traceable", "cast_shadow", "receive_shadow",
                                "transparent_shadow", "only_shadow"), "Surface material")
check_headings(r, "Surface material")
types = [n for n in r.walk() if n.kind == "operator"]
check([n.attrs.get("type") for n in types] == ["NORMAL", "HALO", "CLOUD"]
      and [n.kw.get("depress") for n in types] == [True, False, False],
      "material type buttons")

cloud = cloud_material()
r = draw(ui.MATERIAL_PT_bi_clouds, material=cloud)
check_headings(r, "Cloud material")
check_toggle_row(r, "Shadows", ("cast_shadow", "receive_shadow", "transparent_shadow"),
                 "Cloud material")
drawn = set(props(r))
table = open(args()[0]).read().split("## Settings", 1)[1].split("\n\n", 2)[1]
fields = set()
for line in table.splitlines():
    cells = line.split("|")
    if len(cells) > 2:
        fields |= set(re.findall(r"`([a-z_]+)`", cells[1]))
fields.discard("color")  # the albedo is Blender's own diffuse_color
check("diffuse_color" in drawn, "Cloud colour")
check(len(fields) >= 14, f"read only {sorted(fields)} from docs/clouds.md")
missing = sorted(fields - drawn)
check(not missing, f"Cloud settings without a field in the Cloud panel: {missing}")
print("CLOUD FIELDS", " ".join(sorted(fields)))
# the Alpha 1 alert with an Alpha texture
sl = cloud.bi_clouds.texture_slots.add()
sl.texture = bpy.data.textures.new("T", "CLOUDS")
sl.map_alpha = "ON"
cloud.bi_clouds.alpha = 1.0
r = draw(ui.MATERIAL_PT_bi_clouds, material=cloud)
check(any("Alpha 1" in n.kw.get("text", "") for n in r.walk() if n.kind == "label"),
      "no alert for Alpha 1 with an Alpha texture")
cloud.bi_clouds.alpha = 0.0
r = draw(ui.MATERIAL_PT_bi_clouds, material=cloud)
check(not any("Alpha 1" in n.kw.get("text", "") for n in r.walk() if n.kind == "label"),
      "alert at Alpha 0")

light = bpy.data.objects["Light"].data
r = draw(ui.DATA_PT_bi_clouds_lamp, light=light)
check_headings(r, "BI Lamp")
check("energy_mode" in props(r) and "energy" in props(r), "lamp energy fields")
check(any(n.kw.get("text") == "BI energy 10" for n in r.walk() if n.kind == "label"),
      "the factory lamp's BI energy shown")
light.bi_clouds.energy_mode = "BI"
r = draw(ui.DATA_PT_bi_clouds_lamp, light=light)
check("bi_energy" in props(r) and "energy" not in props(r), "BI energy field")
done()
