"""Background segmentation by trough detection on a smoothed histogram (Wei & He 2018).

The paper builds a 0..255 histogram of the intrinsic image (its Fig. 3), finds the
two peaks and the gap between them, and picks the threshold at the trough ("the
triangle on the curve"). Pixels on the sky/bright-water side are background and are
removed before the energy minimisation. When the histogram shows no clear trough
(low contrast, no sky, its Fig. 12) the paper searches the whole image instead.

Choices the paper leaves open
-----------------------------
* Smoothing: a Gaussian of ``sigma = 2`` bins. Raw 256-bin histograms of textured
  scenes have single-bin spikes (quantisation, JPEG/sensor noise) that would each
  count as a peak; 2 bins is ~0.09 in eq. (5) units with the fixed mapping, well
  below the ~1.5 separating sky from vegetation, so real modes survive.
* Which peaks: the two with the largest topographic prominence; the trough is the
  minimum of the smoothed curve between them (the middle of the run when the minimum
  is a flat gap).
* "Clear": the trough must be at most ``trough_ratio = 0.5`` of the lower peak, and
  each side must hold at least ``min_mode_fraction = 5 %`` of the pixels; otherwise
  there is no threshold and the caller falls back to the whole image.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from scipy.ndimage import gaussian_filter1d
from scipy.signal import find_peaks

from .base import check_plane

N_BINS = 256


@dataclass(frozen=True)
class Trough:
    """Result of :func:`find_trough`.

    Attributes
    ----------
    threshold : float or None
        Threshold on the 0..255 axis (bin centre of the trough), None when unclear.
    peaks : tuple of int
        The (up to two) peak bins used, ascending.
    reason : str
        Why no clear trough was found; empty otherwise.
    """

    threshold: float | None
    peaks: tuple[int, ...]
    reason: str


def histogram(values: np.ndarray, mask: np.ndarray | None = None) -> np.ndarray:
    """256-bin histogram of ``values`` on 0..255.

    Parameters
    ----------
    values : (H, W) ndarray of float
        Values in ``[0, 255]``; bin ``k`` holds ``[k, k + 1)`` (255 falls in the last);
        values outside ``[0, 256)`` are not counted.
    mask : (H, W) ndarray of bool, optional
        Only pixels where ``mask`` is True are counted.

    Returns
    -------
    (256,) ndarray of float64
        Pixel counts.
    """
    check_plane(values, "values")
    src = np.asarray(values, dtype=np.float32)
    m8 = None if mask is None else np.asarray(mask, dtype=bool).view(np.uint8)
    # OpenCV's histogram: bins [k, k + 1) over [0, 256), no temporary index image
    hist = cv2.calcHist([src], [0], m8, [N_BINS], [0.0, float(N_BINS)])
    return hist.ravel().astype(np.float64)


def smooth_histogram(hist: np.ndarray, sigma: float) -> np.ndarray:
    """Gaussian-smoothed histogram (zero padding, so mass at the ends is not mirrored)."""
    if sigma <= 0:
        return np.asarray(hist, dtype=np.float64)
    return gaussian_filter1d(np.asarray(hist, dtype=np.float64), sigma, mode="constant")


def find_trough(
    hist: np.ndarray, *, trough_ratio: float = 0.5, min_mode_fraction: float = 0.05
) -> Trough:
    """Trough between the two most prominent peaks of a (smoothed) histogram.

    Parameters
    ----------
    hist : (N,) ndarray of float
        Smoothed histogram.
    trough_ratio : float
        The trough counts at most this fraction of the lower of the two peaks.
    min_mode_fraction : float
        Each side of the trough holds at least this fraction of all counts.

    Returns
    -------
    Trough
        ``threshold`` is the trough's bin centre (``k + 0.5``), or None with a reason.
    """
    hist = np.asarray(hist, dtype=np.float64)
    total = float(hist.sum())
    if total <= 0:
        return Trough(None, (), "empty histogram")
    # pad with zeros so a mode sitting in the first or last bin is still a peak
    padded = np.concatenate(([0.0], hist, [0.0]))
    peaks, props = find_peaks(padded, prominence=1e-3 * float(hist.max()))
    peaks = peaks - 1
    if len(peaks) < 2:
        return Trough(None, tuple(int(p) for p in peaks), "histogram has a single mode")
    top2 = np.sort(peaks[np.argsort(props["prominences"])[-2:]])
    p1, p2 = int(top2[0]), int(top2[1])
    between = hist[p1 : p2 + 1]
    low = float(between.min())
    run = np.flatnonzero(between == low)
    trough = p1 + int(run[len(run) // 2])
    if low > trough_ratio * min(hist[p1], hist[p2]):
        return Trough(None, (p1, p2), "no clear trough between the histogram peaks")
    left = float(hist[: trough + 1].sum()) / total
    if min(left, 1.0 - left) < min_mode_fraction:
        return Trough(None, (p1, p2), "one histogram mode is too small to be a region")
    return Trough(trough + 0.5, (p1, p2), "")


def background_mask(values: np.ndarray, threshold: float, background: str = "low") -> np.ndarray:
    """Background pixels: below (``"low"``) or above (``"high"``) the threshold.

    Parameters
    ----------
    values : (H, W) ndarray of float
        Image on 0..255.
    threshold : float
        From :func:`find_trough`.
    background : {"low", "high"}
        Which side is background: ``"low"`` for the intrinsic image (sky and water are
        bluish, hence dark), ``"high"`` for the gray image (sky and bright water are
        bright).

    Returns
    -------
    (H, W) ndarray of bool
        True where the pixel is background.
    """
    check_plane(values, "values")
    if background == "low":
        return values < threshold
    if background == "high":
        return values >= threshold
    raise ValueError(f"background side must be 'low' or 'high', got {background!r}")
