# SPDX-License-Identifier: GPL-2.0-or-later
"""tools/accuracy_cost: the metrics against closed forms, the Pareto front on a
hand-made set, the order fit on synthetic data, the axes table, and the tool
itself in --quick mode on tiny scenes (every output written, the converged
setting at error 0 against the cached reference, error falling with SampStep)."""

import csv
import math
import os
import re
import subprocess
import sys

import numpy as np
import pytest

import relib as R

TOOLS = os.path.join(R.ROOT, "tools")
sys.path.insert(0, TOOLS)
from accuracy import axes as A  # noqa: E402
from accuracy import metrics as M  # noqa: E402
from accuracy import sweep as S  # noqa: E402

TOOL = os.path.join(TOOLS, "accuracy_cost")
REF_STEP = A.REF_STEP_FACTOR
# relative wobble of an error already at the floor of the other axes (OSA 16 in the
# reference): 3.3e-4 measured between the two finest SampSteps with the cell integration
FLOOR_REL_TOL = 5e-4


# ---- metrics

def test_rmse_max_psnr_closed_forms():
    a = np.zeros((4, 4, 4), np.float32)
    b = np.full((4, 4, 4), 0.25, np.float32)
    assert M.rmse(a, b) == pytest.approx(0.25)
    assert M.max_error(a, b) == pytest.approx(0.25)
    assert M.psnr(a, b) == pytest.approx(20 * math.log10(1 / 0.25))  # 12.04 dB
    # one channel of one pixel off by d: RMSE = d / sqrt(64) = d / 8
    c = a.copy()
    c[1, 2, 3] = -0.8
    assert M.rmse(a, c) == pytest.approx(0.1)
    assert M.max_error(a, c) == pytest.approx(0.8)
    assert M.psnr(a, c) == pytest.approx(20.0)
    # a ramp against its half: RMSE^2 = mean((x/2)^2) over x = 0..1 in 5 steps
    x = np.linspace(0, 1, 5).reshape(1, 5, 1)
    assert M.rmse(x, x / 2) == pytest.approx(math.sqrt(np.mean((x / 2) ** 2)))
    assert M.rmse(a, a) == 0.0 and M.max_error(a, a) == 0.0 and M.psnr(a, a) == math.inf


def test_pareto_front_hand_made():
    pts = [(1.0, 10.0),   # fastest: on the front
           (2.0, 5.0),    # on
           (2.5, 6.0),    # dominated by (2, 5)
           (3.0, 5.0),    # dominated by (2, 5): same error, slower
           (4.0, 1.0),    # on
           (4.0, 1.0),    # duplicate: kept
           (5.0, 0.0),    # on: the only error 0
           (6.0, 0.0)]    # dominated by (5, 0)
    assert M.pareto_front(pts) == [True, True, False, False, True, True, True, False]
    assert M.pareto_front([]) == []


def test_convergence_order_recovers_known_orders():
    h = np.array([0.8, 0.4, 0.2, 0.1, 0.05])
    for p_true, c_true in ((1.0, 0.3), (2.0, 5.0), (0.5, 0.01)):
        p, c, r2, n = M.convergence_order(h, c_true * h ** p_true)
        assert p == pytest.approx(p_true, abs=1e-9) and c == pytest.approx(c_true, rel=1e-9)
        assert r2 == pytest.approx(1.0) and n == 5
    # multiplicative noise of +-10 % moves the order little
    rng = np.random.default_rng(7)
    e = 2.0 * h ** 1.5 * (1 + 0.1 * rng.uniform(-1, 1, h.size))
    assert M.convergence_order(h, e)[0] == pytest.approx(1.5, abs=0.1)
    # zero errors are left out; one point is no fit
    assert M.convergence_order([1, 0.5, 0.25], [0.0, 0.0, 0.1]) is None
    assert M.convergence_order([1, 0.5], [0.4, 0.1])[0] == pytest.approx(2.0)


# ---- axes table

