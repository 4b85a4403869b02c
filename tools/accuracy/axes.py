# SPDX-License-Identifier: GPL-2.0-or-later
"""The swept settings, one row of AXES per axis, and the converged reference.

An axis sets one or more fields of the datablocks it selects in a scene dict
(scene-file format, docs/scene_format.md).  A "scale" axis multiplies each
selected datablock's own value by a factor (the sweep value), so a scene with
several clouds of different steps keeps their ratios; otherwise the value is
set as is.  `finest` is the axis's converged value: the reference render has
every applicable axis at its finest at once.

To add an axis (e.g. the light cache of issue 8) append an Axis to AXES: the
sweep, the tables, the plot, the reference and its cache key follow.
"""

import copy
import math
from dataclasses import dataclass, replace
from typing import Callable, Optional, Sequence, Tuple, Union

# Reference settings.  Chosen so that each is at (or beyond) the finest value a
# user would pick, and documented in docs/accuracy_cost.md.
REF_STEP_FACTOR = 1.0 / 8.0   # samp_step, shad_step divided by 8: for a first-order
                              # march the step error drops 8x below the scene's own
REF_OSA = 16                  # the largest OSA level (BI's 16 sample pattern)
REF_SHADOW_SAMPLES = 16       # Blender's upper limit of ray shadow samples (256 rays)
REF_SAMPLE_METHOD = "CONSTANT_QMC"  # Adaptive QMC stops early (biased by its threshold)
REF_JITTER = True             # jittered marches average out over the OSA samples,
                              # unjittered ones leave stripes at the step
REF_DEPTH_CUTOFF = 0.0        # never stop a march early

# Step factors of the sweep: up to 8x coarser than the scene and down to the
# reference's 1/8, in halvings so the log-log fit has evenly spaced points.
STEP_FACTORS = (8.0, 4.0, 2.0, 1.0, 0.5, 0.25, 0.125)
STEP_FACTORS_QUICK = (4.0, 1.0, 0.25, 0.125)


def _used_materials(scene):
    names = set()
    for ob in scene.get("objects", []):
        if ob.get("visible", True):
            names.update(m for m in ob.get("materials", []) if m)
    return names


def cloud_materials(scene):
    """Cloud materials that some visible object uses, when clouds are on."""
    if not scene.get("settings", {}).get("use_clouds", True):
        return []
    used = _used_materials(scene)
    return [m for m in scene.get("materials", [])
            if m.get("type") == "CLOUD" and m["name"] in used]


def soft_shadow_lamps(scene):
    """Lamps casting ray shadows whose samples matter (lamp.c: a soft size,
    or an area lamp of some size; Hemi lamps cast no shadows)."""
    st = scene.get("settings", {})
    if not (st.get("use_shadows", True) and st.get("use_raytrace", True)):
        return []
    out = []
    for la in scene.get("lamps", []):
        if not la.get("use_shadow") or la.get("type") == "HEMI" or la.get("energy", 1) == 0:
            continue
        if la.get("type") == "AREA":
            soft = la.get("size", 1) > 0 or la.get("size_y", 1) > 0
        else:
            soft = la.get("shadow_soft_size", 3) > 0
        if soft:
            out.append(la)
    return out


def shadow_lamps(scene):
    """Lamps casting ray shadows (sharp or soft), when shadows are on."""
    st = scene.get("settings", {})
    if not (st.get("use_shadows", True) and st.get("use_raytrace", True)):
        return []
    return [la for la in scene.get("lamps", [])
            if la.get("use_shadow") and la.get("type") != "HEMI" and la.get("energy", 1) != 0]


def adaptive_lamps(scene):
    return [la for la in soft_shadow_lamps(scene)
            if la.get("shadow_ray_sample_method", "ADAPTIVE_QMC") == "ADAPTIVE_QMC"]


def settings_block(scene):
    return [scene.setdefault("settings", {})]


def _samples_y(lamp, n):
    """Rectangular area lamps take their samples along Y separately (lamp.c);
    elsewhere shadow_ray_samples_y is unused and left as it is."""
    if lamp.get("type") == "AREA" and lamp.get("shape") == "RECTANGLE":
        lamp["shadow_ray_samples_y"] = n


