# SPDX-License-Identifier: GPL-2.0-or-later
"""The thesis demos (demos/*.blend) and the Cloud hard cases as regression
renders (issue 7).

Each demo is rendered headless as a user would, `blender -b demos/X.blend
-f 1`, at 25 % of its 640x480 for CI, after checking BI Clouds rendered it;
the hard cases come from tests/blender/demo_hard_cases.py.  Images are
compared with stored references (tests/ref/demo_*.png, tests/ref/hard_*.png)
by `idiff`; a difference picture goes to tests/out/<name>_diff.png.

Regenerate the references on purpose (after looking at the new pictures):

    BI_CLOUDS_UPDATE_REFS=1 /usr/bin/python3 -m pytest tests/test_demos.py

which writes tests/out/<name>_diff.png (old reference against new render,
differences x10) before replacing each reference."""
import json
import os
import re
import shutil
import subprocess
import sys

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "blender"))
import addon_runner as R  # noqa: E402

DEMOS = ["clouds", "smoke", "smoke_control", "dust", "smoke_sim"]
# The frame each demo is rendered at: the smoke simulation's baked frame
# (make_demos.py SMOKE_SIM_FRAME, the one frame its cache keeps).
FRAME = {"smoke_sim": 36}
HARD = ["camera_inside", "overlapping", "opaque_inside", "ztransp", "open_mesh",
        "extreme_density", "tiny_step", "huge_step", "ten_slots", "anim_1", "anim_2", "anim_3"]
DEMO_DIR = os.path.join(R.REPO, "demos")
REF_DIR = os.path.join(R.REPO, "tests", "ref")
OUT_DIR = os.path.join(R.REPO, "tests", "out")
PERCENT = 25  # 160x120: each demo in a few seconds
# The renders are deterministic (fixed QMC sequences, images independent of
# tiles and threads), so a reference differs only when the library changes.
# 8-bit PNG: a pixel fails beyond 0.01 (2.5 PNG steps: rounding and float
# reordering stay below), the image when more than 0.2 % of its pixels fail.
# Measured at 160x120: demo_clouds with SampStep 0.25 instead of 0.2 has
# 0.23 % of its pixels over 0.01 (fails); demo_smoke with 6 x 6 shadow rays
# instead of 8 x 8 moves pixels by at most 0.008 (passes: QMC converged).
IDIFF = ["-fail", "0.01", "-failpercent", "0.2", "-warn", "0.004", "-warnpercent", "0.05"]
UPDATE = bool(os.environ.get("BI_CLOUDS_UPDATE_REFS"))
# Adaptive QMC casts more than a third of its N x N rays before it may stop
# (shadow.c): at least 22 of the smoke lamp's 8 x 8 per lit cloud sample.
ADAPTIVE_MIN_RAYS_8X8 = 22
# Smallest per-pixel change between animation frames that counts as "moved".
ANIM_MIN_DIFF = 0.05

pytestmark = [
    pytest.mark.skipif(shutil.which(R.BLENDER) is None, reason="blender not installed"),
    pytest.mark.skipif(not os.path.exists(R.LIB), reason="library not built (tools/build)"),
    pytest.mark.skipif(shutil.which("idiff") is None, reason="idiff (openimageio-tools) missing"),
]


def stats(out):
    """Counters of the 'BI_CLOUDS stats:' lines, as dicts of floats."""
    res = []
    for line in R.lines(out, "BI_CLOUDS stats: "):
        d = {}
        for part in line[len("BI_CLOUDS stats: "):].split(", "):
            words = part.split()
            d[words[0]] = float(words[1])
        res.append(d)
    return res


