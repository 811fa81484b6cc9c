"""``calibration``: flat water and one straight vertical wall across the view.

The exactness reference of the test bed: the waterline is the image of the
world line {y = bank_distance_m, z = 0}, known in closed form for any camera
pose (see :func:`calibration_waterline_line`). Keep it unchanged.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from scenes.geometry import Material, Scene, SceneObject, box
from scenes.presets import register
from scenes.validation import bounded, check_fields


@dataclass(frozen=True)
class CalibrationParams:
    bank_distance_m: float = bounded(30.0, 1.0, 5000.0, "distance of the wall face ahead (+Y)")
    wall_height_m: float = bounded(4.0, 0.05, 500.0, "wall top above the water plane")
    half_width_m: float = bounded(3000.0, 1.0, 1e5, "wall extends over |x| <= this")
    wall_rgb: tuple[float, float, float] = (0.55, 0.5, 0.45)

    def __post_init__(self) -> None:
        check_fields(self)


@register(
    "calibration",
    CalibrationParams,
    "flat water + one straight vertical wall: closed-form waterline reference",
)
def build(spec, rng) -> Scene:
    p: CalibrationParams = spec.content.parsed_params()
    d, h, w = p.bank_distance_m, p.wall_height_m, p.half_width_m
    depth_below = 2.0
    thickness = 2.0
    wall = box((2 * w, thickness, h + depth_below), (0.0, d + thickness / 2, (h - depth_below) / 2))
    scene = Scene()
    scene.add(SceneObject("wall", wall, "wall", Material("diffuse", tuple(p.wall_rgb))))
    scene.metadata.update({"bank_distance_m": d, "wall_height_m": h})
    return scene


def calibration_waterline_line(bank_distance_m: float, half_width_m: float) -> np.ndarray:
    """Two world points (2, 3) on the calibration wall's waterline (y = d, z = 0)."""
    return np.array([[-half_width_m, bank_distance_m, 0.0], [half_width_m, bank_distance_m, 0.0]])
