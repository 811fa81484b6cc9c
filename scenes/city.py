"""Rows of buildings behind a bank, and a distant skyline.

Buildings are placed in rows parallel to the shoreline, left to right with
random widths and gaps, each row at its own depth band behind the waterline,
turned to follow the bank. Bodies become one vertex-coloured ``building``
object; their glass becomes a few glossy objects (one per glass shade).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import trimesh

from scenes.buildings import FACADE_RGB, Building, building_meshes, draw_building
from scenes.geometry import Material, SceneObject, merge_objects
from scenes.terrain import Shoreline

#: Glass shades (linear RGB body colour under the smooth coat).
GLASS_SHADES = ((0.015, 0.02, 0.03), (0.03, 0.04, 0.05), (0.02, 0.035, 0.03))


@dataclass(frozen=True)
class Placement:
    """One building and where it stands (centre of its footprint, ground z, yaw)."""

    building: Building
    xyz: tuple[float, float, float]
    yaw_rad: float
    rgb: tuple[float, float, float]


def log_uniform(rng: np.random.Generator, lo: float, hi: float) -> float:
    """A draw uniform in log between ``lo`` and ``hi``."""
    return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))


def building_rows(
    rng: np.random.Generator,
    shoreline: Shoreline,
    ground_z_m: float,
    rows_m: tuple[tuple[float, float], ...],
    x_range_m: tuple[float, float],
    height_range_m: tuple[float, float],
    keep: Callable[[float, float, float], bool] | None = None,
    gap_range_m: tuple[float, float] = (3.0, 14.0),
) -> list[Placement]:
    """Buildings in rows behind the shoreline.

    Parameters
    ----------
    rows_m : tuple of (front, back)
        Depth band of each row: the front face stands between these offsets
        behind the waterline.
    x_range_m : (lo, hi)
        Extent along the bank.
    height_range_m : (lo, hi)
        Heights are log-uniform in this range.
    keep : callable (x, y, radius) -> bool, optional
        False rejects a spot (e.g. on a bridge's line).
    gap_range_m : (lo, hi)
        Gaps between neighbours in a row.
    """
    out = []
    for front, back in rows_m:
        x = x_range_m[0] + float(rng.uniform(0.0, 15.0))
        while x < x_range_m[1]:
            width = float(rng.uniform(14.0, 40.0))
            gap = float(rng.uniform(*gap_range_m))
            depth = float(rng.uniform(12.0, 30.0))
            height = log_uniform(rng, *height_range_m)
            offset = float(rng.uniform(front, back))
            rgb = FACADE_RGB[int(rng.integers(len(FACADE_RGB)))]
            b = draw_building(rng, width, depth, height)
            cx = x + width / 2
            h = 0.5
            slope = float((shoreline.y(np.array([cx + h])) - shoreline.y(np.array([cx - h])))[0])
            yaw = math.atan2(slope, 2 * h)
            nx, ny = -math.sin(yaw), math.cos(yaw)
            base = float(shoreline.y(np.array([cx]))[0]) + offset
            cy = base + ny * depth / 2
            cxx = cx + nx * depth / 2
            if keep is None or keep(cxx, cy, 0.5 * math.hypot(width, depth)):
                out.append(Placement(b, (cxx, cy, ground_z_m), yaw, rgb))
            x += width + gap
    return out


def city_objects(
    rng: np.random.Generator, placements: list[Placement], first_instance_id: int, name: str
) -> list[SceneObject]:
    """The ``building`` objects of placed buildings: bodies and glass."""
    bodies, glass = [], [[] for _ in GLASS_SHADES]
    for k, pl in enumerate(placements):
        iid = first_instance_id + k
        tint = np.clip(np.asarray(pl.rgb) * rng.uniform(0.85, 1.15), 0.0, 1.0)
        meshes, pane_mesh, _ = building_meshes(pl.building, rng, pl.xyz, pl.yaw_rad)
        bodies += [(m, tuple(tint), iid) for m in meshes]
        if pane_mesh is not None:
            glass[int(rng.integers(len(GLASS_SHADES)))].append((pane_mesh, iid))
    if not bodies:
        return []
    objects = [merge_objects(name, bodies, "building", Material("diffuse"))]
    for j, panes in enumerate(glass):
        if panes:
            mesh = trimesh.util.concatenate([m for m, _ in panes])
            ids = np.concatenate([np.full(len(m.faces), iid) for m, iid in panes])
            material = Material("plastic", GLASS_SHADES[j], ior=1.5)
            objects.append(
                SceneObject(f"{name}_glass{j}", mesh, "building", material, face_instance_ids=ids)
            )
    return objects


def skyline_objects(
    rng: np.random.Generator, distance_m: float, hfov_deg: float, first_instance_id: int = 5000
) -> list[SceneObject]:
    """A distant skyline: a loose row of towers ``distance_m`` + 300-700 m ahead."""
    far = distance_m + float(rng.uniform(300.0, 700.0))
    half = far * math.tan(math.radians(hfov_deg / 2.0 + 5.0))
    flat = Shoreline(far)
    placements = building_rows(
        rng, flat, -0.5, ((0.0, 150.0),), (-half, half), (25.0, 110.0), gap_range_m=(20.0, 110.0)
    )
    return city_objects(rng, placements, first_instance_id, "skyline")
