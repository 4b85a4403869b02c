# SPDX-License-Identifier: GPL-2.0-or-later
"""Sphere on a plane under each BI lamp type, rendered by the biclouds
command line and compared with idiff against tests/ref/shading_<lamp>.png.

Regenerate the references on purpose (and look at them before committing):
    BI_CLOUDS_UPDATE_REFS=1 /usr/bin/python3 -m pytest tests/test_shading_images.py
The scenes are also written as tests/out/shading_<lamp>.json for inspection.
"""

import os
import shutil
import subprocess

import pytest

import relib

REF_DIR = os.path.join(relib.ROOT, "tests", "ref")


def lamp_scene(kind):
    s = relib.base_scene(160, 120, osa=5, filter="GAUSS")
    s["camera"] = {"matrix": relib.look_at((0, -7, 3.5), (0, 0, 0.6)), "lens": 35}
    s["world"] = {"horizon": [0.05, 0.08, 0.15], "zenith": [0.2, 0.3, 0.6], "sky_blend": True,
                  "ambient": [0.05, 0.05, 0.05]}
    s["materials"] = [
        {"name": "Ground", "color": [0.8, 0.8, 0.8]},
        {"name": "Ball", "color": [0.8, 0.3, 0.2], "specular_shader": "COOKTORR", "hard": 50},
    ]
    s["meshes"] = [relib.quad_mesh("Plane", 6.0),
                   relib.uv_sphere_mesh("Sphere", 1.0, segments=32, rings=16)]
    s["objects"] = [{"name": "Plane", "mesh": "Plane", "materials": ["Ground"]},
                    {"name": "Sphere", "mesh": "Sphere", "materials": ["Ball"],
                     "matrix": relib.translate(0, 0, 1)}]
    eye = (3, -2, 5)
    lamp = {"name": "Lamp", "use_shadow": True, "matrix": relib.look_at(eye, (0, 0, 0))}
    if kind == "point":
        lamp.update(type="LOCAL", energy=1.5, shadow_soft_size=1.0, shadow_ray_samples=4,
                    shadow_ray_sample_method="ADAPTIVE_QMC")
    elif kind == "sun":
        lamp.update(type="SUN", energy=1.0)
    elif kind == "spot":
        lamp.update(type="SPOT", energy=2.0, spot_size=0.9, spot_blend=0.3,
                    shadow_soft_size=0.5, shadow_ray_samples=3,
                    shadow_ray_sample_method="CONSTANT_QMC")
    elif kind == "hemi":
        lamp.update(type="HEMI", energy=0.8)
    elif kind == "area":
        lamp.update(type="AREA", energy=1.0, shape="RECTANGLE", size=2.0, size_y=1.0,
                    distance=5.0, shadow_ray_samples=3, shadow_ray_samples_y=2,
                    shadow_ray_sample_method="CONSTANT_JITTERED")
    s["lamps"] = [lamp]
    return s


_prepared = []


def lamps_prepared():
    """Whether the render lights scenes: a shadowed sun must cast shadow rays."""
    if not _prepared:
        s = lamp_scene("sun")
        s["settings"].update(resolution_x=8, resolution_y=6, osa=0)
        src = relib.write_json(s)
        try:
            p = relib.run_biclouds(["-b", src, "-o", src + "_", "-F", "PNG"], check=0)
        finally:
            os.unlink(src)
            if os.path.exists(src + "_0001.png"):
                os.unlink(src + "_0001.png")
        _prepared.append(" shadow rays 0" not in p.stdout + p.stderr)
    return _prepared[0]


KINDS = ["point", "sun", "spot", "hemi", "area"]


@pytest.mark.parametrize("kind", KINDS)
def test_lamp_image(kind, tmp_path):
    src = relib.write_json(lamp_scene(kind), os.path.join(relib.OUT, f"shading_{kind}.json"))
    prefix = str(tmp_path / kind) + "_"
    if not lamps_prepared():
        # RE_render_new does not call lamp_prepare yet (render integration pending)
        pytest.skip("lamps are not prepared by the render yet")
    p = relib.run_biclouds(["-b", src, "-o", prefix, "-F", "PNG", "-q"], check=0)
    out = prefix + "0001.png"
    ref = os.path.join(REF_DIR, f"shading_{kind}.png")
    if os.environ.get("BI_CLOUDS_UPDATE_REFS"):
        shutil.copy(out, ref)
    assert os.path.exists(ref), f"{ref} missing: regenerate (see module doc)"
    d = subprocess.run(["idiff", "-fail", "0.004", "-failpercent", "0.1", "-warn", "0.002",
                        "-abs", "-o", str(tmp_path / "diff.png"), ref, out],
                       capture_output=True, text=True)
    assert d.returncode in (0, 1), d.stdout + d.stderr + p.stdout
