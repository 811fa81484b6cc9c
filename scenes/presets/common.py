"""Helpers shared by the presets: seeded draws, shorelines, banks, boats.

Draw discipline: a preset first draws all of its top-level choices from the
generator it is given, always all of them and in a fixed order, replacing a
draw by the fixed parameter where one is given (:func:`resolved`). It then
splits off one child generator per component (:func:`child_rngs`), so that
changing one component's size (e.g. the tree count) never shifts the random
numbers of another.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import trimesh

from scenes.boats import boat_length_m, make_boat, place_boat
from scenes.geometry import InstanceGroup, Material, SceneObject, merge_objects, similarity
from scenes.structures import railing, shore_polyline, split_runs
from scenes.terrain import SHORELINE_SHAPES, BankProfile, Shoreline, irregular_noise


def resolved(value: Any, drawn: Any) -> Any:
    """The fixed parameter if given, else the value drawn from the seed."""
    return drawn if value is None else value


def child_rngs(rng: np.random.Generator, names: tuple[str, ...]) -> dict[str, np.random.Generator]:
    """One independent generator per component name, seeded in the given order."""
    seeds = rng.integers(0, 2**63 - 1, len(names))
    return {n: np.random.default_rng(int(s)) for n, s in zip(names, seeds)}


def draw_shoreline(
    rng: np.random.Generator,
    distance_m: float,
    shape: str | None,
    amplitude_m: float | None,
    angle_deg: float | None,
    shape_weights,
    amplitude_range: tuple[float, float] = (0.08, 0.3),
    angle_std_deg: float = 8.0,
) -> Shoreline:
    """A random shoreline; given values override the draws (all draws always happen).

    ``amplitude_range`` is relative to the distance; a headland's reach is
    capped at 0.6 x the distance so it never reaches the camera.
    """
    d_shape = str(rng.choice(SHORELINE_SHAPES, p=shape_weights))
    d_amp = float(rng.uniform(*amplitude_range)) * distance_m
    d_angle = float(rng.normal(0.0, angle_std_deg))
    d_scale = float(rng.uniform(0.4, 1.2)) * distance_m
    d_centre = float(rng.uniform(-0.3, 0.3)) * distance_m
    noise_seed = int(rng.integers(0, 2**31))
    shape = resolved(shape, d_shape)
    amp = resolved(amplitude_m, d_amp)
    if shape == "headland":
        amp = min(amp, 0.6 * distance_m)
    noise: tuple = ()
    if shape == "irregular":
        noise = irregular_noise(np.random.default_rng(noise_seed), 0.35 * amp, d_scale)
    angle = resolved(angle_deg, d_angle)
    return Shoreline(distance_m, shape, angle, amp, d_scale, d_centre, noise)


def view_half_width_m(distance_m: float, hfov_deg: float, margin_deg: float = 12.0) -> float:
    """Half-width of the bank seen at ``distance_m`` ahead, widened by ``margin_deg``."""
    return distance_m * math.tan(math.radians(min(hfov_deg / 2.0 + margin_deg, 80.0)))


def coloured_object(
    name: str, mesh: trimesh.Trimesh, colours: np.ndarray, semantic: str
) -> SceneObject:
    """A diffuse object coloured per vertex."""
    material = Material("diffuse", use_vertex_colors=True)
    return SceneObject(name, mesh, semantic, material, vertex_colors=colours)


def parts_object(
    name: str,
    parts: list[tuple[trimesh.Trimesh, tuple[float, float, float], int]],
    semantic: str,
    material: Material | None = None,
) -> SceneObject | None:
    """Merge (mesh, rgb, instance id) parts into one object; None when there are none."""
    if not parts:
        return None
    return merge_objects(name, parts, semantic, material or Material("diffuse"))


def scatter_boats(
    rng: np.random.Generator,
    shoreline: Shoreline,
    count: int,
    kinds: tuple[str, ...],
    hfov_deg: float,
    extra_draft_m: float = 0.0,
    first_instance_id: int = 1,
    clear_of=None,
) -> list[tuple[trimesh.Trimesh, tuple[float, float, float], int]]:
    """Up to ``count`` boats on the water in view, clear of the bank and each other.

    Parameters
    ----------
    clear_of : callable (x, y, radius) -> bool, optional
        Extra keep-out test (e.g. bridge piers); True means the spot is taken.

    Returns (mesh, rgb, instance id) parts; every boat gets its own id.
    """
    placed: list[tuple[float, float, float]] = []
    out = []
    half_view = math.radians(hfov_deg / 2.0) * 0.9
    for _ in range(count * 12):
        if len(placed) >= count:
            break
        kind = str(rng.choice(kinds))
        parts = make_boat(kind, rng, extra_draft_m)
        length = boat_length_m(parts)
        bearing = rng.uniform(-half_view, half_view)
        shore_y = float(shoreline.y(np.array([0.0]))[0])
        rng_m = rng.uniform(max(8.0, 0.2 * shore_y), max(9.0, 0.95 * shore_y))
        x, y = rng_m * math.sin(bearing), rng_m * math.cos(bearing)
        yaw = rng.uniform(0.0, 2.0 * math.pi)
        radius = length / 2 + 1.0
        if y + radius > float(shoreline.y(np.array([x]))[0]) - 4.0:
            continue
        if any(math.hypot(x - px, y - py) < radius + pr for px, py, pr in placed):
            continue
        if clear_of is not None and clear_of(x, y, radius):
            continue
        placed.append((x, y, radius))
        iid = first_instance_id + len(placed) - 1
        out += [(m, rgb, iid) for m, rgb in place_boat(parts, x, y, yaw)]
    return out


def submesh(
    mesh: trimesh.Trimesh, colours: np.ndarray, face_mask: np.ndarray
) -> tuple[trimesh.Trimesh, np.ndarray]:
    """The faces selected by ``face_mask`` with their own (compacted) vertices and colours."""
    faces = mesh.faces[face_mask]
    used, inverse = np.unique(faces.ravel(), return_inverse=True)
    sub = trimesh.Trimesh(mesh.vertices[used], inverse.reshape(-1, 3), process=False)
    return sub, colours[used]


def bank_objects(
    mesh: trimesh.Trimesh,
    colours: np.ndarray,
    shoreline: Shoreline,
    profile: BankProfile,
    wall: bool,
) -> list[SceneObject]:
    """The bank as terrain, or split into its embankment face (``wall``) and the rest.

    With ``wall`` the faces between the toe and the crest of the profile
    (the built embankment face) become a ``wall`` object, the underwater floor
    and the top stay ``terrain``.
    """
    if not wall:
        return [coloured_object("bank", mesh, colours, "terrain")]
    s_nodes, z_nodes = profile.nodes()
    toe, crest = s_nodes[1], s_nodes[int(np.argmax(z_nodes >= profile.height_m))]
    v = mesh.vertices
    offset = v[:, 1] - shoreline.y(v[:, 0])
    in_face = (offset >= toe - 0.01) & (offset <= crest + 0.01)
    face_mask = np.all(in_face[mesh.faces], axis=1)
    wall_mesh, wall_rgb = submesh(mesh, colours, face_mask)
    top_mesh, top_rgb = submesh(mesh, colours, ~face_mask)
    return [
        coloured_object("embankment", wall_mesh, wall_rgb, "wall"),
        coloured_object("bank", top_mesh, top_rgb, "terrain"),
    ]


def shore_railing(
    shoreline: Shoreline,
    profile: BankProfile,
    x_range_m: tuple[float, float],
    style: str,
    rgb: tuple[float, float, float],
    height_m: float,
    spacing_m: float,
    offset_m: float = 0.35,
    keep=None,
) -> list:
    """(mesh, rgb) parts of a railing just behind the crest, split where ``keep`` is False.

    ``keep`` maps the (N, 3) post positions to a boolean mask (e.g. away from
    a bridge end).
    """
    crest = profile.nodes()[0][int(np.argmax(profile.nodes()[1] >= profile.height_m))]
    pts = shore_polyline(shoreline, profile, x_range_m, crest + offset_m, spacing_m)
    mask = np.ones(len(pts), dtype=bool) if keep is None else keep(pts)
    parts = []
    for run in split_runs(pts, mask):
        parts += railing(run, style, rgb, height_m)
    return parts


def drop_instances(groups: list[InstanceGroup], keep) -> list[InstanceGroup]:
    """Groups without the instances whose positions ``keep`` (N, 3) -> mask rejects."""
    out = []
    for g in groups:
        mask = keep(g.transforms[:, :3, 3])
        if mask.any():
            out.append(
                InstanceGroup(g.name, g.prototypes, g.transforms[mask], g.instance_ids[mask])
            )
    return out


def footprint_radius_m(parts: list) -> float:
    """Half the largest horizontal extent of (mesh, rgb) parts in their own frame."""
    lo = np.min([m.bounds[0, :2] for m, _ in parts], axis=0)
    hi = np.max([m.bounds[1, :2] for m, _ in parts], axis=0)
    return float(0.5 * np.max(hi - lo))


def scatter_on_water(
    rng: np.random.Generator,
    count: int,
    make,
    range_m: tuple[float, float],
    hfov_deg: float,
    placed: list[tuple[float, float, float]],
    first_instance_id: int,
    clear_of=None,
) -> list[tuple[trimesh.Trimesh, tuple[float, float, float], int]]:
    """Up to ``count`` floating objects in view, log-uniform in range, clear of each other.

    Parameters
    ----------
    make : callable rng -> list of (mesh, rgb)
        Builds one object in its own frame (the water plane at z = 0).
    range_m : (near, far)
        Distances from the camera's ground point.
    placed : list of (x, y, radius)
        Spots already taken; extended in place.
    clear_of : callable (x, y, radius) -> bool, optional
        Extra keep-out test; True means the spot is taken.

    Returns (mesh, rgb, instance id) parts; every object gets its own id.
    """
    out = []
    half_view = math.radians(hfov_deg / 2.0) * 0.95
    n_done = 0
    for _ in range(count * 12):
        if n_done >= count:
            break
        parts = make(rng)
        radius = footprint_radius_m(parts) + 0.5
        bearing = rng.uniform(-half_view, half_view)
        dist = math.exp(rng.uniform(math.log(range_m[0]), math.log(range_m[1])))
        yaw = rng.uniform(0.0, 2.0 * math.pi)
        x, y = dist * math.sin(bearing), dist * math.cos(bearing)
        if any(math.hypot(x - px, y - py) < radius + pr for px, py, pr in placed):
            continue
        if clear_of is not None and clear_of(x, y, radius):
            continue
        placed.append((x, y, radius))
        xf = similarity([x, y, 0.0], yaw)
        out += [(m.copy().apply_transform(xf), rgb, first_instance_id + n_done) for m, rgb in parts]
        n_done += 1
    return out
