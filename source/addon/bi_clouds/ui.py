# SPDX-License-Identifier: GPL-2.0-or-later
"""Panels of BI Clouds in the Properties editor, laid out as BI 2.4x users
know them: Render (OSA, pipeline), Material (type, shaders, Cloud), Textures
(18 slots), Lamp, World."""

import bpy
from bpy.types import Panel, UIList

from .engine import ENGINE_ID
from .export import alpha_textures_ineffective, bi_lamp_energy
from .properties import CLOUD_TEXCO, MATERIAL_TYPES, MAX_TEXTURE_SLOTS


class _BIPanel:
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    COMPAT_ENGINES = {ENGINE_ID}

    @classmethod
    def poll(cls, context):
        return context.engine in cls.COMPAT_ENGINES


# -- Render ---------------------------------------------------------------
PIPELINE = ("use_shadows", "use_raytrace", "use_clouds", "use_halo", "use_osa")
# BI wrote its colours to the display as they were (sRGB, no view transform):
# Blender's Standard. Filmic compresses highlights and lowers contrast.
BI_VIEW_TRANSFORM = "Standard"


def draw_view_transform(layout, scene):
    """Colour management's View Transform, with a note when it is not BI's."""
    layout.prop(scene.view_settings, "view_transform", text="View Transform")
    if scene.view_settings.view_transform != BI_VIEW_TRANSFORM:
        row = layout.row()
        row.alignment = "RIGHT"
        row.label(text=f"BI's look: {BI_VIEW_TRANSFORM}", icon="INFO")


class RENDER_PT_bi_clouds(_BIPanel, Panel):
    bl_label = "BI Clouds"
    bl_context = "render"

    def draw(self, context):
        layout = self.layout
        bs = context.scene.bi_clouds
        rd = context.scene.render
        # A label over the toggles: a column heading outside a split layout
        # is drawn among the row's buttons (issue 17).
        layout.label(text="Pipeline")
        row = layout.row(align=True)
        for p in PIPELINE:
            row.prop(bs, p, toggle=True)
        layout.separator()
        col = layout.column()
        col.use_property_split = True
        draw_view_transform(col, context.scene)
        sub = col.column()
        sub.active = bs.use_osa
        sub.prop(bs, "osa_samples", expand=True)
        sub.prop(bs, "filter")
        sub.prop(bs, "filter_size")
        col.prop(bs, "alpha_mode", expand=True)
        col.prop(rd, "threads_mode")
        sub = col.column()
        sub.enabled = rd.threads_mode == "FIXED"
        sub.prop(rd, "threads")
        row = col.row(align=True)
        row.prop(bs, "tile_x", text="Tiles X")
        row.prop(bs, "tile_y", text="Y")
        col.prop(bs, "use_empty_skip")
        col.prop(bs, "use_light_cache")
        sub = col.column()
        sub.active = bs.use_light_cache and bs.use_clouds
        sub.prop(bs, "light_cache_resolution")
        sub.prop(bs, "light_cache_max_mb")
        for name in ("ms_resolution", "ms_walks", "ms_order"):
            sub.prop(bs, name)
        col.prop(bs, "voxel_max_mb")