def cloud_scene(width=80, height=60, osa=0):
    """A box of Clouds-textured cloud (material alpha 0, the texture's
    intensity to Alpha: the density varies) under a sun with ray shadows, over
    a ground quad that receives the cloud's shadow, blend sky."""
    s = R.base_scene(width, height, osa=osa)
    s["camera"]["matrix"] = R.look_at((0, -7, 2.5), (0, 0, 1.0))
    s["world"] = {"horizon": [0.45, 0.55, 0.7], "zenith": [0.1, 0.2, 0.45], "sky_blend": True}
    s["textures"] = [{"name": "Puff", "type": "CLOUDS", "noise_scale": 0.6, "noise_depth": 2}]
    s["materials"] = [
        {"name": "Cloud", "type": "CLOUD", "alpha": 0.0, "density": 4.0, "samp_step": 0.2,
         "shad_density": 4.0, "shad_step": 0.2, "color": [1, 1, 1],
         "mtex": [{"texture": "Puff", "map_color": 0, "map_alpha": 1}]},
        {"name": "Ground", "color": [0.5, 0.6, 0.4]}]
    s["meshes"] = [R.cube_mesh("Box"), R.quad_mesh("Floor", 5.0)]
    s["objects"] = [{"name": "Box", "mesh": "Box", "materials": ["Cloud"],
                     "matrix": [[1.6, 0, 0, 0], [0, 1.2, 0, 0], [0, 0, 0.8, 1.6], [0, 0, 0, 1]]},
                    {"name": "Floor", "mesh": "Floor", "materials": ["Ground"],
                     "matrix": R.translate(0, 0, 0)}]
    s["lamps"] = [{"name": "Sun", "type": "SUN", "use_shadow": True, "energy": 1.5,
                   "shadow_soft_size": 0.0, "matrix": R.look_at((3, -2, 6), (0, 0, 0))}]
    return s


def surface_scene():
    """A cube on a quad under a soft point lamp (2 x 2 Adaptive QMC samples), OSA 5."""
    s = R.base_scene(64, 48, osa=5)
    s["camera"]["matrix"] = R.look_at((0, -6, 3), (0, 0, 0.5))
    s["materials"] = [{"name": "Grey", "color": [0.8, 0.8, 0.8]},
                      {"name": "Red", "color": [0.9, 0.2, 0.1], "spec": 0.5}]
    s["meshes"] = [R.quad_mesh("Floor", 4.0), R.cube_mesh("Box", 0.7)]
    s["objects"] = [{"name": "Floor", "mesh": "Floor", "materials": ["Grey"],
                     "matrix": R.translate(0, 0, 0)},
                    {"name": "Box", "mesh": "Box", "materials": ["Red"],
                     "matrix": R.translate(0, 0, 0.7)}]
    s["lamps"] = [{"name": "Lamp", "type": "LOCAL", "use_shadow": True,
                   "shadow_soft_size": 1.5, "shadow_ray_samples": 2, "energy": 1.5,
                   "shadow_ray_sample_method": "ADAPTIVE_QMC",
                   "matrix": R.translate(2, -2, 4)}]
    return s


