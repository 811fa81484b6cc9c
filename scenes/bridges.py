"""Bridges: stone arch bridges (parks) and girder bridges on piers (rivers).

An arch bridge is a solid x-profile (deck top above, arch intrados below,
piers between the arches going down into the water) extruded across its
width, with parapets; a girder bridge is a deck slab on elliptical piers
standing in the water, with guardrails. Both are built in a local frame and
placed with a 4x4 transform; parts are (mesh, rgb) lists.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import trimesh

from scenes.structures import Part, band_prism, railing

#: Depth below the water plane to which piers and abutments reach (m).
FOUNDATION_DEPTH_M = 3.0


@dataclass(frozen=True)
class ArchBridge:
    """A masonry bridge across a gap, along local x from ``-length/2`` to ``+length/2``.

    Attributes
    ----------
    length_m : float
        Deck length, abutments included.
    water_width_m : float
        Width of the water crossed; the arches share it.
    width_m : float
        Deck width (local y).
    end_height_m : float
        Deck top at both ends (the bank top), above the water plane.
    hump_m : float
        Extra deck height at mid-span.
    n_arches : int
        Odd numbers look right (1, 3, 5).
    spring_m : float
        Height of the arches' springing above the water.
    """

    length_m: float
    water_width_m: float
    width_m: float = 4.0
    end_height_m: float = 1.0
    hump_m: float = 2.0
    n_arches: int = 3
    spring_m: float = 0.4


def arch_profile(bridge: ArchBridge, dx_m: float = 0.2) -> tuple[np.ndarray, ...]:
    """Sample x, the intrados (underside) and the deck top of an arch bridge.

    The central arch is the widest; piers take 14 % of the water width
    between arches. Arches are segmental with a rise of 0.45-0.5 x span.
    """
    n, w = bridge.n_arches, bridge.water_width_m
    weights = 1.0 - 0.25 * np.abs(np.arange(n) - (n - 1) / 2) / max((n - 1) / 2, 1)
    pier_total = 0.14 * w if n > 1 else 0.0
    spans = weights / weights.sum() * (w - pier_total)
    pier = pier_total / max(n - 1, 1)
    half_len = bridge.length_m / 2
    x = [-half_len]
    low = [-FOUNDATION_DEPTH_M]
    edge = -w / 2
    for k, span in enumerate(spans):
        xs = np.arange(0.0, span + 1e-9, dx_m)
        xs[-1] = span
        rise = 0.47 * span
        radius = (span**2 / 4 + rise**2) / (2 * rise)
        z = (
            bridge.spring_m
            + np.sqrt(np.maximum(radius**2 - (xs - span / 2) ** 2, 0.0))
            - (radius - rise)
        )
        x += [edge, *list(edge + xs), edge + span]
        low += [-FOUNDATION_DEPTH_M, *list(z), -FOUNDATION_DEPTH_M]
        edge += span + (pier if k < n - 1 else 0.0)
    x.append(half_len)
    low.append(-FOUNDATION_DEPTH_M)
    x_arr, low_arr = np.asarray(x), np.asarray(low)
    hump = np.cos(0.5 * math.pi * np.clip(x_arr / half_len, -1.0, 1.0))
    high = bridge.end_height_m + bridge.hump_m * hump
    return x_arr, np.minimum(low_arr, high - 0.6), high


def arch_bridge_parts(bridge: ArchBridge, stone_rgb, rail_rgb=None) -> list[Part]:
    """Body and parapets of an arch bridge in its local frame."""
    x, low, high = arch_profile(bridge)
    half_w = bridge.width_m / 2
    parts: list[Part] = [(band_prism(x, low, high, -half_w, half_w), tuple(stone_rgb))]
    rail_rgb = tuple(stone_rgb) if rail_rgb is None else tuple(rail_rgb)
    xs = np.linspace(x[0], x[-1], 60)
    zt = np.interp(xs, x, high)
    for y0 in (-half_w, half_w - 0.25):
        parts.append((band_prism(xs, zt - 0.05, zt + 0.85, y0, y0 + 0.25), rail_rgb))
    return parts


@dataclass(frozen=True)
class GirderBridge:
    """A deck slab on piers, along local +y from ``start_m`` to ``end_m``.

    Attributes
    ----------
    start_m, end_m : float
        Deck extent along local y.
    width_m, deck_height_m, deck_thickness_m : float
        Deck width, height of the deck top above the water plane, slab depth.
    pier_ys_m : tuple of float
        Local y of each pier (in the water).
    pier_width_m, pier_length_m : float
        Pier thickness along the bridge (local y) and length across it
        (local x, along the river's flow).
    twin_columns : bool
        Two round columns under each pier cap instead of one wall pier.
    """

    start_m: float
    end_m: float
    width_m: float = 16.0
    deck_height_m: float = 8.0
    deck_thickness_m: float = 1.4
    pier_ys_m: tuple[float, ...] = ()
    pier_width_m: float = 2.5
    pier_length_m: float = 12.0
    twin_columns: bool = False


def pier_parts(bridge: GirderBridge, y_m: float, bottom_m: float, rgb) -> list[Part]:
    """A pier at local ``y_m``: a wall pier or twin columns, under a cap beam."""
    darker = tuple(0.8 * c for c in rgb)
    height = bottom_m + FOUNDATION_DEPTH_M
    parts: list[Part] = []
    if bridge.twin_columns:
        for x in (-0.3 * bridge.width_m, 0.3 * bridge.width_m):
            col = trimesh.creation.cylinder(
                radius=bridge.pier_width_m / 2, height=height, sections=16
            )
            col.apply_translation([x, y_m, (bottom_m - FOUNDATION_DEPTH_M) / 2])
            parts.append((col, darker))
    else:
        pier = trimesh.creation.cylinder(radius=1.0, height=height, sections=20)
        pier.apply_scale([bridge.pier_length_m / 2, bridge.pier_width_m / 2, 1.0])
        pier.apply_translation([0.0, y_m, (bottom_m - FOUNDATION_DEPTH_M) / 2])
        parts.append((pier, darker))
    cap = trimesh.creation.box(extents=(bridge.width_m * 0.85, bridge.pier_width_m * 1.3, 0.8))
    cap.apply_translation([0.0, y_m, bottom_m - 0.4])
    parts.append((cap, tuple(rgb)))
    return parts


def girder_bridge_parts(bridge: GirderBridge, concrete_rgb) -> tuple[list[Part], list[Part]]:
    """(structure parts, guardrail parts) of a girder bridge in its local frame."""
    rgb = tuple(concrete_rgb)
    top, bottom = bridge.deck_height_m, bridge.deck_height_m - bridge.deck_thickness_m
    half_w = bridge.width_m / 2
    deck = trimesh.creation.box(
        extents=(bridge.width_m, bridge.end_m - bridge.start_m, bridge.deck_thickness_m)
    )
    deck.apply_translation([0.0, (bridge.start_m + bridge.end_m) / 2, (top + bottom) / 2])
    parts: list[Part] = [(deck, rgb)]
    for side in (-1.0, 1.0):
        curb = trimesh.creation.box(extents=(0.4, bridge.end_m - bridge.start_m, 0.35))
        curb.apply_translation([side * (half_w - 0.2), (bridge.start_m + bridge.end_m) / 2, top])
        parts.append((curb, rgb))
    for py in bridge.pier_ys_m:
        parts += pier_parts(bridge, py, bottom, rgb)
    rails: list[Part] = []
    ys = np.arange(bridge.start_m, bridge.end_m + 1e-9, 3.0)
    for side in (-1.0, 1.0):
        pts = np.stack([np.full(len(ys), side * (half_w - 0.3)), ys, np.full(len(ys), top)], 1)
        rails += railing(pts, "railing", (0.35, 0.36, 0.38), height_m=1.1)
    return parts, rails


def transform_parts(parts: list[Part], matrix: np.ndarray) -> list[Part]:
    """Copies of the parts moved by a 4x4 matrix."""
    return [(m.copy().apply_transform(matrix), rgb) for m, rgb in parts]
