"""Background segmentation by trough detection on a smoothed histogram (Wei & He 2018).

The paper builds a 0..255 histogram of the intrinsic image (its Fig. 3), finds the
two peaks and the gap between them, and picks the threshold at the trough ("the
triangle on the curve"). Pixels on the sky/bright-water side are background and are
removed before the energy minimisation. When the histogram shows no clear trough
(low contrast, no sky, its Fig. 12) the paper searches the whole image instead.

Choices the paper leaves open
-----------------------------
* Smoothing width, *relative to the used range*. The paper's histogram (its Fig. 3)
  spans 0..255 with its two modes spread across it; with the fixed mapping of
  :mod:`detector.intrinsic` a natural frame occupies only ~40-60 of the 256 bins, so a
  Gaussian of 2 absolute bins would be ~5 % of the used range and merges modes a few
  bins apart (on the rendered lake scenes: sky ~116, water ~123, vegetation ~137 in a
  used range of ~112..151, smoothed into one mode). ``sigma`` is therefore given in
  bins of the image's own used range (0.5-99.5 percentiles) stretched to 256 bins,
  :func:`relative_sigma`; ``hist_sigma = 2`` such bins is ~0.8 % of the used range
  (0.3-0.5 absolute bins on those frames), floored at 0.25 absolute bins; the used
  range is read off the raw histogram (to one bin), not from a sort of the pixels. This only
  rescales the smoothing; the axis keeps its fixed meaning.
* Which trough. The background is the sky and the bright water, the *low* end of
  eq. (5) (bluish), and the bank and its shadows are everything above it. With more
  than two modes (sky, water and vegetation are three on the renders) the threshold is
  the *lowest* clear trough: the first valley, from the low end, that is clear. The
  previous choice (between the two most prominent peaks) could pick water against
  vegetation, removing the water that holds the cast shadow ``R_d``, or put the
  threshold in the middle of the water mode. For a bright background (the gray image
  of ``wei2018-gray``) the rule is mirrored: the first clear valley from the high end.
* "Clear": the valley's minimum (middle of the run when flat) is at most
  ``trough_ratio = 0.5`` of the highest peak on *each* side, and each side holds at
  least ``min_mode_fraction = 5 %`` of the pixels. No clear valley: no threshold, and
  the caller falls back to the whole image.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from .base import check_plane


def gaussian_filter1d(*args, **kwargs):
    """``scipy.ndimage.gaussian_filter1d``, imported on first use (fast start-up)."""
    from scipy.ndimage import gaussian_filter1d as impl

    return impl(*args, **kwargs)


def find_peaks(*args, **kwargs):
    """``scipy.signal.find_peaks``, imported on first use (fast start-up)."""
    from scipy.signal import find_peaks as impl

    return impl(*args, **kwargs)


N_BINS = 256
#: Smallest smoothing width in absolute bins (keeps single-bin quantisation spikes out).
MIN_SIGMA_BINS = 0.25


@dataclass(frozen=True)
class Trough:
    """Result of :func:`find_trough`.

    Attributes
    ----------
    threshold : float or None
        Threshold on the 0..255 axis (bin centre of the trough), None when unclear.
    peaks : tuple of int
        The highest bins left and right of the chosen valley (or the peaks found when
        none is clear), ascending.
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


def relative_sigma(hist: np.ndarray, sigma: float, floor: float = MIN_SIGMA_BINS) -> float:
    """Smoothing width in absolute bins for ``sigma`` bins of the image's used range.

    Parameters
    ----------
    hist : (N,) ndarray of float
        Raw histogram of the image on the 0..255 axis (:func:`histogram`).
    sigma : float
        Width in bins of the used range (the bins holding the 0.5-99.5 % of the
        pixels) stretched to 256 bins.
    floor : float
        Smallest width returned, absolute bins.

    Returns
    -------
    float
        ``sigma * used_range / 255``, at least ``floor``; 0 when ``sigma <= 0`` or the
        histogram is empty.
    """
    hist = np.asarray(hist, dtype=np.float64)
    total = float(hist.sum())
    if sigma <= 0 or total <= 0:
        return 0.0
    cum = np.cumsum(hist) / total
    lo = int(np.searchsorted(cum, 0.005))  # first bin reaching 0.5 %
    hi = int(np.searchsorted(cum, 0.995)) + 1  # end of the bin reaching 99.5 %
    return max(sigma * (hi - lo) / (N_BINS - 1.0), floor)


def _valleys(hist: np.ndarray, peaks: np.ndarray) -> list[int]:
    """Bin of the minimum between each pair of neighbouring peaks (middle of a flat run)."""
    out = []
    for p1, p2 in zip(peaks[:-1], peaks[1:], strict=True):
        between = hist[p1 : p2 + 1]
        run = np.flatnonzero(between == between.min())
        out.append(int(p1 + run[len(run) // 2]))
    return out


def find_trough(
    hist: np.ndarray,
    *,
    trough_ratio: float = 0.5,
    min_mode_fraction: float = 0.05,
    background: str = "low",
) -> Trough:
    """Clear trough nearest the background's end: the background/foreground threshold.

    Parameters
    ----------
    hist : (N,) ndarray of float
        Smoothed histogram.
    trough_ratio : float
        The valley counts at most this fraction of the highest peak on either side.
    min_mode_fraction : float
        Each side of the valley holds at least this fraction of all counts.
    background : {"low", "high"}
        Which end is background: valleys are tried from that end, so the threshold cuts
        off the most extreme mode(s) only (``"low"``: the intrinsic image's bluish sky and
        water; ``"high"``: the gray image's bright sky and water).

    Returns
    -------
    Trough
        ``threshold`` is the valley's bin centre (``k + 0.5``), or None with a reason.
    """
    if background not in ("low", "high"):
        raise ValueError(f"background side must be 'low' or 'high', got {background!r}")
    hist = np.asarray(hist, dtype=np.float64)
    total = float(hist.sum())
    if total <= 0:
        return Trough(None, (), "empty histogram")
    # pad with zeros so a mode sitting in the first or last bin is still a peak
    padded = np.concatenate(([0.0], hist, [0.0]))
    peaks = find_peaks(padded, prominence=1e-3 * float(hist.max()))[0] - 1
    if len(peaks) < 2:
        return Trough(None, tuple(int(p) for p in peaks), "histogram has a single mode")
    cum = np.cumsum(hist) / total
    reason = "no clear trough between the histogram peaks"
    valleys = _valleys(hist, peaks)  # ascending
    for t in valleys if background == "low" else valleys[::-1]:
        left_peak, right_peak = int(np.argmax(hist[: t + 1])), t + int(np.argmax(hist[t:]))
        if hist[t] > trough_ratio * min(hist[left_peak], hist[right_peak]):
            continue
        if min(cum[t], 1.0 - cum[t]) < min_mode_fraction:
            reason = "one histogram mode is too small to be a region"
            continue
        return Trough(t + 0.5, (left_peak, right_peak), "")
    return Trough(None, tuple(int(p) for p in peaks), reason)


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
