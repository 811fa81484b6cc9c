"""Waterline truth from a water mask: the rule of DESIGN.md for real photographs.

Per column, scanning up from the bottom row, the waterline is the top of the
lowest run of water: ``y = r`` for the boundary between a non-water row
``r - 1`` and the water row ``r`` (the corner-origin frame of DESIGN.md, so the
boundary lies on the top edge of row ``r``). A column gets NaN when it has no
water, or when its lowest run of water reaches the top row (nothing stands
above the water there). This is the rule of the synthetic truth (the first
water-to-other transition from the bottom), so hulls, buoys and birds that
stand on the water bend the line.

Annotation specks are ignored first: connected water regions smaller than
``speck_px`` pixels are taken as not water, and enclosed non-water holes
(not touching the image border) smaller than ``speck_px`` are taken as water.
The default size is :func:`default_speck_px`: 0.0025 % of the image area, at
least 4 px (23 px on 1280x720, 5 px on 704x288) -- smaller than any object a
detector is expected to follow, larger than a brush slip.

Pixels marked "ignore" by a dataset (MaSTr 4, LaRS 255) are neither water nor
obstacle: a column whose lowest water run ends under an ignore pixel has no
reliable boundary and gets NaN.

Pure numpy/scipy; no renderer, no detector.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

SPECK_AREA_FRACTION = 2.5e-5
MIN_SPECK_PX = 4


def default_speck_px(height: int, width: int) -> int:
    """Size below which a connected mask region is an annotation speck.

    Examples
    --------
    >>> default_speck_px(720, 1280), default_speck_px(288, 704)
    (23, 5)
    """
    return max(MIN_SPECK_PX, int(round(SPECK_AREA_FRACTION * height * width)))


def _check_mask(mask: np.ndarray, name: str) -> np.ndarray:
    mask = np.asarray(mask)
    if mask.ndim != 2 or mask.shape[0] < 1 or mask.shape[1] < 1:
        raise ValueError(f"{name} must be a non-empty (H, W) array, got shape {mask.shape}")
    return mask.astype(bool)


def remove_specks(water: np.ndarray, speck_px: int) -> np.ndarray:
    """Drop water specks and fill enclosed non-water holes smaller than ``speck_px``.

    Parameters
    ----------
    water : (H, W) bool ndarray
    speck_px : int
        Regions of fewer pixels are specks; 0 or less disables the cleaning.

    Returns
    -------
    (H, W) bool ndarray
    """
    water = _check_mask(water, "water")
    if speck_px <= 1:
        return water.copy()
    out = water.copy()
    # Water specks (8-connected regions of water) become non-water.
    lab, n = ndimage.label(out, structure=np.ones((3, 3), bool))
    if n:
        sizes = np.bincount(lab.ravel())
        small = sizes < speck_px
        small[0] = False
        out[small[lab]] = False
    # Enclosed holes (4-connected non-water regions off the border) become water.
    lab, n = ndimage.label(~out)
    if n:
        sizes = np.bincount(lab.ravel())
        border = np.unique(np.concatenate([lab[0], lab[-1], lab[:, 0], lab[:, -1]]))
        small = sizes < speck_px
        small[0] = False
        small[border] = False
        out[small[lab]] = True
    return out


def waterline_from_mask(
    water: np.ndarray,
    ignore: np.ndarray | None = None,
    speck_px: int | None = None,
) -> np.ndarray:
    """Per-column truth rows from a water mask (DESIGN.md, "Truth from a mask").

    Parameters
    ----------
    water : (H, W) bool ndarray
        True where the annotation says water.
    ignore : (H, W) bool ndarray, optional
        True where the annotation says "ignore" (neither water nor obstacle).
    speck_px : int, optional
        Annotation specks smaller than this are ignored; default
        :func:`default_speck_px` of the mask size. 0 disables the cleaning.

    Returns
    -------
    (W,) float ndarray
        Row of the water's top edge at x = j + 0.5 (integer values: a mask has
        no sub-pixel information); NaN where the column has no water or its
        lowest water run reaches the top row.

    Examples
    --------
    >>> m = np.zeros((6, 3), bool)
    >>> m[3:, 0] = True          # water rows 3..5: boundary at y = 3
    >>> m[:, 1] = True           # water up to the top: no waterline
    >>> m[4:, 2] = True; m[1, 2] = True   # a higher run does not count
    >>> waterline_from_mask(m, speck_px=0)
    array([ 3., nan,  4.])
    """
    water = _check_mask(water, "water")
    h, w = water.shape
    if ignore is not None:
        ignore = _check_mask(ignore, "ignore")
        if ignore.shape != water.shape:
            raise ValueError(f"ignore mask shape {ignore.shape} differs from water {water.shape}")
        water = water & ~ignore
    if speck_px is None:
        speck_px = default_speck_px(h, w)
    water = remove_specks(water, speck_px)

    rows = np.arange(h)[:, None]
    has_water = water.any(axis=0)
    # Lowest water row of each column.
    bottom = np.where(has_water, h - 1 - np.argmax(water[::-1], axis=0), -1)
    # Top of the run ending at `bottom`: one past the last non-water row above it.
    above_dry = (~water) & (rows < bottom[None, :])
    last_dry = np.where(above_dry.any(axis=0), h - 1 - np.argmax(above_dry[::-1], axis=0), -1)
    top = last_dry + 1
    y = top.astype(np.float64)
    y[~has_water | (top <= 0)] = np.nan
    if ignore is not None:
        cols = np.nonzero(np.isfinite(y))[0]
        bad = ignore[top[cols] - 1, cols]
        y[cols[bad]] = np.nan
    return y
