"""Analytic cross-check: the bank/water intersection curve, projected.

The section of every non-water mesh with the mean water plane z = 0
(``trimesh`` plane section) is the set of 3D points where something meets
flat water. Projected with the camera model it predicts, per column, where
the waterline must be wherever that curve is visible and unoccluded. Because
a pinhole camera maps 3D segments to 2D segments, linear interpolation along
each projected segment is exact.
"""

from __future__ import annotations

import numpy as np
import trimesh

from scenes.camera import camera_axes_world, camera_centre_world, project
from scenes.geometry import Scene
from scenes.spec import CameraSpec


def _crosses_water_plane(bounds: np.ndarray, transform: np.ndarray | None = None) -> bool:
    """Whether a mesh with local (2, 3) ``bounds`` can reach z = 0 once transformed."""
    corners = np.array(
        [[x, y, z] for x in bounds[:, 0] for y in bounds[:, 1] for z in bounds[:, 2]]
    )
    z = corners[:, 2] if transform is None else corners @ transform[2, :3] + transform[2, 3]
    return z.min() <= 0.0 <= z.max()


def _section(mesh: trimesh.Trimesh) -> np.ndarray | None:
    lines = trimesh.intersections.mesh_plane(mesh, [0.0, 0.0, 1.0], [0.0, 0.0, 0.0])
    return np.asarray(lines, dtype=np.float64) if len(lines) else None


def water_plane_sections(scene: Scene) -> list[np.ndarray]:
    """(M, 2, 3) segment arrays of each non-water mesh cut by z = 0.

    Instanced copies are transformed only when their bounds reach the plane
    (most trees stand on the bank and never do).
    """
    candidates = [
        o.mesh
        for o in scene.objects
        if o.semantic != "water" and _crosses_water_plane(o.mesh.bounds)
    ]
    for g in scene.groups:
        for proto in g.prototypes:
            bounds = proto.mesh.bounds
            candidates += [
                proto.mesh.copy().apply_transform(xf)
                for xf in g.transforms
                if _crosses_water_plane(bounds, xf)
            ]
    return [seg for seg in map(_section, candidates) if seg is not None]


def projected_section_rows(camera: CameraSpec, segments: list[np.ndarray]) -> np.ndarray:
    """Per column, the lowest image row (largest y) of the projected section curve.

    The lowest crossing is the one nearest to the camera along the column,
    i.e. the visible one when nothing else occludes it. NaN where no segment
    in front of the camera crosses the column inside the image.
    """
    w, h = camera.width_px, camera.height_px
    best = np.full(w, -np.inf)
    fwd = camera_axes_world(camera)[2]
    c = camera_centre_world(camera)
    for seg in segments:
        depth = (seg - c) @ fwd
        keep = np.all(depth > 0.05, axis=1)
        seg = seg[keep]
        if len(seg) == 0:
            continue
        uv = project(camera, seg.reshape(-1, 3)).reshape(-1, 2, 2)
        u0, v0, u1, v1 = uv[:, 0, 0], uv[:, 0, 1], uv[:, 1, 0], uv[:, 1, 1]
        lo_u, hi_u = np.minimum(u0, u1), np.maximum(u0, u1)
        j0 = np.clip(np.ceil(lo_u - 0.5), 0, w).astype(int)
        j1 = np.clip(np.floor(hi_u - 0.5), -1, w - 1).astype(int)
        for k in np.flatnonzero(j1 >= j0):
            js = np.arange(j0[k], j1[k] + 1)
            x = js + 0.5
            du = u1[k] - u0[k]
            t = (x - u0[k]) / du if du != 0 else np.zeros_like(x)
            v = v0[k] + t * (v1[k] - v0[k])
            best[js] = np.maximum(best[js], v)
    best[~np.isfinite(best) | (best < 0) | (best > h)] = np.nan
    return best


def analytic_waterline(camera: CameraSpec, scene: Scene) -> np.ndarray:
    """(W,) projected rows of the bank/water intersection (NaN where none)."""
    return projected_section_rows(camera, water_plane_sections(scene))
