"""Lens distortion: the camera model two ways, the truth, and the rendered edge."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from groundtruth.waterline import waterline_by_bisection
from render.mitsuba_scene import load_scene
from render.renderer import render_radiance
from scenes.build import build_scene
from scenes.camera import camera_metadata, pixel_ray, project, undistort_normalized
from scenes.cameras import CAMERA_PRESETS, camera_preset
from scenes.geometry import Material
from scenes.spec import SceneSpec, SpecError

DIST = {"k1": -0.18, "k2": 0.03, "p1": 0.002, "p2": -0.001, "k3": 0.0}


def distorted(width=176, height=72, **extra):
    cam = {"width_px": width, "height_px": height, "hfov_deg": 80.0, **DIST, **extra}
    return SceneSpec.from_dict(
        {
            "camera": cam,
            "content": {"preset": "calibration", "params": {"bank_distance_m": 12.0}},
        }
    )


def test_projection_matches_opencv_and_inverts_rays():
    spec = distorted(1280, 720, pitch_deg=2.0, roll_deg=3.0)
    cam = spec.camera
    rng = np.random.default_rng(0)
    u, v = rng.uniform(0, 1280, 2000), rng.uniform(0, 720, 2000)
    o, d = pixel_ray(cam, u, v)
    pts = o + 7.5 * d
    uv = project(cam, pts)
    assert np.abs(uv - np.stack([u, v], 1)).max() < 1e-8
    meta = camera_metadata(cam)
    xf = np.array(meta["world_to_camera"])
    rvec, _ = cv2.Rodrigues(xf[:3, :3])
    cv, _ = cv2.projectPoints(
        pts, rvec, xf[:3, 3], np.array(meta["K"]), np.array(meta["dist_coeffs"])
    )
    assert np.abs(cv.reshape(-1, 2) - uv).max() < 1e-6


def test_too_strong_distortion_is_refused_and_needs_square_pixels():
    with pytest.raises(ValueError, match="not invertible"):
        undistort_normalized(np.array([1.5]), np.array([0.0]), (-0.9, 0.0, 0.0, 0.0, 0.0))
    with pytest.raises(SpecError, match="square pixels"):
        SceneSpec.from_dict({"camera": {"pixel_aspect": 1.8, "k1": -0.1}})


def _closed_form_rows(spec) -> np.ndarray:
    """Where the wall's foot (the line y = D, z = 0) crosses each column, by forward projection."""
    cam = spec.camera
    dist_m = spec.content.params["bank_distance_m"]
    xs = np.linspace(-60.0, 60.0, 200001)
    uv = project(cam, np.stack([xs, np.full_like(xs, dist_m), np.zeros_like(xs)], 1))
    ok = np.isfinite(uv[:, 0])
    order = np.argsort(uv[ok, 0])
    cols = np.arange(cam.width_px) + 0.5
    return np.interp(cols, uv[ok, 0][order], uv[ok, 1][order])


def test_truth_follows_the_distortion_exactly(variant):
    spec = distorted(roll_deg=2.0)
    loaded = load_scene(spec, build_scene(spec), variant)
    truth = waterline_by_bisection(loaded).y
    expected = _closed_form_rows(spec)
    assert np.nanmax(np.abs(truth - expected)) < 0.01
    # barrel distortion bends the straight shore (1.06 px off its chord here; a
    # pinhole keeps it straight), which the 0.01 px agreement resolves 100 times over
    chord = np.interp(np.arange(176), [0, 175], truth[[0, 175]])
    assert np.max(np.abs(truth - chord)) > 0.8


def test_rendered_distorted_edge_agrees_with_truth():
    """Emissive wall over black water, as the pinhole proof: median < 0.1 px."""
    spec = distorted().replace(**{"sun.intensity_scale": 0.0, "sky.intensity_scale": 0.0})
    scene = build_scene(spec)
    for obj in scene.objects:
        obj.material = (
            Material("diffuse", (0.0, 0.0, 0.0))
            if obj.semantic == "water"
            else Material("emitter", (1.0, 1.0, 1.0))
        )
    loaded = load_scene(spec, scene, "llvm_ad_rgb", integrator={"type": "path", "max_depth": 1})
    truth = waterline_by_bisection(loaded).y
    lum = render_radiance(loaded, spp=64).mean(axis=2)
    edge = []
    for j, y in enumerate(truth):
        a, b = int(np.floor(y)) - 3, int(np.floor(y)) + 4
        edge.append(a + lum[a:b, j].sum())
    err = np.abs(np.array(edge) - truth)
    assert np.median(err) < 0.1 and np.percentile(err, 95) < 0.3, (np.median(err), err.max())


def test_camera_presets_are_complete_valid_cameras():
    for name in CAMERA_PRESETS:
        cam = SceneSpec.from_dict({"camera": camera_preset(name)}).camera
        assert cam.model == name
    assert SceneSpec.from_dict({"camera": camera_preset("intcatch-720p")}).camera.height_m == 0.3
    with pytest.raises(KeyError, match="known"):
        camera_preset("nope")
