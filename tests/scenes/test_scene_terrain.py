"""Bank terrain: shoreline shapes, the bank/water intersection, materials."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from scenes.build import build_scene
from scenes.spec import SceneSpec
from scenes.terrain import (
    BANK_MATERIALS,
    SHORELINE_SHAPES,
    BankProfile,
    Shoreline,
    bank_mesh,
    shoreline_from_data,
    shoreline_to_data,
)


def waterline_points(mesh: trimesh.Trimesh) -> np.ndarray:
    """(N, 2) x, y of the terrain's section with the water plane z = 0."""
    lines = trimesh.intersections.mesh_plane(mesh, [0.0, 0.0, 1.0], [0.0, 0.0, 0.0])
    return np.asarray(lines).reshape(-1, 3)[:, :2]


def straight_line_deviation(points: np.ndarray) -> float:
    """Largest distance of points from their total-least-squares straight line."""
    centred = points - points.mean(axis=0)
    _, _, vt = np.linalg.svd(centred, full_matrices=False)
    normal = vt[1]
    return float(np.abs(centred @ normal).max())


def lake_bank(**params) -> trimesh.Trimesh:
    spec = SceneSpec.from_dict({"seed": 2, "content": {"preset": "lake", "params": params}})
    return next(o for o in build_scene(spec).objects if o.name == "bank").mesh


@pytest.mark.parametrize("shape", ["curved", "irregular", "cove", "headland"])
def test_curved_shorelines_give_a_non_straight_waterline(shape):
    mesh = lake_bank(
        shoreline=shape, bank_distance_m=60.0, shoreline_amplitude_m=20.0, shoreline_angle_deg=0.0
    )
    pts = waterline_points(mesh)
    pts = pts[np.abs(pts[:, 0]) < 120.0]  # the part the camera can see, and its surroundings
    assert len(pts) > 100
    assert straight_line_deviation(pts) > 3.0


def test_straight_shoreline_gives_a_straight_waterline():
    mesh = lake_bank(shoreline="straight", bank_distance_m=60.0, shoreline_angle_deg=10.0)
    pts = waterline_points(mesh)
    assert straight_line_deviation(pts) < 1e-6
    assert np.allclose(np.polyfit(pts[:, 0], pts[:, 1], 1)[0], np.tan(np.radians(10.0)))


def test_section_passes_through_the_shoreline_curve():
    shore = Shoreline(50.0, "cove", amplitude_m=12.0, scale_m=30.0, centre_m=5.0)
    mesh, _ = bank_mesh(shore, BankProfile(height_m=1.2, slope_deg=30.0), 100.0, 0.5)
    pts = waterline_points(mesh)
    assert np.abs(pts[:, 1] - shore.y(pts[:, 0])).max() < 0.05


@pytest.mark.parametrize("material", sorted(BANK_MATERIALS))
def test_bank_materials_colour_the_mesh(material):
    rng = np.random.default_rng(0)
    shore = Shoreline(30.0)
    mesh, colours = bank_mesh(
        shore, BankProfile(), 50.0, 1.0, material=material, rng=rng, colour_noise=0.2
    )
    assert colours.shape == (len(mesh.vertices), 3)
    assert (colours >= 0).all() and (colours <= 1).all() and colours.std() > 0.0


def test_height_and_slope_shape_the_profile():
    for slope in (15.0, 45.0, 90.0):
        profile = BankProfile(height_m=2.0, slope_deg=slope)
        s, z = profile.nodes()
        crest = s[np.argmax(z >= 2.0)]
        expected = 0.02 if slope >= 89.9 else 2.0 / np.tan(np.radians(slope))
        assert np.isclose(crest, expected) and z.max() == 2.0


def test_inlet_reaches_back_and_keeps_the_rest():
    base = Shoreline(40.0, "straight")
    inlet = Shoreline(
        40.0, "straight", inlet_depth_m=100.0, inlet_half_width_m=10.0, inlet_centre_m=5.0
    )
    assert np.isclose(inlet.y(np.array([5.0]))[0], 140.0)
    assert np.isclose(inlet.y(np.array([60.0]))[0], base.y(np.array([60.0]))[0])
    assert shoreline_from_data(shoreline_to_data(inlet)) == inlet


def test_shoreline_round_trip_with_noise():
    from scenes.terrain import irregular_noise

    shore = Shoreline(60.0, "irregular", noise=irregular_noise(np.random.default_rng(3), 5.0, 40.0))
    again = shoreline_from_data(shoreline_to_data(shore))
    x = np.linspace(-100, 100, 50)
    assert np.array_equal(again.y(x), shore.y(x))


def test_all_shapes_are_buildable():
    for shape in SHORELINE_SHAPES:
        assert lake_bank(shoreline=shape).is_empty is False