def compare(name, image):
    """idiff `image` against tests/ref/<name>.png; with BI_CLOUDS_UPDATE_REFS
    the reference is replaced (after writing the diff picture)."""
    ref = os.path.join(REF_DIR, f"{name}.png")
    os.makedirs(OUT_DIR, exist_ok=True)
    diff = os.path.join(OUT_DIR, f"{name}_diff.png")
    if os.path.exists(diff):
        os.remove(diff)
    if not os.path.exists(ref) and not UPDATE:
        pytest.fail(f"no reference {ref}: run BI_CLOUDS_UPDATE_REFS=1 pytest {__file__}")
    if os.path.exists(ref):
        p = subprocess.run(["idiff"] + IDIFF + ["-abs", "-scale", "10", "-o", diff, ref, image],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        print(p.stdout)
    if UPDATE:
        shutil.copy(image, ref)
        print(f"reference {ref} updated; old against new: {diff}")
        return
    assert p.returncode in (0, 1), f"{name}: differs from {ref} (see {diff}):\n{p.stdout}"


def pixels(path):
    import numpy as np
    from PIL import Image
    return np.asarray(Image.open(path).convert("RGB"), dtype=np.float32) / 255.0


# -- the demos -------------------------------------------------------------------

def test_demo_files_are_what_make_demos_builds(tmp_path):
    """demos/*.blend are reproducible: make_demos.py builds the same content
    (every setting, matrix, material, slot, texture, lamp), and each is
    640x480, OSA off, view transform Standard, engine BI_CLOUDS."""
    gen = tmp_path / "gen"
    R.run(["-b", "--factory-startup", "--addons", "bi_clouds", "--python-exit-code", "1",
           "--python", os.path.join(DEMO_DIR, "make_demos.py"), "--", str(gen)], tmp_path)
    files = [os.path.join(DEMO_DIR, f"demo_{n}.blend") for n in DEMOS]
    files += [str(gen / f"demo_{n}.blend") for n in DEMOS]
    rc, out = R.script("demo_summary.py", tmp_path, *files)
    got = [json.loads(l.split(" ", 2)[2]) for l in R.lines(out, "SUMMARY ")]
    assert len(got) == 2 * len(DEMOS), out[-3000:]
    for name, stored, built in zip(DEMOS, got[:len(DEMOS)], got[len(DEMOS):]):
        differ = sorted(k for k in stored if stored[k] != built.get(k))
        assert not differ, f"demos/demo_{name}.blend is stale in {differ}: rerun make_demos.py"
        assert stored["render"]["engine"] == "BI_CLOUDS"
        assert (stored["render"]["resolution_x"], stored["render"]["resolution_y"],
                stored["render"]["resolution_percentage"]) == (640, 480, 100)
        assert stored["scene"]["use_osa"] is False and stored["view_transform"] == "Standard"
        clouds = [m for m in stored["materials"].values() if m["type"] == "CLOUD"]
        assert clouds and all(m["slots"] for m in clouds), name
    by = dict(zip(DEMOS, got))
    smoke_lamps = by["smoke"]["lights"].values()
    assert [(la["bi_clouds"]["shadow_ray_samples"], la["shadow_soft_size"] > 0)
            for la in smoke_lamps] == [(8, True)]
    slots = by["smoke_control"]["materials"]["ShapedSmoke"]["slots"]
    spheres = [sl for sl in slots if sl["texture_coords"] == "OBJECT"]
    assert len(spheres) == 4 and len(slots) == 5
    assert all(by["smoke_control"]["textures"][sl["texture"]]["progression"] == "SPHERICAL"
               and by["smoke_control"]["objects"][sl["object"]]["type"] == "EMPTY"
               for sl in spheres)
    assert len({sl["object"] for sl in spheres}) == 4
    assert len(by["clouds"]["materials"]["Clouds"]["slots"]) == 3
    sim = by["smoke_sim"]
    [dom] = [o for o in sim["objects"].values() if o["modifiers"]
             and o["modifiers"][0].get("fluid_type") == "DOMAIN"]
    ds = dom["modifiers"][0]["domain_settings"]
    assert (ds["domain_type"], ds["resolution_max"]) == ("GAS", 48)
    assert ds["cache_directory"] == "//demo_smoke_sim_cache"
    assert sim["frames"][2] == FRAME["smoke_sim"]
    flame = sim["textures"]["Flame"]["bi_clouds"]
    assert flame["use_voxel_data"] and flame["domain_grid"] == "FLAME"
    assert sim["textures"]["Flame"]["use_color_ramp"]
    cache = os.path.join(DEMO_DIR, "demo_smoke_sim_cache")
    kept = sorted(f for _r, _d, fs in os.walk(cache) for f in fs)
    assert kept == ["config_0036.uni", "fluid_data_0036.vdb"], kept


@pytest.mark.parametrize("name", DEMOS)
def test_demo_render_matches_reference(tmp_path, name):
    blend = os.path.join(DEMO_DIR, f"demo_{name}.blend")
    rc, out = R.run(["-b", "--factory-startup", "--addons", "bi_clouds", blend,
                     "--python-expr", "import bpy; "
                     f"bpy.context.scene.render.resolution_percentage = {PERCENT}",
                     "-o", str(tmp_path / f"{name}_"), "-F", "PNG", "-f",
                     str(FRAME.get(name, 1))], tmp_path)
    w, h = 640 * PERCENT // 100, 480 * PERCENT // 100
    line = R.lines(out, R.ENGINE_LINE)
    assert line and line[0].startswith(f"BI_CLOUDS: rendered {w}x{h} in "), out[-3000:]
    print(line[0])
    st = stats(out)[0]
    for k in ("cloud_segments", "volume_samples", "lit_samples", "texture_evals",
              "shadow_rays"):
        assert st[k] > 0, (k, st)
    if name == "smoke":  # the soft 8-sample QMC shadow
        assert st["shadow_rays"] >= ADAPTIVE_MIN_RAYS_8X8 * st["lit_samples"], st
    assert "BI_CLOUDS warning" not in out, out[-3000:]
    compare(f"demo_{name}", str(tmp_path / f"{name}_{FRAME.get(name, 1):04d}.png"))


# -- the hard cases ----------------------------------------------------------------

@pytest.fixture(scope="module")
def hard(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("hard")
    rc, out = R.script("demo_hard_cases.py", tmp, tmp)
    assert "HARD_CASES done" in out, out[-3000:]
    cases, cur = {}, None
    for line in out.splitlines():
        if line.startswith("CASE "):
            cur = line[5:].strip()
            cases[cur] = []
        elif cur:
            cases[cur].append(line)
    return tmp, {k: "\n".join(v) for k, v in cases.items()}


def exr_stats(path):
    """{channel: (min, max, nan count, inf count)} from oiiotool --stats."""
    info = subprocess.run(["oiiotool", "--info", "-v", "--stats", str(path)],
                          stdout=subprocess.PIPE, text=True, check=True).stdout
    chans = re.search(r"channel list: (.*)", info).group(1).split(", ")
    rows = [[float(v) for v in re.search(rf"Stats {k}: (.*?)\s*(\(|$)", info, re.M)
             .group(1).split()] for k in ("Min", "Max", "NanCount", "InfCount")]
    return {c.split(".", 1)[1]: tuple(r[i] for r in rows) for i, c in enumerate(chans)}


@pytest.mark.parametrize("case", HARD)
def test_hard_case(hard, case):
    tmp, out = hard
    text = out[case]
    assert R.ENGINE_LINE in text, text
    st = stats(text)[0]
    ch = exr_stats(tmp / f"hard_{case}.exr")
    for c, (lo, hi, nan, inf) in ch.items():
        assert nan == 0 and inf == 0, f"{case}: {c} has {nan:.0f} NaN, {inf:.0f} Inf"
    for c in ("Combined.R", "Combined.G", "Combined.B", "Cloud.R"):
        assert ch[c][0] >= 0.0, (case, c, ch[c])
    for c in ("Combined.A", "Cloud.A", "Shadow.R"):  # fractions
        assert 0.0 <= ch[c][0] and ch[c][1] <= 1.0 + 1e-6, (case, c, ch[c])
    assert st["cloud_segments"] > 0 and ch["Cloud.A"][1] > 0.1, (st, ch["Cloud.A"])
    warnings = R.lines(text, "BI_CLOUDS warning")
    if case == "open_mesh":
        assert any("OpenBox" in w and "not closed" in w for w in warnings), text
    elif case == "tiny_step":
        for field in ("samp_step", "shad_step"):
            assert any(f"{field} 1e-06 is below" in w for w in warnings), text
    else:
        assert not warnings, text
    if case == "camera_inside":  # every camera ray starts in the medium
        assert st["cloud_segments"] >= st["camera_samples"], st
    if case == "huge_step":  # one sample per segment
        assert st["volume_samples"] == st["cloud_segments"], st
    if case in ("ten_slots", "extreme_density"):  # a full shadow on the ground
        assert ch["Shadow.R"][0] < 1e-4, ch["Shadow.R"]
    compare(f"hard_{case}", str(tmp / f"hard_{case}.png"))


def test_hard_case_object_mapping_moves_over_frames(hard):
    tmp, _ = hard
    frames = [pixels(tmp / f"hard_anim_{f}.png") for f in (1, 2, 3)]
    for a, b in ((0, 1), (1, 2), (0, 2)):
        d = abs(frames[a] - frames[b]).max()
        assert d > ANIM_MIN_DIFF, f"frames {a + 1} and {b + 1} differ by only {d:.4f}"
