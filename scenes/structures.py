"""Man-made parts of a bank: railings and balustrades, poles, lamps, prisms.

All builders return plain meshes or (mesh, rgb) parts in world coordinates,
ready for :func:`scenes.geometry.merge_objects`. Railings follow a polyline on
the ground (typically the top of an embankment, a few decimetres behind the
waterline) resampled by arc length, so they stay regular along curved banks.
"""

from __future__ import annotations

import math

import numpy as np
import trimesh

from scenes.terrain import BankProfile, Shoreline

Part = tuple[trimesh.Trimesh, tuple[float, float, float]]

RAILING_STYLES = ("railing", "balustrade", "guardrail")
POLE_WOOD_RGB = (0.12, 0.08, 0.05)
METAL_RGB = (0.08, 0.085, 0.09)


#: Corner signs of a unit box (x along the segment, y across, z up) and its triangles.
_BOX_CORNERS = np.array(
    [[x, y, z] for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)], dtype=float
)
_BOX_FACES = np.array(
    [
        [0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
        [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3],
    ]
)  # fmt: skip


def segment_boxes(p0, p1, width_m, height_m) -> trimesh.Trimesh:
    """Boxes along many segments p0[i] -> p1[i] (centre lines), as one mesh.

    Each box is ``width_m`` wide horizontally across its segment and
    ``height_m`` tall perpendicular to it (vertical for a level segment); a
    vertical segment (a post) gets its width along x. Scalars or (N,) arrays.
    """
    p0 = np.atleast_2d(np.asarray(p0, dtype=float))
    p1 = np.atleast_2d(np.asarray(p1, dtype=float))
    n = len(p0)
    w = np.broadcast_to(np.asarray(width_m, dtype=float), (n,))
    h = np.broadcast_to(np.asarray(height_m, dtype=float), (n,))
    d = p1 - p0
    length = np.linalg.norm(d, axis=1)
    fwd = d / np.maximum(length, 1e-12)[:, None]
    side = np.cross(np.array([0.0, 0.0, 1.0]), fwd)
    vertical = np.linalg.norm(side, axis=1) < 1e-9
    side[vertical] = [1.0, 0.0, 0.0]
    side /= np.linalg.norm(side, axis=1, keepdims=True)
    up = np.cross(fwd, side)
    c = _BOX_CORNERS[None, :, :]
    verts = (
        (0.5 * (p0 + p1))[:, None, :]
        + c[..., 0:1] * (length[:, None, None] * fwd[:, None, :])
        + c[..., 1:2] * (w[:, None, None] * side[:, None, :])
        + c[..., 2:3] * (h[:, None, None] * up[:, None, :])
    )
    faces = (_BOX_FACES[None, :, :] + 8 * np.arange(n)[:, None, None]).reshape(-1, 3)
    return trimesh.Trimesh(verts.reshape(-1, 3), faces, process=False)


def segment_box(p0, p1, width_m: float, height_m: float) -> trimesh.Trimesh:
    """One box along the segment p0 -> p1 (see :func:`segment_boxes`)."""
    return segment_boxes(p0, p1, width_m, height_m)


def band_prism(
    x_m: np.ndarray, z_low_m: np.ndarray, z_high_m: np.ndarray, y0_m: float, y1_m: float
) -> trimesh.Trimesh:
    """A closed solid between two curves z_low(x) <= z_high(x), extruded over y0..y1.

    ``x_m`` must be non-decreasing; a repeated x makes a vertical step (the
    face of a pier under an arch, for instance).
    """
    x, lo, hi = (np.asarray(a, dtype=float) for a in (x_m, z_low_m, z_high_m))
    n = len(x)
    ring = [(lo, y0_m), (hi, y0_m), (hi, y1_m), (lo, y1_m)]
    verts = np.concatenate([np.stack([x, np.full(n, y), z], axis=1) for z, y in ring])
    faces = []
    i = np.arange(n - 1)
    for k in range(4):
        a, b = k * n + i, ((k + 1) % 4) * n + i
        faces += [np.stack([a, a + 1, b + 1], 1), np.stack([a, b + 1, b], 1)]
    for end in (0, n - 1):
        q = [end, n + end, 2 * n + end, 3 * n + end]
        faces += [np.array([[q[0], q[1], q[2]], [q[0], q[2], q[3]]])]
    return trimesh.Trimesh(verts, np.concatenate(faces), process=False)


def shore_polyline(
    shoreline: Shoreline,
    profile: BankProfile,
    x_range_m: tuple[float, float],
    offset_m: float,
    spacing_m: float,
) -> np.ndarray:
    """Points (N, 3) on the ground ``offset_m`` behind the waterline, ``spacing_m`` apart.

    The curve y = y_s(x) + offset is resampled by arc length, so the spacing
    holds on steep stretches (e.g. the flanks of an inlet).
    """
    x = np.arange(x_range_m[0], x_range_m[1] + 0.1, 0.1)
    y = shoreline.y(x) + offset_m
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])
    t = np.arange(0.0, arc[-1], spacing_m)
    z = np.interp(offset_m, *profile.nodes())
    return np.stack([np.interp(t, arc, x), np.interp(t, arc, y), np.full(len(t), z)], axis=1)


