# SPDX-License-Identifier: GPL-2.0-or-later
"""Properties of BI Clouds, where Blender 3.4 has no native setting.

Every property here is named as the C library's field it feeds (see
source/render/intern/source/props_*.c), so export.py can copy them
generically: a C field with a property of the same name in the group is
taken from the group, otherwise from Blender's own datablock.
Enum identifiers are the C enum item names.
"""

import struct

import bpy
from bpy.props import (BoolProperty, CollectionProperty, EnumProperty, FloatProperty,
                       FloatVectorProperty, IntProperty, PointerProperty, StringProperty)
from bpy.types import PropertyGroup

from . import capi

MAX_TEXTURE_SLOTS = 18  # RE_MAX_MTEX, as BI 2.5+

# The library's hard ranges of fields whose Blender property needs one
# (props_*.c): unbounded values (float32 up to 3.4e38) would be refused.
BIG = 1e30          # Emit, Emission, texture factors
BIG_CLOUD = 1e9     # cloud densities and steps
MIN_STEP = 1e-6     # SampStep / ShadStep


def _f32(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]


def _f32_next(f, up):
    bits = struct.unpack("<I", struct.pack("<f", f))[0]
    bits += 1 if (f > 0) == up else -1
    return struct.unpack("<f", struct.pack("<I", bits))[0]


def within(lo, hi):
    """min= and max= of a FloatProperty whose values stay inside the library's
    range [lo, hi]: Blender stores float32, and the float32 nearest a decimal
    bound can fall just outside it (3.14 -> 3.1400001, 1e-6 -> 9.9999999e-7),
    which the library refuses; so take the float32 just inside."""
    a, b = _f32(lo), _f32(hi)
    if a < lo:
        a = _f32_next(a, True)
    if b > hi:
        b = _f32_next(b, False)
    return {"min": a, "max": b}


_TIME = " Render time grows roughly as 1 / step"

# UI text of enum items: {C identifier: (label, description[, icon])}; the
# identifiers, their order and the default are the C table's (props_material.c).
MATERIAL_TYPES = [  # also the items of the add-material operator and the type buttons (ui)
    ("NORMAL", "Surface", "Shaded surface (BI Normal material)", "MATERIAL", 0),
    ("HALO", "Halo", "Each vertex is a glowing halo sprite", "LIGHT_POINT", 1),
    ("CLOUD", "Cloud", "The closed mesh bounds a participating medium whose density comes "
     "from the texture stack's alpha (thesis chapter 6)", "OUTLINER_DATA_VOLUME", 2),
]
DIFFUSE_SHADERS = {"LAMBERT": ("Lambert", ""), "OREN_NAYAR": ("Oren-Nayar", ""),
                   "TOON": ("Toon", ""), "MINNAERT": ("Minnaert", ""),
                   "FRESNEL": ("Fresnel", "")}
SPECULAR_SHADERS = {"COOKTORR": ("CookTorr", ""), "PHONG": ("Phong", ""),
                    "BLINN": ("Blinn", ""), "TOON": ("Toon", ""),
                    "WARDISO": ("WardIso", "")}
PHASES = {"ISOTROPIC": ("Isotropic", "Scatters equally in all directions"),
          "RAYLEIGH": ("Rayleigh", "Small particles (clear sky)"),
          "HENYEY_GREENSTEIN": ("Henyey-Greenstein", "Forward/back scattering by Asymmetry"),
          "SCHLICK": ("Schlick", "Fast approximation of Henyey-Greenstein")}
SCATTERINGS = {
    "SINGLE": ("Single", "Light scattered once, as in the thesis: thick clouds look grey. "
               "The fastest"),
    "OCTAVES": ("Multiple (Octaves)", "Multiple scattering approximated by octaves of single "
                "scattering through an ever thinner shadow (Wrenninge et al., Oz 2013): the soft "
                "glow of thick clouds. Each octave costs one cheap term per lamp and sample; "
                "shadows are traced once"),
    "PATHS": ("Multiple (Paths)", "Physically based multiple scattering: random walks from the "
              "nodes of a radiance grid built with the light cache (needs Light Cache), light "
              "spreading around and through the cloud, energy conserving. Costs build time "
              "(MS Resolution^3 x Walks in the render settings), then one grid lookup per "
              "sample")}


