# SPDX-License-Identifier: GPL-2.0-or-later
"""Image textures rendered by the add-on in Blender 3.4.1 (tests/blender/addon_image.py):
an image-coloured surface, a cloud whose density is an image's alpha through Orco, and a
texture the library refuses (a NaN pixel) that is a warning while the render goes on.
Before the Image type existed every render with an Image texture failed on the export of
its boolean use_flip_axis."""
import os
import re
import shutil
import sys

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "blender"))
import addon_runner as R  # noqa: E402

pytestmark = [
    pytest.mark.skipif(shutil.which(R.BLENDER) is None, reason="blender not installed"),
    pytest.mark.skipif(not os.path.exists(R.LIB), reason="library not built (scons -Q -j2)"),
]


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("image")
    rc, out = R.script("addon_image.py", tmp, tmp)
    assert "ADDON_TEST OK" in out, out[-4000:]
    cases = {"_head": out.split("CASE ")[0]}
    for block in out.split("CASE ")[1:]:
        name, _, body = block.partition("\n")
        cases[name.strip()] = body
    return cases


def _pixels(body, case):
    m = re.search(rf"PIXELS {case} left ((?:[0-9.]+ ?){{4}}) right ((?:[0-9.]+ ?){{4}})", body)
    assert m, body[-2000:]
    return [float(v) for v in m.group(1).split()], [float(v) for v in m.group(2).split()]


def test_each_image_exported_once(run):
    """Four textures, two of them on one image, one on the broken image: two images."""
    m = re.search(r"EXPORT images (\d+) textures (\d+) info_images (\d+)", run["_head"])
    assert m, run["_head"][-2000:]
    assert (int(m.group(1)), int(m.group(2)), int(m.group(3))) == (2, 4, 2)


@pytest.mark.parametrize("case", ["surface", "cloud"])
def test_rendered_by_bi_clouds(run, case):
    """Each case was rendered by BI_CLOUDS (not EEVEE, not failed)."""
    body = run[case]
    assert len(R.lines(body, R.ENGINE_LINE)) == 1, body[-3000:]
    assert "BI_CLOUDS error" not in body


def test_surface_shows_the_image(run):
    """Shadeless, nearest pixel: the plane's left half is the image's red, its right half
    the image's blue (exact: 0 and 1 are the same in sRGB)."""
    left, right = _pixels(run["surface"], "surface")
    assert left == pytest.approx([1, 0, 0, 1], abs=1e-3)
    assert right == pytest.approx([0, 0, 1, 1], abs=1e-3)


def test_refused_texture_is_a_warning(run):
    """A float image with a NaN pixel: the library refuses its pixels; the export warns
    naming the texture and the field, drops that texture, and the render goes on (the
    first slot's image shows, above)."""
    body = run["surface"]
    warn = [l for l in body.splitlines() if l.startswith("BI_CLOUDS warning:")
            and '"BrokenTex"' in l]
    assert len(warn) == 1, body[-3000:]
    assert "field 'image'" in warn[0] and "not finite" in warn[0]
    assert "texture not rendered" in warn[0]


def test_refused_field_value_is_a_warning(run):
    """A Clouds texture whose ramp colour is NaN: refused by the library's field setter; the
    warning names the texture and the field, the texture is left out (the plane's colours
    above are the image's alone)."""
    warn = [l for l in run["surface"].splitlines() if l.startswith("BI_CLOUDS warning:")
            and '"NanRamp"' in l]
    assert len(warn) == 1, run["surface"][-3000:]
    assert "'color_ramp_colors'" in warn[0] and "texture not rendered" in warn[0]


def test_unevaluated_field_is_a_warning(run):
    """Blender's default filter (EWA) is sampled as Box: the warning names texture and field."""
    assert re.search(r"BI_CLOUDS warning: texture 'Halves': field 'filter_type' = EWA",
                     run["surface"])


def test_cloud_density_from_the_image(run):
    """Density x image alpha through Orco: opaque where the image's alpha is 1 (left),
    nothing where it is 0 (right: the transparent sky of Premul)."""
    left, right = _pixels(run["cloud"], "cloud")
    assert left[3] > 0.5 and min(left[:3]) > 0.1
    assert right == pytest.approx([0, 0, 0, 0], abs=1e-4)
