# SPDX-License-Identifier: GPL-2.0-or-later
"""Camera rays traced in packets (raytrace_packet.c) against the same rays
traced one by one (the setting use_ray_packets off): the same face lists, so the same
counters and the same pixels, bit for bit (each hit's t, u, v are computed
again from the ray and the triangle alone, raytrace.c refine_hit: Embree's
packet and single-ray kernels round theirs differently)."""

import json
import os

import numpy as np
import pytest

import relib
from test_clouds import cloud_scene, smoke_control_scene


def render_both(scene, monkeypatch):
    alone = relib.render(relib.variant(scene, settings={"use_ray_packets": False}))
    packed = relib.render(scene)
    return alone, packed


def deep_glass_scene(layers=40):
    """layers faint ZTransp quads stacked in front of the camera: every camera
    ray crosses more faces than a packet lane holds (RAY_PACKET_HITS 32)."""
    s = relib.base_scene(24, 18)
    s["materials"] = [{"name": "Glass", "color": [0.9, 0.6, 0.2], "ztransp": True,
                       "alpha": 0.05, "shadeless": True}]
    s["meshes"] = [relib.quad_mesh(size=20.0)]
    s["objects"] = [{"name": f"Layer{i}", "mesh": "Quad", "materials": ["Glass"],
                     "matrix": relib.translate(0.01 * i, 0, -0.05 * i)} for i in range(layers)]
    return s


def perspective_cloud(**settings):
    s = smoke_control_scene(**settings)
    s["camera"] = {"matrix": relib.look_at((3.0, -4.0, 2.5), (0, 0, 0)), "lens": 35}
    s["settings"].update(resolution_x=40, resolution_y=30)
    return s


SCENES = {
    "cloud, perspective, sun shadows": lambda: perspective_cloud(),
    "cloud, OSA 8": lambda: perspective_cloud(osa=8),
    "ZTransp over opaque": lambda: relib.two_quads_scene(),
    # 18 pixels over the ortho view of 4 units: pixel centres land on the cube's
    # edges (x or y = +-1) and vertices, where crossings are merged and probed
    "rays through edges and vertices": lambda: cloud_scene(w=18, h=18, sun=1.0),
    "deeper than a lane": lambda: deep_glass_scene(),
}


@pytest.mark.parametrize("name", list(SCENES))
def test_packets_give_the_single_rays_face_lists(name, monkeypatch):
    alone, packed = render_both(SCENES[name](), monkeypatch)
    assert alone.stats["camera_packets"] == 0
    assert packed.stats["camera_packets"] > 0
    # a packet holds up to 16 samples: no sample left out, none shaded twice
    assert packed.stats["camera_packets"] * 16 >= packed.stats["camera_samples"]
    for k in ("camera_samples", "facelist_hits", "surface_shades", "cloud_segments",
              "volume_samples", "lit_samples", "shadow_rays", "texture_evals"):
        assert packed.stats[k] == alone.stats[k], k
    for p in alone.passes:
        a, b = alone.passes[p], packed.passes[p]
        assert np.all(np.isfinite(b)), p
        assert np.array_equal(a, b), (p, float(np.max(np.abs(a - b))))
    assert packed.rgba[..., 3].max() > 0.2  # something was there to see


def demo_smoke_noshadow():
    """demos/demo_smoke.blend as the add-on exports it, shadows off (the
    thesis's 0:03 picture): the column's silhouette and the ground behind it
    are where Embree's two kernels round hits differently (8 pixels of 640 x
    480 differed before refine_hit)."""
    with open(os.path.join(relib.ROOT, "tests", "ref", "demo_smoke_noshadow.json")) as f:
        return json.load(f)


def test_demo_smoke_is_the_same_in_packets_and_in_any_tiles(monkeypatch):
    scene = demo_smoke_noshadow()
    alone, packed = render_both(scene, monkeypatch)
    assert packed.stats["camera_packets"] == 640 * 480 // 16
    assert packed.stats["facelist_hits"] == alone.stats["facelist_hits"]
    for p in alone.passes:
        assert np.array_equal(alone.passes[p], packed.passes[p]), p
    for tx, ty in [(13, 29), (9, 11)]:
        r = relib.render(relib.variant(scene, settings={"tile_x": tx, "tile_y": ty}))
        assert np.array_equal(r.rgba, packed.rgba), (tx, ty)


def test_a_lane_deeper_than_it_holds_is_traced_alone(monkeypatch):
    alone, packed = render_both(deep_glass_scene(), monkeypatch)
    n = packed.stats["camera_samples"]
    assert packed.stats["packet_lanes_alone"] == n  # every ray crosses 40 layers
    assert alone.stats["packet_lanes_alone"] == 0
    # all 40 layers are in every face list (0.95^40 of the sky comes through)
    assert packed.stats["facelist_hits"] == 40 * n
    few, _ = render_both(deep_glass_scene(layers=8), monkeypatch)
    assert few.stats["facelist_hits"] == 8 * few.stats["camera_samples"]
    shallow = relib.render(deep_glass_scene(layers=8))
    assert shallow.stats["packet_lanes_alone"] == 0
