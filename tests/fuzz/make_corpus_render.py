# SPDX-License-Identifier: GPL-2.0-or-later
"""Writes the seed corpus of the render fuzz target (tests/fuzz/fuzz_render.c) into
tests/fuzz/corpus_render/: small valid scenes (under the 4096 bytes that tests/test_fuzz.py
gives libFuzzer's -max_len) that reach every stage: a cloud cube with and without the light
cache, every texture type in a cloud's slots, surfaces with every lamp type and Map To
Hard, halos, ZTransp with OSA, and Wood's Saw far past a / 2pi = 2^31.
Run: /usr/bin/python3 tests/fuzz/make_corpus_render.py (tests/test_fuzz.py checks the files are
what it writes)."""
import json
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))

import relib  # noqa: E402

OUT = os.path.join(HERE, "corpus_render")
MAX_BYTES = 4096


def cube():
    m = relib.cube_mesh("Cube")
    m["vertices"] = [round(v, 3) for v in m["vertices"]]
    return m


def scene(**settings):
    s = relib.base_scene(8, 8, **settings)
    s["lamps"] = [{"name": "Sun", "type": "SUN", "matrix": relib.translate(0, 0, 5),
                   "use_shadow": True}]
    return s


def cloud(textures, slots, **material):
    s = scene()
    s["textures"] = textures
    s["materials"] = [dict({"name": "M", "type": "CLOUD", "mtex": slots}, **material)]
    s["meshes"] = [cube()]
    s["objects"] = [{"name": "C", "mesh": "Cube", "materials": ["M"]}]
    return s


def scenes():
    out = {}
    s = cloud([{"name": "T", "noise_depth": 4}], [{"texture": "T", "map_alpha": 1}], density=2.0)
    s["settings"].update(use_light_cache=True, light_cache_resolution=8)
    out["cloud_cache"] = s
    s = cloud([{"name": "T", "noise_basis": "VORONOI_F1"}],
              [{"texture": "T", "map_alpha": 1, "map_emit": 1}], emission=0.5,
              phase="HENYEY_GREENSTEIN", asymmetry=0.4, jitter=True)
    s["settings"].update(use_light_cache=False)
    s["lamps"] = [{"name": "Spot", "type": "SPOT", "matrix": relib.look_at((3, 0, 3), (0, 0, 0)),
                   "shadow_soft_size": 0.3, "shadow_ray_samples": 2, "use_shadow": True}]
    out["cloud_march_spot"] = s
    types = [("CLOUDS", {"cloud_type": "COLOR"}), ("WOOD", {"noise_basis_2": "SAW"}),
             ("MARBLE", {"noise_basis_2": "TRI"}), ("MAGIC", {}), ("STUCCI", {}),
             ("NOISE", {}), ("MUSGRAVE", {"musgrave_type": "HETERO_TERRAIN"}),
             ("VORONOI", {"color_mode": "POSITION"}), ("DISTORTED_NOISE", {}),
             ("BLEND", {"progression": "RADIAL"})]
    texs = [dict({"name": t, "type": t}, **p) for t, p in types]
    slots = [{"texture": t, "map_color": 1, "map_alpha": 1, "alpha_factor": 0.5}
             for t, _ in types]
    out["cloud_all_types"] = cloud(texs, slots)
    s = cloud([{"name": "W", "type": "WOOD", "noise_basis_2": "SAW", "use_clamp": False}],
              [{"texture": "W", "map_alpha": 1, "scale": [1e9, 1e9, 1e9]}])
    out["cloud_saw_far"] = s
    s = scene(osa=5)
    s["textures"] = [{"name": "T", "type": "MARBLE"}]
    s["materials"] = [{"name": "S", "spec": 0.8, "hard": 80, "specular_shader": "PHONG",
                       "mtex": [{"texture": "T", "map_color": 0, "map_hard": 1,
                                 "map_spec": 1, "map_normal": 1}]},
                      {"name": "G", "ztransp": True, "alpha": 0.4, "diffuse_shader": "OREN_NAYAR"}]
    s["meshes"] = [relib.quad_mesh()]
    s["objects"] = [{"name": "Q", "mesh": "Quad", "materials": ["S"],
                     "matrix": relib.translate(0, 0, -1)},
                    {"name": "F", "mesh": "Quad", "materials": ["G"],
                     "matrix": relib.translate(0.5, 0, 0, 0.5)}]
    s["lamps"] = [{"name": "P", "type": "LOCAL", "matrix": relib.translate(1, 1, 2),
                   "falloff_type": "INVERSE_SQUARE", "use_shadow": True},
                  {"name": "A", "type": "AREA", "matrix": relib.translate(-1, 0, 3), "size": 0.5,
                   "shadow_ray_samples": 2, "use_shadow": True},
                  {"name": "H", "type": "HEMI", "matrix": relib.translate(0, 0, 4)}]
    out["surface_lamps"] = s
    s = scene()
    s["materials"] = [{"name": "H", "type": "HALO", "halo_size": 0.3, "halo_hard": 40}]
    s["meshes"] = [relib.quad_mesh()]
    s["objects"] = [{"name": "Q", "mesh": "Quad", "materials": ["H"]}]
    out["halo"] = s
    return out


def main():
    os.makedirs(OUT, exist_ok=True)
    for name, s in scenes().items():
        text = json.dumps(s, separators=(",", ":"))
        assert len(text) < MAX_BYTES, f"{name}: {len(text)} bytes"
        with open(os.path.join(OUT, name + ".json"), "w") as f:
            f.write(text + "\n")


if __name__ == "__main__":
    main()
