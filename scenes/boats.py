"""Small boats: rowing boats, pedal boats with a canopy, motor and sailing boats.

Hulls are lofted: U-shaped cross sections along the length, widest a little
aft of midships, closing to a stem at the bow and a transom at the stern. A
boat is built in its own frame (x forward, y to port, z up, the mean water
plane at z = 0) as a list of (mesh, rgb) parts; :func:`place_boat` moves it
into the world. ``extra_draft_m`` deepens the hull below the water (for
waves) without changing what shows above it.
"""

from __future__ import annotations

import math

import numpy as np
import trimesh

from scenes.geometry import box, similarity

BOAT_KINDS = ("rowing", "pedal", "motor", "sailing")

#: Linear-RGB hull paints (white, red, blue, green, yellow, varnished wood).
HULL_PAINTS = (
    (0.62, 0.62, 0.6),
    (0.45, 0.05, 0.04),
    (0.05, 0.12, 0.35),
    (0.06, 0.22, 0.1),
    (0.6, 0.45, 0.05),
    (0.25, 0.12, 0.05),
)
WOOD_RGB = (0.3, 0.17, 0.08)

Part = tuple[trimesh.Trimesh, tuple[float, float, float]]


def hull_sections(
    length_m: float,
    beam_m: float,
    freeboard_m: float,
    draft_m: float,
    transom: float,
    n_stations: int = 18,
    n_side: int = 7,
) -> np.ndarray:
    """Points of the hull surface, shape (n_stations, 2 * n_side + 1, 3).

    Station 0 is the stern (x = -length/2), the last the bow (x = +length/2);
    along each section the points run from the port gunwale over the keel to
    the starboard gunwale.
    """
    u = np.linspace(0.0, 1.0, n_stations)
    half_beam = 0.5 * beam_m * np.sqrt(np.clip(1.0 - ((u - 0.4) / 0.6) ** 2, 0.0, 1.0))
    half_beam = np.maximum(half_beam, 0.5 * beam_m * transom * (1.0 - u) ** 4)
    sheer = freeboard_m + 0.35 * freeboard_m * ((u - 0.4) / 0.6) ** 2
    keel = -draft_m + (draft_m + 0.6 * freeboard_m) * np.clip((u - 0.7) / 0.3, 0.0, 1.0) ** 2
    t = np.linspace(-1.0, 1.0, 2 * n_side + 1)
    lateral = np.sin(0.5 * math.pi * t)[None, :] * half_beam[:, None]
    rise = np.abs(t) ** 1.8
    z = keel[:, None] + (sheer - keel)[:, None] * rise[None, :]
    x = np.repeat(((u - 0.5) * length_m)[:, None], len(t), axis=1)
    return np.stack([x, lateral, z], axis=-1)


def sheet(points: np.ndarray) -> trimesh.Trimesh:
    """Triangles of a (rows, cols, 3) point grid."""
    rows, cols = points.shape[:2]
    idx = np.arange(rows * cols).reshape(rows, cols)
    a, b = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel()
    c, d = idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    faces = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    return trimesh.Trimesh(points.reshape(-1, 3), faces, process=False)


def cap(loop: np.ndarray) -> trimesh.Trimesh:
    """Fan triangles closing a convex planar loop of points (N, 3)."""
    centre = loop.mean(axis=0)
    n = len(loop)
    verts = np.vstack([loop, centre])
    faces = np.stack([np.full(n, n), np.arange(n), (np.arange(n) + 1) % n], axis=1)
    return trimesh.Trimesh(verts, faces, process=False)


def hull(
    length_m: float, beam_m: float, freeboard_m: float, draft_m: float, transom: float, open_top
) -> list[trimesh.Trimesh]:
    """Outer hull, stern cap, and either an inner skin (open boat) or a deck."""
    outer = hull_sections(length_m, beam_m, freeboard_m, draft_m, transom)
    parts = [sheet(outer), cap(outer[0])]
    if open_top:
        inner = outer.copy()
        inner[..., 1] *= 0.9
        inner[..., 2] = np.maximum(inner[..., 2] * 0.93, -draft_m + 0.06)
        inner[..., 0] *= 0.97
        rim = (
            np.stack([outer[:, 0], inner[:, 0]], axis=1),
            np.stack([outer[:, -1], inner[:, -1]], 1),
        )
        parts += [sheet(inner), sheet(rim[0]), sheet(rim[1]), cap(inner[0])]
    else:
        deck = np.stack([outer[:, 0], outer[:, -1]], axis=1)
        parts.append(sheet(deck))
    return parts


def rowing_boat(rng: np.random.Generator, extra_draft_m: float = 0.0) -> list[Part]:
    """An open rowing boat, 2.8-4.5 m, with two thwarts."""
    length = rng.uniform(2.8, 4.5)
    beam = length * rng.uniform(0.32, 0.38)
    paint = HULL_PAINTS[int(rng.integers(len(HULL_PAINTS)))]
    skins = hull(length, beam, 0.38, 0.15 + extra_draft_m, 0.7, open_top=True)
    parts: list[Part] = [(skins[0], paint), (skins[1], paint)]
    parts += [(m, WOOD_RGB) for m in skins[2:]]
    for x in (-0.15 * length, 0.12 * length):
        parts.append((box((0.25, beam * 0.82, 0.04), (x, 0.0, 0.2)), WOOD_RGB))
    return parts