def _tag_owner(self, _context):
    """A property's update: tag its datablock, so that the depsgraph reports
    the change (to the viewport's view_update and the preview ball; an ID
    property alone tags only a transform and geometry the material has not)."""
    self.id_data.update_tag()


class _CField:
    """A property whose kind, default, range and enum items come from the C
    library's field table (capi.field_info), with the UI text C has none of:
    `labels` {identifier: (label, description[, icon])} for enum items, and
    bpy keyword arguments (name, description, soft ranges, unit...).
    `exact` False: the float range is the float32 just inside C's (within()),
    as these properties always had; True: C's bounds as given."""

    def __init__(self, dtype, field, labels=None, exact=True, **ui):
        self.dtype, self.field, self.labels, self.exact, self.ui = dtype, field, labels, exact, ui

    def build(self, L):
        info = capi.field_info(L, self.dtype, self.field)
        kind, ui = info["kind"], dict(self.ui, update=_tag_owner)
        labels = self.labels or {}
        if isinstance(labels, list):  # (identifier, label, description, icon, number) items
            labels = {t[0]: t[1:4] for t in labels}
        lo, hi = info["min"], info["max"]
        if kind == "enum":
            items = []
            for k, ident in enumerate(info["items"]):
                text = labels.get(ident, (ident.replace("_", " ").title(), ""))
                items.append((ident, text[0], text[1], *text[2:], k) if len(text) > 2
                             else (ident, text[0], text[1]))
            return EnumProperty(items=items, default=info["items"][int(info["default"])], **ui)
        if kind == "bool":
            return BoolProperty(default=bool(info["default"]), **ui)
        if kind == "int":
            return IntProperty(default=int(info["default"]), min=int(lo), max=int(hi), **ui)
        if kind in ("float", "vec3", "color"):
            if not self.exact:
                ui.update(within(-BIG if lo is None else lo, BIG if hi is None else hi))
            else:
                ui.update({k: v for k, v in (("min", lo), ("max", hi)) if v is not None})
            if kind == "float":
                return FloatProperty(default=info["default"], **ui)
            return FloatVectorProperty(size=3, default=info["default"], **ui)
        raise TypeError(f"{self.field}: C kind {kind} has no property builder")


# Map To: C's map_* fields are ints (1 on, 0 off, -1 negative: the scene file
# and the setters take numbers); the add-on shows them as BI's buttons, an
# enum of these identifiers, MAP_VALUES (export.py) turning them back into the ints.
MAP_VALUES = {"OFF": 0, "ON": 1, "NEGATIVE": -1}
MAP_ITEMS = (("OFF", "Off", "Not mapped"), ("ON", "On", "Mapped"),
             ("NEGATIVE", "Neg", "Mapped inverted"))


class _CMap:
    """A slot's Map To enum, from the C int field `field`: its items are the
    values of the field's range (MAP_ITEMS order), its default the C default.
    `negative` False leaves out NEGATIVE although C takes -1: BI's Map To Col
    button had two states, so the add-on keeps Col on / off."""

    def __init__(self, field, name, negative=True):
        self.field, self.name, self.negative = field, name, negative

    def build(self, L):
        info = capi.field_info(L, capi.MTEX, self.field)
        if info["kind"] != "int":
            raise TypeError(f"{self.field}: C kind {info['kind']} is not a Map To int")
        items = [t for t in MAP_ITEMS if info["min"] <= MAP_VALUES[t[0]] <= info["max"]
                 and (self.negative or t[0] != "NEGATIVE")]
        default = next(t[0] for t in MAP_ITEMS if MAP_VALUES[t[0]] == int(info["default"]))
        return EnumProperty(name=self.name, items=items, default=default, update=_tag_owner,
                            description=f"Map the texture to {self.name}")


def _c(field, **kw):
    return _CField(capi.MATERIAL, field, **kw)


def _m(field, **kw):
    return _CField(capi.MTEX, field, **kw)


