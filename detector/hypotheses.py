"""Second hypotheses of ``water-edge`` (steps 5b and 5c of :mod:`detector.water_edge`).

On chop, the re-fits of ``water-edge`` (its step 5) learn from the path they are given,
so an error of the first pass can be locked in: far water that mirrors dark trees is
learned as land (the path runs through the chop below it), or a wall, bank or hull that
neither seed band showed is learned as water (the path runs along its top). Each step
here runs steps 2-5 again under another assumption and keeps the second path only where
the texture and brightness of the rows it moves say the assumption holds:

* :func:`lift_deep_stretch` (5b): land seeds from the top of the frame only, or else
  water seeds from the rows just above the stretch; the rows given back to the water
  must be streaked like the water below (and, for the second kind, not darker).
* :func:`drop_to_water` (5c): the two bands under the path taken as land; the rows given
  to the land must be less streaked and darker than the water below, or show almost none
  of its streaks. Far water, seen at
  a grazing angle, is at least as bright as near water (its Fresnel reflectance is
  higher), and where it mirrors something dark it is still streaked by the waves; a
  bank, wall or hull is neither.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np


def band_rows(band_frac: float, rows: int) -> int:
    """Rows per side of the band evidence on a working copy ``rows`` tall (at least 2)."""
    return max(2, int(round(band_frac * rows)))


def lift_deep_stretch(
    feats: np.ndarray, path: np.ndarray, p, hypothesis: Callable
) -> tuple[np.ndarray, int]:
    """Step 5b: ``(path, columns lifted)``; a stretch locked deep in the water taken back.

    Parameters
    ----------
    feats : (h, w, 5) ndarray
        :func:`detector.water_model.pixel_features` of the working copy.
    path : (w,) ndarray of int
        The chop path of steps 2-5 (working rows).
    p : WaterEdgeParams
    hypothesis : callable
        Steps 2-5 on chop with keyword options (``top_land=True``, then ``over=path,
        over_cols=deep`` here): ``(path, strength, ratio)``, or a string saying why
        there is none.
    """
    if p.deep_bands <= 0:
        return path, 0
    rows = feats.shape[0]
    band = band_rows(p.band_frac, rows)
    level = float(np.median(path))
    deep = path > level + p.deep_bands * band
    if not deep.any() or deep.all():
        return path, 0
    out = _lift_with(feats, path, p, hypothesis(top_land=True), deep, level)
    if out[1]:
        return out
    # where the re-fits alone do not reach the shore: the rows just above the stretch
    # taught as water. Whatever lies there becomes water by construction (a hull's lower
    # strip too), so the rows taken back must also not be darker than the water below:
    # far water is at least as bright as near water unless it mirrors something dark
    res = hypothesis(over=path, over_cols=deep)
    return _lift_with(feats, path, p, res, deep, level, darker=p.land_darker)


def _lift_with(
    feats, path, p, res, deep, level: float, darker: float | None = None
) -> tuple[np.ndarray, int]:
    """:func:`lift_deep_stretch`'s checks of one second hypothesis ``res``."""
    if isinstance(res, str):
        return path, 0
    rows = feats.shape[0]
    band = band_rows(p.band_frac, rows)
    other = res[0]
    # the second hypothesis must confirm the rest of the line, or it changed the models
    # everywhere (a dark bank taken for water once its pixels are no land seeds)
    if np.mean(np.abs(other[~deep] - path[~deep]) <= band) < p.deep_agreement:
        return path, 0
    lift = deep & (other < path)
    lifted = np.maximum(other, int(level - band))
    row_idx = np.arange(rows)[:, None]
    between = (row_idx > lifted[None, :]) & (row_idx < path[None, :]) & lift[None, :]
    below = row_idx > path[None, :] + band
    if not between.any() or not below.any():
        return path, 0
    # the rows taken back must be streaked along the rows as the water below is (waves
    # seen from a low camera), which banks, facades and trees are not
    streaks = float(np.median(feats[..., 4][below]))
    if streaks <= 0 or np.median(feats[..., 4][between]) < p.deep_anisotropy * streaks:
        return path, 0
    if darker is not None:
        if _median_feature(feats, 0, between) < _median_feature(feats, 0, below) - darker:
            return path, 0
    out = path.copy()
    out[lift] = lifted[lift]
    return out, int(lift.sum())


def _median_feature(feats: np.ndarray, k: int, mask: np.ndarray) -> float:
    """Median of feature ``k`` over the pixels in ``mask``; NaN when there are none."""
    return float(np.median(feats[..., k][mask])) if mask.any() else float("nan")


def _medians(feats: np.ndarray, region, water) -> tuple[float, float, float, float]:
    """Median anisotropy and L* of ``region`` and of ``water``: ``(a_r, a_w, l_r, l_w)``."""
    return (
        _median_feature(feats, 4, region),
        _median_feature(feats, 4, water),
        _median_feature(feats, 0, region),
        _median_feature(feats, 0, water),
    )


