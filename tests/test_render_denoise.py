"""Denoising with Open Image Denoise: guides, noise, edges, determinism."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from groundtruth.waterline import waterline_by_bisection
from render.denoise import denoise_radiance, guide_images
from render.film_rays import fresnel_dielectric
from render.mitsuba_scene import load_scene
from render.renderer import render_radiance, render_spec
from scenes.build import build_scene
from scenes.spec import SceneSpec
from sweeps.io import encode_png

CALIB = {
    "camera": {"width_px": 176, "height_px": 72, "height_m": 1.2},
    "sun": {"elevation_deg": 35.0, "azimuth_deg": 180.0},
    "content": {"preset": "calibration", "params": {"bank_distance_m": 30.0}},
}


def test_fresnel_matches_normal_incidence_and_grazing_limits():
    r = fresnel_dielectric(np.array([1.0, 0.5, 1e-6]), 1.333)
    assert r[0] == pytest.approx(((1.333 - 1) / (1.333 + 1)) ** 2, rel=1e-9)  # 0.0204
    assert r[0] < r[1] < r[2] and r[2] == pytest.approx(1.0, abs=1e-4)


def test_guides_mirror_the_wall_on_water_and_mark_the_sky(variant):
    spec = SceneSpec.from_dict(CALIB)
    loaded = load_scene(spec, build_scene(spec), variant)
    albedo, normal = guide_images(loaded, strata=1)
    assert albedo.shape == normal.shape == (72, 176, 3)
    truth = waterline_by_bisection(loaded).y
    row = int(np.nanmedian(truth))
    wall = albedo[row - 3, 88]
    water_near = albedo[row + 2, 88]  # grazing view (F ~ 0.73): mostly the wall's mirror image
    body = np.array([o.material.rgb for o in loaded.scene.objects if o.semantic == "water"][0])
    assert np.allclose(wall, [0.55, 0.5, 0.45], atol=1e-3)
    assert np.linalg.norm(normal[row - 3, 88]) == pytest.approx(1.0, abs=1e-3)
    # A first-hit guide would be the body's colour; the mirror mix is nearer the wall.
    assert np.linalg.norm(water_near - wall) < 0.5 * np.linalg.norm(water_near - body)
    assert np.all(np.isfinite(albedo)) and np.all(np.isfinite(normal))


def test_guides_are_one_and_zero_on_the_sky(variant):
    spec = SceneSpec.from_dict({**CALIB, "camera": {**CALIB["camera"], "pitch_deg": 8.0}})
    loaded = load_scene(spec, build_scene(spec), variant)
    albedo, normal = guide_images(loaded, strata=1)
    assert np.allclose(albedo[0], 1.0) and np.allclose(normal[0], 0.0)


def _flat_noise(rad: np.ndarray, ref: np.ndarray, rows: slice) -> float:
    """Robust relative residual against the reference: MAD / mean (fireflies excluded)."""
    d = (rad - ref)[rows, 20:-20]
    return float(np.median(np.abs(d - np.median(d))) / np.mean(ref[rows, 20:-20]))


def _fireflies(rad: np.ndarray, rows: slice) -> int:
    """Pixels brighter than 3x their region's median luminance."""
    lum = rad[rows, 20:-20].mean(axis=2)
    return int(np.sum(lum > 3.0 * np.median(lum)))


def test_denoising_removes_path_tracing_noise_and_fireflies_in_flat_regions():
    """4 spp + OIDN against a 256 spp reference, beside plain 32 spp.

    Measured on this scene: robust residual 0.023 vs 0.065 (wall and water
    alike), so the bound is half of the 32 spp figure; fireflies (the sun's
    caustics off the water onto the wall) are present at 32 spp and gone.
    """
    spec = SceneSpec.from_dict(CALIB)
    loaded = load_scene(spec, build_scene(spec), "llvm_ad_rgb")
    ref = render_radiance(loaded, spp=256, seed=7, denoise=False)
    noisy32 = render_radiance(loaded, spp=32, denoise=False)
    clean4 = render_radiance(loaded, spp=4, denoise=True)
    row = int(np.nanmedian(waterline_by_bisection(loaded).y))
    regions = (slice(row - 12, row - 3), slice(row + 6, 70))
    for rows in regions:
        assert _flat_noise(clean4, ref, rows) < 0.5 * _flat_noise(noisy32, ref, rows)
        assert _fireflies(clean4, rows) == 0
    assert sum(_fireflies(ref, rows) for rows in regions) > 0  # the test can see them


def test_denoising_keeps_the_rendered_edge_on_the_truth():
    """Emissive wall over black water (see test_groundtruth_waterline): median < 0.1 px."""
    from tests.test_groundtruth_waterline import high_contrast_calibration

    spec, scene = high_contrast_calibration(7.0)
    loaded = load_scene(spec, scene, "llvm_ad_rgb", integrator={"type": "path", "max_depth": 1})
    truth = waterline_by_bisection(loaded).y
    lum = render_radiance(loaded, spp=8, denoise=True).mean(axis=2)
    edge = []
    for j, y in enumerate(truth):
        a, b = int(np.floor(y)) - 3, int(np.floor(y)) + 4
        edge.append(a + lum[a:b, j].sum())
    err = np.abs(np.array(edge) - truth)
    assert np.median(err) < 0.1 and np.percentile(err, 95) < 0.35, (np.median(err), err.max())


def test_denoise_rejects_mismatched_guides():
    with pytest.raises(ValueError, match="guides must match"):
        denoise_radiance(np.zeros((4, 5, 3)), np.zeros((4, 4, 3)), np.zeros((4, 5, 3)))


TINY_DENOISED = {
    "camera": {"width_px": 88, "height_px": 36},
    "render": {"spp": 4, "denoise": True},
    "content": {"preset": "lake", "params": {"tree_count": 40, "bank_distance_m": 30}},
}


def test_denoised_render_is_deterministic_across_processes(tmp_path):
    spec = SceneSpec.from_dict(TINY_DENOISED)
    res = render_spec(spec, "llvm_ad_rgb")
    assert "denoise" in res.timings_s
    here = encode_png(res.image)
    (tmp_path / "spec.json").write_text(spec.to_json())
    code = (
        "import sys; from scenes.spec import SceneSpec; from render.renderer import "
        "render_spec; from sweeps.io import write_png\n"
        "spec = SceneSpec.from_json(open(sys.argv[1]).read())\n"
        "write_png(sys.argv[2], render_spec(spec, 'llvm_ad_rgb').image)"
    )
    out = tmp_path / "img.png"
    subprocess.run([sys.executable, "-c", code, str(tmp_path / "spec.json"), str(out)], check=True)
    assert out.read_bytes() == here


def test_denoise_flag_leaves_older_spec_identities_alone():
    base = SceneSpec.from_dict(CALIB)
    assert base.content_hash() == SceneSpec.from_dict(base.to_dict()).content_hash()
    on = base.replace(**{"render.denoise": True})
    assert on.content_hash() != base.content_hash()
    assert "denoise" in base.to_dict()["render"]  # spec.json still shows the setting