TEXCO = [("ORCO", "Orco", "Original coordinates in the mesh's texture space (-1..1)"),
         ("GLOBAL", "Glob", "World coordinates in Blender units"),
         ("OBJECT", "Object", "Coordinates in the space of another object"),
         ("UV", "UV", "UV map (surfaces only)"),
         ("NORMAL", "Nor", "Normal (surfaces only)"),
         ("WINDOW", "Win", "Screen coordinates (surfaces only)")]
PROJ = {"NONE": ("", "")}  # the mapping_* items; X, Y, Z are labelled as named
# Texture coordinates the thesis supports on Cloud materials (appendix 3).
CLOUD_TEXCO = {"ORCO", "GLOBAL", "OBJECT"}
MAP_CHANNELS = ("color", "alpha", "emit", "ref", "spec", "hard", "amb", "normal")


class BIClouds_TextureSlot(PropertyGroup):
    """Every property but the two datablock pointers (Blender's own Texture
    and Object; C names them by string) is the C MTex table's field of its name."""
    texture: PointerProperty(name="Texture", type=bpy.types.Texture, update=_tag_owner,
                             description="Texture of the slot (bpy.data.textures)")
    use: _m("use", name="Use", description="Slot enabled")
    texture_coords: _m("texture_coords", labels=TEXCO, name="Coordinates")
    object: PointerProperty(name="Object", type=bpy.types.Object, update=_tag_owner,
                            description="Object whose space gives the coordinates")
    offset: _m("offset", name="Offset", subtype='XYZ',
               description="ofs: added to the coordinates before size")
    scale: _m("scale", name="Size", subtype='XYZ', description="size: multiplies the coordinates")
    mapping_x: _m("mapping_x", labels=PROJ, name="X")
    mapping_y: _m("mapping_y", labels=PROJ, name="Y")
    mapping_z: _m("mapping_z", labels=PROJ, name="Z")
    blend_type: _m("blend_type", name="Blend")
    map_color: _CMap("map_color", "Col", negative=False)
    map_alpha: _CMap("map_alpha", "Alpha")
    map_emit: _CMap("map_emit", "Emit")
    map_ref: _CMap("map_ref", "Ref")
    map_spec: _CMap("map_spec", "Spec")
    map_hard: _CMap("map_hard", "Hard")
    map_amb: _CMap("map_amb", "Amb")
    map_normal: _CMap("map_normal", "Nor")
    color: _m("color", name="Color", subtype='COLOR',
              description="Colour blended by intensity textures")
    default_value: _m("default_value", name="DVar", description="Value blended into scalar channels")
    color_factor: _m("color_factor", exact=False, name="Col", soft_min=0, soft_max=1)
    alpha_factor: _m("alpha_factor", exact=False, name="Alpha", soft_min=0, soft_max=1)
    emit_factor: _m("emit_factor", exact=False, name="Emit", soft_min=0, soft_max=1)
    ref_factor: _m("ref_factor", exact=False, name="Ref", soft_min=0, soft_max=1)
    spec_factor: _m("spec_factor", exact=False, name="Spec", soft_min=0, soft_max=1)
    hard_factor: _m("hard_factor", exact=False, name="Hard", soft_min=0, soft_max=1)
    amb_factor: _m("amb_factor", exact=False, name="Amb", soft_min=0, soft_max=1)
    normal_factor: _m("normal_factor", exact=False, name="Nor", soft_min=0, soft_max=1)
    invert: _m("invert", name="Neg", description="Use 1 - texture")
    use_rgb_to_intensity: _m("use_rgb_to_intensity", name="No RGB",
                             description="Use a colour texture as intensity")
    use_stencil: _m("use_stencil", name="Stencil",
                    description="Mask the slots below by this one's intensity")