def _unlike_water(m: tuple[float, float, float, float], anisotropy: float, darker: float) -> bool:
    """Is the region of ``m`` (:func:`_medians`) less streaked than ``anisotropy`` times the
    water and ``darker`` L* darker?

    Far water, seen at a grazing angle, is at least as bright as near water (its Fresnel
    reflectance is higher) unless it mirrors something dark, and then it is still
    streaked by the waves; a bank, wall or hull above the water is neither.
    """
    a_r, a_w, l_r, l_w = m
    return a_w > 0 and a_r < anisotropy * a_w and l_r < l_w - darker


def _bare(m: tuple[float, float, float, float], share: float) -> bool:
    """Does the region of ``m`` (:func:`_medians`) show less than ``share`` of the water's
    streaks (anisotropy)?"""
    a_r, a_w = m[0], m[1]
    return a_w > 0 and a_r < share * a_w


def drop_to_water(
    feats: np.ndarray, path: np.ndarray, p, hypothesis: Callable
) -> tuple[np.ndarray, int]:
    """Step 5c: ``(path, columns dropped)``; a path on top of land the models took for water.

    The whole path is examined first, then, if the rest of it holds, a stretch more than
    ``deep_bands`` bands above its median (a tree crown or a roof taken from the sky
    down, at the side of a frame whose other columns are right).

    Parameters as :func:`lift_deep_stretch`; ``hypothesis`` is called with ``under=path``
    (land seeds from the two bands under the path, which it must stay a band below) and,
    for a stretch, ``under_cols`` (the columns where that holds).
    """
    if p.land_anisotropy <= 0:
        return path, 0
    out = _drop_where(feats, path, p, hypothesis, None)
    if out[1] or p.deep_bands <= 0:
        return out
    band = band_rows(p.band_frac, feats.shape[0])
    high = path < float(np.median(path)) - p.deep_bands * band
    if not high.any() or high.all():
        return path, 0
    return _drop_where(feats, path, p, hypothesis, high)


def _drop_where(feats, path, p, hypothesis: Callable, columns) -> tuple[np.ndarray, int]:
    """:func:`drop_to_water` on every column (``columns`` None) or on a stretch of them."""
    rows, cols = feats.shape[:2]
    row_idx = np.arange(rows)[:, None]
    band = band_rows(p.band_frac, rows)
    seed = max(1, int(round(p.seed_frac * rows)))
    where = np.ones(cols, bool) if columns is None else columns
    top = path[None, :] + max(1, band // 2)
    # a cheap test first: the two bands under the path are darker and less streaked than
    # the water at the bottom of the frame, or bare of its streaks
    under = (row_idx >= top) & (row_idx < top + 2 * band) & (row_idx < rows - seed) & where
    bottom = np.broadcast_to(row_idx >= rows - seed, (rows, cols))
    m = _medians(feats, under, bottom)
    if not _unlike_water(m, 1.0, 0.0) and not _bare(m, p.bare_anisotropy):
        return path, 0
    res = hypothesis(under=path) if columns is None else hypothesis(under=path, under_cols=where)
    if isinstance(res, str) or res[1] < p.min_evidence:
        return path, 0
    other = res[0]
    between = (row_idx >= path[None, :]) & (row_idx < other[None, :]) & where
    below = row_idx >= other[None, :] + band
    # rows that show almost none of the water's streaks are land however bright they are
    # (a sunlit crown); otherwise they must be darker too (far water may lose its streaks)
    m = _medians(feats, between, below)
    bare = _bare(m, p.bare_anisotropy)
    if not bare and not _unlike_water(m, p.land_anisotropy, p.land_darker):
        return path, 0
    # only where the land lies: the rows between the two paths, in a window of columns,
    # must be darker than the water below on their own (the second path runs a band or
    # more into the water where the first was right; streaks are too sparse to count in
    # so few pixels)
    window = max(1, int(round(p.land_window * cols))) | 1
    kernel = np.ones(window)
    local_sum = np.convolve((feats[..., 0] * between).sum(axis=0), kernel, mode="same")
    local_count = np.convolve(between.sum(axis=0), kernel, mode="same")
    local_level = local_sum / np.maximum(local_count, 1)
    land = local_level < float(np.mean(feats[..., 0][below])) - p.land_darker
    if bare:
        local_sum = np.convolve((feats[..., 4] * between).sum(axis=0), kernel, mode="same")
        streaks = float(np.mean(feats[..., 4][below]))
        land |= local_sum / np.maximum(local_count, 1) < p.bare_anisotropy * streaks
    land &= (other > path) & where
    if not land.any():
        return path, 0
    return np.where(land, other, path), int(land.sum())
