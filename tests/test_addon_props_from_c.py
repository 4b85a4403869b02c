# SPDX-License-Identifier: GPL-2.0-or-later
"""Issue 18 item 3: the add-on's properties come from the C field tables.
Blender dumps the RNA of every BI Clouds property group
(tests/blender/addon_props_dump.py); each property's default, hard range and
enum items must be the C field's of its name (RE_scene_field_range / _item*),
read here from the library itself, not from the add-on.  The few properties
the add-on keeps as its own (Blender-side controls, pointers) are listed
below with the C facts they stand for, and checked against those.  And the
RNA's identifiers, defaults, ranges and items are those of the add-on before
its properties were built from the tables (tests/ref/addon_props_rna.json)."""
import json
import math
import os
import shutil
import struct
import sys

import pytest

import relib

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "blender"))
import addon_runner as R  # noqa: E402

pytestmark = [
    pytest.mark.skipif(shutil.which(R.BLENDER) is None, reason="blender not installed"),
    pytest.mark.skipif(not os.path.exists(R.LIB), reason="library not built"),
]

FLT_MAX = 3.4028234663852886e38
UNBOUNDED = 1e29  # the library's 1e30 "unbounded", and the add-on's float32 just inside it


def f32(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]


def ulp(x):
    return math.ulp(f32(x)) * (2 ** 29) if x else 1e-45  # float32 ulp from the double one