class BIClouds_MaterialSettings(PropertyGroup):
    """Every property but the slots is the C material table's field of its name."""
    texture_slots: CollectionProperty(type=BIClouds_TextureSlot)
    active_texture_index: IntProperty(name="Active Slot", default=0, min=0)
    type: _c("type", labels=MATERIAL_TYPES, name="Type", description="BI material type")
    diffuse_shader: _c("diffuse_shader", labels=DIFFUSE_SHADERS, name="Diffuse Shader")
    specular_shader: _c("specular_shader", labels=SPECULAR_SHADERS, name="Specular Shader")
    ref: _c("ref", name="Ref", description="Diffuse reflectivity")
    spec: _c("spec", name="Spec", description="Specular intensity")
    hard: _c("hard", name="Hard", description="Specular hardness")
    alpha: _c("alpha", name="Alpha",
              description="Opacity (surfaces: needs ZTransp). Cloud: the density "
              "factor the Alpha textures blend into (0: the textures alone give "
              "the density; at 1 an Alpha texture changes nothing)")
    emit: _c("emit", exact=False, name="Emit", soft_max=2,
             description="Light emitted by the surface")
    amb: _c("amb", name="Amb", description="How much world ambient light the material receives")
    roughness: _c("roughness", exact=False, name="Rough", description="Oren-Nayar roughness")
    diffuse_toon_size: _c("diffuse_toon_size", exact=False, name="Size")
    diffuse_toon_smooth: _c("diffuse_toon_smooth", name="Smooth")
    darkness: _c("darkness", name="Dark", description="Minnaert darkness")
    diffuse_fresnel: _c("diffuse_fresnel", name="Fresnel")
    diffuse_fresnel_factor: _c("diffuse_fresnel_factor", name="Factor")
    specular_ior: _c("specular_ior", name="IOR", description="Blinn index of refraction")
    specular_toon_size: _c("specular_toon_size", name="Size")
    specular_toon_smooth: _c("specular_toon_smooth", name="Smooth")
    specular_slope: _c("specular_slope", exact=False, name="rms", description="WardIso rms slope")
    shadeless: _c("shadeless", name="Shadeless", description="No lighting: the colour as is")
    ztransp: _c("ztransp", name="ZTransp", description="Alpha transparency through face lists")
    traceable: _c("traceable", name="Traceable", description="Seen by shadow rays")
    receive_shadow: _c("receive_shadow", name="Shadow", description="Receives shadows")
    transparent_shadow: _c("transparent_shadow", name="TraShadow",
                           description="Receives coloured transparent shadows")
    only_shadow: _c("only_shadow", name="OnlyShadow",
                    description="Renders only the shadow it receives")
    cast_shadow: _c("cast_shadow", name="Cast Shadow", description="Casts shadows")
    halo_size: _c("halo_size", name="HaloSize", unit='LENGTH',
                  description="Halo radius in Blender units")
    halo_hard: _c("halo_hard", name="Hard", description="Halo hardness")
    halo_add: _c("halo_add", name="Add", description="Additive blending of the halo")
    # Cloud (thesis appendix 3)
    density: _c(
        "density", exact=False, name="Density", soft_max=50,
        description="Extinction per Blender unit where the texture alpha is 1: higher is "
        "more opaque. Costs no time by itself")
    samp_step: _c(
        "samp_step", exact=False, name="SampStep", soft_min=0.001, soft_max=1, precision=4,
        unit='LENGTH',
        description="Ray-march step along camera rays, in Blender units: smaller is "
        "more accurate; halving it doubles the cloud's render time")
    shad_density: _c(
        "shad_density", exact=False, name="ShadDensity", soft_max=50,
        description="Extinction per Blender unit on shadow rays (how dark the cloud's "
        "shadows are, on itself and on other objects)")
    shad_step: _c(
        "shad_step", exact=False, name="ShadStep", soft_min=0.001, soft_max=1, precision=4,
        unit='LENGTH',
        description="Ray-march step along shadow rays, in Blender units: halving it "
        "doubles the shadow time (usually most of a cloud render)")
    phase: _c("phase", labels=PHASES, name="Phase",
              description="Phase function (normalised to mean 1)")
    asymmetry: _c("asymmetry", exact=False, name="Asymmetry",
                  description="Phase asymmetry g: > 0 scatters forward "
                  "(bright towards the light), < 0 backward")
    emission: _c("emission", exact=False, name="Emission", soft_max=10,
                 description="Factor of the cloud's Emit texture channel (fire)")
    jitter: _c("jitter", name="Jitter",
               description="Per-pixel random march offset: noise instead of banding, same time")
    depth_cutoff: _c("depth_cutoff", name="Depth Cutoff",
                     description="Stop marching once the transmittance falls "
                     "below this: saves time in dense clouds (0: never)")
    # the C voxel datablock's "grid" of a Volume object using this material
    volume_grid: StringProperty(
        name="Volume Grid", default="density",
        description="Volume objects with this Cloud material: the name of the OpenVDB grid "
        "whose values start the density (Alpha) before the texture slots")

    # multiple scattering (cloud_ms.h)
    scattering: _c("scattering", labels=SCATTERINGS, name="Scattering",
                   description="How often light scatters in the cloud")
    ms_octaves: _c("ms_octaves", name="Octaves",
                   description="Terms of the octave sum, the first being single scattering; "
                   "each adds b^i of the light for one exponential and one phase value per "
                   "lamp and sample (shadows are not traced again)")
    ms_attenuation: _c("ms_attenuation", name="Attenuation",
                       description="a: octave i sees the shadow's extinction times a^i; lower "
                       "lets the light reach the cloud's core (keep Contribution <= Attenuation)")
    ms_contribution: _c("ms_contribution", name="Contribution",
                        description="b: octave i adds b^i of the single-scattering light; "
                        "higher is brighter (keep Contribution <= Attenuation, so that no "
                        "octave scatters more than lights it)")
    ms_eccentricity: _c("ms_eccentricity", name="Eccentricity",
                        description="c: octave i scatters with phase asymmetry c^i g; lower "
                        "makes the multiply scattered light more isotropic")


