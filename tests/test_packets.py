# SPDX-License-Identifier: GPL-2.0-or-later
"""Camera rays traced in packets (raytrace_packet.c) against the same rays
traced one by one (BI_CLOUDS_PACKETS=off): the same face lists, so the same
counters and, to within the rounding of Embree's two intersectors, the same
pixels."""

import numpy as np
import pytest

import relib
from test_clouds import cloud_scene, smoke_control_scene

# Embree's packet and single-ray triangle tests round the distance of a hit
# differently in the last bits (seen: 4.8e-7 on demo_smoke); a march that
# starts 1 ulp later moves its samples by as much, nothing more.
PACKET_TOLERANCE = 1e-5


def render_both(scene, monkeypatch):
    monkeypatch.setenv("BI_CLOUDS_PACKETS", "off")
    alone = relib.render(scene)
    monkeypatch.delenv("BI_CLOUDS_PACKETS")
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
        assert np.max(np.abs(a - b)) <= PACKET_TOLERANCE, (p, float(np.max(np.abs(a - b))))
    assert packed.rgba[..., 3].max() > 0.2  # something was there to see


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