def split_runs(points: np.ndarray, keep: np.ndarray) -> list[np.ndarray]:
    """Consecutive runs of kept points (each with at least two points)."""
    runs, start = [], None
    for i, k in enumerate(list(keep) + [False]):
        if k and start is None:
            start = i
        elif not k and start is not None:
            if i - start >= 2:
                runs.append(points[start:i])
            start = None
    return runs


def railing(points: np.ndarray, style: str, rgb, height_m: float = 1.0) -> list[Part]:
    """A railing along a ground polyline (N, 3) whose points are the posts.

    ``railing``: thin posts and two rails; ``balustrade``: a stone top rail on
    closely spaced balusters with a plinth; ``guardrail``: a highway-style
    beam on stout posts. Returns one (mesh, rgb) part.
    """
    if style not in RAILING_STYLES:
        raise ValueError(f"railing style {style!r} is not one of {RAILING_STYLES}")
    pts = np.asarray(points, dtype=float)
    up = np.array([0.0, 0.0, 1.0])
    a, b = pts[:-1], pts[1:]
    post_w = 0.05 if style == "railing" else 0.12
    p0s, p1s, ws, hs = [pts - 0.15 * up], [pts + height_m * up], [post_w], [post_w]
    n_post = [len(pts)]
    if style == "balustrade":
        rails = [(0.1, 0.2, 0.2), (1.0, 0.18, 0.1)]
        for t in (0.25, 0.5, 0.75):
            q = a + t * (b - a)
            p0s += [q]
            p1s += [q + height_m * up]
            ws += [0.08]
            hs += [0.08]
            n_post += [len(q)]
    elif style == "guardrail":
        rails = [(0.62, 0.04, 0.3)]
    else:
        rails = [(0.45, 0.04, 0.04), (0.97, 0.04, 0.04)]
    for frac, width, height in rails:
        p0s += [a + frac * height_m * up]
        p1s += [b + frac * height_m * up]
        ws += [width]
        hs += [height]
        n_post += [len(a)]
    widths = np.concatenate([np.full(n, w) for n, w in zip(n_post, ws)])
    heights = np.concatenate([np.full(n, h) for n, h in zip(n_post, hs)])
    mesh = segment_boxes(np.concatenate(p0s), np.concatenate(p1s), widths, heights)
    return [(mesh, tuple(rgb))]


def tapered_pole(base, height_m: float, r_base_m: float, r_top_m: float, sections=10):
    """A vertical tapered cylinder standing 0.3 m deep at ``base``."""
    pole = trimesh.creation.cylinder(radius=r_base_m, height=height_m + 0.3, sections=sections)
    pole.apply_translation([0.0, 0.0, (height_m - 0.3) / 2])
    v = pole.vertices
    t = np.clip(v[:, 2] / height_m, 0.0, 1.0)
    v[:, :2] *= (1.0 - t * (1.0 - r_top_m / r_base_m))[:, None]
    pole.vertices = v
    pole.apply_translation(np.asarray(base, dtype=float))
    return pole