# Voxel Data (issue 19): the source grids of a smoke domain (Blender's
# FluidDomainSettings.<name>_grid), the file formats (C's file_format items,
# NONE being "a domain object's grid": the add-on copies it in).
DOMAIN_GRIDS = [("DENSITY", "Density", "Smoke density"),
                ("FLAME", "Flame", "Fire: the flame's reaction coordinate, 0..1"),
                ("HEAT", "Heat", "Heat (temperature above the ambient)"),
                ("TEMPERATURE", "Temperature", "Temperature"),
                ("COLOR", "Color", "Smoke colour (RGB)")]
VOXEL_FORMATS = {"NONE": ("Smoke", "The baked grid of a fluid domain object, current frame"),
                 "BLENDER_VOXEL": ("Blender Voxel", ".bvox file (BI's binary format)"),
                 "RAW_8BIT": ("8 bit RAW", "Raw bytes, x fastest, of the given resolution"),
                 "OPENVDB": ("OpenVDB", "A float or vector grid of a .vdb file, by name"),
                 "IMAGE_SEQUENCE": ("Image Sequence", "Voxels from a sequence of image "
                                    "slices stacked along Z (each pixel's mean of R, G, B)")}
VOXEL_INTERPOLATIONS = {"NEREASTNEIGHBOR": ("Nearest Neighbor", "No interpolation"),
                        "TRILINEAR": ("Linear", "Trilinear"),
                        "QUADRATIC": ("Quadratic", "Quadratic B-spline"),
                        "TRICUBIC_CATMULL": ("Cubic Catmull-Rom", "Sharper, may overshoot"),
                        "TRICUBIC_BSPLINE": ("Cubic B-Spline", "Smoothest")}


def _t(field, **kw):
    return _CField(capi.TEXTURE, field, **kw)


def _v(field, **kw):
    return _CField(capi.VOXEL, field, **kw)