def pedal_boat(rng: np.random.Generator, extra_draft_m: float = 0.0) -> list[Part]:
    """A park pedal boat: a decked hull, a seat block and a canopy on four posts."""
    length = rng.uniform(2.4, 3.2)
    beam = rng.uniform(1.4, 1.7)
    paint = HULL_PAINTS[int(rng.integers(5))]
    roof = HULL_PAINTS[int(rng.integers(5))]
    skins = hull(length, beam, 0.45, 0.2 + extra_draft_m, 0.9, open_top=False)
    parts: list[Part] = [(m, paint) for m in skins]
    parts.append((box((0.9, beam * 0.8, 0.35), (-0.15 * length, 0.0, 0.62)), (0.55, 0.55, 0.52)))
    post_h = 1.15
    for sx in (-0.35, 0.2):
        for sy in (-0.36, 0.36):
            parts.append(
                (box((0.05, 0.05, post_h), (sx * length, sy * beam, 0.45 + post_h / 2)), roof)
            )
    parts.append((box((0.65 * length, 0.85 * beam, 0.06), (-0.08 * length, 0.0, 1.6)), roof))
    return parts


def motor_boat(rng: np.random.Generator, extra_draft_m: float = 0.0) -> list[Part]:
    """A small decked motor boat, 4-6.5 m, with a cabin and an outboard."""
    length = rng.uniform(4.0, 6.5)
    beam = length * rng.uniform(0.32, 0.38)
    paint = HULL_PAINTS[int(rng.integers(4))]
    skins = hull(length, beam, 0.6, 0.3 + extra_draft_m, 0.85, open_top=False)
    parts: list[Part] = [(m, paint) for m in skins]
    cab_l = length * rng.uniform(0.25, 0.35)
    cabin = box((cab_l, beam * 0.62, 0.75), (-0.02 * length, 0.0, 0.95))
    parts.append((cabin, (0.6, 0.6, 0.58)))
    glass = box((0.05, beam * 0.6, 0.45), (-0.02 * length + cab_l / 2 + 0.03, 0.0, 1.05))
    parts.append((glass, (0.02, 0.025, 0.03)))
    parts.append((box((0.3, 0.25, 0.7), (-length / 2 - 0.1, 0.0, 0.35)), (0.03, 0.03, 0.03)))
    return parts


def sailing_boat(rng: np.random.Generator, extra_draft_m: float = 0.0) -> list[Part]:
    """A small decked sailing yacht, 6-9 m, sails furled: cabin, mast and boom."""
    length = rng.uniform(6.0, 9.0)
    beam = length * rng.uniform(0.3, 0.35)
    paint = HULL_PAINTS[int(rng.integers(3))]
    skins = hull(length, beam, 0.8, 0.45 + extra_draft_m, 0.8, open_top=False)
    parts: list[Part] = [(m, paint) for m in skins]
    cab_l = length * rng.uniform(0.3, 0.4)
    parts.append((box((cab_l, beam * 0.55, 0.5), (-0.05 * length, 0.0, 1.2)), (0.6, 0.6, 0.58)))
    mast_x = 0.12 * length
    mast_h = length * rng.uniform(1.1, 1.4)
    parts.append((box((0.12, 0.12, mast_h), (mast_x, 0.0, 1.0 + mast_h / 2)), (0.55, 0.56, 0.58)))
    boom_l = 0.38 * length
    boom = box((boom_l, 0.22, 0.22), (mast_x - boom_l / 2, 0.0, 2.1))
    parts.append((boom, (0.08, 0.12, 0.3)))
    return parts


def make_boat(kind: str, rng: np.random.Generator, extra_draft_m: float = 0.0) -> list[Part]:
    """Parts of a boat of one of :data:`BOAT_KINDS`."""
    builders = {
        "rowing": rowing_boat,
        "pedal": pedal_boat,
        "motor": motor_boat,
        "sailing": sailing_boat,
    }
    if kind not in builders:
        raise ValueError(f"boat kind {kind!r} is not one of {BOAT_KINDS}")
    return builders[kind](rng, extra_draft_m)


def boat_length_m(parts: list[Part]) -> float:
    """Overall length (m) of a boat's parts in its own frame."""
    lo = min(m.bounds[0, 0] for m, _ in parts)
    hi = max(m.bounds[1, 0] for m, _ in parts)
    return float(hi - lo)


def place_boat(parts: list[Part], x_m: float, y_m: float, yaw_rad: float) -> list[Part]:
    """The parts moved to (x, y) on the water, bow turned ``yaw_rad`` from +x."""
    xf = similarity([x_m, y_m, 0.0], yaw_rad)
    return [(m.copy().apply_transform(xf), rgb) for m, rgb in parts]