def cloud_settings(scene):
    """The render settings, when a cloud is rendered (settings of Cloud work)."""
    return settings_block(scene) if cloud_materials(scene) else []


def octave_materials(scene):
    """The Cloud materials with multiple scattering by octaves (cloud_ms.h):
    a scene of single scattering has none, so its reference is unchanged."""
    return [m for m in cloud_materials(scene) if m.get("scattering") == "OCTAVES"]


MS_OCTAVES_MAX = 16  # MA_MS_OCTAVES_MAX (material_types.h): the octave sum's converged value


LIGHT_CACHE_OFF = "off"  # shadow rays marched at every cloud sample: the exact one


def _cache_get(st):
    return st["light_cache_resolution"] if st["use_light_cache"] else LIGHT_CACHE_OFF


def _cache_put(st, v):
    st["use_light_cache"] = v != LIGHT_CACHE_OFF
    if v != LIGHT_CACHE_OFF:
        st["light_cache_resolution"] = v


def _cache_parse(text):
    return LIGHT_CACHE_OFF if text == LIGHT_CACHE_OFF else int(text)


def _cache_order(v):
    """Coarse to fine: resolutions upward, then no cache (direct marching)."""
    return math.inf if v == LIGHT_CACHE_OFF else v


def _methods(blocks):
    """Constant Jittered differs from Constant QMC only on area lamps (lamp.c)."""
    m = ["CONSTANT_QMC", "ADAPTIVE_QMC"]
    if any(b.get("type") == "AREA" for b in blocks):
        m.append("CONSTANT_JITTERED")
    return tuple(m)


Values = Union[Sequence, Callable[[list], Sequence]]

FLOAT32_REL = 1e-6  # float32 keeps 7 digits: values this close are one value


def _same(a, b):
    if isinstance(a, bool) or isinstance(b, bool) or not isinstance(a, (int, float)) \
            or not isinstance(b, (int, float)):
        return a == b
    return abs(a - b) <= FLOAT32_REL * max(1.0, abs(a), abs(b))

FINER_SMALLER, UNORDERED, FINER_LARGER = -1, 0, 1


@dataclass(frozen=True)
class Axis:
    name: str                       # --axes name, table label
    doc: str
    select: Callable[[dict], list]  # the datablocks the axis sets (empty: not applicable)
    fields: Tuple[str, ...]         # fields set together (all to the same value)
    values: Values                  # sweep values (or a function of the selected blocks)
    quick_values: Values            # --quick sweep values
    finest: object                  # converged value (in the reference render)
    finer: object = UNORDERED       # which way is more accurate: FINER_SMALLER / _LARGER,
                                    # or a key function growing toward the finer values
    scale: bool = False             # values are factors on each block's own value
    fit_order: bool = False         # fit error ~ C * step^p (steps only)
    default: bool = True            # swept when --axes is not given
    also: Optional[Callable[[dict, object], None]] = None  # sets dependent fields of a block
    get: Optional[Callable[[dict], object]] = None        # a block's value (default: fields[0])
    put: Optional[Callable[[dict, object], None]] = None  # sets a block (default: every field)
    convert: Optional[Callable[[str], object]] = None     # --ref text to a value

    def sweep_values(self, scene, quick=False):
        """Values swept on `scene`: the table's, the scene's own values and the
        finest; ordered from coarse to fine, none beyond the finest."""
        v = self.quick_values if quick else self.values
        v = list(v(self.select(scene)) if callable(v) else v)
        if not self.scale:
            own = self.own_values(scene)
            # a table value the scene already has (to float32 precision: the
            # library stores floats) is the scene's own point, in its place
            v = [next((o for o in own if _same(x, o)), x) for x in v]
            v += [o for o in own if o not in v]
        if self.finest not in v:
            v.append(self.finest)
        if self.finer == UNORDERED:
            return v
        if callable(self.finer):
            key = self.finer
        else:
            key = (lambda x: -x) if self.finer == FINER_SMALLER else (lambda x: x)
        return sorted({x for x in v if key(x) <= key(self.finest)}, key=key)

    def own_values(self, scene):
        """The scene's own values of the first field, one per selected block
        (scenes are normalised by the library first, so every field is there)."""
        return [self.get(b) if self.get else b[self.fields[0]] for b in self.select(scene)]

    def apply(self, scene, value):
        """A copy of `scene` with the axis at `value`."""
        s = copy.deepcopy(scene)
        for b in self.select(s):
            if self.put:
                self.put(b, value)
                continue
            for f in self.fields:
                b[f] = b[f] * value if self.scale else value
            if self.also:
                self.also(b, b[self.fields[0]])
        return s

    def parse(self, text):
        """A value of this axis from the command line (`1/8` for a factor)."""
        if self.convert:
            return self.convert(text)
        kind = type(self.finest)
        if kind is bool:
            if text.lower() not in ("true", "false", "1", "0"):
                raise ValueError(f"{self.name}: true or false, not {text!r}")
            return text.lower() in ("true", "1")
        if kind in (int, float):
            num, _, den = text.partition("/")
            try:
                v = float(num) / float(den) if den else float(num)
            except (ValueError, ZeroDivisionError):
                raise ValueError(f"{self.name}: a number or a fraction, not {text!r}") from None
            if kind is int and v != int(v):
                raise ValueError(f"{self.name}: an integer, not {text!r}")
            return int(v) if kind is int else v
        return text

    def label(self, scene, value):
        """How a sweep value reads in the tables: factors with the step they give
        when every block has the same own value."""
        if not self.scale:
            if isinstance(value, bool):
                return str(value).lower()
            return f"{value:.6g}" if isinstance(value, float) else str(value)
        own = set(self.own_values(scene))
        frac = f"x{value:g}" if value >= 1 else f"x1/{1 / value:g}"
        if len(own) == 1:
            return f"{next(iter(own)) * value:.4g} ({frac})"
        return frac