class BIClouds_TextureSettings(PropertyGroup):
    """BI's Voxel Data texture, which Blender 3.4 lacks: on, the texture is
    exported as C's VOXEL_DATA type (its Blender type ignored) reading a voxel
    datablock made from these settings.  interpolation and voxel_extension are
    (and voxel_intensity) the C texture table's fields; file_format and
    resolution the C voxel table's; the domain pointer and grid, the file path,
    the grid name, the still frame and the image sequence's slices are the
    add-on's (C takes the grid's values, strings and frame: the scene's current
    frame, or the still frame)."""
    use_voxel_data: BoolProperty(
        name="Voxel Data", default=False, update=_tag_owner,
        description="Make this a Voxel Data texture: values from a smoke simulation's "
        "grid or a voxel file, over the texture coordinates -1..1 (Orco of the domain)")
    file_format: _v("file_format", labels=VOXEL_FORMATS, name="Source",
                    description="Where the voxels come from")
    domain_object: PointerProperty(
        name="Domain", type=bpy.types.Object, update=_tag_owner,
        description="Fluid domain object (baked) whose grid of the current frame is read")
    domain_grid: EnumProperty(name="Grid", items=DOMAIN_GRIDS, default="DENSITY",
                              update=_tag_owner, description="Which grid of the fluid domain")
    filepath: StringProperty(name="File", subtype="FILE_PATH", update=_tag_owner,
                             description="The voxel file (.bvox, raw, .vdb)")
    grid: StringProperty(name="Grid Name", default="density", update=_tag_owner,
                         description="OpenVDB: the name of the grid read")
    resolution: _v("resolution", name="Resolution",
                   description="8 bit RAW: voxels along X, Y, Z")
    use_still_frame: BoolProperty(
        name="Still Frame Only", default=False, update=_tag_owner,
        description="Blender Voxel: always read the Still Frame of the file, not the scene's "
        "current frame (BI's Still Frame Only)")
    still_frame: IntProperty(name="Still Frame", default=1, min=1, max=1048575,
                             update=_tag_owner, description="Blender Voxel: the frame read "
                             "when Still Frame Only is on (1 = the file's first)")
    image: PointerProperty(name="Image", type=bpy.types.Image, update=_tag_owner,
                           description="Image Sequence: any image of the sequence (the "
                           "number in its file name is the frame)")
    slice_start: IntProperty(name="Start Frame", default=1, min=0, max=1048575,
                             update=_tag_owner,
                             description="Image Sequence: the frame number of the bottom slice")
    slices: IntProperty(name="Slices", default=1, min=1, max=4096, update=_tag_owner,
                        description="Image Sequence: how many images are stacked along Z")
    interpolation: _t("interpolation", labels=VOXEL_INTERPOLATIONS, name="Interpolation")
    voxel_extension: _t("voxel_extension", name="Extension",
                        description="Outside the grid: extend its edge, clip to 0, repeat")
    voxel_intensity: _t("voxel_intensity", exact=False, name="Intensity",
                        description="The grid's values are multiplied by it")


ENERGY_MODES = [
    ("WATTS", "Blender Watts", "Blender's Power in W (Sun: Strength in W/m^2), converted to BI's "
     "lamp energy as Blender 2.80 converted BI lamps: W / 100, a Sun's strength as is"),
    ("BI", "BI Energy", "BI's own dimensionless lamp energy (BI Energy), as in BI scenes")]
SAMPLE_METHODS = {"CONSTANT_QMC": ("Constant QMC", "Hammersley samples, all rays cast"),
                  "ADAPTIVE_QMC": ("Adaptive QMC", "Halton samples, stops early where the "
                                   "point is clearly lit or shadowed"),
                  "CONSTANT_JITTERED": ("Constant Jittered", "Area lamps only")}


def _l(field, **kw):
    return _CField(capi.LAMP, field, **kw)