@pytest.fixture(scope="module")
def rna(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("props_dump")
    path = str(tmp / "rna.json")
    rc, out = R.script("addon_props_dump.py", tmp, path)
    assert "ADDON_TEST OK" in out, out[-3000:]
    with open(path) as f:
        return json.load(f)


@pytest.fixture(scope="module")
def c():
    return relib.capi()


def _groups(c):
    return {"BIClouds_MaterialSettings": c.MATERIAL, "BIClouds_TextureSlot": c.MTEX,
            "BIClouds_LightSettings": c.LAMP, "BIClouds_WorldSettings": c.WORLD,
            "BIClouds_SceneSettings": c.SETTINGS, "BIClouds_TextureSettings": c.TEXTURE}


# Properties that are not a C field of their own name, and why (checked in
# test_add_on_only_properties): {group: {property: C field it stands for, or None}}
ADDON_ONLY = {
    "BIClouds_MaterialSettings": {"texture_slots": None, "active_texture_index": None,
                                  "volume_grid": "grid"},  # a Volume object's voxels' grid
    "BIClouds_TextureSlot": {"texture": "texture", "object": "object"},  # pointers for C refs
    "BIClouds_LightSettings": {"energy_mode": None, "bi_energy": "energy", "use_hemi": "type"},
    "BIClouds_SceneSettings": {"use_osa": "osa", "osa_samples": "osa"},
    # Voxel Data (issue 19): the texture's type, and its voxel datablock's fields
    "BIClouds_TextureSettings": {"use_voxel_data": "type", "domain_object": None,
                                 "domain_grid": None, "filepath": "filepath", "grid": "grid",
                                 "file_format": "file_format", "resolution": "resolution",
                                 # the voxels' frame (the scene's, or the still frame), and
                                 # an image sequence's slices (read into the voxels)
                                 "use_still_frame": "frame", "still_frame": "frame",
                                 "image": None, "slice_start": None, "slices": None},
}
# ADDON_ONLY properties that are a field of the C voxel table under their own name.
VOXEL_FIELDS = ("file_format", "resolution")
MAP_VALUES = {"OFF": 0, "ON": 1, "NEGATIVE": -1}
BUILTIN = {"name"}  # every PropertyGroup's own


def _check_float_bound(p, key, cbound, sign, what):
    v = p[key]
    if cbound is None:  # unbounded in C: the add-on's bound, if any, is beyond any real value
        assert sign * v >= UNBOUNDED * (1 - 1e-6), what
        return
    # C's bound, or the float32 just inside it (properties.within)
    assert sign * (v - cbound) <= 0 or v == f32(cbound), (what, v, cbound)
    assert abs(v - cbound) <= max(ulp(cbound), 1e-45), (what, v, cbound)


def _compare(p, info, what):
    kind = info["kind"]
    if kind == "enum":
        assert p["type"] == "ENUM", what
        assert [i[0] for i in p["items"]] == info["items"], what
        assert p["default"] == info["items"][int(info["default"])], what
    elif kind == "bool":
        assert p["type"] == "BOOLEAN" and p["default"] == bool(info["default"]), what
    elif kind == "int" and p["type"] == "ENUM":  # a Map To button: C's int values as items
        values = [MAP_VALUES[i[0]] for i in p["items"]]
        assert values and all(info["min"] <= v <= info["max"] for v in values), what
        assert set(range(int(info["min"]), int(info["max"]) + 1)) - set(values) <= {-1}, what
        assert MAP_VALUES[p["default"]] == info["default"], what
    elif kind == "int":
        assert p["type"] == "INT", what
        assert (p["default"], p["min"], p["max"]) == (info["default"], info["min"],
                                                        info["max"]), what
    elif kind in ("float", "vec3", "color"):
        assert p["type"] == "FLOAT" and p["size"] == (0 if kind == "float" else 3), what
        d = info["default"] if kind != "float" else (info["default"],)
        pd = p["default"] if kind != "float" else [p["default"]]
        assert pd == [f32(x) for x in d], (what, pd, d)
        _check_float_bound(p, "min", info["min"], -1, what + " min")
        _check_float_bound(p, "max", info["max"], 1, what + " max")
    else:
        raise AssertionError(f"{what}: C kind {kind} has no property")


def test_every_property_is_its_c_field(rna, c):
    L = c.lib(("scene", "fields"))
    compared = 0
    for group, dtype in _groups(c).items():
        own = ADDON_ONLY.get(group, {})
        for name, p in rna[group].items():
            if name in own or name in BUILTIN:
                continue
            _compare(p, c.field_info(L, dtype, name), f"{group}.{name}")
            compared += 1
    assert compared >= 90, compared


def test_add_on_only_properties(rna, c):
    """Each property the add-on keeps as its own, against the C facts it stands for."""
    L = c.lib(("scene", "fields"))
    for group, own in ADDON_ONLY.items():
        assert set(own) <= set(rna[group]), (group, set(own) - set(rna[group]))
    g = rna["BIClouds_TextureSlot"]
    for name in ("texture", "object"):  # C names the datablock; Blender points at it
        assert g[name]["type"] == "POINTER" and c.field_info(L, c.MTEX, name)["kind"] == "ref"
    vd = rna["BIClouds_TextureSettings"]
    assert "VOXEL_DATA" in c.field_info(L, c.TEXTURE, "type")["items"]
    assert c.field_info(L, c.TEXTURE, "voxels")["kind"] == "ref"
    assert vd["use_voxel_data"]["default"] is False
    for name in VOXEL_FIELDS:
        _compare(vd[name], c.field_info(L, c.VOXEL, name), f"BIClouds_TextureSettings.{name}")
    for group, name in (("BIClouds_TextureSettings", "filepath"),
                        ("BIClouds_TextureSettings", "grid"),
                        ("BIClouds_MaterialSettings", "volume_grid")):
        assert rna[group][name]["type"] == "STRING", name
        assert c.field_info(L, c.VOXEL, ADDON_ONLY[group][name])["kind"] == "string", name
    assert rna["BIClouds_MaterialSettings"]["volume_grid"]["default"] == "density"
    light = rna["BIClouds_LightSettings"]
    # BI Energy is the C field energy under another name (Light.energy is Blender's Watts)
    _compare(light["bi_energy"], c.field_info(L, c.LAMP, "energy"), "bi_energy")
    # Blender has no Hemi light: a Sun with use_hemi is exported as C's HEMI type
    assert "HEMI" in c.field_info(L, c.LAMP, "type")["items"]
    assert light["use_hemi"]["default"] is False
    # the Watts / BI Energy switch converts Blender-side; C has no unit to choose
    with pytest.raises(KeyError):
        c.field_info(L, c.LAMP, "energy_mode")
    # OSA: a toggle (off = C's default osa 0) and the counts the library accepts
    scene = rna["BIClouds_SceneSettings"]
    osa = c.field_info(L, c.SETTINGS, "osa")
    assert scene["use_osa"]["default"] is (osa["default"] != 0)
    counts = [int(i[0]) for i in scene["osa_samples"]["items"]]
    assert int(scene["osa_samples"]["default"]) in counts
    accepted = []
    for n in range(int(osa["min"]), int(osa["max"]) + 1):
        sc = c.Scene(L)
        sc.set(c.SETTINGS, 0, "osa", n)
        try:
            sc.validate()
            accepted.append(n)
        except c.SceneError:
            pass
        sc.free()
    assert accepted == [0] + counts


def test_rna_unchanged(rna):
    with open(os.path.join(relib.ROOT, "tests", "ref", "addon_props_rna.json")) as f:
        ref = json.load(f)
    for group, props in ref.items():
        for name, want in props.items():
            got = rna[group].get(name)
            assert got is not None, f"{group}.{name} is gone"
            got = {k: ([i[0] for i in got[k]] if k == "items" else got[k]) for k in want}
            assert got == want, f"{group}.{name}"
