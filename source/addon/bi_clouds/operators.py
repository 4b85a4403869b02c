# SPDX-License-Identifier: GPL-2.0-or-later
"""Operators: texture slot list editing, and File > Export > BI Clouds scene."""

import bpy
from bpy.props import EnumProperty, StringProperty
from bpy_extras.io_utils import ExportHelper

from . import export
from .properties import MAX_TEXTURE_SLOTS


def _material(context):
    return getattr(context, "material", None)


class BICLOUDS_OT_texture_slot_add(bpy.types.Operator):
    """Add a texture slot (at most 18)"""
    bl_idname = "bi_clouds.texture_slot_add"
    bl_label = "Add Texture Slot"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        m = _material(context)
        return m is not None and len(m.bi_clouds.texture_slots) < MAX_TEXTURE_SLOTS

    def execute(self, context):
        bc = _material(context).bi_clouds
        bc.texture_slots.add()
        bc.active_texture_index = len(bc.texture_slots) - 1
        return {"FINISHED"}


class BICLOUDS_OT_texture_slot_remove(bpy.types.Operator):
    """Remove the active texture slot"""
    bl_idname = "bi_clouds.texture_slot_remove"
    bl_label = "Remove Texture Slot"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        m = _material(context)
        return m is not None and len(m.bi_clouds.texture_slots) > 0

    def execute(self, context):
        bc = _material(context).bi_clouds
        bc.texture_slots.remove(bc.active_texture_index)
        bc.active_texture_index = max(0, min(bc.active_texture_index,
                                             len(bc.texture_slots) - 1))
        return {"FINISHED"}


class BICLOUDS_OT_texture_slot_move(bpy.types.Operator):
    """Move the active texture slot up or down (slots blend top to bottom)"""
    bl_idname = "bi_clouds.texture_slot_move"
    bl_label = "Move Texture Slot"
    bl_options = {"REGISTER", "UNDO"}
    direction: EnumProperty(items=[("UP", "Up", ""), ("DOWN", "Down", "")])

    @classmethod
    def poll(cls, context):
        m = _material(context)
        return m is not None and len(m.bi_clouds.texture_slots) > 1

    def execute(self, context):
        bc = _material(context).bi_clouds
        i = bc.active_texture_index
        j = i - 1 if self.direction == "UP" else i + 1
        if 0 <= j < len(bc.texture_slots):
            bc.texture_slots.move(i, j)
            bc.active_texture_index = j
        return {"FINISHED"}


class BICLOUDS_OT_export_scene(bpy.types.Operator, ExportHelper):
    """Export the scene as a BI Clouds scene file, rendered by `biclouds`"""
    bl_idname = "export_scene.bi_clouds"
    bl_label = "Export BI Clouds scene"
    filename_ext = ".json"
    filter_glob: StringProperty(default="*.json", options={"HIDDEN"})

    def execute(self, context):
        sc = None
        try:
            depsgraph = context.evaluated_depsgraph_get()
            sc, info = export.export_scene(
                depsgraph, warn=lambda m: self.report({"WARNING"}, m))
            sc.write(self.filepath)
        except Exception as e:
            print(f"BI_CLOUDS error: {e}")
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        finally:
            if sc is not None:
                sc.free()
        print(f"BI_CLOUDS: exported {self.filepath} ({info['objects']} objects, "
              f"{info['triangles']} triangles)")
        self.report({"INFO"}, f"Exported {self.filepath}")
        return {"FINISHED"}


def menu_export(self, context):
    self.layout.operator(BICLOUDS_OT_export_scene.bl_idname,
                         text="BI Clouds scene (.json)")


CLASSES = (BICLOUDS_OT_texture_slot_add, BICLOUDS_OT_texture_slot_remove,
           BICLOUDS_OT_texture_slot_move, BICLOUDS_OT_export_scene)


def register():
    for c in CLASSES:
        bpy.utils.register_class(c)
    bpy.types.TOPBAR_MT_file_export.append(menu_export)


def unregister():
    bpy.types.TOPBAR_MT_file_export.remove(menu_export)
    for c in reversed(CLASSES):
        bpy.utils.unregister_class(c)