class BIClouds_LightSettings(PropertyGroup):
    """The C lamp table's fields Blender's Light lacks, by the field's name;
    energy_mode and use_hemi are the add-on's own (export.py): Blender's
    Watts and its missing Hemi type are Blender-side, C has BI's energy and a
    HEMI lamp type."""
    energy_mode: EnumProperty(name="Energy", items=ENERGY_MODES, default="WATTS",
                              update=_tag_owner,
                              description="Where the lamp's BI energy comes from")
    # the C field "energy" in BI Energy mode (its name kept: Light.energy is Blender's Watts)
    bi_energy: _l("energy", exact=False, name="BI Energy", soft_max=10,
                  description="BI lamp energy (1: BI's default lamp, 100 W)")
    use_sphere: _l("use_sphere", name="Sphere", description="Light ends at the falloff distance")
    use_negative: _l("use_negative", name="Negative", description="The lamp removes light")
    no_diffuse: _l("no_diffuse", name="No Diffuse")
    no_specular: _l("no_specular", name="No Specular")
    use_hemi: BoolProperty(name="Hemi", default=False, update=_tag_owner,
                           description="Sun lights only: render as a BI Hemi lamp")
    shadow_ray_samples: _l(
        "shadow_ray_samples", name="Samples",
        description="Shadow samples N (N x N rays per shading point): smoother soft "
        "shadows; time grows with N squared")
    shadow_ray_samples_y: _l("shadow_ray_samples_y", name="Samples Y",
                             description="Rectangular area lamps: samples along Y")
    shadow_ray_sample_method: _l("shadow_ray_sample_method", labels=SAMPLE_METHODS,
                                 name="Method")
    shadow_adaptive_threshold: _l(
        "shadow_adaptive_threshold", name="Threshold", precision=4,
        description="Adaptive QMC: stop when the lit fraction is this close to 0 or 1 "
        "(higher is faster and noisier)")


def _w(field, **kw):
    return _CField(capi.WORLD, field, **kw)


class BIClouds_WorldSettings(PropertyGroup):
    """The C world table's fields Blender's World lacks, by the field's name."""
    zenith: _w("zenith", name="Zenith", subtype='COLOR')
    ambient: _w("ambient", name="Ambient", subtype='COLOR',
                description="Ambient light colour (times material Amb)")
    sky_blend: _w("sky_blend", name="Blend", description="Blend horizon to zenith")
    sky_real: _w("sky_real", name="Real", description="Real horizon: blend by elevation")
    sky_paper: _w("sky_paper", name="Paper", description="Paper sky: blend over the image")


# OSA: BI's two controls, a toggle and the sample count, for the one C field
# "osa" (0 off, else the count): the counts are the ones the library accepts
# (scene_validate: 5, 8, 11, 16), the add-on's own default count BI's 8.
OSA_ITEMS = [(str(n), str(n), f"{n} samples per pixel") for n in (5, 8, 11, 16)]
FILTERS = [("BOX", "Box", ""), ("TENT", "Tent", ""), ("QUAD", "Quad", ""),
           ("CUBIC", "Cubic", ""), ("GAUSS", "Gauss", ""), ("CATROM", "CatRom", ""),
           ("MITCH", "Mitch", "")]
ALPHA_MODES = {"SKY": ("Sky", "The sky under the image, alpha 1"),
               "PREMUL": ("Premul", "Transparent sky, premultiplied colour"),
               "KEY": ("Key", "Transparent sky, colour divided by alpha")}


def _s(field, **kw):
    return _CField(capi.SETTINGS, field, **kw)


