# SPDX-License-Identifier: GPL-2.0-or-later
"""Issue 18 item 3: the texture-type table and the field introspection the
add-on builds its properties from (RE_scene_field_index / _range / _item*)."""
import ctypes
import os
import re
import sys

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(REPO, "source", "addon", "bi_clouds"))
import capi  # noqa: E402

LIB = os.path.join(REPO, "build", "release", "lib", "libbiclouds.so")
pytestmark = pytest.mark.skipif(not os.path.exists(LIB), reason="library not built")


@pytest.fixture(scope="module")
def L():
    capi.reset()
    os.environ.pop("BI_CLOUDS_LIB", None)
    return capi.lib(("scene", "fields"))


def _table_rows():
    src = open(os.path.join(REPO, "source/render/intern/source/texture_table.c")).read()
    return re.findall(r'\[(TEX_\w+)\] = \{"(\w+)", (\w+|NULL)', src)


def test_texture_table_rows_match_enum_and_props_items(L):
    enum = open(os.path.join(REPO, "source/render/intern/include/texture_types.h")).read()
    body = re.search(r"enum \{ TEX_NONE = 0,(.*?)TEX_TYPES \};", enum, re.S).group(1)
    names = ["TEX_NONE"] + re.findall(r"(TEX_\w+)", body)
    rows = _table_rows()
    assert [r[0] for r in rows] == names  # one row per type, in enum order
    i = L.RE_scene_field_index(capi.TEXTURE, b"type")
    items = [L.RE_scene_field_item(capi.TEXTURE, i, k).decode()
             for k in range(L.RE_scene_field_item_count(capi.TEXTURE, i))]
    assert [r[1] for r in rows] == items  # the row's name is the props item
    assert [r[0] for r in rows if r[2] == "NULL"] == ["TEX_NONE"]  # every real type evaluates


def test_field_info_material(L):
    info = capi.field_info(L, capi.MATERIAL, "samp_step")
    assert info["kind"] == "float" and info["default"] == pytest.approx(0.1)
    assert info["min"] == pytest.approx(1e-6) and info["max"] == pytest.approx(1e9)
    info = capi.field_info(L, capi.MATERIAL, "emit")
    assert info["min"] == 0 and info["max"] is None  # 1e30: unbounded
    info = capi.field_info(L, capi.MATERIAL, "type")
    assert info["kind"] == "enum" and info["items"] == ["NORMAL", "HALO", "CLOUD"]
    assert info["default"] == 0 and (info["min"], info["max"]) == (0, 2)
    info = capi.field_info(L, capi.MATERIAL, "color")
    assert info["kind"] == "color" and info["default"] == pytest.approx((0.8, 0.8, 0.8))
    info = capi.field_info(L, capi.MATERIAL, "hard")
    assert (info["kind"], info["default"], info["min"], info["max"]) == ("int", 50, 1, 511)
    with pytest.raises(KeyError):
        capi.field_info(L, capi.MATERIAL, "no_such_field")


def test_field_api_edges(L):
    assert L.RE_scene_field_index(capi.MATERIAL, None) == -1
    assert L.RE_scene_field_index(99, b"type") == -1
    d = (ctypes.c_double * 3)()
    assert L.RE_scene_field_range(capi.MATERIAL, -1, d, None, None) != 0
    assert L.RE_scene_field_range(capi.MATERIAL, 10 ** 6, None, None, None) != 0
    i = L.RE_scene_field_index(capi.MATERIAL, b"ref")
    assert L.RE_scene_field_item_count(capi.MATERIAL, i) == 0  # not an enum
    assert L.RE_scene_field_item(capi.MATERIAL, i, 0) is None
    j = L.RE_scene_field_index(capi.MATERIAL, b"type")
    assert L.RE_scene_field_item(capi.MATERIAL, j, 3) is None
    assert L.RE_scene_field_item(capi.MATERIAL, j, -1) is None
