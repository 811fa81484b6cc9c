"""Exact per-column waterline by bisection on camera rays.

For each image column j (at x = j + 0.5), scanning up from the bottom of the
image, the waterline is the continuous row y where the first hit of the
camera ray changes from the water surface to anything else (bank, tree,
boat, pier, or the sky at the horizon). It is found in two steps, for all
columns at once:

1. a scan of the pixel-centre rays (one per pixel, shared with the labels)
   brackets the transition between the lowest run of water pixels and the
   pixel above it;
2. bisection on the continuous row inside that one-pixel bracket, until the
   bracket is narrower than ``tol_px``.

This holds for any geometry (curved banks, waves, occluding boats) and
agrees with the renderer by construction (same scene, same camera rays).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from groundtruth.raycast import Hits, cast_rays, semantic_of_hits
from render.mitsuba_scene import LoadedScene
from scenes.camera import pixel_ray


@dataclass
class Waterline:
    """Ground-truth waterline of one image.

    Attributes
    ----------
    y : (W,) float64
        Row of the transition at x = j + 0.5 (continuous, y down); NaN where
        the column shows no water or no transition inside the image.
    kind : (W,) object
        Semantic class hit just above the transition, ``horizon`` where water
        meets the sky, ``none`` where ``y`` is NaN.
    """

    y: np.ndarray
    kind: np.ndarray

    def to_json(self) -> dict:
        return {
            "y": [None if not np.isfinite(v) else float(v) for v in self.y],
            "kind": [str(k) for k in self.kind],
        }


def pixel_centre_hits(loaded: LoadedScene) -> Hits:
    """First hits of the H*W pixel-centre rays, row-major."""
    cam = loaded.spec.camera
    jj, ii = np.meshgrid(np.arange(cam.width_px), np.arange(cam.height_px))
    o, d = pixel_ray(cam, jj.ravel() + 0.5, ii.ravel() + 0.5)
    return cast_rays(loaded, o, d)


def _is_water(loaded: LoadedScene, hits: Hits) -> np.ndarray:
    return semantic_of_hits(loaded, hits) == "water"


def bracket_transitions(water: np.ndarray) -> np.ndarray:
    """Per column, the row index of the top pixel of the lowest water run.

    Parameters
    ----------
    water : (H, W) bool
        Pixel-centre hit is water.

    Returns
    -------
    (W,) int64
        Row i such that pixel (i, j) is water and (i - 1, j) is not (the
        transition lies between their centres); -1 where the column has no
        water, or its lowest water run reaches the top of the image.

    Examples
    --------
    >>> w = np.array([[0, 0, 1], [1, 0, 1], [1, 0, 1], [0, 0, 1]], bool)
    >>> bracket_transitions(w).tolist()
    [1, -1, -1]
    """
    h, w = water.shape
    out = np.full(w, -1, dtype=np.int64)
    rows_from_bottom = water[::-1]
    has_water = rows_from_bottom.any(axis=0)
    first = np.argmax(rows_from_bottom, axis=0)  # lowest water pixel, counted from bottom
    for j in np.flatnonzero(has_water):
        col = rows_from_bottom[first[j] :, j]
        run = np.argmin(col) if not col.all() else len(col)
        top = h - 1 - (first[j] + run - 1)
        if top > 0:
            out[j] = top
    return out


def waterline_by_bisection(
    loaded: LoadedScene, centre_hits: Hits | None = None, tol_px: float = 1e-4
) -> Waterline:
    """The exact waterline of the loaded scene's camera (see module docstring).

    Parameters
    ----------
    loaded : LoadedScene
        A flat (non-instanced) scene; see :func:`groundtruth.raycast.flat_scene_for_truth`.
    centre_hits : Hits, optional
        Pixel-centre hits, if already cast (labels use the same ones).
    tol_px : float
        Final bracket width; the answer is its midpoint (error <= tol_px / 2).
    """
    cam = loaded.spec.camera
    h, w = cam.height_px, cam.width_px
    hits = centre_hits if centre_hits is not None else pixel_centre_hits(loaded)
    water = _is_water(loaded, hits).reshape(h, w)
    top = bracket_transitions(water)
    cols = np.flatnonzero(top >= 0)
    y = np.full(w, np.nan)
    kind = np.full(w, "none", dtype=object)
    if len(cols) == 0:
        return Waterline(y, kind)
    u = cols + 0.5
    lo = top[cols] + 0.5  # water (larger y = lower in the image)
    hi = top[cols] - 0.5  # not water
    while np.max(lo - hi) > tol_px:
        mid = 0.5 * (lo + hi)
        o, d = pixel_ray(cam, u, mid)
        is_w = _is_water(loaded, cast_rays(loaded, o, d))
        lo = np.where(is_w, mid, lo)
        hi = np.where(is_w, hi, mid)
    y[cols] = 0.5 * (lo + hi)
    o, d = pixel_ray(cam, u, hi)
    above = semantic_of_hits(loaded, cast_rays(loaded, o, d))
    kind[cols] = np.where(above == "sky", "horizon", above)
    return Waterline(y, kind)
