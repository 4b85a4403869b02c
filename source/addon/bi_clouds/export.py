# SPDX-License-Identifier: GPL-2.0-or-later
"""Export of an evaluated depsgraph to an RE_Scene (the C API).

Fields are copied generically: for each field of a C datablock table
(RE_scene_field_*), the value comes from, in order, an explicit rule of this
module (native Blender data under another name), the add-on's property group
(properties.py, named as the C fields), or Blender's datablock when it has an
attribute of that name.  A field found nowhere keeps the library's BI default.
"""

import hashlib
import os
import time

import numpy as np

from . import capi
from .capi import (CAMERA, IMAGE, LAMP, MATERIAL, MESH, MTEX, OBJECT, SETTINGS, TEXTURE,
                   WORLD)
from .export_volume import VoxelExport, fluid_domain
from .properties import CLOUD_TEXCO, MAP_VALUES  # noqa: F401 (MAP_VALUES: tests)

GEOMETRY_TYPES = {"MESH", "CURVE", "SURFACE", "META", "FONT"}
# |det| of an object's 3x3 matrix below which it is treated as zero-scale:
# such an object has no volume and no inverse (Object mapping needs one).
ZERO_SCALE_DET = 1e-18
DEBUG = bool(os.environ.get("BI_CLOUDS_DEBUG"))
# Blender colour spaces whose byte pixels are linear already (no conversion).
LINEAR_COLORSPACES = {"Linear", "Non-Color", "Raw"}
# Image texture settings the library does not evaluate (a warning when on).
IMAGE_IGNORED = ("use_normal_map",)


# Lamp energy.  Blender's lights are in Watts (a Sun's strength in W/m^2); BI
# lamps had a dimensionless energy.  When Blender 2.80 dropped BI it converted
# BI lamps (source/blender/blenloader/intern/versioning_cycles.c,
# light_emission_unify(), run by do_versions_after_linking_cycles() on files
# older than 2.80.64): every lamp but the Sun had its energy multiplied by 100,
# a Sun kept its energy as its strength; a Hemi had become a Sun before
# (versioning_280.c, blo_do_versions_280(), 2.80.33 "Removed Hemi lights").
# The export applies the inverse: BI energy = W / 100, Sun (and Hemi) as is.
WATTS_PER_BI_ENERGY = 100.0


def bi_lamp_energy(light):
    """The BI energy of a Blender light: its BI Energy field in BI mode, else
    its Power (Strength) converted as Blender 2.80 converted BI lamps."""
    bc = light.bi_clouds
    if bc.energy_mode == "BI":
        return bc.bi_energy
    if light.type == "SUN":
        return light.energy
    return light.energy / WATTS_PER_BI_ENERGY


def alpha_textures_ineffective(bc):
    """A Cloud material at Alpha 1 whose Alpha slots Mix in DVar 1: BI's rule
    A = (1 - f) A + f DVar keeps A at 1, so the textures change nothing."""
    return bc.type == "CLOUD" and bc.alpha >= 1.0 and any(
        sl.use and sl.texture is not None and sl.map_alpha == "ON"
        and sl.default_value >= 1.0 and sl.blend_type == "MIX" for sl in bc.texture_slots)


class ExportError(RuntimeError):
    """Export failed; the message names the Blender datablock and the setting."""


def _debug(msg):
    if DEBUG:
        print(f"BI_CLOUDS debug: {msg}")


def cname(s):
    """A C datablock name (1..63 bytes) for a Blender name, unique by hash if cut."""
    b = s.encode()
    if len(b) <= capi.MAX_NAME - 1:
        return s
    h = hashlib.md5(b).hexdigest()[:8]
    return b[:capi.MAX_NAME - 11].decode(errors="ignore") + "~" + h


def matrix_rows(m):
    """Row-major 16 floats of a mathutils.Matrix (object -> world)."""
    return [v for row in m for v in row]


def _convert(kind, value):
    """A Blender value as the C setter of `kind` takes it."""
    if kind == "ref":
        return "" if value is None else cname(value.name) if hasattr(value, "name") else str(value)
    if kind == "int" and isinstance(value, str) and value in MAP_VALUES:
        return MAP_VALUES[value]
    if kind in ("vec3", "color"):
        return [float(v) for v in value][:3]
    if kind == "matrix":
        return matrix_rows(value) if hasattr(value, "row") else [float(v) for v in value]
    if kind == "floats":
        return [float(v) for v in value]
    if kind == "enum":
        return str(value)
    if isinstance(value, bool):
        return 1.0 if value else 0.0
    return value