# -- Material -------------------------------------------------------------
class MATERIAL_PT_bi_clouds(_BIPanel, Panel):
    bl_label = "BI Material"
    bl_context = "material"

    @classmethod
    def poll(cls, context):
        return super().poll(context) and context.material is not None

    def draw(self, context):
        mat = context.material
        bc = mat.bi_clouds
        layout = self.layout
        # Operator buttons, not the enum itself: switching to Cloud sets the
        # material up (operators.BICLOUDS_OT_material_type).
        row = layout.row(align=True)
        for ident, name, _doc, icon, _n in MATERIAL_TYPES:
            row.operator("bi_clouds.material_type", text=name, icon=icon,
                         depress=bc.type == ident).type = ident
        if bc.type == "CLOUD":
            self.draw_cloud(layout, mat, bc)
        elif bc.type == "HALO":
            col = layout.column()
            col.use_property_split = True
            col.prop(mat, "diffuse_color", text="Color")
            col.prop(bc, "alpha")
            col.prop(bc, "halo_size")
            col.prop(bc, "halo_hard")
            col.prop(bc, "halo_add")
        else:
            self.draw_normal(layout, mat, bc)

    @staticmethod
    def draw_normal(layout, mat, bc):
        split = layout.split()
        col = split.column()
        col.label(text="Diffuse")
        col.prop(mat, "diffuse_color", text="")
        col.prop(bc, "diffuse_shader", text="")
        col.prop(bc, "ref", slider=True)
        ds = bc.diffuse_shader
        if ds == "OREN_NAYAR":
            col.prop(bc, "roughness")
        elif ds == "TOON":
            col.prop(bc, "diffuse_toon_size")
            col.prop(bc, "diffuse_toon_smooth")
        elif ds == "MINNAERT":
            col.prop(bc, "darkness")
        elif ds == "FRESNEL":
            col.prop(bc, "diffuse_fresnel")
            col.prop(bc, "diffuse_fresnel_factor")
        col = split.column()
        col.label(text="Specular")
        col.prop(mat, "specular_color", text="")
        col.prop(bc, "specular_shader", text="")
        col.prop(bc, "spec", slider=True)
        ss = bc.specular_shader
        if ss in ("COOKTORR", "PHONG", "BLINN"):
            col.prop(bc, "hard")
        if ss == "BLINN":
            col.prop(bc, "specular_ior")
        elif ss == "TOON":
            col.prop(bc, "specular_toon_size")
            col.prop(bc, "specular_toon_smooth")
        elif ss == "WARDISO":
            col.prop(bc, "specular_slope")
        split = layout.split()
        col = split.column()
        col.label(text="Shading")
        col.prop(bc, "emit")
        col.prop(bc, "amb", slider=True)
        col.prop(bc, "shadeless")
        col = split.column()
        col.label(text="Transparency")
        col.prop(bc, "ztransp")
        sub = col.column()
        sub.active = bc.ztransp
        sub.prop(bc, "alpha", slider=True)
        draw_shadow_toggles(layout, bc, ("traceable", "cast_shadow", "receive_shadow",
                                         "transparent_shadow", "only_shadow"))

    @staticmethod
    def draw_cloud(layout, mat, bc):
        col = layout.column()
        col.use_property_split = True
        col.prop(mat, "diffuse_color", text="Color")
        col.prop(bc, "alpha", slider=True)
        if alpha_textures_ineffective(bc):
            box = col.box()
            box.alert = True
            box.label(text="Alpha 1: Alpha textures change nothing (set 0)", icon="ERROR")
        col.prop(bc, "emit")
        col.prop(bc, "amb", slider=True)
        box = col.box()
        box.label(text="Camera rays", icon="VIEW_CAMERA")
        box.prop(bc, "density")
        box.prop(bc, "samp_step")
        box = col.box()
        box.label(text="Shadow rays", icon="LIGHT_SUN")
        box.prop(bc, "shad_density")
        box.prop(bc, "shad_step")
        col.prop(bc, "phase")
        sub = col.column()
        sub.active = bc.phase in ("HENYEY_GREENSTEIN", "SCHLICK")
        sub.prop(bc, "asymmetry")
        col.prop(bc, "emission")
        col.prop(bc, "volume_grid")
        col.prop(bc, "depth_cutoff")
        col.prop(bc, "jitter")
        box = col.box()
        box.prop(bc, "scattering")
        sub = box.column()
        sub.active = bc.scattering == "OCTAVES"
        for p in ("ms_octaves", "ms_attenuation", "ms_contribution", "ms_eccentricity"):
            sub.prop(bc, p)
        draw_shadow_toggles(layout, bc, ("cast_shadow", "receive_shadow", "transparent_shadow"))


def draw_shadow_toggles(layout, bc, names):
    """A "Shadows" label over one row of toggles (see RENDER_PT_bi_clouds)."""
    layout.label(text="Shadows")
    row = layout.row(align=True)
    for p in names:
        row.prop(bc, p, toggle=True)