AXES = (
    Axis("samp_step", "Cloud materials' ray-march step (SampStep)", cloud_materials,
         ("samp_step",), STEP_FACTORS, STEP_FACTORS_QUICK, REF_STEP_FACTOR, FINER_SMALLER,
         scale=True, fit_order=True),
    Axis("shad_step", "Cloud materials' shadow-ray march step (ShadStep)", cloud_materials,
         ("shad_step",), STEP_FACTORS, STEP_FACTORS_QUICK, REF_STEP_FACTOR, FINER_SMALLER,
         scale=True, fit_order=True),
    Axis("shadows", "ray shadows of the lamps that cast them (false: none)", shadow_lamps,
         ("use_shadow",), (False, True), (False, True), True),
    Axis("shadow_samples", "soft-shadow lamps' samples N (N*N rays)", soft_shadow_lamps,
         ("shadow_ray_samples",), (1, 2, 4, 8, 12, 16), (1, 4, 16), REF_SHADOW_SAMPLES,
         FINER_LARGER, also=_samples_y),
    Axis("sample_method", "soft-shadow lamps' sampling (QMC method)", soft_shadow_lamps,
         ("shadow_ray_sample_method",), _methods, _methods, REF_SAMPLE_METHOD),
    Axis("osa", "anti-aliasing samples per pixel (0 = off)", settings_block, ("osa",),
         (0, 5, 8, 11, 16), (0, 5, 16), REF_OSA, FINER_LARGER),
    Axis("jitter", "Cloud materials' per-pixel march offset", cloud_materials, ("jitter",),
         (False, True), (False, True), REF_JITTER),
    Axis("depth_cutoff", "Cloud materials' early stop at low transmittance", cloud_materials,
         ("depth_cutoff",), (0.1, 0.05, 0.01, 0.001, 0.0), (0.05, 0.0), REF_DEPTH_CUTOFF,
         FINER_SMALLER),
    Axis("light_cache", "light cache nodes along the clouds' longest axis (off: shadows "
         "marched per sample)", cloud_settings, ("use_light_cache", "light_cache_resolution"),
         (16, 32, 64, 128, 256, LIGHT_CACHE_OFF), (16, 64, LIGHT_CACHE_OFF), LIGHT_CACHE_OFF,
         _cache_order, get=_cache_get, put=_cache_put, convert=_cache_parse),
    Axis("ms_octaves", "octave-scattering Cloud materials' octaves (1: single scattering)",
         octave_materials, ("ms_octaves",), (1, 2, 4, 8, 12, MS_OCTAVES_MAX), (1, 4, MS_OCTAVES_MAX),
         MS_OCTAVES_MAX, FINER_LARGER, default=False),
    Axis("adaptive_threshold", "Adaptive QMC lamps' early-stop threshold", adaptive_lamps,
         ("shadow_adaptive_threshold",), (0.05, 0.01, 0.001, 0.0), (0.05, 0.0), 0.0,
         FINER_SMALLER, default=False),
)

