# SPDX-License-Identifier: GPL-2.0-or-later
"""The Cloud material (issue 5): closed forms of the march and of the single-
scattering convention, numerical stability in the hard cases, and the
counters that prove only the work a scene calls for is done."""
import math
import os

import numpy as np
import pytest

import relib

SIGMA = 0.7


def cloud_scene(w=16, h=12, density=SIGMA, step=0.1, shad_step=0.1, color=(1, 0.5, 0.25),
                size=1.0, sun=None, ortho=True, **mat):
    """A cube of half size `size` at the origin with a Cloud material, seen by
    an orthographic camera looking down -Z from z = 6, black world."""
    s = relib.base_scene(w, h, alpha_mode="PREMUL")
    if ortho:
        s["camera"] = {"matrix": relib.translate(0, 0, 6), "type": "ORTHO", "ortho_scale": 4 * size,
                       "clip_end": 1000}
    s["world"] = {"horizon": [0, 0, 0], "ambient": [0, 0, 0]}
    m = {"name": "C", "type": "CLOUD", "density": density, "samp_step": step,
         "shad_step": shad_step, "shad_density": density, "color": list(color), "amb": 0}
    m.update(mat)
    s["materials"] = [m]
    s["meshes"] = [relib.cube_mesh(size=size)]
    s["objects"] = [{"name": "Cloud", "mesh": "Cube", "materials": ["C"],
                     "matrix": relib.translate(0, 0, 0)}]
    if sun is not None:
        s["lamps"] = [{"name": "Sun", "type": "SUN", "energy": sun, "use_shadow": True,
                       "matrix": relib.translate(0, 0, 10)}]
    return s


def gradient_texture(name="Grad"):
    """A Blend texture: intensity rising linearly along X across the Orco cube."""
    return {"name": name, "type": "BLEND", "progression": "LINEAR"}


def textured(scene, tex=None, **slot):
    """Add a texture slot mapping to Alpha.  BI blends DVar (1) into Alpha
    with the texture as the factor, so the material's own alpha is set to 0
    and the density follows the texture: A = tin * factor."""
    s = relib.variant(scene)
    s["materials"][0]["alpha"] = 0.0
    tex = tex or gradient_texture()
    s["textures"] = s.get("textures", []) + [tex]
    m = dict({"texture": tex["name"], "map_alpha": 1, "map_color": 0}, **slot)
    s["materials"][0].setdefault("mtex", []).append(m)
    return s


def all_finite(r):
    for name, p in r.passes.items():
        assert np.all(np.isfinite(p)), f"{name} has NaN or Inf"


