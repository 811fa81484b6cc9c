"""Floating buoys: navigation marks (can, cone, spar with a top mark) and mooring balls.

A buoy is built in its own frame, standing upright with the mean water plane
at z = 0, as (mesh, rgb) parts; its body always reaches below the water
(``draft_m`` plus ``extra_draft_m`` for waves), so the water's edge on it is
a real intersection the ground truth sees. :func:`place_buoy` moves it.
"""

from __future__ import annotations

import numpy as np
import trimesh

from scenes.geometry import similarity

BUOY_KINDS = ("can", "cone", "spar", "mooring")

#: Linear-RGB paints of lateral and special marks (red, green, yellow) and of
#: mooring balls (white, orange).
MARK_PAINTS = ((0.5, 0.03, 0.02), (0.02, 0.25, 0.06), (0.65, 0.5, 0.02))
MOORING_PAINTS = ((0.7, 0.7, 0.68), (0.7, 0.22, 0.02))

Part = tuple[trimesh.Trimesh, tuple[float, float, float]]


def _cylinder(radius_m: float, z0_m: float, z1_m: float, sections: int = 14) -> trimesh.Trimesh:
    mesh = trimesh.creation.cylinder(radius=radius_m, height=z1_m - z0_m, sections=sections)
    mesh.apply_translation([0.0, 0.0, 0.5 * (z0_m + z1_m)])
    return mesh


def can_buoy(rng: np.random.Generator, extra_draft_m: float = 0.0) -> list[Part]:
    """A cylindrical lateral mark, 0.6-1.2 m across, 1-2 m above the water."""
    radius = float(rng.uniform(0.3, 0.6))
    height = float(rng.uniform(1.0, 2.0))
    paint = MARK_PAINTS[int(rng.integers(len(MARK_PAINTS)))]
    return [(_cylinder(radius, -0.5 - extra_draft_m, height), paint)]


def cone_buoy(rng: np.random.Generator, extra_draft_m: float = 0.0) -> list[Part]:
    """A conical mark: a short float with a cone on top."""
    radius = float(rng.uniform(0.35, 0.65))
    float_h = float(rng.uniform(0.3, 0.6))
    cone_h = float(rng.uniform(0.8, 1.5))
    paint = MARK_PAINTS[int(rng.integers(len(MARK_PAINTS)))]
    cone = trimesh.creation.cone(radius=radius, height=cone_h, sections=14)
    cone.apply_translation([0.0, 0.0, float_h])
    return [(_cylinder(radius, -0.5 - extra_draft_m, float_h), paint), (cone, paint)]


def spar_buoy(rng: np.random.Generator, extra_draft_m: float = 0.0) -> list[Part]:
    """A slim spar 2-4 m tall with a spherical top mark."""
    height = float(rng.uniform(2.0, 4.0))
    paint = MARK_PAINTS[int(rng.integers(len(MARK_PAINTS)))]
    ball = trimesh.creation.icosphere(subdivisions=2, radius=0.25)
    ball.apply_translation([0.0, 0.0, height + 0.25])
    float_r = float(rng.uniform(0.3, 0.45))
    return [
        (_cylinder(float_r, -0.8 - extra_draft_m, 0.4), paint),
        (_cylinder(0.08, 0.4, height, 8), paint),
        (ball, (0.03, 0.03, 0.03)),
    ]


def mooring_buoy(rng: np.random.Generator, extra_draft_m: float = 0.0) -> list[Part]:
    """A mooring ball 0.5-1.0 m across, floating half submerged."""
    radius = float(rng.uniform(0.25, 0.5))
    paint = MOORING_PAINTS[int(rng.integers(len(MOORING_PAINTS)))]
    ball = trimesh.creation.icosphere(subdivisions=2, radius=radius)
    ball.apply_translation([0.0, 0.0, 0.15 * radius - extra_draft_m * 0.5])
    return [(ball, paint)]


def make_buoy(kind: str, rng: np.random.Generator, extra_draft_m: float = 0.0) -> list[Part]:
    """Parts of a buoy of one of :data:`BUOY_KINDS`."""
    builders = {"can": can_buoy, "cone": cone_buoy, "spar": spar_buoy, "mooring": mooring_buoy}
    if kind not in builders:
        raise ValueError(f"buoy kind {kind!r} is not one of {BUOY_KINDS}")
    return builders[kind](rng, extra_draft_m)


def place_buoy(parts: list[Part], x_m: float, y_m: float, yaw_rad: float = 0.0) -> list[Part]:
    """The parts moved to (x, y) on the water."""
    xf = similarity([x_m, y_m, 0.0], yaw_rad)
    return [(m.copy().apply_transform(xf), rgb) for m, rgb in parts]