BY_NAME = {a.name: a for a in AXES}


SCENE_REFERENCE = "scene"  # --ref token: every axis's reference is the scene's own value


def _axis_values(items, table, what, text):
    """[(axis name, parsed value)] of "axis=value" items, or ValueError naming
    the malformed text or the unknown axes."""
    pairs = [p.split("=", 1) for p in items]
    if any(len(p) != 2 for p in pairs):
        raise ValueError(f"{what} are axis=value pairs, not {text!r}")
    by = {a.name: a for a in table}
    unknown = [k.strip() for k, _ in pairs if k.strip() not in by]
    if unknown:
        raise ValueError(f"unknown axis {', '.join(unknown)}; axes: {', '.join(by)}")
    return [(k.strip(), by[k.strip()].parse(v.strip())) for k, v in pairs]


def with_reference(overrides, table=AXES, scene=None):
    """The table with some axes' finest values replaced: overrides is
    "axis=value,..." (e.g. "osa=8,samp_step=1/4", for scenes whose full
    reference is too slow) or a dict {axis: value}.  The token "scene" first
    sets every axis the scene uses to the scene's own value (x1 for factors),
    so that "scene,samp_step=1/2" sweeps toward a reference that differs
    from the scene in SampStep only."""
    if isinstance(overrides, str):
        items = [p.strip() for p in overrides.split(",") if p.strip()]
        if SCENE_REFERENCE in items:
            items.remove(SCENE_REFERENCE)
            if scene is not None:  # (None: only check the overrides)
                table = scene_reference(scene, table)
        overrides = dict(_axis_values(items, table, "reference overrides", overrides))
    return tuple(replace(a, finest=overrides[a.name]) if a.name in overrides else a
                 for a in table)


def apply_base(text, scene, table=AXES):
    """`scene` with some axes set first (`--base`): text is "axis=value,..."
    (e.g. "light_cache=64"); the sweep then runs around the changed scene, as
    if the scene had been saved with those values."""
    items = [p.strip() for p in text.split(",") if p.strip()]
    by = {a.name: a for a in table}
    for name, value in _axis_values(items, table, "base settings", text):
        if scene is not None:  # (None: only check the text)
            if not by[name].select(scene):
                raise ValueError(f"--base {name}: the scene has nothing it sets")
            scene = by[name].apply(scene, value)
    return scene


def scene_reference(scene, table=AXES):
    """The table with each axis's finest value at the scene's own (axes whose
    blocks disagree, e.g. two lamps of different samples, are left as they are)."""
    out = []
    for a in table:
        own = set(a.own_values(scene)) if a.select(scene) else set()
        if a.scale and own:
            a = replace(a, finest=1.0)
        elif len(own) == 1:
            a = replace(a, finest=next(iter(own)))
        out.append(a)
    return tuple(out)


def reference(scene, table=AXES):
    """`scene` with every applicable axis at its finest value (in table order:
    an axis may stop applying once an earlier one is set, e.g. the adaptive
    threshold once the lamps use Constant QMC), and [(axis, value label)]."""
    s, applied = scene, []
    for ax in table:
        if ax.select(s):
            applied.append((ax.name, ax.label(s, ax.finest)))
            s = ax.apply(s, ax.finest)
    return s, applied


def pick(names=None, table=AXES):
    """The axes named (comma list or sequence), or the default ones."""
    if names is None:
        return [a for a in table if a.default]
    if isinstance(names, str):
        names = [n.strip() for n in names.split(",") if n.strip()]
    by = {a.name: a for a in table}
    unknown = [n for n in names if n not in by]
    if unknown:
        raise ValueError(f"unknown axis {', '.join(unknown)}; axes: {', '.join(by)}")
    return [by[n] for n in names]