# bpy.types.Texture settings with no C field that leave the value a texture gives unchanged:
# ID bookkeeping, the preview, the colour ramp (exported as the color_ramp_* fields),
# animation (its current values are what is exported), texture nodes (use_nodes warns),
# nabla (the step of the bump normal: the library maps no normals), and the add-on's
# own settings (bi_clouds: its Voxel Data switch, off for the textures checked here).
TEXTURE_NO_EFFECT = frozenset((
    "rna_type", "name", "original", "use_fake_user", "use_extra_user", "tag", "library",
    "library_weak_reference", "asset_data", "override_library", "preview", "is_evaluated",
    "is_embedded_data", "is_library_indirect", "is_missing", "is_runtime_data", "name_full",
    "session_uid", "users", "id_type", "use_preview_alpha", "color_ramp", "animation_data",
    "use_nodes", "node_tree", "nabla", "users_material", "users_object_modifier",
    "bi_clouds"))


class Exporter:
    """Builds one RE_Scene from a depsgraph.  `warn(msg)` receives warnings."""

    def __init__(self, depsgraph, warn=None, L=None, bvox_dir=None, bvox_prefix="",
                 data_cache=None):
        self.depsgraph = depsgraph
        # geometry kept between exports by a viewport session
        # (export_cache.DataCache; None: read everything)
        self.data_cache = data_cache
        self.scene = depsgraph.scene
        self.warn = warn or (lambda msg: print(f"BI_CLOUDS warning: {msg}"))
        self.sc = capi.Scene(L)
        self.materials = {}      # C name -> bpy material
        self.textures = {}       # C name -> bpy texture
        self.images = {}         # C name -> bpy image (pixels copied once per image)
        self.mesh_ids = {}       # key -> C mesh id
        self.object_names = set()
        self.referenced_objects = {}  # C name -> bpy object (Object mapping)
        self.warned_objects = set()   # original names already warned about
        self.voxels = VoxelExport(self, bvox_dir, bvox_prefix)
        self.info = {"objects": 0, "instances": 0, "meshes": 0, "triangles": 0,
                     "vertices": 0, "lamps": 0, "materials": 0, "textures": 0, "images": 0,
                     "mesh_time": 0.0, "time": 0.0}

    # -- generic field copy ---------------------------------------------------
    def copy_fields(self, dtype, idx, what, sources, rules=None):
        """Set every C field of datablock (dtype, idx) found in `rules`
        (field -> value or callable) or as an attribute of one of `sources`."""
        rules = rules or {}
        for field, (kind, _doc) in self.sc.fields(dtype).items():
            if field in rules:
                value = rules[field]
                if callable(value):
                    value = value()
                if value is None:
                    continue
            else:
                for src in sources:
                    if src is not None and hasattr(src, field):
                        value = getattr(src, field)
                        break
                else:
                    _debug(f"{what}: no Blender setting for field '{field}', default kept")
                    continue
            self.set(dtype, idx, field, _convert(kind, value), what)

    def set(self, dtype, idx, field, value, what):
        try:
            self.sc.set(dtype, idx, field, value)
        except capi.SceneError as e:
            raise ExportError(f"{what}, setting '{field}': {e}") from None

    # -- datablocks -------------------------------------------------------------
    def export_settings(self):
        scene, r, bs = self.scene, self.scene.render, self.scene.bi_clouds
        rules = {
            "resolution_x": r.resolution_x, "resolution_y": r.resolution_y,
            "percentage": r.resolution_percentage,
            "pixel_aspect_x": r.pixel_aspect_x, "pixel_aspect_y": r.pixel_aspect_y,
            "frame": scene.frame_current,
            "threads": r.threads if r.threads_mode == "FIXED" else 0,
            "osa": int(bs.osa_samples) if bs.use_osa else 0,
        }
        self.copy_fields(SETTINGS, 0, f'scene "{scene.name}" render settings', [bs], rules)

    def export_camera(self):
        ob = self.scene.camera
        if ob is None:
            raise ExportError(f'scene "{self.scene.name}" has no camera')
        ob = ob.evaluated_get(self.depsgraph)
        cam = ob.data
        if cam.type not in ("PERSP", "ORTHO"):
            raise ExportError(f'camera "{ob.name}": type {cam.type} is not supported '
                              "(use Perspective or Orthographic)")
        # Blender's camera view ignores the camera object's scale.
        rules = {"type": cam.type, "matrix": ob.matrix_world.normalized()}
        self.copy_fields(CAMERA, 0, f'camera "{ob.name}"', [cam], rules)

    def export_world(self):
        world = self.scene.world
        if world is None:
            return
        ms = world.mist_settings
        rules = {"horizon": world.color, "use_mist": ms.use_mist}
        for field in self.sc.fields(WORLD):
            if field.startswith("mist_") and hasattr(ms, field[5:]):
                rules[field] = getattr(ms, field[5:])
        self.copy_fields(WORLD, 0, f'world "{world.name}"', [world.bi_clouds], rules)

    def export_image(self, image, what):
        """The C name of Blender image `image`, its pixels copied once per image
        (every texture naming it shares them).  An image without pixels stays
        empty (a warning; its textures give 0); pixels the library refuses raise
        ExportError naming the texture `what` and its field 'image'."""
        name = cname(image.name)
        if name in self.images:
            return name
        iwhat = f'image "{image.name}"'
        if image.source in ("MOVIE", "SEQUENCE", "TILED"):
            self.warn(f"{iwhat} (used by {what}): source {image.source}: only the pixels "
                      "Blender holds now (the current frame, the first tile) are rendered")
        w, h = image.size[0], image.size[1]
        ch = image.channels
        n = len(image.pixels) if w and h else 0
        i = self.sc.add(IMAGE, name)
        self.images[name] = image
        if not n or n != w * h * ch:
            self.warn(f"{iwhat} (used by {what}) has no pixels (file missing?): "
                      "textures using it give 0")
            return name
        px = np.empty(n, dtype=np.float32)
        image.pixels.foreach_get(px)
        cs = image.colorspace_settings
        if image.is_float or cs.is_data or cs.name in LINEAR_COLORSPACES:
            colorspace = "LINEAR"  # Blender samples float buffers as scene linear
        elif cs.name == "sRGB":
            colorspace = "SRGB"
        else:
            colorspace = "LINEAR"
            self.warn(f"{iwhat}: colour space {cs.name} is not converted: read as Linear")
        self.set(IMAGE, i, "colorspace", colorspace, iwhat)
        self.set(IMAGE, i, "use_alpha", 0.0 if image.alpha_mode == "NONE" else 1.0, iwhat)
        try:
            # float buffers are premultiplied in Blender, byte buffers straight
            self.sc.set_image(i, px.reshape(h, w, ch), image.is_float)
        except capi.SceneError as e:
            raise ExportError(f"{what}, field 'image': {iwhat}: {e}") from None
        return name

    def export_texture(self, tex):
        """Export `tex` once.  A texture the library cannot take (a type or a
        value it refuses) is a warning naming the texture and the field; the
        texture then renders as nothing (type NONE: its slots are skipped)."""
        name = cname(tex.name)
        if name in self.textures:
            return name
        i = self.sc.add(TEXTURE, name)
        self.textures[name] = tex
        try:
            self._texture_fields(tex, i)
        except ExportError as e:
            self.warn(f"{e}: texture not rendered")
            self.sc.set(TEXTURE, i, "type", "NONE")
        return name

    def _texture_fields(self, tex, i):
        what = f'texture "{tex.name}"'
        ramp = tex.color_ramp if getattr(tex, "use_color_ramp", False) else None
        rules = {}
        for field, (kind, doc) in self.sc.fields(TEXTURE).items():
            if not field.startswith("color_ramp_"):
                continue
            attr = field[len("color_ramp_"):]
            if ramp is None:
                rules[field] = None
            elif attr == "positions":
                rules[field] = [e.position for e in ramp.elements]
            elif attr == "colors":
                rules[field] = [c for e in ramp.elements for c in e.color]  # RGBA
            elif attr == "count":
                rules[field] = len(ramp.elements)
            elif hasattr(ramp, attr):
                rules[field] = getattr(ramp, attr)
            else:
                rules[field] = None
        if "use_color_ramp" in self.sc.fields(TEXTURE):
            rules["use_color_ramp"] = ramp is not None
        if tex.bi_clouds.use_voxel_data:
            rules["type"] = "VOXEL_DATA"
            try:
                rules["voxels"] = self.voxels.texture_voxels(tex, what)
            except ValueError as e:
                raise ExportError(str(e)) from None
            self.copy_fields(TEXTURE, i, what, [tex.bi_clouds, tex], rules)
            return
        if tex.type == "IMAGE":
            # Image's use_flip_axis is a bool where Blend's is an enum: the C
            # field is the enum, VERTICAL swapping X and Y for both
            rules["use_flip_axis"] = "VERTICAL" if tex.use_flip_axis else "HORIZONTAL"
            rules["image"] = self.export_image(tex.image, what) if tex.image else ""
            if not tex.image:
                self.warn(f"{what} (IMAGE): field 'image' is empty: the texture gives 0")
            for field in IMAGE_IGNORED:
                if getattr(tex, field, False):
                    self.warn(f"{what}: field '{field}' is not supported: ignored")
        self.copy_fields(TEXTURE, i, what, [tex], rules)
        self.warn_unimplemented_texture_fields(tex)

    def warn_unimplemented_texture_fields(self, tex):
        """A warning naming the texture and the field for every Blender setting of `tex`
        that changes its evaluation and has no C field (so a difference is never silent):
        texture nodes in use, and any setting of the type that is neither exported nor
        known to leave the evaluation unchanged (a field added to Blender later)."""
        if tex.type == "IMAGE":
            return  # _texture_fields warns for the Image settings it leaves out (IMAGE_IGNORED)
        what = f'texture "{tex.name}"'
        if getattr(tex, "use_nodes", False):
            self.warn(f"{what}: field 'use_nodes': texture nodes are not rendered; "
                      "the texture's own settings are used")
        fields = self.sc.fields(TEXTURE)
        for prop in tex.bl_rna.properties:
            f = prop.identifier
            if f in fields or f in TEXTURE_NO_EFFECT or (prop.is_readonly and
                                                         prop.type != "POINTER"):
                continue
            self.warn(f"{what}: field '{f}' is not implemented by BI Clouds: ignored")

    def export_material(self, mat):
        name = cname(mat.name)
        if name in self.materials:
            return name
        i = self.sc.add(MATERIAL, name)
        self.materials[name] = mat
        bc = mat.bi_clouds
        what = f'material "{mat.name}"'
        rules = {"color": mat.diffuse_color, "spec_color": mat.specular_color}
        self.copy_fields(MATERIAL, i, what, [bc], rules)
        slots = bc.texture_slots
        if len(slots) > capi.MAX_MTEX:
            self.warn(f"{what} has {len(slots)} texture slots; only the first "
                      f"{capi.MAX_MTEX} are rendered")
        if alpha_textures_ineffective(bc):
            self.warn(f"{what}: Alpha is 1, so its Alpha textures change nothing "
                      "(A = (1 - f) A + f DVar): set Alpha 0 for the textures to give "
                      "the density")
        for s, slot in enumerate(list(slots)[:capi.MAX_MTEX]):
            swhat = f"{what} texture slot {s + 1}"
            if slot.texture is None:
                if slot.use:
                    self.warn(f"{swhat} has no texture: slot skipped")
                continue
            if bc.type == "CLOUD" and slot.texture_coords not in CLOUD_TEXCO:
                self.warn(f"{swhat}: {slot.texture_coords} coordinates are not defined "
                          "inside a cloud (use Orco, Glob or Object)")
            if slot.texture_coords == "OBJECT" and slot.object is not None:
                self.referenced_objects[cname(slot.object.name)] = slot.object
            tex_name = self.export_texture(slot.texture)
            rules = {"texture": tex_name,
                     "object": (cname(slot.object.name) if slot.object else "")}
            self.copy_fields(MTEX, i * capi.MAX_MTEX + s, swhat, [slot], rules)
        return name

    def _read_mesh(self, ob):
        """(vertices, triangles, material indices) of evaluated object `ob`
        as flat arrays, or None when it has no mesh."""
        # An evaluated MESH object's data already is the evaluated mesh (modifiers
        # applied): read it in place; other types convert through to_mesh.
        owned = ob.type != "MESH"
        me = ob.to_mesh(preserve_all_data_layers=False, depsgraph=self.depsgraph) \
            if owned else ob.data
        try:
            if me is None:
                return None
            me.calc_loop_triangles()
            nv, nt = len(me.vertices), len(me.loop_triangles)
            co = np.empty(nv * 3, dtype=np.float32)
            me.vertices.foreach_get("co", co)
            tris = np.empty(nt * 3, dtype=np.int32)
            me.loop_triangles.foreach_get("vertices", tris)
            mi = np.empty(nt, dtype=np.int32)
            me.loop_triangles.foreach_get("material_index", mi)
        finally:
            if owned:
                ob.to_mesh_clear()
        return co, tris, mi

    def _mesh_arrays(self, key, ob):
        """_read_mesh's arrays, from the data cache when it holds them."""
        cache = self.data_cache
        arrays = cache.mesh(key) if cache is not None else None
        if arrays is None:
            arrays = self._read_mesh(ob)
            if cache is not None and arrays is not None:
                cache.keep_mesh(key, ob, arrays)
        return arrays

    def _mesh(self, key, ob, what):
        """The C mesh id of an evaluated geometry object (exported once per key)."""
        if key in self.mesh_ids:
            return self.mesh_ids[key]
        t0 = time.perf_counter()
        arrays = self._mesh_arrays(key, ob)
        if arrays is None:
            return None
        co, tris, mi = arrays
        nv, nt = len(co) // 3, len(mi)
        nslots = len(ob.material_slots)
        if nt and nslots:
            mi = np.clip(mi, 0, nslots - 1)  # a copy: the cached indices stay as read
        mesh_id = self.sc.add(MESH, cname(key))
        try:
            self.sc.set_mesh(mesh_id, co.reshape(-1, 3), tris.reshape(-1, 3), mi)
        except capi.SceneError as e:
            raise ExportError(f"{what}: {e}") from None
        orig = getattr(ob.original, "data", None)
        if orig is not None and hasattr(orig, "texspace_location"):
            # Orco is the texture space of the ORIGINAL data (BI: undeformed mesh).
            self.set(MESH, mesh_id, "auto_texspace", 0.0, what)
            self.set(MESH, mesh_id, "texspace_location", list(orig.texspace_location), what)
            self.set(MESH, mesh_id, "texspace_size", list(orig.texspace_size), what)
        self.mesh_ids[key] = mesh_id
        self.info["meshes"] += 1
        self.info["triangles"] += nt
        self.info["vertices"] += nv
        self.info["mesh_time"] += time.perf_counter() - t0
        return mesh_id

    def _unique_object_name(self, base):
        name = cname(base)
        k = 1
        while name in self.object_names:
            name = cname(f"{base}#{k}")
            k += 1
        self.object_names.add(name)
        return name

    def warn_once(self, ob, msg):
        """A warning about object `ob` (evaluated), once per original object."""
        if ob.original.name not in self.warned_objects:
            self.warned_objects.add(ob.original.name)
            self.warn(msg)

    def _add_object(self, ob, matrix, name, what):
        """The C object of a rendered object (matrix, materials), or None
        (a warning) when its scale is zero."""
        if abs(matrix.to_3x3().determinant()) < ZERO_SCALE_DET:
            self.warn(f"{what} has zero scale: not rendered")
            return None
        oid = self.sc.add(OBJECT, name)
        self.object_names.add(name)
        self.set(OBJECT, oid, "matrix", matrix_rows(matrix), what)
        self.info["objects"] += 1
        names = []
        for slot in ob.material_slots:
            names.append(self.export_material(slot.material) if slot.material else "")
        if names:
            try:
                self.sc.set_object_materials(oid, names[:capi.MAX_OBJECT_MATERIALS])
            except capi.SceneError as e:
                raise ExportError(f"{what}: {e}") from None
        return oid

    def export_volume_object(self, ob, matrix, name, what):
        """A Volume object or a baked smoke domain: a C object whose `volume`
        is its (density) grid, no mesh; what cannot be read is a warning."""
        if ob.type == "VOLUME":
            voxels = self.voxels.volume_object(ob, what)
        else:
            why = self.voxels.domain_not_baked(ob, what)
            voxels = None
            if why:
                self.warn_once(ob, why)
            else:
                try:
                    voxels = self.voxels.domain_grid(ob, "DENSITY", what)
                except ValueError as e:
                    self.warn_once(ob, f"{e}: not rendered")
        first = ob.material_slots[0].material if ob.material_slots else None
        if voxels is not None and (first is None or first.bi_clouds.type != "CLOUD"):
            # the library's medium is a variant of the first material (RE_scene_validate)
            self.warn_once(ob, f"{what}: its first material slot holds no Cloud material: "
                           "not rendered (the grid is the density of a Cloud medium)")
            voxels = None
        if voxels is None:
            self.object_names.discard(name)
            return
        oid = self._add_object(ob, matrix, name, what)
        if oid is not None:
            self.set(OBJECT, oid, "volume", voxels, what)

    def export_object(self, ob, matrix, name, mesh_key, show):
        what = f'object "{name}"'
        if ob.type == "LIGHT":
            self.export_lamp(ob, matrix, name)
            return
        if show and (ob.type == "VOLUME" or fluid_domain(ob) is not None):
            self.export_volume_object(ob, matrix, name, what)
            return
        if not (show and ob.type in GEOMETRY_TYPES):
            # Empties, cameras, hidden instancers: the library needs them only
            # when Object mapping names them (added after the loop), and a
            # moving camera object would needlessly change the scene the
            # light cache store keys on
            self.object_names.discard(name)
            return
        oid = self._add_object(ob, matrix, name, what)
        if oid is None:
            return
        mesh_id = self._mesh(mesh_key, ob, what)
        if mesh_id is None:
            return
        self.set(OBJECT, oid, "mesh", self.sc.L.RE_scene_name(self.sc.ptr, MESH,
                                                               mesh_id).decode(), what)

    def export_lamp(self, ob, matrix, name):
        light = ob.data
        what = f'light "{name}"'
        lid = self.sc.add(LAMP, name)
        self.info["lamps"] += 1
        bc = light.bi_clouds
        ltype = {"POINT": "LOCAL", "SUN": "SUN", "SPOT": "SPOT", "AREA": "AREA"}[light.type]
        if ltype == "SUN" and bc.use_hemi:
            ltype = "HEMI"
        rules = {"type": ltype, "matrix": matrix_rows(matrix), "energy": bi_lamp_energy(light)}
        falloff = getattr(light, "falloff_type", None)
        if falloff in ("INVERSE_COEFFICIENTS", "CUSTOM_CURVE"):
            self.warn(f"{what}: falloff {falloff} is not a BI falloff, Inverse Square used")
            rules["falloff_type"] = "INVERSE_SQUARE"
        shape = getattr(light, "shape", None)
        if shape in ("DISK", "ELLIPSE"):
            rules["shape"] = "SQUARE" if shape == "DISK" else "RECTANGLE"
        self.copy_fields(LAMP, lid, what, [bc, light], rules)

    def export_objects(self):
        for inst in self.depsgraph.object_instances:
            ob = inst.object
            if inst.is_instance:
                parent = inst.parent
                base = f"{parent.name}>{ob.name}" if parent else ob.name
                name = self._unique_object_name(base)
                key = f"{ob.original.name}|{ob.data.name if ob.data else ''}"
                show = True
                self.info["instances"] += 1
            else:
                name = self._unique_object_name(ob.name)
                key = ob.original.name
                show = inst.show_self
            self.export_object(ob, inst.matrix_world.copy(), name, key, show)
        # Objects named by Object mapping but not rendered (Empties, cameras,
        # hidden objects): their matrix only, invisible.
        for name, ob in self.referenced_objects.items():
            if name not in self.object_names:
                oid = self.sc.add(OBJECT, name)
                self.object_names.add(name)
                self.info["objects"] += 1
                obe = ob.evaluated_get(self.depsgraph)
                self.set(OBJECT, oid, "matrix", matrix_rows(obe.matrix_world),
                         f'object "{name}"')
                self.set(OBJECT, oid, "visible", 0.0, f'object "{name}"')

    def warn_unsupported_settings(self):
        r = self.scene.render
        if r.use_motion_blur:
            self.warn(f'scene "{self.scene.name}": Motion Blur (Render Properties > Motion '
                      "Blur) is not supported by BI Clouds: rendered without")

    def run(self):
        t0 = time.perf_counter()
        self.warn_unsupported_settings()
        self.export_settings()
        self.export_camera()
        self.export_world()
        self.export_objects()
        self.info["materials"] = len(self.materials)
        self.info["textures"] = len(self.textures)
        self.info["images"] = len(self.images)
        self.info.update(self.voxels.info)
        self.info["time"] = time.perf_counter() - t0
        return self.sc


def export_scene(depsgraph, warn=None, L=None, bvox_dir=None, bvox_prefix=""):
    """(RE_Scene wrapper, info dict) for an evaluated depsgraph.  Raises
    ExportError (message naming the datablock and setting) or LibraryError.
    bvox_dir: a scene file's folder, where smoke domains' scalar grids are
    written as <bvox_prefix><grid>.bvox (else they are copied in memory)."""
    ex = Exporter(depsgraph, warn, L, bvox_dir, bvox_prefix)
    try:
        sc = ex.run()
    except BaseException:
        ex.sc.free()
        raise
    return sc, ex.info
