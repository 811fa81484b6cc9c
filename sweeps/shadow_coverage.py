"""How much of the water just below the true waterline lies in cast shadow.

The paper's premise is that the region below the waterline, ``R_d``, "contains only
cast shadows". This measures how far a sample meets it, from its ground truth alone:
per column, the water pixels whose centres lie within ``band_px`` rows below the truth
line ``y[j]``; the coverage is the share of those in cast shadow on water (shadow.png
classes 6 penumbra and 7 umbra on water) among all water classes there (2, 6, 7).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

#: shadow.png values used here (groundtruth.shadows.SHADOW_CLASSES, checked by a test).
LIT_WATER, PENUMBRA_WATER, UMBRA_WATER = 2, 6, 7
DEFAULT_BAND_PX = 20.0


def band_mask(y_truth: np.ndarray, height: int, band_px: float = DEFAULT_BAND_PX) -> np.ndarray:
    """``(H, W)`` bool: pixel centres strictly below ``y[j]`` and within ``band_px`` of it.

    Parameters
    ----------
    y_truth : (W,) ndarray of float
        Truth rows at ``x = j + 0.5``; NaN columns get no band.
    height : int
    band_px : float
        Depth of the band, rows.
    """
    y = np.asarray(y_truth, dtype=np.float64)
    if y.ndim != 1:
        raise ValueError(f"y_truth must be (W,), got shape {y.shape}")
    if not band_px > 0:
        raise ValueError(f"band_px must be > 0, got {band_px}")
    centres = np.arange(height, dtype=np.float64)[:, None] + 0.5
    with np.errstate(invalid="ignore"):
        return (centres > y[None, :]) & (centres <= y[None, :] + band_px)


def cast_shadow_share(
    shadow: np.ndarray, y_truth: np.ndarray, band_px: float = DEFAULT_BAND_PX
) -> float | None:
    """Share of the water band below the truth line in cast shadow (classes 6, 7).

    Parameters
    ----------
    shadow : (H, W) ndarray of uint8
        shadow.png.
    y_truth : (W,) ndarray of float
    band_px : float

    Returns
    -------
    float in [0, 1], or None when the band holds no water pixel (no truth, no water).
    """
    if shadow.ndim != 2 or shadow.shape[1] != np.asarray(y_truth).shape[0]:
        raise ValueError(f"shadow {shadow.shape} and y_truth {np.shape(y_truth)} do not match")
    band = band_mask(y_truth, shadow.shape[0], band_px)
    cast = np.isin(shadow, (PENUMBRA_WATER, UMBRA_WATER)) & band
    water = (np.isin(shadow, (LIT_WATER,)) & band) | cast
    n = int(water.sum())
    return float(cast.sum()) / n if n else None


def sample_coverage(folder: str | Path, band_px: float = DEFAULT_BAND_PX) -> float | None:
    """:func:`cast_shadow_share` of a sample folder (``shadow.png`` + ``waterline.json``)."""
    import cv2

    folder = Path(folder)
    shadow = cv2.imread(str(folder / "shadow.png"), cv2.IMREAD_UNCHANGED)
    if shadow is None:
        raise OSError(f"cannot read {folder / 'shadow.png'}")
    data = json.loads((folder / "waterline.json").read_text(encoding="utf-8"))
    y = np.array([np.nan if v is None else float(v) for v in data["y"]], dtype=np.float64)
    return cast_shadow_share(shadow, y, band_px)