def test_axes_apply_scale_select_and_reference():
    s = cloud_scene()
    s["materials"].append(dict(s["materials"][0], name="Cloud2", samp_step=0.05))
    s["objects"].append(dict(s["objects"][0], name="Box2", materials=["Cloud2"]))
    s["materials"].append(dict(s["materials"][0], name="Unused", samp_step=1.0))
    ax = A.BY_NAME["samp_step"]
    assert [m["name"] for m in ax.select(s)] == ["Cloud", "Cloud2"]  # unused left out
    half = ax.apply(s, 0.5)
    assert [m.get("samp_step") for m in half["materials"]] == [0.1, None, 0.025, 1.0]
    assert s["materials"][0]["samp_step"] == 0.2  # the original is untouched
    assert ax.label(s, 0.25) == "x1/4"
    assert ax.sweep_values(s) == [8, 4, 2, 1, 0.5, 0.25, 0.125]  # coarse to fine
    # the scene's own value joins an absolute axis, in order
    osa = A.BY_NAME["osa"]
    assert osa.sweep_values({"settings": {"osa": 5}}, quick=True) == [0, 5, 16]
    s["settings"]["osa"] = 11
    assert osa.sweep_values(s, quick=True) == [0, 5, 11, 16]
    # the library stores float32: 0.01 comes back as 0.00999999978, the same value
    cut = A.BY_NAME["depth_cutoff"]
    for m in s["materials"]:
        m["depth_cutoff"] = 0.00999999978
    assert cut.sweep_values(s) == [0.1, 0.05, 0.00999999978, 0.001, 0.0]
    assert cut.label(s, 0.00999999978) == "0.01"
    for own in (False, True):  # the table's order, whatever the scene has
        for m in s["materials"]:
            m["jitter"] = own
        assert A.BY_NAME["jitter"].sweep_values(s) == [False, True]
    # Constant Jittered only where an area lamp can use it
    meth = A.BY_NAME["sample_method"]
    assert meth.select(s) == [] and len(meth.select(surface_scene())) == 1
    # the light cache: one axis of resolutions, then off (direct marching, the reference)
    lc = A.BY_NAME["light_cache"]
    s["settings"].update(use_light_cache=True, light_cache_resolution=40)
    assert lc.sweep_values(s) == [16, 32, 40, 64, 128, 256, "off"]
    assert lc.apply(s, "off")["settings"]["use_light_cache"] is False
    assert lc.apply(s, 128)["settings"]["light_cache_resolution"] == 128
    assert lc.select(surface_scene()) == []  # no cloud: nothing to cache
    s["settings"]["use_light_cache"] = False
    area = surface_scene()
    area["lamps"][0].update(type="AREA", size=1.0)
    assert "CONSTANT_JITTERED" in meth.sweep_values(area)
    assert "CONSTANT_JITTERED" not in meth.sweep_values(surface_scene())
    samples = A.BY_NAME["shadow_samples"]
    area["lamps"][0]["shape"] = "RECTANGLE"
    assert samples.apply(area, 8)["lamps"][0]["shadow_ray_samples_y"] == 8
    assert "shadow_ray_samples_y" not in samples.apply(surface_scene(), 8)["lamps"][0]
    sh = A.BY_NAME["shadows"]
    assert sh.sweep_values(surface_scene()) == [False, True]
    assert sh.apply(surface_scene(), False)["lamps"][0]["use_shadow"] is False
    ref, applied = A.reference(surface_scene())
    la = ref["lamps"][0]
    assert (la["shadow_ray_samples"], la["shadow_ray_sample_method"]) == (16, "CONSTANT_QMC")
    assert ref["settings"]["osa"] == 16
    # Constant QMC in the reference: the adaptive threshold no longer applies
    assert [a for a, _ in applied] == ["shadows", "shadow_samples", "sample_method", "osa"]
    with pytest.raises(ValueError, match="unknown axis nope"):
        A.pick("osa,nope")
    # a cheaper reference: nothing is swept beyond it
    table = A.with_reference("samp_step=1/4,osa=8,jitter=false")
    by = {a.name: a for a in table}
    assert (by["samp_step"].finest, by["osa"].finest, by["jitter"].finest) == (0.25, 8, False)
    assert by["samp_step"].sweep_values(cloud_scene()) == [8, 4, 2, 1, 0.5, 0.25]
    assert by["osa"].sweep_values(cloud_scene()) == [0, 5, 8]
    assert A.reference(surface_scene(), table)[0]["settings"]["osa"] == 8
    with pytest.raises(ValueError, match="an integer"):
        A.with_reference("osa=5.5")
    # "scene": the reference is the scene itself but for the named axes
    sc = surface_scene()
    sc["settings"].update(use_light_cache=False, light_cache_resolution=64)
    sc["lamps"][0].update(shadow_adaptive_threshold=0.001)
    by = {a.name: a for a in A.with_reference("scene,osa=8", scene=sc)}
    assert (by["shadow_samples"].finest, by["sample_method"].finest) == (2, "ADAPTIVE_QMC")
    assert by["osa"].finest == 8 and by["samp_step"].finest == REF_STEP  # no cloud: as is
    assert by["shadow_samples"].sweep_values(sc) == [1, 2]
    ref, applied = A.reference(sc, tuple(by.values()))
    assert ref["lamps"] == sc["lamps"] and ref["settings"]["osa"] == 8