def telegraph_pole(base, height_m: float, yaw_rad: float) -> tuple[list[Part], np.ndarray]:
    """A wooden pole with a cross-arm and insulators.

    Returns the parts and the insulator tops (K, 3) where wires attach.
    """
    base = np.asarray(base, dtype=float)
    parts: list[Part] = [(tapered_pole(base, height_m, 0.14, 0.09), POLE_WOOD_RGB)]
    arm_dir = np.array([math.cos(yaw_rad), math.sin(yaw_rad), 0.0])
    top = base + [0.0, 0.0, height_m - 0.45]
    parts.append((segment_box(top - 0.9 * arm_dir, top + 0.9 * arm_dir, 0.1, 0.1), POLE_WOOD_RGB))
    tips = []
    for off in (-0.8, -0.3, 0.3, 0.8):
        q = top + off * arm_dir + [0.0, 0.0, 0.05]
        insulator = trimesh.creation.cylinder(radius=0.04, height=0.14, sections=8)
        insulator.apply_translation(q + [0.0, 0.0, 0.07])
        parts.append((insulator, (0.35, 0.36, 0.35)))
        tips.append(q + [0.0, 0.0, 0.14])
    return parts, np.array(tips)


def wire(p0, p1, sag_m: float, radius_m: float = 0.012, n: int = 12) -> list[trimesh.Trimesh]:
    """A sagging wire (parabolic approximation of a catenary) as thin segments."""
    p0, p1 = np.asarray(p0, dtype=float), np.asarray(p1, dtype=float)
    t = np.linspace(0.0, 1.0, n + 1)
    pts = p0[None] + t[:, None] * (p1 - p0)[None]
    pts[:, 2] -= 4.0 * sag_m * t * (1.0 - t)
    return [segment_boxes(pts[:-1], pts[1:], 2 * radius_m, 2 * radius_m)]


def lamp_post(base, height_m: float, rgb=METAL_RGB) -> list[Part]:
    """A park or street lamp: a slim pole with a lantern on top."""
    base = np.asarray(base, dtype=float)
    parts: list[Part] = [(tapered_pole(base, height_m, 0.07, 0.045, 8), rgb)]
    lantern = trimesh.creation.cylinder(radius=0.18, height=0.4, sections=8)
    lantern.apply_translation(base + [0.0, 0.0, height_m + 0.15])
    parts.append((lantern, (0.5, 0.5, 0.45)))
    roof = trimesh.creation.cone(radius=0.26, height=0.2, sections=8)
    roof.apply_translation(base + [0.0, 0.0, height_m + 0.35])
    parts.append((roof, rgb))
    return parts


def pier(
    start_xy,
    heading_rad: float,
    length_m: float,
    width_m: float,
    deck_z_m: float,
    pile_spacing_m: float,
    deck_rgb=(0.3, 0.22, 0.14),
    pile_rgb=(0.12, 0.09, 0.06),
) -> list[Part]:
    """A fixed pier: a plank deck on two rows of piles standing in the water.

    Parameters
    ----------
    start_xy : (x, y)
        Where the pier leaves the bank (m).
    heading_rad : float
        Direction the pier runs, from +x counter-clockwise (-pi/2 = towards a
        camera that looks along +y from behind it).
    length_m, width_m : float
        Deck length and width.
    deck_z_m : float
        Top of the deck above the mean water plane (the deck is 0.25 m thick).
    pile_spacing_m : float
        Pile spacing along each side; piles reach 2 m below the water.
    """
    start = np.array([start_xy[0], start_xy[1], 0.0], dtype=float)
    along = np.array([np.cos(heading_rad), np.sin(heading_rad), 0.0])
    side = np.array([-along[1], along[0], 0.0])
    thick = 0.25
    z_deck = np.array([0.0, 0.0, deck_z_m - thick / 2])
    deck = segment_box(start + z_deck, start + length_m * along + z_deck, width_m, thick)
    n = max(2, int(np.floor(length_m / pile_spacing_m)) + 1)
    t = np.linspace(0.4, length_m - 0.4, n)
    offsets = (0.5 * width_m - 0.15) * np.array([-1.0, 1.0])
    feet = (start + t[:, None, None] * along + offsets[None, :, None] * side).reshape(-1, 3)
    piles = segment_boxes(feet - [0.0, 0.0, 2.0], feet + [0.0, 0.0, deck_z_m - thick], 0.22, 0.22)
    return [(deck, tuple(deck_rgb)), (piles, tuple(pile_rgb))]