class BICLOUDS_UL_texture_slots(UIList):
    def draw_item(self, context, layout, data, item, icon, active_data, active_propname,
                  index):
        tex = item.texture
        row = layout.row(align=True)
        if tex is not None:
            row.label(text=tex.name, icon="TEXTURE")
        else:
            row.label(text="(empty)", icon="ERROR")
        row.prop(item, "use", text="")


class MATERIAL_PT_bi_clouds_textures(_BIPanel, Panel):
    bl_label = "BI Textures"
    bl_context = "material"

    @classmethod
    def poll(cls, context):
        return super().poll(context) and context.material is not None

    def draw(self, context):
        mat = context.material
        bc = mat.bi_clouds
        layout = self.layout
        row = layout.row()
        row.template_list("BICLOUDS_UL_texture_slots", "", bc, "texture_slots", bc,
                          "active_texture_index", rows=4, maxrows=MAX_TEXTURE_SLOTS)
        col = row.column(align=True)
        col.operator("bi_clouds.texture_slot_add", icon="ADD", text="")
        col.operator("bi_clouds.texture_slot_remove", icon="REMOVE", text="")
        col.separator()
        col.operator("bi_clouds.texture_slot_move", icon="TRIA_UP", text="").direction = "UP"
        col.operator("bi_clouds.texture_slot_move", icon="TRIA_DOWN",
                     text="").direction = "DOWN"
        idx = bc.active_texture_index
        if not (0 <= idx < len(bc.texture_slots)):
            return
        slot = bc.texture_slots[idx]
        layout.template_ID(slot, "texture", new="texture.new")
        if slot.texture is None:
            layout.label(text="Slot has no texture: it is skipped", icon="ERROR")
        split = layout.split(factor=0.5)
        self.draw_slot(split.column(), bc, slot)
        if slot.texture is not None:
            draw_texture(split.column(), slot.texture)

    @staticmethod
    def draw_slot(layout, bc, slot):
        layout.label(text="Mapping")
        layout.prop(slot, "texture_coords", text="")
        if bc.type == "CLOUD" and slot.texture_coords not in CLOUD_TEXCO:
            box = layout.box()
            box.alert = True
            box.label(text="Clouds: use Orco, Glob or Object", icon="ERROR")
        if slot.texture_coords == "OBJECT":
            layout.prop(slot, "object", text="")
        layout.prop(slot, "offset")
        layout.prop(slot, "scale")
        row = layout.row(align=True)
        row.prop(slot, "mapping_x", text="")
        row.prop(slot, "mapping_y", text="")
        row.prop(slot, "mapping_z", text="")
        layout.label(text="Map To")
        layout.prop(slot, "blend_type")
        # row by row: each channel's Off / On / Neg beside its factor
        grid = layout.grid_flow(row_major=True, columns=2, align=True)
        chans = ("color", "alpha", "emit") if bc.type == "CLOUD" else (
            "color", "alpha", "emit", "ref", "spec", "hard", "amb", "normal")
        for ch in chans:
            grid.prop(slot, f"map_{ch}", text="")
            sub = grid.row()
            sub.active = getattr(slot, f"map_{ch}") != "OFF"
            sub.prop(slot, f"{ch}_factor", slider=True)
        layout.prop(slot, "color")
        layout.prop(slot, "default_value", slider=True)
        row = layout.row(align=True)
        row.prop(slot, "invert", toggle=True)
        row.prop(slot, "use_rgb_to_intensity", toggle=True)
        row.prop(slot, "use_stencil", toggle=True)


_BASE_TEXTURE_PROPS = None