def test_base_settings_change_the_scene_before_the_sweep():
    s = cloud_scene()
    s["settings"].update(use_light_cache=False, light_cache_resolution=64)
    b = A.apply_base("light_cache=32, samp_step=0.5", s)
    assert b["settings"]["use_light_cache"] is True and b["settings"]["light_cache_resolution"] == 32
    assert b["materials"][0]["samp_step"] == 0.1  # a factor on the scene's own 0.2
    assert s["settings"]["use_light_cache"] is False  # the original is untouched
    # the changed scene is the one swept: its own value joins the axis
    assert 32 in A.BY_NAME["light_cache"].sweep_values(b)
    assert A.apply_base("", s) is s
    assert A.apply_base("osa=5", None) is None  # text checked without a scene
    with pytest.raises(ValueError, match="unknown axis nope"):
        A.apply_base("nope=1", s)
    with pytest.raises(ValueError, match="axis=value"):
        A.apply_base("light_cache", s)
    with pytest.raises(ValueError, match="nothing it sets"):
        A.apply_base("light_cache=32", surface_scene())
    p = subprocess.run([sys.executable, TOOL, "scene.json", "--base", "osa=five"],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 2 and "osa" in p.stderr


def test_reference_key_follows_scene_and_reference_settings():
    s = surface_scene()
    ref, _ = A.reference(s)
    k = S.reference_key(ref)
    assert k == S.reference_key(A.reference(surface_scene())[0])
    assert k != S.reference_key(A.reference(s, A.with_reference("osa=8"))[0])
    s2 = surface_scene()
    s2["settings"]["percentage"] = 50
    assert k != S.reference_key(A.reference(s2)[0])


# ---- the tool

def run_tool(scene, out, cache, *args):
    path = R.write_json(scene, os.path.join(str(out) + ".json"))
    p = subprocess.run([TOOL, path, "--quick", "--out", str(out), "--cache", str(cache)]
                       + list(args), capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    with open(os.path.join(out, "results.csv")) as f:
        rows = list(csv.DictReader(f))
    return p, rows


def test_quick_run_writes_every_output_and_reuses_reference(tmp_path):
    out, cache = tmp_path / "surface", tmp_path / "cache"
    p, rows = run_tool(surface_scene(), out, cache)
    for name in ("results.csv", "results.md", "error_vs_time.png", "contact_sheet.png"):
        assert os.path.getsize(out / name) > 0, name
    for name in ("error_vs_time.png", "contact_sheet.png"):
        with open(out / name, "rb") as f:
            assert f.read(8) == b"\x89PNG\r\n\x1a\n"
    assert "reference: rendered" in p.stderr and "] 1/" in p.stderr  # progress lines
    md = (out / "results.md").read_text()
    assert "| axis | value | time (s) |" in md and "## All settings" in md
    axes = {r["axis"] for r in rows}
    assert {"scene", "shadow_samples", "sample_method", "osa", "converged"} <= axes
    assert "samp_step not swept: nothing in the scene uses it" in md
    ctl = re.search(r"- machine control \(.*median of 3\): ([0-9.]+) ms at the start, "
                    r"([0-9.]+) ms at the end", md)
    assert ctl and 0 < float(ctl.group(1)) < 1000 and 0 < float(ctl.group(2)) < 1000, md
    assert re.search(r"^machine control: [0-9.]+ ms at the start, [0-9.]+ ms at the end$",
                     p.stdout, re.M)
    for r in rows:  # the converged setting is timed once (it is the slowest)
        assert int(r["runs"]) == (1 if r["axis"] == "converged" else 3), r
        assert float(r["time_s"]) > 0 and r["repeatable"] == "1"
    conv = [r for r in rows if r["axis"] == "converged"][0]
    assert float(conv["rmse"]) == 0 and conv["psnr_db"] == "inf"
    base = rows[0]
    # the scene's own OSA (5) is the scene row itself, rendered once
    for axis, value in (("osa", "5"), ("shadow_samples", "2"), ("sample_method", "ADAPTIVE_QMC")):
        own = [r for r in rows if r["axis"] == axis and r["value"] == value][0]
        assert own["own"] == "1" and own["rmse"] == base["rmse"]
        assert own["time_s"] == base["time_s"]
    # OSA 0 is worse than the scene's OSA 5; 1 shadow sample worse than 2
    osa0 = [r for r in rows if r["axis"] == "osa" and r["value"] == "0"][0]
    assert float(osa0["rmse"]) > float(base["rmse"]) > 0
    one = [r for r in rows if r["axis"] == "shadow_samples" and r["value"] == "1"][0]
    assert float(one["rmse"]) > float(base["rmse"])
    assert any(r["pareto"] == "1" for r in rows)

    # second run: the reference comes from the cache and the converged setting,
    # rendered again (--quick verifies it), is still at error 0
    p2, rows2 = run_tool(surface_scene(), tmp_path / "again", cache, "--no-progress")
    assert "reference: reused" in p2.stderr and "] 1/" not in p2.stderr
    conv2 = [r for r in rows2 if r["axis"] == "converged"][0]
    assert float(conv2["rmse"]) == 0 and conv2["cached_time"] == "0"
    assert [r["rmse"] for r in rows2] == [r["rmse"] for r in rows]


def test_machine_control_is_a_fixed_cloud_on_one_thread():
    """The control renders the same work every time: a cloud filling the
    view, textured (every sample evaluates the stack), one thread, no shadow
    ray; the same bits twice, and a positive median time."""
    from accuracy import control as C
    from accuracy import engine as E
    eng = E.Engine(R.LIB)
    a, st, warnings = eng.render(C.scene())
    b, _, _ = eng.render(C.scene())
    assert warnings == [] and a.tobytes() == b.tobytes()
    assert st["threads"] == 1 and st["shadow_rays"] == 0
    assert st["volume_samples"] > 100000 and st["texture_evals"] == st["volume_samples"]
    assert a[..., 3].min() > 0.5  # the cloud covers every pixel
    assert C.measure(eng, runs=3) > 0


def test_cloud_error_falls_with_samp_step(tmp_path):
    """On a textured cloud (the march error is real), both errors fall as
    SampStep and ShadStep shrink: against the axis's finest step strictly, and
    against the converged reference (which also has OSA 16, so the scene's OSA
    0 leaves a floor) down to that floor."""
    p, rows = run_tool(cloud_scene(), tmp_path / "cloud", tmp_path / "cache",
                       "--axes", "samp_step,shad_step,osa,light_cache")
    base = rows[0]
    assert int(base["volume_samples"]) > 0 and int(base["shadow_march_samples"]) > 0
    for axis in ("samp_step", "shad_step"):
        rs = [r for r in rows if r["axis"] == axis]
        assert [float(r["value"]) for r in rs] == [4, 1, 0.25, 0.125]
        iso = [float(r["rmse_vs_axis_finest"]) for r in rs]
        assert all(a > b for a, b in zip(iso, iso[1:])) and iso[-1] == 0, (axis, iso)
        ref = [float(r["rmse"]) for r in rs]
        # at the floor the error moves in its 4th digit either way
        assert all(b <= a * (1 + FLOOR_REL_TOL) for a, b in zip(ref, ref[1:])), (axis, ref)
        assert ref[0] > ref[-1], (axis, ref)
        # halving the step costs work: the finest takes the most samples of the
        # axis (its time, on a shared machine, is the docs' figure, not a test)
        work = "volume_samples" if axis == "samp_step" else "shadow_march_samples"
        assert int(rs[-1][work]) > int(rs[0][work]), (axis, [r[work] for r in rs])
    # the light cache: coarser grids blur the shadows more; off is direct marching
    lc = {r["value"]: r for r in rows if r["axis"] == "light_cache"}
    assert list(lc) == ["16", "64", "off"] and lc["off"]["own"] == "1"
    assert float(lc["16"]["rmse_vs_axis_finest"]) > float(lc["64"]["rmse_vs_axis_finest"]) > 0
    assert int(lc["16"]["light_cache_bytes"]) < int(lc["64"]["light_cache_bytes"])
    assert int(lc["off"]["light_cache_bytes"]) == 0
    md = (tmp_path / "cloud" / "results.md").read_text()
    assert "## Convergence order" in md and "samp_step: order p = " in md
    assert "jitter not swept" not in md  # only the named axes
