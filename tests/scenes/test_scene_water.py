"""Water: calm plane, wavy height field, seeding and the shoreline fade."""

from __future__ import annotations

import numpy as np
import pytest

from scenes.build import build_scene, shoreline_of
from scenes.spec import SceneSpec
from scenes.validation import SpecError

WAVY = {"wave_amplitude_m": 0.08, "wave_wavelength_m": 2.5, "roughness": 0.05}


def water_mesh(scene):
    return next(o for o in scene.objects if o.semantic == "water").mesh


def spec(seed=0, preset="lake", water=None, params=None):
    return SceneSpec.from_dict(
        {
            "seed": seed,
            "water": water or {},
            "content": {"preset": preset, "params": params or {"bank_distance_m": 40.0}},
        }
    )


def test_calm_water_is_the_flat_two_triangle_plane():
    mesh = water_mesh(build_scene(spec()))
    assert len(mesh.faces) == 2 and np.all(mesh.vertices[:, 2] == 0.0)
    assert mesh.bounds[1, 1] >= 20000.0


def test_wavy_water_is_a_closed_upward_height_field_to_the_horizon():
    mesh = water_mesh(build_scene(spec(water=WAVY)))
    assert len(mesh.faces) > 10000
    assert (mesh.face_normals[:, 2] > 0.0).all()  # one-sided water BSDF: normals up
    assert mesh.bounds[1, 1] > 19000.0 and mesh.bounds[0, 1] < -19000.0
    z = mesh.vertices[:, 2]
    assert 0.03 < z.max() <= 0.2 and z.min() < -0.03
    r = np.hypot(mesh.vertices[:, 0], mesh.vertices[:, 1])
    assert np.all(z[r > 60.0] == 0.0)  # flat beyond wave_extent_m
    # every edge is shared by two faces except none: a single crack-free sheet
    edges = np.sort(mesh.edges, axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    assert counts.max() == 2


def test_waves_fade_to_zero_at_the_shore():
    scene = build_scene(spec(water=WAVY))
    shore = shoreline_of(scene)
    v = water_mesh(scene).vertices
    land = v[:, 1] >= shore.y(v[:, 0])
    assert land.any() and np.all(v[land, 2] == 0.0)


def test_waves_are_seeded_and_do_not_move_the_content():
    a = build_scene(spec(0, water=WAVY))
    b = build_scene(spec(0, water=WAVY))
    c = build_scene(spec(1, water=WAVY))
    assert np.array_equal(water_mesh(a).vertices, water_mesh(b).vertices)
    assert not np.array_equal(water_mesh(a).vertices, water_mesh(c).vertices)
    calm = build_scene(spec(0))
    bank_wavy = next(o for o in a.objects if o.name == "bank").mesh.vertices
    bank_calm = next(o for o in calm.objects if o.name == "bank").mesh.vertices
    assert np.array_equal(bank_wavy, bank_calm)


def test_wave_direction_orients_the_crests():
    def slope_spread(direction):
        w = dict(WAVY, wave_spread_deg=0.0, wave_direction_deg=direction, wave_components=4)
        mesh = water_mesh(build_scene(spec(water=w)))
        n = mesh.face_normals
        near = np.hypot(*mesh.triangles_center[:, :2].T) < 20.0
        return np.abs(n[near, 0]).mean(), np.abs(n[near, 1]).mean()

    along_x = slope_spread(90.0)
    along_y = slope_spread(0.0)
    assert along_x[0] > 3 * along_x[1] and along_y[1] > 3 * along_y[0]


@pytest.mark.parametrize(
    "water, match",
    [
        ({"wave_amplitude_m": 1.0, "wave_wavelength_m": 2.0}, r"water\.wave_amplitude_m: .*steep"),
        ({"wave_amplitude_m": -0.1}, r"water\.wave_amplitude_m: -0\.1 is outside"),
        ({"wave_wavelength_m": 0.0}, r"water\.wave_wavelength_m"),
        ({"wave_spread_deg": 120}, r"water\.wave_spread_deg"),
        ({"wave_components": 0}, r"water\.wave_components"),
        ({"wave_extent_m": 5000, "extent_m": 1000}, r"water\.wave_extent_m"),
        ({"wave_height": 1}, r"water\.wave_height: unknown key"),
    ],
)
def test_bad_water_values_raise_spec_errors(water, match):
    with pytest.raises(SpecError, match=match):
        SceneSpec.from_dict({"water": water})
