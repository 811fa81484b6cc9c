"""Range syntax of the CLIs and the Cartesian grid of specs."""

from __future__ import annotations

import pytest

from scenes.spec import SceneSpec
from scenes.validation import SpecError
from sweeps.grid import GridError, grid_specs, parse_range


@pytest.mark.parametrize(
    "text, expected",
    [
        ("5..60", [5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 45.0, 50.0, 55.0, 60.0]),
        ("5..12", [5.0, 10.0]),
        ("0.5..2:0.5", [0.5, 1.0, 1.5, 2.0]),
        ("0.1..0.3:0.1", [0.1, 0.2, 0.3]),
        ("5,15,30", [5.0, 15.0, 30.0]),
        ("-5..5", [-5.0, 0.0, 5.0]),
        ("30", [30.0]),
        ("1..2:0.5,10", [1.0, 1.5, 2.0, 10.0]),
        (" 7 , 8 ", [7.0, 8.0]),
    ],
)
def test_parse_range(text, expected):
    assert parse_range(text) == expected


def test_integer_ranges_default_step_one():
    assert parse_range("0..3", default_step=1, integer=True) == [0, 1, 2, 3]
    with pytest.raises(GridError, match="not an integer"):
        parse_range("0.5", integer=True)


@pytest.mark.parametrize(
    "text, match",
    [
        ("", "empty"),
        ("5..", "is not a number"),
        ("a..b", "'a' is not a number"),
        ("60..5", "runs backwards"),
        ("5..60:0", "step must be positive"),
        ("5..60:-5", "step must be positive"),
        ("5,,6", "empty item"),
        ("nan", "not finite"),
        ("0..1e9:1e-3", "more than"),
    ],
)
def test_bad_ranges(text, match):
    with pytest.raises(GridError, match=match):
        parse_range(text, "--sun-elev")


def test_grid_is_the_cartesian_product():
    specs = grid_specs(SceneSpec(), {"seed": [0, 1], "sun.elevation_deg": [5.0, 10.0, 15.0]})
    assert [(s.seed, s.sun.elevation_deg) for s in specs] == [
        (0, 5.0),
        (0, 10.0),
        (0, 15.0),
        (1, 5.0),
        (1, 10.0),
        (1, 15.0),
    ]


def test_grid_validates_values():
    with pytest.raises(SpecError, match="sun.elevation_deg: 95.0 is outside"):
        grid_specs(SceneSpec(), {"sun.elevation_deg": [30.0, 95.0]})