def draw_voxel_data(layout, vd):
    """BI's Voxel Data settings (the add-on's texture setting, issue 19)."""
    layout.prop(vd, "file_format", text="")
    if vd.file_format == "NONE":
        layout.prop(vd, "domain_object")
        layout.prop(vd, "domain_grid")
        dom = vd.domain_object
        if dom is not None and not any(m.type == "FLUID" and m.fluid_type == "DOMAIN"
                                       for m in dom.modifiers):
            layout.label(text="Not a fluid domain", icon="ERROR")
    elif vd.file_format == "IMAGE_SEQUENCE":
        layout.template_ID(vd, "image", open="image.open")
        layout.prop(vd, "slice_start")
        layout.prop(vd, "slices")
    else:
        layout.prop(vd, "filepath")
        if vd.file_format == "OPENVDB":
            layout.prop(vd, "grid")
        elif vd.file_format == "RAW_8BIT":
            layout.prop(vd, "resolution")
        elif vd.file_format == "BLENDER_VOXEL":
            layout.prop(vd, "use_still_frame")
            if vd.use_still_frame:
                layout.prop(vd, "still_frame")
    layout.prop(vd, "interpolation")
    layout.prop(vd, "voxel_extension")
    layout.prop(vd, "voxel_intensity")


def draw_texture(layout, tex):
    """The texture's own settings: type, its type-specific properties
    (whatever the Blender type defines), BRICONT and the colour ramp."""
    global _BASE_TEXTURE_PROPS
    if _BASE_TEXTURE_PROPS is None:
        _BASE_TEXTURE_PROPS = {p.identifier for p in bpy.types.Texture.bl_rna.properties}
    layout.label(text="Texture")
    vd = getattr(tex, "bi_clouds", None)
    if vd is not None:
        layout.prop(vd, "use_voxel_data")
    if vd is not None and vd.use_voxel_data:
        draw_voxel_data(layout, vd)
    else:
        layout.prop(tex, "type", text="")
    if tex.type == "IMAGE" and not (vd and vd.use_voxel_data):  # the image is a pointer, which the loop below leaves out
        layout.template_ID(tex, "image", new="image.new", open="image.open")
    for p in tex.bl_rna.properties:
        if p.identifier in _BASE_TEXTURE_PROPS or p.is_readonly or p.type in (
                "POINTER", "COLLECTION"):
            continue
        layout.prop(tex, p.identifier)
    layout.label(text="Colors (BRICONT)")
    col = layout.column(align=True)
    col.prop(tex, "intensity", text="Bright")
    col.prop(tex, "contrast")
    col.prop(tex, "saturation")
    row = layout.row(align=True)
    row.prop(tex, "factor_red", text="R")
    row.prop(tex, "factor_green", text="G")
    row.prop(tex, "factor_blue", text="B")
    layout.prop(tex, "use_clamp")
    layout.prop(tex, "use_color_ramp", text="Ramp")
    if tex.use_color_ramp:
        layout.template_color_ramp(tex, "color_ramp", expand=True)


# -- Light ----------------------------------------------------------------
class DATA_PT_bi_clouds_lamp(_BIPanel, Panel):
    bl_label = "BI Lamp"
    bl_context = "data"

    @classmethod
    def poll(cls, context):
        return super().poll(context) and context.light is not None

    def draw(self, context):
        light = context.light
        bc = light.bi_clouds
        layout = self.layout
        layout.row().prop(light, "type", expand=True)
        col = layout.column()
        col.use_property_split = True
        if light.type == "SUN":
            col.prop(bc, "use_hemi")
        col.prop(light, "color")
        col.row().prop(bc, "energy_mode", expand=True)
        if bc.energy_mode == "BI":
            col.prop(bc, "bi_energy")
        else:
            col.prop(light, "energy", text="Strength" if light.type == "SUN" else "Power")
            row = col.row()
            row.alignment = "RIGHT"
            row.label(text=f"BI energy {bi_lamp_energy(light):.4g}")
        if light.type in ("POINT", "SPOT", "AREA"):
            col.prop(light, "distance")
            col.prop(light, "falloff_type")
            if light.falloff_type == "LINEAR_QUADRATIC_WEIGHTED":
                col.prop(light, "linear_attenuation", slider=True)
                col.prop(light, "quadratic_attenuation", slider=True)
            col.prop(bc, "use_sphere")
        row = col.row(heading="Options", align=True)
        row.prop(bc, "use_negative", toggle=True)
        row.prop(bc, "no_diffuse", toggle=True)
        row.prop(bc, "no_specular", toggle=True)
        if light.type == "SPOT":
            col.prop(light, "spot_size")
            col.prop(light, "spot_blend", slider=True)
            col.prop(light, "use_square")
        if light.type == "AREA":
            col.prop(light, "shape")
            col.prop(light, "size")
            if light.shape in ("RECTANGLE", "ELLIPSE"):
                col.prop(light, "size_y")


