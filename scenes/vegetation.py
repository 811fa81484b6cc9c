"""Tree prototypes (deciduous and conifer) and forests placed behind a shoreline.

A forest is an :class:`~scenes.geometry.InstanceGroup` per prototype: a few
distinct tree meshes, each instanced many times with its own position, yaw
and scale, so hundreds of trees load and render fast.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import trimesh

from scenes.geometry import InstanceGroup, Material, SceneObject, similarity
from scenes.terrain import BankProfile, Shoreline

TRUNK_RGB = (0.07, 0.05, 0.035)


def _jitter_vertices(mesh: trimesh.Trimesh, rng: np.random.Generator, rel: float) -> None:
    """Radial lumpiness: displace vertices along their direction from the centroid."""
    centre = mesh.vertices.mean(axis=0)
    offset = mesh.vertices - centre
    norm = np.linalg.norm(offset, axis=1, keepdims=True)
    scale = 1.0 + rel * rng.uniform(-1.0, 1.0, size=(len(mesh.vertices), 1))
    mesh.vertices = centre + offset / np.maximum(norm, 1e-9) * norm * scale


def deciduous_tree(rng: np.random.Generator, height_m: float, crown_rgb) -> list[SceneObject]:
    """A trunk and a lumpy ellipsoidal crown; base at the origin, Z up."""
    trunk_h = height_m * rng.uniform(0.18, 0.35)
    trunk_r = 0.02 * height_m + 0.08
    trunk = trimesh.creation.cylinder(radius=trunk_r, height=trunk_h + 0.5, sections=10)
    trunk.apply_translation([0, 0, trunk_h / 2 - 0.25])
    crown_h = height_m - trunk_h * 0.8
    rx = crown_h * rng.uniform(0.38, 0.6)
    ry = rx * rng.uniform(0.8, 1.2)
    crown = trimesh.creation.icosphere(subdivisions=2)
    crown.apply_scale([rx, ry, crown_h / 2])
    _jitter_vertices(crown, rng, 0.18)
    crown.apply_translation(
        [rng.normal(0, 0.1 * rx), rng.normal(0, 0.1 * rx), height_m - crown_h / 2]
    )
    return [
        SceneObject("trunk", trunk, "vegetation", Material("diffuse", TRUNK_RGB)),
        SceneObject("crown", crown, "vegetation", Material("diffuse", tuple(crown_rgb))),
    ]


def conifer_tree(rng: np.random.Generator, height_m: float, crown_rgb) -> list[SceneObject]:
    """A trunk and three stacked cones; base at the origin, Z up."""
    trunk_r = 0.015 * height_m + 0.06
    trunk = trimesh.creation.cylinder(radius=trunk_r, height=height_m * 0.4 + 0.5, sections=8)
    trunk.apply_translation([0, 0, height_m * 0.2 - 0.25])
    cones = []
    base_r = height_m * rng.uniform(0.16, 0.24)
    n_tiers = 3
    for k in range(n_tiers):
        z0 = height_m * (0.18 + 0.24 * k)
        h = height_m - z0 if k == n_tiers - 1 else height_m * 0.42
        r = base_r * (1.0 - 0.25 * k)
        cone = trimesh.creation.cone(radius=r, height=h, sections=12)
        cone.apply_translation([0, 0, z0])
        cones.append(cone)
    crown = trimesh.util.concatenate(cones)
    _jitter_vertices(crown, rng, 0.06)
    return [
        SceneObject("trunk", trunk, "vegetation", Material("diffuse", TRUNK_RGB)),
        SceneObject("crown", crown, "vegetation", Material("diffuse", tuple(crown_rgb))),
    ]


def shrub(rng: np.random.Generator, height_m: float, crown_rgb) -> list[SceneObject]:
    """A low lumpy bush (no trunk); base at the origin, Z up."""
    body = trimesh.creation.icosphere(subdivisions=2)
    r = height_m * rng.uniform(0.6, 1.0)
    body.apply_scale([r, r * rng.uniform(0.7, 1.1), height_m / 2])
    _jitter_vertices(body, rng, 0.22)
    body.apply_translation([0, 0, height_m / 2 - 0.2])
    return [SceneObject("crown", body, "vegetation", Material("diffuse", tuple(crown_rgb)))]


def crown_colour(rng: np.random.Generator, conifer: bool, autumn: float = 0.0) -> np.ndarray:
    """A linear-RGB foliage albedo: dark blue-greens for conifers, varied greens else."""
    if conifer:
        base = np.array([0.025, 0.055, 0.03])
    else:
        base = np.array([0.045, 0.09, 0.025])
        if rng.uniform() < autumn:
            base = np.array([0.16, 0.08, 0.02]) * rng.uniform(0.6, 1.2)
    return np.clip(base * rng.uniform(0.6, 1.5, 3) * rng.uniform(0.75, 1.25), 0.0, 1.0)


@dataclass(frozen=True)
class ForestParams:
    """How many trees, where, how tall."""

    count: int = 120
    conifer_fraction: float = 0.3
    shrub_count: int = 0
    shrub_height_range_m: tuple[float, float] = (1.2, 3.5)
    height_range_m: tuple[float, float] = (8.0, 20.0)
    depth_range_m: tuple[float, float] = (0.5, 45.0)
    half_width_m: float = 150.0
    n_prototypes: int = 10
    autumn: float = 0.0


def forest(
    rng: np.random.Generator,
    shoreline: Shoreline,
    params: ForestParams,
    profile: BankProfile,
    name: str = "forest",
    first_instance_id: int = 1,
) -> list[InstanceGroup]:
    """Trees scattered behind the shoreline, nearest rows overhanging the water.

    Depth behind the shore is drawn with a bias towards the front so that the
    first row is dense (its crowns cast the shadows on the water).
    """
    if params.count <= 0:
        return []
    n_proto = max(1, min(params.n_prototypes, params.count))
    protos = []
    for _ in range(n_proto):
        conifer = rng.uniform() < params.conifer_fraction
        colour = crown_colour(rng, conifer, params.autumn)
        make = conifer_tree if conifer else deciduous_tree
        protos.append(make(rng, 1.0 * 14.0, colour))
    x = rng.uniform(-params.half_width_m, params.half_width_m, params.count)
    lo, hi = params.depth_range_m
    depth = lo + (hi - lo) * rng.uniform(0.0, 1.0, params.count) ** 1.8
    heights = rng.uniform(*params.height_range_m, params.count)
    yaw = rng.uniform(0.0, 2.0 * math.pi, params.count)
    which = rng.integers(0, n_proto, params.count)
    y = shoreline.y(x) + depth
    ground_z = np.interp(depth, *profile.nodes()) - 0.15
    groups = _place(
        f"{name}", protos, which, x, y, ground_z, yaw, heights / 14.0, first_instance_id
    )
    if params.shrub_count > 0:
        n = params.shrub_count
        bushes = [shrub(rng, 1.0, crown_colour(rng, False, params.autumn)) for _ in range(4)]
        sx = rng.uniform(-params.half_width_m, params.half_width_m, n)
        sdepth = rng.uniform(0.2, 4.0, n)
        sy = shoreline.y(sx) + sdepth
        sz = np.interp(sdepth, *profile.nodes()) - 0.1
        sh = rng.uniform(*params.shrub_height_range_m, n)
        groups += _place(
            f"{name}_shrub",
            bushes,
            rng.integers(0, len(bushes), n),
            sx,
            sy,
            sz,
            rng.uniform(0.0, 2.0 * math.pi, n),
            sh,
            first_instance_id + params.count,
        )
    return groups


def _place(name, protos, which, x, y, z, yaw, scale, first_id) -> list[InstanceGroup]:
    """One InstanceGroup per prototype with the copies assigned to it."""
    groups = []
    for k in range(len(protos)):
        sel = np.flatnonzero(which == k)
        if len(sel) == 0:
            continue
        xfs = np.stack([similarity([x[i], y[i], z[i]], yaw[i], scale[i]) for i in sel])
        groups.append(InstanceGroup(f"{name}{k}", protos[k], xfs, first_id + sel))
    return groups
