"""SceneSpec: exact JSON round trip and one clear error per bad field."""

from __future__ import annotations

import json

import numpy as np
import pytest

from scenes.spec import SceneSpec, SunSpec, sun_direction_world
from scenes.validation import SpecError


def test_json_round_trip_is_exact():
    spec = SceneSpec.from_dict(
        {
            "seed": 7,
            "camera": {"height_m": 1.37, "pitch_deg": -2.5, "roll_deg": 0.1},
            "sun": {"elevation_deg": 12.345678901234567, "azimuth_deg": -33.3},
            "sky": {"turbidity": 6.5},
            "water": {"body_rgb": [0.1, 0.2, 0.3]},
            "content": {
                "preset": "lake",
                "params": {"bank_distance_m": 42.0, "tree_height_m": [5, 9]},
            },
        }
    )
    again = SceneSpec.from_json(spec.to_json())
    assert again == spec
    assert again.to_json() == spec.to_json()
    assert again.content_hash() == spec.content_hash()
    assert again.sun.elevation_deg == 12.345678901234567


def test_params_are_stored_complete():
    spec = SceneSpec.from_dict({"content": {"preset": "calibration"}})
    assert spec.content.params["bank_distance_m"] == 30.0
    assert set(spec.content.params) >= {"wall_height_m", "half_width_m"}


def test_derived_sun_vector_is_written_and_ignored_on_read():
    data = json.loads(SceneSpec().to_json())
    assert np.allclose(data["derived"]["sun_direction_world"], SceneSpec().sun_direction())
    data["derived"]["sun_direction_world"] = [0, 0, 1]
    assert SceneSpec.from_dict(data) == SceneSpec()


@pytest.mark.parametrize(
    "data, match",
    [
        ({"sun": {"elevation_deg": 95}}, r"sun\.elevation_deg: 95\.0 is outside \[-5, 90\]"),
        ({"sun": {"elevation_deg": -6}}, r"sun\.elevation_deg: -6\.0 is outside"),
        ({"sky": {"turbidity": 0.5}}, r"sky\.turbidity: 0\.5 is outside \[1, 10\]"),
        ({"sky": {"turbidity": 10.5}}, r"sky\.turbidity"),
        ({"sun": {"elevation": 30}}, r"sun\.elevation: unknown key"),
        ({"bogus": 1}, r"bogus: unknown key"),
        ({"sun": {"elevation_deg": "high"}}, r"sun\.elevation_deg: expected a number, got str"),
        ({"sun": {"elevation_deg": True}}, r"sun\.elevation_deg: expected a number, got bool"),
        ({"seed": 1.5}, r"seed: expected an integer"),
        ({"seed": -1}, r"seed: -1 is outside"),
        ({"camera": {"width_px": "704"}}, r"camera\.width_px: expected an integer, got str"),
        ({"camera": 3}, r"camera: expected an object, got int"),
        ({"water": {"body_rgb": [0.1, 0.2]}}, r"water\.body_rgb: expected 3 values, got 2"),
        ({"water": {"body_rgb": [0.1, 0.2, 1.5]}}, r"body_rgb\[2\]: 1\.5 is outside \[0, 1\]"),
        ({"content": {"preset": "moon"}}, r"content\.preset: 'moon' is not one of"),
        (
            {"content": {"preset": "lake", "params": {"trees": 3}}},
            r"content\.params\.trees: unknown key",
        ),
        (
            {"content": {"preset": "lake", "params": {"bank_distance_m": 500}}},
            r"content\.params\.bank_distance_m: 500\.0 is outside \[10, 150\]",
        ),
        ({"render": {"spp": 0}}, r"render\.spp: 0 is outside \[1, 65536\]"),
        ({"sun": {"elevation_deg": float("nan")}}, r"sun\.elevation_deg: must be finite"),
    ],
)
def test_invalid_values_name_the_field(data, match):
    with pytest.raises(SpecError, match=match):
        SceneSpec.from_dict(data)


def test_invalid_json_text():
    with pytest.raises(SpecError, match="not valid JSON"):
        SceneSpec.from_json("{nope")


def test_direct_construction_is_validated():
    with pytest.raises(SpecError, match="elevation_deg"):
        SunSpec(elevation_deg=120.0)


def test_replace_by_dotted_path():
    spec = SceneSpec().replace(**{"sun.elevation_deg": 5, "content.params.bank_distance_m": 20})
    assert spec.sun.elevation_deg == 5.0
    assert spec.content.params["bank_distance_m"] == 20.0
    with pytest.raises(SpecError, match="sun.height: unknown field"):
        SceneSpec().replace(**{"sun.height": 3})


def test_sun_direction_convention():
    # azimuth clockwise from the heading seen from above; 0 = straight ahead (+Y at heading 0)
    assert np.allclose(sun_direction_world(0, 0, 0), [0, 1, 0])
    assert np.allclose(sun_direction_world(0, 90, 0), [1, 0, 0])
    assert np.allclose(sun_direction_world(0, 180, 0), [0, -1, 0])
    assert np.allclose(sun_direction_world(90, 0, 0), [0, 0, 1])
    assert np.allclose(sun_direction_world(0, 0, 90), [1, 0, 0])  # heading turns with the camera
    el30 = sun_direction_world(30, 45, 0)
    assert np.isclose(np.linalg.norm(el30), 1.0) and np.isclose(el30[2], 0.5)


def test_seed_zero_is_a_seed():
    a = SceneSpec(seed=0).rng("content").uniform(size=4)
    b = SceneSpec(seed=1).rng("content").uniform(size=4)
    c = SceneSpec(seed=0).rng("content").uniform(size=4)
    assert np.array_equal(a, c) and not np.array_equal(a, b)
    assert not np.array_equal(SceneSpec(seed=0).rng("sensor").uniform(size=4), a)