class DATA_PT_bi_clouds_shadow(_BIPanel, Panel):
    bl_label = "BI Shadow"
    bl_context = "data"

    @classmethod
    def poll(cls, context):
        return super().poll(context) and context.light is not None

    def draw_header(self, context):
        self.layout.prop(context.light, "use_shadow", text="")

    def draw(self, context):
        light = context.light
        bc = light.bi_clouds
        col = self.layout.column()
        col.use_property_split = True
        col.active = light.use_shadow
        col.label(text="Ray Shadow", icon="LIGHT")
        col.prop(light, "shadow_color")
        if light.type != "AREA":
            col.prop(light, "shadow_soft_size", text="Soft Size")
        col.prop(bc, "shadow_ray_samples")
        if light.type == "AREA" and light.shape in ("RECTANGLE", "ELLIPSE"):
            col.prop(bc, "shadow_ray_samples_y")
        col.prop(bc, "shadow_ray_sample_method")
        sub = col.column()
        sub.active = bc.shadow_ray_sample_method == "ADAPTIVE_QMC"
        sub.prop(bc, "shadow_adaptive_threshold")


# -- World ----------------------------------------------------------------
class WORLD_PT_bi_clouds_preview(_BIPanel, Panel):
    """The World tab's preview: Blender 3.4 draws only Cycles' (its
    CYCLES_WORLD_PT_preview); template_preview asks the scene's engine
    (bl_use_preview) to render Blender's preview scene with this world
    (render() with is_preview): BI Clouds draws the BI sky there."""
    bl_label = "Preview"
    bl_context = "world"

    @classmethod
    def poll(cls, context):
        return super().poll(context) and context.world is not None

    def draw(self, context):
        self.layout.template_preview(context.world)


class WORLD_PT_bi_clouds(_BIPanel, Panel):
    bl_label = "BI World"
    bl_context = "world"

    @classmethod
    def poll(cls, context):
        return super().poll(context) and context.world is not None

    def draw(self, context):
        world = context.world
        bc = world.bi_clouds
        layout = self.layout
        row = layout.row(align=True)
        row.prop(bc, "sky_blend", toggle=True)
        row.prop(bc, "sky_real", toggle=True)
        row.prop(bc, "sky_paper", toggle=True)
        col = layout.column()
        col.use_property_split = True
        col.prop(world, "color", text="Horizon")
        sub = col.column()
        sub.active = bc.sky_blend
        sub.prop(bc, "zenith")
        col.prop(bc, "ambient")


class WORLD_PT_bi_clouds_mist(_BIPanel, Panel):
    bl_label = "BI Mist"
    bl_context = "world"
    bl_options = {"DEFAULT_CLOSED"}

    @classmethod
    def poll(cls, context):
        return super().poll(context) and context.world is not None

    def draw_header(self, context):
        self.layout.prop(context.world.mist_settings, "use_mist", text="")

    def draw(self, context):
        ms = context.world.mist_settings
        col = self.layout.column()
        col.use_property_split = True
        col.active = ms.use_mist
        col.prop(ms, "falloff")
        col.prop(ms, "start")
        col.prop(ms, "depth")
        col.prop(ms, "height")
        col.prop(ms, "intensity")


CLASSES = (RENDER_PT_bi_clouds, MATERIAL_PT_bi_clouds, BICLOUDS_UL_texture_slots,
           MATERIAL_PT_bi_clouds_textures, DATA_PT_bi_clouds_lamp, DATA_PT_bi_clouds_shadow,
           WORLD_PT_bi_clouds_preview, WORLD_PT_bi_clouds, WORLD_PT_bi_clouds_mist)


def register():
    for c in CLASSES:
        bpy.utils.register_class(c)


def unregister():
    for c in reversed(CLASSES):
        bpy.utils.unregister_class(c)
