"""Open water and marina presets: draws, horizon truth, hulls and piers in the truth."""

from __future__ import annotations

import numpy as np
import pytest

from groundtruth.raycast import flat_scene_for_truth
from groundtruth.waterline import waterline_by_bisection
from render.mitsuba_scene import load_scene
from render.renderer import render_spec
from scenes.build import build_scene
from scenes.spec import SceneSpec

#: Truth-only ray casts (no render) at a quarter of the camera's width.
TRUTH_CAMERA = {"width_px": 176, "height_px": 72}


def spec_for(preset: str, seed: int, camera=None, water=None, **params) -> SceneSpec:
    return SceneSpec.from_dict(
        {
            "seed": seed,
            "camera": camera or TRUTH_CAMERA,
            "water": water or {},
            "content": {"preset": preset, "params": params},
        }
    )


def truth(spec: SceneSpec):
    loaded = load_scene(spec, build_scene(spec), "scalar_rgb")
    return waterline_by_bisection(flat_scene_for_truth(loaded))


def test_open_fixing_one_parameter_keeps_the_other_draws():
    free = build_scene(spec_for("open", 4)).metadata
    fixed = build_scene(spec_for("open", 4, boat_count=7, coast=True)).metadata
    for key in ("coast_distance_m", "coast_height_m", "coast_span_deg", "buoy_count"):
        assert free[key] == fixed[key]
    assert fixed["boat_count"] == 7 and fixed["coast"]


def test_open_makes_waves_only_for_a_calm_spec():
    calm = build_scene(spec_for("open", 1))
    water = next(o for o in calm.objects if o.semantic == "water")
    assert calm.metadata["preset_waves"] and np.ptp(water.mesh.vertices[:, 2]) > 0.05
    flat = build_scene(spec_for("open", 1, waves=False))
    water = next(o for o in flat.objects if o.semantic == "water")
    assert np.ptp(water.mesh.vertices[:, 2]) == 0.0
    own = build_scene(spec_for("open", 1, water={"wave_amplitude_m": 0.3, "wave_wavelength_m": 6}))
    assert not own.metadata["preset_waves"] and own.metadata["wave_amplitude_m"] == 0.3


@pytest.mark.parametrize("seed", [0, 1, 3])
def test_open_water_meets_the_sky_at_the_horizon(seed):
    spec = spec_for("open", seed)
    wl = truth(spec)
    kinds = wl.kind.astype(str)
    horizon = kinds == "horizon"
    assert horizon.mean() >= 0.5, dict(zip(*np.unique(kinds, return_counts=True)))
    # A level camera's horizon is the middle row; the plane ends 20 km away, which
    # lowers the water's edge by f * h / 20 km ~ 0.005 px here.
    assert np.abs(wl.y[horizon] - spec.camera.height_px / 2).max() < 0.02
    # Hulls and buoys stand in front of the horizon: their columns end lower.
    afloat = np.isin(kinds, ["boat", "buoy"])
    assert afloat.any() and (wl.y[afloat] > spec.camera.height_px / 2 + 0.05).all()


def test_open_coast_lies_on_the_horizon_where_drawn():
    spec = spec_for("open", 2, coast=True, coast_span_deg=15.0, coast_bearing_deg=0.0)
    wl = truth(spec)
    coast = wl.kind.astype(str) == "terrain"
    # 15 of 49.3 deg, less the sunken ends
    assert 0.1 < coast.mean() < 0.31
    # the coast's foot is ~km away: within a pixel of the horizon row
    assert np.abs(wl.y[coast] - spec.camera.height_px / 2).max() < 1.0


def test_open_tiny_render_has_no_black_band_at_the_horizon():
    spec = spec_for("open", 0, camera={"width_px": 88, "height_px": 36}, boat_count=0, buoy_count=0)
    spec = spec.replace(**{"render.spp": 4, "sun.elevation_deg": 20.0})
    image = render_spec(spec, "scalar_rgb").image.astype(float)
    rows = image.mean(axis=(1, 2))
    h = spec.camera.height_px // 2
    # the first water row and the last sky row are both lit, and no row is black
    assert rows.min() > 10
    assert rows[h] > 0.3 * rows[h - 1]


def test_marina_piers_and_quay_in_view():
    for seed in range(6):
        meta = build_scene(spec_for("marina", seed)).metadata
        assert 20.0 <= meta["bank_distance_m"] <= 60.0
        assert 1 <= meta["pier_count"] <= 3
        assert meta["moored_boats"] >= 1


@pytest.mark.parametrize("seed", [1, 3])
def test_marina_truth_follows_the_moored_hulls(seed):
    moored = truth(spec_for("marina", seed, buoy_count=0))
    empty = truth(spec_for("marina", seed, buoy_count=0, occupancy=0.0))
    hull = moored.kind.astype(str) == "boat"
    assert hull.mean() > 0.1
    # a hull stands in front of the quay wall: its waterline is lower in the image
    assert (moored.y[hull] > empty.y[hull] + 0.2).mean() > 0.95
    quay = moored.kind.astype(str) == "wall"
    assert np.allclose(moored.y[quay], empty.y[quay], atol=1e-3)
    assert set(empty.kind.astype(str)) <= {"wall", "pier"}
