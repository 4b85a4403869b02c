# SPDX-License-Identifier: GPL-2.0-or-later
"""Operators: texture slot list editing, and File > Export > BI Clouds scene."""

import os

import bpy
from bpy.props import EnumProperty, StringProperty
from bpy_extras.io_utils import ExportHelper

from . import export
from .properties import MATERIAL_TYPES, MAX_TEXTURE_SLOTS


def _material(context):
    return getattr(context, "material", None)


# The Clouds texture a new Cloud slot gets (docs/addon.md, "A cloud in ten steps").
CLOUD_NOISE_SIZE = 0.7
CLOUD_CONTRAST = 3.0
CLOUD_BRIGHTNESS = 0.9


def _alpha_mapped(bc):
    return any(sl.map_alpha == "ON" for sl in bc.texture_slots)


def new_cloud_slot(mat):
    """A texture slot for a Cloud material as a BI user sets one up: a new
    Clouds texture (noise Size 0.7, Contrast 3, Brightness 0.9) mapped to
    Alpha (the density) and not to Col (whose default magenta would tint the
    cloud).  When no slot mapped Alpha yet and the material's Alpha is 1
    (BI's default, where an Alpha texture changes nothing: A = (1 - f) A +
    f DVar), Alpha is set to 0 so the texture alone gives the density.  Returns (slot, whether Alpha was set to 0)."""
    bc = mat.bi_clouds
    zero_alpha = bc.alpha == 1.0 and not _alpha_mapped(bc)
    slot = bc.texture_slots.add()
    tex = bpy.data.textures.new("Clouds", "CLOUDS")
    # Puffs with gaps on a 2-unit cube, not Blender's fine, even default noise:
    # Size 0.7; BRICONT (v - 0.5) * 3 + 0.9 - 0.5 cuts the low values to 0.
    tex.noise_scale = CLOUD_NOISE_SIZE
    tex.contrast = CLOUD_CONTRAST
    tex.intensity = CLOUD_BRIGHTNESS
    slot.texture = tex
    slot.map_color = "OFF"
    slot.map_alpha = "ON"
    bc.active_texture_index = len(bc.texture_slots) - 1
    if zero_alpha:
        bc.alpha = 0.0
    return slot, zero_alpha


class BICLOUDS_OT_material_type(bpy.types.Operator):
    """Set the BI material type. Cloud on a material without texture slots also
    sets it up to show a cloud at once: a Clouds texture mapped to Alpha, Alpha 0"""
    bl_idname = "bi_clouds.material_type"
    bl_label = "Material Type"
    bl_options = {"REGISTER", "UNDO"}
    type: EnumProperty(name="Type", items=MATERIAL_TYPES, default="NORMAL")

    @classmethod
    def poll(cls, context):
        return _material(context) is not None

    def execute(self, context):
        mat = _material(context)
        bc = mat.bi_clouds
        if bc.type == self.type:
            return {"CANCELLED"}
        bc.type = self.type
        if self.type == "CLOUD" and len(bc.texture_slots) == 0:
            slot, zero = new_cloud_slot(mat)
            self.report({"INFO"}, f'Cloud "{mat.name}": texture "{slot.texture.name}" '
                        "(Clouds) mapped to Alpha gives the density"
                        + (", Alpha set to 0" if zero else ""))
        return {"FINISHED"}


class BICLOUDS_OT_texture_slot_add(bpy.types.Operator):
    """Add a texture slot (at most 18). On a Cloud material: with a new Clouds
    texture mapped to Alpha (Col off)"""
    bl_idname = "bi_clouds.texture_slot_add"
    bl_label = "Add Texture Slot"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        m = _material(context)
        return m is not None and len(m.bi_clouds.texture_slots) < MAX_TEXTURE_SLOTS

    def execute(self, context):
        mat = _material(context)
        bc = mat.bi_clouds
        if bc.type == "CLOUD":
            slot, zero = new_cloud_slot(mat)
            if zero:
                self.report({"INFO"}, f'Cloud "{mat.name}": Alpha set to 0 so the Alpha '
                            "texture gives the density")
            return {"FINISHED"}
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
            # smoke domains' grids as <scene>_<grid>.bvox beside the scene file
            stem = os.path.splitext(os.path.basename(self.filepath))[0]
            sc, info = export.export_scene(
                depsgraph, warn=lambda m: self.report({"WARNING"}, m),
                bvox_dir=os.path.dirname(os.path.abspath(self.filepath)),
                bvox_prefix=stem + "_")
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


CLASSES = (BICLOUDS_OT_material_type, BICLOUDS_OT_texture_slot_add, BICLOUDS_OT_texture_slot_remove,
           BICLOUDS_OT_texture_slot_move, BICLOUDS_OT_export_scene)


def register():
    for c in CLASSES:
        bpy.utils.register_class(c)
    bpy.types.TOPBAR_MT_file_export.append(menu_export)


def unregister():
    bpy.types.TOPBAR_MT_file_export.remove(menu_export)
    for c in reversed(CLASSES):
        bpy.utils.unregister_class(c)