def centre(r):
    return r.rgba[r.height // 2, r.width // 2]


# ---------------------------------------------------------------- closed forms

@pytest.mark.parametrize("step", [0.3, 0.7, 3.0, 0.013])
def test_slab_transmittance_exact(step):
    """alpha = 1 - exp(-sigma L) for any step, L = 2 not a multiple of it
    (3.0: a step longer than the segment still integrates all of it)."""
    r = relib.render(cloud_scene(step=step))
    all_finite(r)
    assert centre(r)[3] == pytest.approx(1 - math.exp(-SIGMA * 2), abs=2e-6)
    assert r.stats["volume_samples"] > 0 and r.stats["shadow_rays"] == 0


def test_single_scattering_sun_is_exact_at_any_step():
    """Sun from above, camera from above: RGB = c E / 2 (1 - exp(-2 sigma L))
    (the single-scattering solution times 4 pi).  The sun's light falls
    exponentially along the ray, which each cell integrates exactly
    (cloud_cell.h, issue 16): the error is float rounding at every step (it
    fell quadratically with the step under the midpoint rule), but for cells
    thinner than CLOUD_MIDPOINT_TAU (0.05: step 0.05 here), which keep the
    midpoint rule, off by x^2 / 8 = 3e-4 (1 / cosh(x / 2))."""
    E, L = 2.0, 2.0
    exact = E / 2 * (1 - math.exp(-2 * SIGMA * L))
    for st in [0.4, 0.2, 0.1, 0.05, 3.0]:
        r = relib.render(cloud_scene(step=st, shad_step=st, sun=E))
        all_finite(r)
        c = centre(r)
        assert c[1] == pytest.approx(0.5 * c[0], rel=1e-5)  # albedo colour
        x = SIGMA * st
        assert c[0] == pytest.approx(exact, rel=1e-6 if x > 0.05 else 1.1 * x * x / 8), st


def test_emission_only():
    """No lamps: RGB = Emission * Emit * c * (1 - exp(-sigma L)) (thesis eq. 11)."""
    r = relib.render(cloud_scene(step=0.37, emit=0.5, emission=2.0))
    c = centre(r)
    a = 1 - math.exp(-SIGMA * 2)
    assert c[:3] == pytest.approx([a, 0.5 * a, 0.25 * a], rel=1e-5)
    assert r.stats["shadow_rays"] == 0


def test_ambient_term():
    r = relib.render(relib.variant(cloud_scene(step=0.37, amb=0.5), world={"ambient": [0.2, 0.2, 0.2]}))
    a = 1 - math.exp(-SIGMA * 2)
    assert centre(r)[0] == pytest.approx(0.5 * 0.2 * a, rel=1e-5)


# ----------------------------------------------------------- step convergence

def shadow_scene(shad_step, step=0.05):
    """A textured cloud lit from the side (sun along -X): self-shadowing
    through a varying density, seen from above."""
    noise = {"name": "Noise", "type": "CLOUDS", "noise_scale": 0.6, "noise_depth": 1}
    s = textured(cloud_scene(w=20, h=16, step=step, shad_step=shad_step, density=2.0, sun=1.0),
                 tex=noise)
    s["lamps"][0]["matrix"] = relib.look_at((10, 0.3, 0.2), (0, 0, 0))
    return s


def test_shadow_step_error_falls_at_least_linearly():
    ref = relib.render(shadow_scene(0.002)).rgba
    steps, errs = [0.4, 0.2, 0.1, 0.05], []
    for st in steps:
        r = relib.render(shadow_scene(st))
        assert r.stats["shadow_march_samples"] > 0
        errs.append(float(np.sqrt(np.mean((r.rgba - ref) ** 2))))
    order = np.polyfit(np.log(steps), np.log(errs), 1)[0]
    assert order >= 0.9, (errs, order)


def test_samp_step_error_falls_at_least_linearly_and_mean_does_not_drift():
    """SampStep alone (no self-shadowing, whose ShadStep grid moves with the
    sample points): RMSE against a converged render falls at least linearly;
    the image mean stays within 1% of the converged one at every step."""
    def sc(st):
        s = shadow_scene(0.05, step=st)
        s["lamps"][0]["use_shadow"] = False
        return s
    ref = relib.render(sc(0.004)).rgba
    steps, errs, means = [0.4, 0.2, 0.1, 0.05], [], []
    for st in steps:
        r = relib.render(sc(st)).rgba
        errs.append(float(np.sqrt(np.mean((r - ref) ** 2))))
        means.append(float(r[..., :3].mean()))
    order = np.polyfit(np.log(steps), np.log(errs), 1)[0]
    assert order >= 0.9, (errs, order)
    ref_mean = float(ref[..., :3].mean())
    for st, m in zip(steps, means):
        assert abs(m - ref_mean) < 0.01 * ref_mean, (st, m, ref_mean)


def test_jitter_trades_stripes_for_noise_with_the_same_mean():
    base = shadow_scene(0.1, step=0.25)
    on = relib.variant(base)
    on["materials"][0]["jitter"] = True
    a, b = relib.render(base).rgba, relib.render(on).rgba
    all_finite(relib.render(on))
    assert not np.array_equal(a, b)
    assert abs(a[..., :3].mean() - b[..., :3].mean()) < 0.02 * a[..., :3].mean()


# ------------------------------------------------------------------- extremes

def test_huge_density_saturates_without_nan():
    r = relib.render(cloud_scene(density=1e6, sun=3.0))
    all_finite(r)
    inside = r.rgba[3:-3, 4:-4]
    assert np.all(inside[..., 3] == 1.0)


@pytest.mark.parametrize("density", [1e-3, 1e-6, 1e-9])
def test_tiny_density_is_continuous(density):
    r = relib.render(cloud_scene(density=density, step=0.3))
    all_finite(r)
    assert centre(r)[3] == pytest.approx(-math.expm1(-density * 2), rel=1e-3)


def test_zero_density_is_empty_and_skips_lighting():
    r = relib.render(cloud_scene(density=0.0, sun=1.0))
    assert np.all(r.rgba == 0)
    st = r.stats
    assert st["volume_samples"] > 0 and st["lit_samples"] == 0
    assert st["empty_samples_skipped"] == st["volume_samples"]
    assert st["shadow_rays"] == 0


def test_tiny_step_is_capped_with_a_warning():
    r = relib.render(cloud_scene(w=8, h=6, step=1e-6))
    assert any("material 'C'" in w and "samp_step" in w for w in r.warnings), r.warnings
    assert centre(r)[3] == pytest.approx(1 - math.exp(-SIGMA * 2), abs=1e-5)
    # at most CLOUD_MAX_SEGMENT_SAMPLES (10000) per segment, one segment per sample
    assert r.stats["volume_samples"] <= 10001 * r.stats["camera_samples"]


def test_coordinates_near_1e6_match_the_origin():
    """The same scene moved 1e6 away renders the same (perspective rays all
    start at the camera, vertices are traced relative to it, the march runs
    in double)."""
    base = textured(cloud_scene(w=20, h=16, sun=1.0, step=0.05, shad_step=0.05, ortho=False))
    base["camera"] = {"matrix": relib.translate(0, 0, 6), "lens": 50}
    far = relib.variant(base)
    off = (1e6, -1e6, 2e5)
    far["camera"]["matrix"] = relib.translate(off[0], off[1], off[2] + 6)
    far["objects"][0]["matrix"] = relib.translate(*off)
    far["lamps"][0]["matrix"] = relib.translate(off[0], off[1], off[2] + 10)
    a, b = relib.render(base), relib.render(far)
    all_finite(b)
    inner = (slice(3, -3), slice(3, -3))
    assert np.max(np.abs(a.rgba[inner] - b.rgba[inner])) < 2e-3


@pytest.mark.parametrize("k", [0.1, 10.0])
def test_scene_scaled_by_k_with_density_over_k_is_the_same(k):
    def sc(k):
        s = textured(cloud_scene(w=20, h=16, size=k, density=2.0 / k, step=0.05 * k,
                                 shad_step=0.05 * k, sun=1.0))
        s["materials"][0]["shad_density"] = 2.0 / k
        s["lamps"][0]["matrix"] = relib.look_at((10 * k, 3 * k, 4 * k), (0, 0, 0))
        s["camera"]["matrix"] = relib.translate(0, 0, 6 * k)
        s["camera"]["clip_start"] = 0.1 * k
        s["camera"]["clip_end"] = 1000 * k
        return s
    a, b = relib.render(sc(1.0)), relib.render(sc(k))
    assert np.max(np.abs(a.rgba - b.rgba)) < 1e-4


# ------------------------------------------------------------ cloud memory

def camera_inside(nested):
    s = cloud_scene(w=9, h=9, ortho=False, size=3.0)
    s["camera"] = {"matrix": relib.translate(0, 0, 0), "lens": 35, "clip_start": 0.1,
                   "clip_end": 100}
    if nested:
        s["materials"].append(dict(s["materials"][0], name="C2", density=0.3))
        s["meshes"].append(relib.cube_mesh("Small", 1.5))
        s["objects"].append({"name": "Inner", "mesh": "Small", "materials": ["C2"],
                             "matrix": relib.translate(0, 0, 0)})
    return s


def test_camera_inside_one_cloud():
    r = relib.render(camera_inside(False))
    # the centre ray starts on the near plane (0.1) and leaves at z = -3
    assert centre(r)[3] == pytest.approx(1 - math.exp(-SIGMA * 2.9), rel=1e-5)


def test_a_near_plane_inside_a_cloud_opens_it():
    """The camera 0.05 outside the cube's top face, its near plane at 0.1:
    the centre ray starts inside the cloud (z = 0.95), after the face it came
    through, so the medium opens at the start; a camera whose near plane
    could reach no cloud skips that test for every ray, and this one must
    not."""
    s = cloud_scene(w=9, h=9, ortho=False)
    s["camera"] = {"matrix": relib.translate(0, 0, 1.05), "lens": 35, "clip_start": 0.1,
                   "clip_end": 100}
    r = relib.render(s)
    assert centre(r)[3] == pytest.approx(1 - math.exp(-SIGMA * 1.95), rel=1e-5)
    far = relib.render(relib.variant(s, camera={"clip_start": 0.01}))
    assert centre(far)[3] == pytest.approx(1 - math.exp(-SIGMA * 2.0), rel=1e-5)


def test_camera_inside_two_clouds():
    r = relib.render(camera_inside(True))
    tau = SIGMA * 2.9 + 0.3 * 1.4
    assert centre(r)[3] == pytest.approx(1 - math.exp(-tau), rel=1e-5)


def test_overlapping_clouds_equal_one_cloud_with_summed_density():
    """Two coincident clouds (densities 0.5 and 1.5, colours mixed by density)
    render as one cloud of density 2 and the density-weighted colour, with
    self-shadowing through both."""
    two = cloud_scene(w=20, h=16, density=0.5, sun=1.0, color=(1, 0, 0))
    two["lamps"][0]["matrix"] = relib.look_at((10, 3, 4), (0, 0, 0))
    two["materials"].append(dict(two["materials"][0], name="C2", density=1.5,
                                 shad_density=1.5, color=[0, 0, 1]))
    two["objects"].append({"name": "Cloud2", "mesh": "Cube", "materials": ["C2"],
                           "matrix": relib.translate(0, 0, 0)})
    one = relib.variant(two)
    one["objects"] = one["objects"][:1]
    one["materials"] = [dict(two["materials"][0], density=2.0, shad_density=2.0,
                             color=[0.25, 0, 0.75])]
    a, b = relib.render(two), relib.render(one)
    assert np.max(np.abs(a.rgba - b.rgba)) < 2e-5


def test_partly_overlapping_clouds_sum_optical_depth():
    s = cloud_scene(w=16, h=12)
    s["materials"].append(dict(s["materials"][0], name="C2", density=0.4))
    s["objects"].append({"name": "Cloud2", "mesh": "Cube", "materials": ["C2"],
                         "matrix": relib.translate(0, 0, -1.5)})
    r = relib.render(s)
    # the centre ray: 1.5 in the first only, 0.5 in both, 1.5 in the second only
    tau = SIGMA * 1.5 + (SIGMA + 0.4) * 0.5 + 0.4 * 1.5
    assert centre(r)[3] == pytest.approx(1 - math.exp(-tau), rel=1e-5)


def surface_inside(ztransp):
    s = cloud_scene(w=16, h=12, step=0.23, emit=1.0, emission=1.0, color=(1, 1, 1))
    s["materials"].append({"name": "Plate", "color": [0, 1, 0], "shadeless": True,
                           "ztransp": ztransp, "alpha": 0.5 if ztransp else 1.0})
    s["meshes"].append(relib.quad_mesh("Plate", 0.5))
    s["objects"].append({"name": "Plate", "mesh": "Plate", "materials": ["Plate"],
                         "matrix": relib.translate(0, 0, 0)})
    return s


def test_opaque_surface_inside_a_cloud():
    r = relib.render(surface_inside(False))
    c = centre(r)
    a = 1 - math.exp(-SIGMA)  # the cloud in front of the plate
    assert c[3] == pytest.approx(1.0, abs=1e-6)
    assert c[:3] == pytest.approx([a, a + (1 - a), a], rel=1e-5)
    assert r.stats["surface_shades"] > 0


def test_ztransp_surface_inside_a_cloud():
    r = relib.render(surface_inside(True))
    c = centre(r)
    a = 1 - math.exp(-SIGMA)
    T1 = 1 - a
    # front half, the half-transparent plate, the back half behind it
    red = a + T1 * 0.5 * a
    green = a + T1 * 0.5 * 1.0 + T1 * 0.5 * a
    assert c[:3] == pytest.approx([red, green, red], rel=1e-5)
    assert c[3] == pytest.approx(1 - T1 * 0.5 * T1, rel=1e-5)


def test_ztransp_surface_behind_a_cloud():
    s = cloud_scene(w=16, h=12, step=0.23, emit=1.0, emission=1.0, color=(1, 1, 1))
    s["materials"].append({"name": "Plate", "color": [0, 1, 0], "shadeless": True,
                           "ztransp": True, "alpha": 0.5})
    s["meshes"].append(relib.quad_mesh("Plate", 2.0))
    s["objects"].append({"name": "Plate", "mesh": "Plate", "materials": ["Plate"],
                         "matrix": relib.translate(0, 0, -2)})
    c = centre(relib.render(s))
    a = 1 - math.exp(-2 * SIGMA)
    assert c[:3] == pytest.approx([a, a + (1 - a) * 0.5, a], rel=1e-5)


def test_open_mesh_warns_and_is_deterministic():
    s = cloud_scene(w=16, h=12, sun=1.0)
    me = s["meshes"][0]
    me["triangles"] = me["triangles"][6:]  # drop the bottom face (-Z)
    a, b = relib.render(s), relib.render(s)
    assert any("object 'Cloud'" in w and "not closed" in w for w in a.warnings), a.warnings
    all_finite(a)
    assert np.array_equal(a.rgba, b.rgba)
    # the medium ends at the mesh's bounds: the centre ray sees at most 2 units
    assert centre(a)[3] <= 1 - math.exp(-SIGMA * 2) + 1e-6


def test_inward_facing_mesh_renders_as_outward():
    s = cloud_scene(w=16, h=12)
    t = s["meshes"][0]["triangles"]
    s["meshes"][0]["triangles"] = [v for i in range(0, len(t), 3) for v in (t[i], t[i + 2], t[i + 1])]
    assert centre(relib.render(s))[3] == pytest.approx(1 - math.exp(-SIGMA * 2), abs=2e-6)


def test_lamp_inside_a_cloud():
    def sc(sd):
        s = cloud_scene(w=16, h=12, sun=None, size=2.0, shad_density=sd)
        s["lamps"] = [{"name": "Bulb", "type": "LOCAL", "energy": 1.0, "use_shadow": True,
                       "matrix": relib.translate(0.3, 0.2, 0.1)}]
        return s
    lit, dim = relib.render(sc(0.0)), relib.render(sc(SIGMA))
    all_finite(dim)
    assert dim.stats["shadow_rays"] > 0
    assert np.all(dim.rgba[..., 0] <= lit.rgba[..., 0] + 1e-6)
    assert dim.rgba[..., 0].sum() < 0.9 * lit.rgba[..., 0].sum()


def test_forward_scattering_is_brighter_toward_the_sun():
    def sc(phase, g):
        s = cloud_scene(w=8, h=6, sun=1.0, phase=phase, asymmetry=g)
        s["lamps"][0]["matrix"] = relib.translate(0, 0, -10)  # behind the cloud, facing the camera
        s["lamps"][0]["matrix"] = relib.look_at((0, 0, -10), (0, 0, 0))
        return s
    iso = centre(relib.render(sc("ISOTROPIC", 0.0)))[0]
    fwd = centre(relib.render(sc("HENYEY_GREENSTEIN", 0.95)))[0]
    back = centre(relib.render(sc("HENYEY_GREENSTEIN", -0.95)))[0]
    assert fwd > 10 * iso > 10 * back
    for ph in ("RAYLEIGH", "SCHLICK"):
        all_finite(relib.render(sc(ph, 0.95)))


# ----------------------------------------------------------------- shadows

def ground_scene(slots=1, tex_alpha=True):
    """A textured cloud above a ground plane, sun from above: the cloud's
    shadow on the ground."""
    s = cloud_scene(w=24, h=18, density=3.0, sun=1.0, size=1.0, ortho=True)
    s["camera"]["ortho_scale"] = 6
    s["camera"]["matrix"] = relib.look_at((0, -6, 8), (0, 0, -1.5))
    s["materials"].append({"name": "Ground", "color": [0.8, 0.8, 0.8]})
    s["meshes"].append(relib.quad_mesh("Ground", 4.0))
    s["objects"].append({"name": "Ground", "mesh": "Ground", "materials": ["Ground"],
                         "matrix": relib.translate(0, 0, -2)})
    return s


def test_clouds_cast_shadows_on_surfaces():
    s = textured(ground_scene())
    r = relib.render(s)
    no = relib.variant(s)
    no["materials"][0]["shad_density"] = 0.0
    r0 = relib.render(no)
    assert r.stats["shadow_march_samples"] > 0 and r0.stats["shadow_march_samples"] == 0
    sh = r.passes["Shadow"]
    assert sh.min() < 0.5 and sh.max() == pytest.approx(1.0)
    assert np.all(r0.passes["Shadow"] > 0.999)
    assert r.rgba[..., 0].sum() < r0.rgba[..., 0].sum()


def test_ten_slots_cast_the_whole_shadow():
    """The thesis's fault (only the first slots shadowed) must not exist: ten
    Add slots of a tenth each equal one Mix slot of the whole."""
    one = textured(ground_scene(), alpha=1.0)
    one["materials"][0]["alpha"] = 0.0
    ten = relib.variant(one)
    ten["materials"][0]["mtex"] = [dict(one["materials"][0]["mtex"][0], blend_type="ADD",
                                        alpha_factor=0.1) for _ in range(10)]
    a, b = relib.render(one), relib.render(ten)
    assert b.stats["texture_evals"] > 0
    assert np.max(np.abs(a.passes["Shadow"] - b.passes["Shadow"])) < 1e-4
    assert np.max(np.abs(a.rgba - b.rgba)) < 1e-4
    assert a.passes["Shadow"].min() < 0.5


def test_objects_cast_shadows_into_clouds():
    s = cloud_scene(w=20, h=16, sun=1.0, density=0.5)
    s["materials"].append({"name": "Blocker", "color": [1, 1, 1]})
    s["meshes"].append(relib.quad_mesh("Blocker", 0.5))
    s["objects"].append({"name": "Blocker", "mesh": "Blocker", "materials": ["Blocker"],
                         "matrix": relib.translate(0, 0, 3)})
    s["camera"]["matrix"] = relib.look_at((0, -8, 0), (0, 0, 0))  # side view
    r = relib.render(s)
    cloud = r.passes["Cloud"]
    # the shaft under the blocker is darker than the cloud beside it
    mid = cloud[r.height // 2]
    assert mid[r.width // 2, 0] < 0.8 * mid[r.width // 2 + 3, 0]


def test_cloud_pass_is_the_clouds_share_of_combined():
    s = surface_inside(True)
    s["lamps"] = []
    r = relib.render(s)
    cl = r.passes["Cloud"]
    # Combined = Cloud + the plate seen through the cloud's front half
    a = 1 - math.exp(-SIGMA)
    plate = (1 - a) * 0.5
    c = cl[r.height // 2, r.width // 2]
    assert c[1] == pytest.approx(centre(r)[1] - plate, rel=1e-5)
    assert c[3] == pytest.approx(centre(r)[3] - plate, rel=1e-5)


# -------------------------------------------------------------- invariance

def test_tile_and_thread_invariance():
    s = textured(ground_scene())
    s["materials"][0]["jitter"] = True
    s["lamps"][0].update(shadow_soft_size=0.5, shadow_ray_samples=2)
    a = relib.render(relib.variant(s, settings={"tile_x": 8, "tile_y": 9, "threads": 1, "osa": 5}))
    b = relib.render(relib.variant(s, settings={"tile_x": 64, "tile_y": 64, "threads": 2, "osa": 5}))
    for name in a.passes:
        assert np.array_equal(a.passes[name], b.passes[name]), name


# ---------------------------------------------------------------- counters

def test_no_cloud_work_where_no_cloud_is_seen():
    s = ground_scene()
    s["objects"][0]["matrix"] = relib.translate(0, 40, 0)  # far outside the view and the light paths
    st = relib.render(s).stats
    for k in ("cloud_segments", "volume_samples", "lit_samples", "shadow_march_samples"):
        assert st[k] == 0, k
    assert st["surface_shades"] > 0


def test_clouds_off_does_no_cloud_work():
    s = textured(ground_scene())
    st = relib.render(relib.variant(s, settings={"use_clouds": False})).stats
    assert st["cloud_segments"] == st["volume_samples"] == st["shadow_march_samples"] == 0
    assert st["texture_evals"] == 0


def test_no_shadow_rays_without_shadow_lamps_or_receivers():
    s = textured(cloud_scene(sun=1.0))
    s["lamps"][0]["use_shadow"] = False
    st = relib.render(s).stats
    assert st["lit_samples"] > 0 and st["shadow_rays"] == 0
    s = textured(cloud_scene(sun=1.0, receive_shadow=False))
    st = relib.render(s).stats
    assert st["lit_samples"] > 0 and st["shadow_rays"] == 0
    st = relib.render(relib.variant(textured(cloud_scene(sun=1.0)), settings={"use_shadows": False})).stats
    assert st["shadow_rays"] == 0


def test_no_texture_work_for_zero_factor_slots():
    s = textured(cloud_scene(), alpha_factor=0.0)
    st = relib.render(s).stats
    assert st["volume_samples"] > 0 and st["texture_evals"] == 0


def test_counters_add_up():
    s = textured(cloud_scene(sun=1.0), tex={"name": "Half", "type": "BLEND", "progression": "LINEAR",
                                             "contrast": 5.0})
    st = relib.render(s).stats
    assert st["empty_samples_skipped"] > 0 and st["lit_samples"] > 0
    assert st["volume_samples"] == st["lit_samples"] + st["empty_samples_skipped"]
    assert st["texture_evals"] >= st["volume_samples"]
    assert st["shadow_rays"] == st["lit_samples"]  # one sharp sun, one ray per lit sample


def test_depth_cutoff_stops_the_march():
    """Marching stops once T falls below the cutoff: fewer samples, alpha at
    least 1 - cutoff, the front of the cloud unchanged."""
    full = relib.render(cloud_scene(density=3.0, step=0.05))
    cut = relib.render(cloud_scene(density=3.0, step=0.05, depth_cutoff=0.2))
    assert cut.stats["volume_samples"] < 0.6 * full.stats["volume_samples"]
    a = centre(cut)[3]
    assert 0.8 <= a <= 0.8 + 3.0 * 0.05


# ------------------------------------------------------ provably empty space

def smoke_control_scene(**settings):
    """A cube cloud shaped by two Blend Sphere slots (Add) times Clouds noise
    (Multiply), lit by a sun with shadows: most of the cube is provably empty."""
    s = cloud_scene(w=32, h=24, size=2.0, density=3.0, sun=2.0, step=0.05, shad_step=0.05,
                    alpha=0.0)
    s["textures"] = [{"name": "Ball", "type": "BLEND", "progression": "SPHERICAL"},
                     {"name": "Puff", "type": "CLOUDS", "noise_scale": 0.4, "noise_depth": 2}]
    s["materials"][0]["mtex"] = [
        {"texture": "Ball", "map_alpha": 1, "map_color": 0, "blend_type": "ADD",
         "scale": [2, 2, 2], "offset": [0.3, 0, 0]},
        {"texture": "Ball", "map_alpha": 1, "map_color": 0, "blend_type": "ADD",
         "scale": [2.5, 2.5, 2.5], "offset": [-0.35, 0.2, -0.1]},
        {"texture": "Puff", "map_alpha": 1, "map_color": 0, "blend_type": "MULTIPLY"}]
    s["settings"].update(settings)
    return s


@pytest.mark.parametrize("extra", [{}, {"use_light_cache": True, "light_cache_resolution": 24},
                                   {"osa": 5}])
def test_empty_space_skipping_changes_no_pixel(extra):
    on = relib.render(smoke_control_scene(**extra))
    off = relib.render(smoke_control_scene(use_empty_skip=False, **extra))
    for name in on.passes:
        assert np.array_equal(on.passes[name], off.passes[name]), name
    assert on.stats["samples_proven_empty"] > 0 and off.stats["samples_proven_empty"] == 0
    assert on.stats["texture_evals"] < 0.7 * off.stats["texture_evals"]
    assert on.rgba[..., 3].max() > 0.3  # the spheres are there


def test_no_empty_space_claimed_for_a_homogeneous_cloud():
    st = relib.render(cloud_scene(sun=1.0)).stats
    assert st["samples_proven_empty"] == 0
    assert st["empty_cells_bounded"] == 0  # no texture: no grid


def grid_cells(st):
    """Cells of the empty grid settled: bounded, or shown dense by their centre."""
    return st["empty_cells_bounded"] + st["empty_cells_dense"]


def test_a_grid_without_an_empty_cell_is_looked_up_nowhere():
    """The empty grid is settled in full before the render; kept where some
    cell is empty (every sample looked up in it), dropped where none is: a
    noise texture reaches 0 nowhere over a whole cell, so no sample pays for
    a look-up, and no pixel changes."""
    cells = 16 ** 3
    shaped = relib.render(smoke_control_scene())
    assert grid_cells(shaped.stats) == cells
    assert shaped.stats["empty_grid_lookups"] == shaped.stats["volume_samples"] + \
        shaped.stats["shadow_march_samples"]
    assert shaped.stats["samples_proven_empty"] > 0
    noise = textured(cloud_scene(sun=1.0), {"name": "N", "type": "CLOUDS", "noise_scale": 0.4})
    on = relib.render(noise)
    assert grid_cells(on.stats) == cells and on.stats["empty_cells_proven"] == 0
    assert on.stats["empty_grid_lookups"] == 0 and on.stats["samples_proven_empty"] == 0
    assert on.stats["volume_samples"] > 0
    off = relib.render(relib.variant(noise, settings={"use_empty_skip": False}))
    assert grid_cells(off.stats) == 0 and off.stats["empty_grid_lookups"] == 0
    for name in on.passes:
        assert np.array_equal(on.passes[name], off.passes[name]), name


def test_a_grid_whose_empty_cells_lie_outside_the_mesh_is_dropped():
    """demo_smoke's column: its Blend sphere is 0 only in the bounding box's
    corners, outside the cylinder, where no sample is ever taken; the grid is
    dropped (no look-ups), while demo_smoke_control-like Blend spheres inside
    a box keep theirs (the test above)."""
    from test_packets import demo_smoke_noshadow
    scene = demo_smoke_noshadow()
    scene["settings"]["percentage"] = 25
    st = relib.render(scene).stats
    assert grid_cells(st) == 16 ** 3 and st["empty_cells_proven"] > 0
    assert st["empty_grid_lookups"] == 0 and st["volume_samples"] > 0
    assert st["samples_proven_empty"] == 0
    # the column's Blend sphere is above 0 at most cells' centres: those
    # need no bound (measured: 3206 of the 4096)
    assert st["empty_cells_dense"] > 16 ** 3 // 2


@pytest.mark.parametrize("extra", [{}, {"threads": 1}])
def test_cells_dense_at_their_centre_are_not_bounded(monkeypatch, extra):
    """A cell whose centre has Alpha > 0 cannot be empty, so the grid skips
    its bound; the grid comes out the same as bounding every cell
    (the setting use_grid_centres off), so do the samples it proves empty and
    every pixel, with fewer bounds."""
    scene = smoke_control_scene(**extra)
    on = relib.render(scene)
    off = relib.render(relib.variant(scene, settings={"use_grid_centres": False}))
    cells = 16 ** 3
    assert off.stats["empty_cells_bounded"] == cells and off.stats["empty_cells_dense"] == 0
    assert grid_cells(on.stats) == cells
    assert 0 < on.stats["empty_cells_dense"] and on.stats["empty_cells_bounded"] < cells
    assert on.stats["empty_cells_proven"] == off.stats["empty_cells_proven"] > 0
    assert on.stats["samples_proven_empty"] == off.stats["samples_proven_empty"] > 0
    for name in on.passes:
        assert np.array_equal(on.passes[name], off.passes[name]), name


def test_alpha_one_is_carved_by_dvar_zero_only():
    """docs/clouds.md: a Cloud of Alpha 1 is carved by Alpha slots with DVar 0
    (A = 1 - f), not by Neg, Map To Alpha negative or a negative factor at
    DVar 1 (A stays 1).  The
    gradient Blend texture rises along X: carved, the left half is denser."""
    base = cloud_scene(w=16, h=4)
    full = relib.render(base).rgba[..., 3]

    def with_slot(**slot):
        s = textured(base, **slot)
        s["materials"][0]["alpha"] = 1.0
        return relib.render(s).rgba[..., 3]

    for slot in ({"invert": True}, {"map_alpha": -1}, {"alpha_factor": -1.0}):
        a = with_slot(**slot)
        assert np.allclose(a, full, atol=1e-6), slot
    carved = with_slot(default_value=0.0)
    # the cube fills the middle half of the 16 columns
    left, right = carved[:, 4:6].mean(), carved[:, 10:12].mean()
    assert left > right + 0.3 and carved.max() <= full.max() + 1e-6


def test_an_infinite_light_is_counted_and_warned_not_hidden():
    """A sample whose light overflows (Emit 1e30 times factor 1e30: absurd
    settings) is not added, and that guard is counted (nonfinite_march) and
    warned; the pixels stay finite, and a sane factor counts nothing."""
    def sc(factor):
        s = textured(cloud_scene(sun=1.0, emission=1e30), map_emit=1, emit_factor=factor)
        s["materials"][0]["alpha"] = 1.0
        return s
    bad = relib.render(sc(1e30), allow_nonfinite=True)
    all_finite(bad)
    assert bad.stats["nonfinite_march"] > 0
    path = relib.write_json(sc(1e30))
    try:
        p = relib.run_biclouds(["-b", path, "-o", os.path.join(relib.OUT, "inf_light_#.png"),
                                "-F", "PNG", "-q"], check=0, allow_nonfinite=True)
    finally:
        os.unlink(path)
    assert "came out NaN or Inf and were taken as 0" in p.stderr, p.stderr
    good = relib.render(sc(1.0))
    assert good.stats["nonfinite_march"] == 0
