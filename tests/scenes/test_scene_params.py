"""Preset parameters: every bad value is a SpecError naming the field."""

from __future__ import annotations

import pytest

from scenes.build import build_scene
from scenes.spec import SceneSpec
from scenes.validation import SpecError

BAD = [
    ("lake", {"bank_distance_m": 5.0}, r"content\.params\.bank_distance_m: 5\.0 is outside"),
    ("lake", {"tree_height_m": [20, 5]}, r"content\.params\.tree_height_m"),
    ("lake", {"tree_height_m": [5]}, r"content\.params\.tree_height_m: expected 2 values"),
    ("lake", {"shoreline": "zigzag"}, r"content\.params\.shoreline: 'zigzag' is not one of"),
    ("lake", {"bank_material": "lava"}, r"content\.params\.bank_material"),
    ("lake", {"tree_count": -1}, r"content\.params\.tree_count: -1 is outside"),
    ("lake", {"boat": "yes"}, r"content\.params\.boat: expected true/false"),
    ("lake", {"overhang_deg": 60}, r"content\.params\.overhang_deg"),
    ("park", {"people_count": 1.5}, r"content\.params\.people_count: expected an integer"),
    ("park", {"railing": "fence"}, r"content\.params\.railing: 'fence' is not one of"),
    ("park", {"bank_height_m": 9.0}, r"content\.params\.bank_height_m: 9\.0 is outside"),
    ("park", {"inlet_width_m": 1.0}, r"content\.params\.inlet_width_m"),
    ("park", {"bridge_distance_m": 10.0}, r"content\.params\.bridge_distance_m"),
    ("park", {"bank_slope_deg": 10.0}, r"content\.params\.bank_slope_deg"),
    ("river", {"building_height_m": [100, 10]}, r"content\.params\.building_height_m"),
    ("river", {"bridge_count": 5}, r"content\.params\.bridge_count: 5 is outside"),
    ("river", {"wall_material": "glass"}, r"content\.params\.wall_material"),
    ("river", {"pier_spacing_m": 2.0}, r"content\.params\.pier_spacing_m"),
    ("river", {"deck_height_m": "high"}, r"content\.params\.deck_height_m: expected a number"),
    ("river", {"towers": 3}, r"content\.params\.towers: unknown key"),
    ("river", {"building_rows": 4}, r"content\.params\.building_rows: 4 is outside"),
]


@pytest.mark.parametrize("preset, params, match", BAD)
def test_bad_params_raise_spec_error_naming_the_field(preset, params, match):
    with pytest.raises(SpecError, match=match):
        SceneSpec.from_dict({"content": {"preset": preset, "params": params}})


@pytest.mark.parametrize(
    "preset, params",
    [
        ("lake", {"tree_count": 0, "treeline": False, "hills": False, "boat": False}),
        ("lake", {"bank_distance_m": 10.0, "shoreline": "headland", "bank_slope_deg": 90.0}),
        ("lake", {"bank_distance_m": 150.0, "shoreline": "irregular", "autumn": 1.0}),
        ("park", {"bridge": False, "railing": "none", "people_count": 0, "boat_count": 0}),
        ("park", {"bank_distance_m": 10.0, "bridge_distance_m": 30.0, "inlet_width_m": 8.0}),
        ("park", {"bank_distance_m": 150.0, "bridge_distance_m": 600.0, "inlet_width_m": 80.0}),
        ("river", {"bridge_count": 0, "building_rows": 0, "guardrail": False}),
        ("river", {"bank_distance_m": 10.0, "bridge_count": 3, "building_rows": 3}),
        ("river", {"bank_distance_m": 150.0, "shoreline": "cove", "street_trees": True}),
    ],
)
def test_extreme_but_valid_params_build(preset, params):
    scene = build_scene(SceneSpec.from_dict({"content": {"preset": preset, "params": params}}))
    assert any(o.semantic == "water" for o in scene.objects)
    assert sum(len(o.mesh.faces) for o in scene.objects) > 2