class BIClouds_SceneSettings(PropertyGroup):
    """The C render settings' fields Blender's scene lacks, by the field's name
    (but use_osa / osa_samples, above)."""
    use_osa: BoolProperty(name="OSA", default=False, update=_tag_owner,
                          description="Oversampling (anti-aliasing): time grows with "
                          "the samples")
    osa_samples: EnumProperty(name="OSA Samples", items=OSA_ITEMS, default="8",
                              update=_tag_owner)
    filter: _s("filter", labels=FILTERS, name="Filter",
               description="Reconstruction filter of the OSA samples")
    filter_size: _s("filter_size", name="Filter Size", description="Filter width in pixels")
    tile_x: _s("tile_x", name="Tile X",
               description="Tile width in pixels (the image does not depend on it)")
    tile_y: _s("tile_y", name="Tile Y")
    alpha_mode: _s("alpha_mode", labels=ALPHA_MODES, name="Alpha")
    use_shadows: _s("use_shadows", name="Shadows")
    use_raytrace: _s("use_raytrace", name="Ray", description="Ray tracing (ray shadows)")
    use_clouds: _s("use_clouds", name="Clouds", description="Render Cloud materials")
    use_halo: _s("use_halo", name="Halo", description="Render Halo materials")
    use_empty_skip: _s(
        "use_empty_skip", name="Skip Empty",
        description="Skip cloud samples where the textures provably give no density: "
        "the image does not change, only the time does")
    use_light_cache: _s(
        "use_light_cache", name="Light Cache",
        description="Cloud samples read lamp shadows from a world-space grid built once per "
        "frame instead of marching shadow rays: much faster, slightly blurred shadows. "
        "Reused over the frames of an animation when only the camera or world moves")
    light_cache_resolution: _s(
        "light_cache_resolution", name="Resolution",
        description="Light cache resolution: about this many nodes cubed over the clouds' "
        "box, whatever its shape; memory and build time grow with its cube")
    ms_resolution: _s(
        "ms_resolution", name="MS Resolution",
        description="Multiple scattering (Paths): resolution of the radiance grid, about this "
        "many nodes cubed over the clouds' box; build time grows with its cube. Finer keeps the "
        "glow's falloff at the cloud's edge (cells of about a mean free path)")
    ms_walks: _s(
        "ms_walks", name="Walks",
        description="Multiple scattering (Paths): random walks per radiance node; noise falls as "
        "1 / sqrt(walks), build time grows with them")
    ms_order: _s(
        "ms_order", name="SH Order",
        description="Multiple scattering (Paths): spherical-harmonics order of each node's "
        "radiance (1: 4 coefficients; 2-4: 9-25). 0: each node holds the camera's phase lobe "
        "itself, exact for strongly forward-scattering media (Henyey-Greenstein g 0.8); about "
        "twice the walk time, and the grid is rebuilt when the camera moves")
    light_cache_max_mb: _s(
        "light_cache_max_mb", exact=False, name="Max Memory (MiB)", soft_max=8192,
        description="Memory bound of the light cache: its grids and the memory its build works in "
        "(the resolution is lowered to fit)")
    voxel_max_mb: _s(
        "voxel_max_mb", exact=False, name="Voxel Memory (MiB)", soft_max=16384,
        description="Memory bound of each voxel grid (smoke, Volume objects, Voxel Data): "
        "a grid needing more is refused with an error naming it")


CLASSES = (BIClouds_TextureSlot, BIClouds_MaterialSettings, BIClouds_TextureSettings,
           BIClouds_LightSettings, BIClouds_WorldSettings, BIClouds_SceneSettings)


def _resolve_c_fields():
    """Turn every _CField annotation into its bpy property, from the loaded
    library's field table.  Without a library (not built, BI_CLOUDS_LIB wrong)
    those properties are left out, with a message: the engine reports the
    missing library at render time, and values saved in .blend files stay in
    the files until a library is there again."""
    try:
        L = capi.lib(("scene", "fields"))
    except capi.LibraryError as e:
        L = None
        print(f"BI Clouds: properties from the library's field table unavailable: {e}")
    for c in CLASSES:
        ann = c.__dict__.get("__annotations__", {})
        for k, v in list(ann.items()):
            if isinstance(v, (_CField, _CMap)):
                if L is None:
                    del ann[k]
                    continue
                try:
                    ann[k] = v.build(L)
                except KeyError:  # a library older than the add-on (e.g. without voxels)
                    print(f"BI Clouds: {c.__name__}.{k}: the library has no field "
                          f"'{v.field}': property left out")
                    del ann[k]


def register():
    _resolve_c_fields()
    for c in CLASSES:
        bpy.utils.register_class(c)
    bpy.types.Material.bi_clouds = PointerProperty(type=BIClouds_MaterialSettings)
    bpy.types.Light.bi_clouds = PointerProperty(type=BIClouds_LightSettings)
    bpy.types.Texture.bi_clouds = PointerProperty(type=BIClouds_TextureSettings)
    bpy.types.World.bi_clouds = PointerProperty(type=BIClouds_WorldSettings)
    bpy.types.Scene.bi_clouds = PointerProperty(type=BIClouds_SceneSettings)


def unregister():
    for t, a in ((bpy.types.Material, "bi_clouds"), (bpy.types.Light, "bi_clouds"),
                 (bpy.types.Texture, "bi_clouds"), (bpy.types.World, "bi_clouds"),
                 (bpy.types.Scene, "bi_clouds")):
        delattr(t, a)
    for c in reversed(CLASSES):
        bpy.utils.unregister_class(c)
