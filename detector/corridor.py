"""The calm path's corridor: near the mirror line, and down to objects' own mirror axes.

Used by :func:`detector.mirror.calm_water_test` (step 1 of ``water-edge``). A bank
mirrors about the mirror line; a hull or buoy nearer the camera meets the water lower in
the frame and mirrors about its own foot, where the path may go too.
"""

from __future__ import annotations

import numpy as np

from .robust_search import max_over_rows


def own_axis_rows(
    ncc: np.ndarray,
    ncc_2d: np.ndarray,
    line: np.ndarray,
    half_rows: float,
    reach_rows: float,
    min_ncc: float,
) -> np.ndarray:
    """Per column, the boundary row of an object's own mirror axis below the corridor, or -1.

    A bank mirrors about the mirror line; a hull or buoy nearer the camera meets the water
    lower in the frame and mirrors about its own foot. A column has such an axis at its
    NCC peak within ``reach_rows`` below the line (and more than ``half_rows`` below it),
    where that peak reaches ``min_ncc``, beats the best NCC within ``half_rows`` of the
    line by :data:`OWN_AXIS_MARGIN`, and the 2-D NCC of the row-varying part reaches
    ``min_ncc`` within 2 rows of it (in the marinas of the renders, the lower edge of a
    uniform hull's reflection peaked the per-column NCC and not the 2-D one).

    Parameters
    ----------
    ncc, ncc_2d : (h + 1, w) ndarray
        Per-column and 2-D mirror NCC (:func:`detector.mirror.mirror_ncc`).
    line : (w,) ndarray
        The mirror line, boundary rows.
    half_rows, reach_rows, min_ncc : float

    Returns
    -------
    (w,) ndarray of intp
        The axis's row, -1 in columns without one (all -1 when ``reach_rows <= half_rows``).
    """
    if ncc.shape != ncc_2d.shape or line.shape != (ncc.shape[1],):
        raise ValueError(f"ncc {ncc.shape}, ncc_2d {ncc_2d.shape} and line {line.shape} differ")
    none = np.full(ncc.shape[1], -1, dtype=np.intp)
    if reach_rows <= half_rows:
        return none
    offset = np.arange(ncc.shape[0])[:, None] - line[None, :]
    cols = np.arange(ncc.shape[1])
    best_near = np.where(np.abs(offset) <= half_rows, ncc, -np.inf).max(axis=0)
    zone = np.where((offset > half_rows) & (offset <= reach_rows), ncc, -np.inf)
    k = zone.argmax(axis=0)
    peak = zone[k, cols]
    around = max_over_rows(ncc_2d, 5)  # the 2-D NCC's largest value within 2 rows
    own = (peak >= min_ncc) & (peak > best_near + OWN_AXIS_MARGIN) & (around[k, cols] >= min_ncc)
    return np.where(own, k, none)


def corridor_mask(
    shape: tuple[int, int], line: np.ndarray, half_rows: float, own_rows: np.ndarray
) -> np.ndarray:
    """Boundaries a calm path may take, ``(h + 1, w)`` bool: within ``half_rows`` of the
    line, and in a column with an own axis (:func:`own_axis_rows`) from there down to
    ``half_rows / 2`` (at least 1) under that axis."""
    b = np.arange(shape[0])[:, None]
    offset = b - line[None, :]
    near = np.abs(offset) <= half_rows
    own = own_rows >= 0
    below = own[None, :] & (offset > half_rows) & (b <= own_rows[None, :] + max(1.0, half_rows / 2))
    return near | below


#: How much an object's own mirror axis below the corridor must beat the corridor's NCC.
OWN_AXIS_MARGIN = 0.05
