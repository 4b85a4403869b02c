# SPDX-License-Identifier: GPL-2.0-or-later
"""Every BI Clouds panel drawn in a real window (run under Xvfb: see
tests/test_addon_screenshot.py): Render, World, Mist; Material for a Surface,
a Halo and a Cloud material; the texture slot panel with every texture type
active in turn (its own settings drawn beside the slot); Lamp and Shadow for
every light type.  The panels' draw methods (draw_header of panels closed by
default) are wrapped to count the calls and print any exception as
"PANEL_ERROR"; the script ends with "PANELS <panel>.<method>=<calls> ..."."""
import os
import sys
import traceback

import bpy

sys.path.insert(0, os.path.dirname(__file__))
from addon_lib import base_scene, cloud_material  # noqa: E402

from bi_clouds import ui  # noqa: E402

calls = {}


def counted(cls, method, key):
    fn = getattr(cls, method)

    def wrapper(self, context):
        calls[key] = calls.get(key, 0) + 1
        try:
            fn(self, context)
        except Exception:
            print(f"PANEL_ERROR {key}:", traceback.format_exc(), flush=True)
            raise
    setattr(cls, method, wrapper)


PANELS = [c for c in vars(ui).values()
          if isinstance(c, type) and issubclass(c, bpy.types.Panel) and c.__module__ == ui.__name__]
KEYS = []
for c in PANELS:
    # a panel closed by default draws only its header
    closed = "DEFAULT_CLOSED" in getattr(c, "bl_options", set())
    method = "draw_header" if closed else "draw"
    counted(c, method, f"{c.__name__}.{method}")
    KEYS.append(f"{c.__name__}.{method}")

s = base_scene(64, 48)
s.world.mist_settings.use_mist = True
cube = bpy.data.objects["Cube"]
light = bpy.data.objects["Light"]
cloud = cloud_material("Cloud")
types = [i.identifier for i in bpy.types.Texture.bl_rna.properties["type"].enum_items]
for k, t in enumerate(types):
    slot = cloud.bi_clouds.texture_slots.add()
    slot.texture = bpy.data.textures.new(f"T_{t}", t)
    slot.texture_coords = "OBJECT" if k % 2 else "UV"  # UV: the panel's Cloud warning
    slot.object = light
cloud.bi_clouds.texture_slots.add()  # an empty slot
surface = bpy.data.materials.new("Surface")
halo = bpy.data.materials.new("Halo")
halo.bi_clouds.type = "HALO"


def big_area():
    win = bpy.context.window_manager.windows[0]
    return win, max(win.screen.areas, key=lambda a: a.width * a.height)


def show(context_name, setup=None):
    """Steps of the walk: set the Properties tab, change the data, redraw."""
    def step():
        area = big_area()[1]
        if setup:
            setup()
        area.spaces.active.context = context_name
        # the whole window, in the timer's context: an operator inside a context
        # override beside a material preview's Python corrupts Python's heap in
        # Blender 3.4.1 (docs/design.md, "The add-on's result writes")
        bpy.ops.wm.redraw_timer(type="DRAW_WIN", iterations=1)
    return step


def material(m, index=0):
    def setup():
        bpy.context.view_layer.objects.active = cube
        cube.data.materials.clear()
        cube.data.materials.append(m)
        m.bi_clouds.active_texture_index = index
    return setup


def lamp(kind):
    def setup():
        bpy.context.view_layer.objects.active = light
        light.data.type = kind
    return setup


steps = [show("RENDER"), show("WORLD"), show("MATERIAL", material(surface)),
         show("MATERIAL", material(halo))]
steps += [show("MATERIAL", material(cloud, k)) for k in range(len(types) + 1)]
steps += [show("DATA", lamp(kind)) for kind in ("POINT", "SUN", "SPOT", "AREA")]


def first():
    win, area = big_area()
    area.type = "PROPERTIES"
    bpy.app.timers.register(walk, first_interval=0.5)


def walk():
    if steps:
        steps.pop(0)()
        return 0.1
    print("TEXTURE_TYPES", " ".join(types))
    print("PANELS", " ".join(f"{k}={calls.get(k, 0)}" for k in KEYS), flush=True)
    bpy.ops.wm.quit_blender()
    return None


bpy.app.timers.register(first, first_interval=1.0)
