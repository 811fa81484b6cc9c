"""Sky removal that does not need a two-mode histogram (used by ``line-robust``, ``curve-robust``).

The paper removes the sky with a threshold at a histogram trough of the intrinsic
image. On rendered lake scenes the sky, the sky-reflecting water and the vegetation
are three overlapping modes (sky ~116, water ~124, trees ~137 of 255), so often no
clear trough exists and the sky stays in. The robust methods instead use what
makes the sky the sky in a forward-looking shoreline frame:

* it is **connected to the top border** (the camera looks at the horizon, the sky is
  above everything else, and sky seen through gaps in a canopy is still connected to
  it through other sky pixels);
* it is **bright**: above Otsu's threshold of the frame's luma (the sky is the light
  source of the scene; a sunset or backlit sky is brighter still);
* it is **bluish or neutral**, not green or yellow: eq. (5)'s log-chromaticity
  ``log((R + 20)(G + 15) / (B + 11)^2)`` (the paper's own intrinsic image, unmapped) is at
  most ``max_chroma = log 2``. Clear sky is ~-0.3 to 0, a whitish or yellow sunset sky
  ~0.4, a neutral grey ~0.1-0.2; daylit foliage absorbs blue and sits at ~1.0-1.4.
  The bound reads "red times green at most twice blue squared, relative to grey";
* it is **smooth**: the gradient magnitude of the lightly blurred luma is below
  ``max_gradient = 6`` gray levels per pixel (flat-shaded tree crowns are smooth too,
  which is why colour and brightness are needed as well).

Pixels meeting the last three conditions form candidate components (4-connected);
those touching the top row and holding at least ``min_area = 0.5 %`` of the frame
are the sky. Water reflecting the sky is bright and bluish as well, but it is not
connected to the top border through sky-like pixels (the bank lies between), so it
stays: the robust methods do not need it removed.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from .base import validate_image
from .intrinsic import log_chromaticity, luma

#: Upper bound of eq. (5)'s log-chromaticity for sky pixels (see module docstring).
SKY_MAX_CHROMA = math.log(2.0)


def sky_mask(
    image: np.ndarray,
    *,
    max_chroma: float = SKY_MAX_CHROMA,
    max_gradient: float = 6.0,
    min_area: float = 0.005,
    gray: np.ndarray | None = None,
    chroma: np.ndarray | None = None,
) -> np.ndarray:
    """Pixels of the sky: bright, bluish-or-neutral, smooth and connected to the top border.

    Parameters
    ----------
    image : (H, W, 3) ndarray of uint8
        RGB image.
    max_chroma : float
        Largest eq. (5) value ``log((R+20)(G+15)/(B+11)^2)`` of a sky pixel (natural log).
    max_gradient : float
        Largest gradient magnitude of the sky's luma (1-px Gaussian blur, Sobel / 8), gray
        levels per pixel.
    min_area : float
        A top-connected component smaller than this share of the frame is not sky.
    gray, chroma : (H, W) ndarray of float32, optional
        Precomputed BT.601 luma and eq. (5) values of ``image`` (computed when omitted;
        other float types are converted to float32).

    Returns
    -------
    (H, W) ndarray of bool
        True on the sky; all False when there is none (e.g. a bank filling the top).
    """
    validate_image(image)
    gray = luma(image) if gray is None else gray
    chroma = log_chromaticity(image) if chroma is None else chroma
    gray = np.asarray(gray, dtype=np.float32)
    chroma = np.asarray(chroma, dtype=np.float32)
    gray8 = np.add(gray, np.float32(0.5))
    low, high = cv2.minMaxLoc(gray)[:2]
    if not (low >= -0.5 and high <= 255.25):  # else the clip to 0..255 changes no byte
        np.clip(gray8, 0, 255, out=gray8)
    gray8 = gray8.astype(np.uint8)
    otsu, _ = cv2.threshold(gray8, 0, 255, cv2.THRESH_BINARY | cv2.THRESH_OTSU)
    # a component touching the top cannot cross a row without candidates: below the
    # first such row nothing is sky, and the gradient is needed only above it (the blur
    # reaches 4 rows and the Sobel 1 row below a pixel, so 5 rows more keep it exact);
    # the bright and bluish pixels are found in bands of rows down to that row
    bright_blue, stop = _bright_blue_rows(gray, chroma, float(np.float32(otsu)), max_chroma)
    if stop == 0:
        return np.zeros(gray.shape, dtype=bool)
    smooth = cv2.GaussianBlur(gray[: stop + 5], (0, 0), 1.0)
    gx = cv2.Sobel(smooth, cv2.CV_32F, 1, 0, ksize=3)[:stop]
    gy = cv2.Sobel(smooth, cv2.CV_32F, 0, 1, ksize=3)[:stop]
    # Sobel 3x3 sums 8 pixel differences: magnitude / 8 <= max_gradient, without the
    # division (x / 8 is exact in float32, so both tests are the same); the bounds are
    # float32, as numpy compares a float32 plane with a Python float
    grad_ok = cv2.compare(cv2.magnitude(gx, gy), 8.0 * float(np.float32(max_gradient)), cv2.CMP_LE)
    # 0 / 255 -> 0 / 1; the rows from `stop` on hold no candidate, so the components (and
    # their areas) are those of the rows above
    cand = np.bitwise_and(cv2.bitwise_and(bright_blue[:stop], grad_ok), 1).view(bool)
    out = np.zeros(gray.shape, dtype=bool)
    if cand[0].any():
        out[:stop] = _top_components(cand, min_area * gray.size)
    return out


#: Rows of the first band of :func:`_bright_blue_rows` (then twice as many each time).
_BAND_ROWS = 64


def _bright_blue_rows(gray, chroma, threshold: float, max_chroma: float):
    """``(gray > threshold) & (chroma <= max_chroma)`` (0 / 255) down to the first row
    without such a pixel, and that row's index (``H`` if none): ``(mask (stop, W), stop)``.
    """
    h, w = gray.shape
    out = np.empty((h, w), dtype=np.uint8)
    bound = float(np.float32(max_chroma))
    r0, rows = 0, _BAND_ROWS
    while r0 < h:  # bands of doubling height: few rows past the stop, few calls
        r1 = min(h, r0 + rows)
        band = cv2.bitwise_and(
            cv2.compare(gray[r0:r1], threshold, cv2.CMP_GT),
            cv2.compare(chroma[r0:r1], bound, cv2.CMP_LE),
        )
        out[r0:r1] = band  # (faster than OpenCV writing into the view)
        per_row = cv2.reduce(band, 1, cv2.REDUCE_SUM, dtype=cv2.CV_32S)[:, 0]  # (MAX: slow)
        empty = np.flatnonzero(per_row == 0)
        if empty.size:
            stop = r0 + int(empty[0])
            return out[:stop], stop
        r0, rows = r1, 2 * rows
    return out, h


def _top_components(cand: np.ndarray, min_pixels: float) -> np.ndarray:
    """The 4-connected components of ``cand`` that touch the top row and hold ``>= min_pixels``.

    Each component touching the top row is flood-filled once from its first top-row
    pixel (OpenCV returns its area), so the labelling of the whole frame is not needed.
    With more components at the top than a uint8 mask can name, every component is
    labelled instead (same result, slower).

    Parameters
    ----------
    cand : (H, W) ndarray of bool
    min_pixels : float

    Returns
    -------
    (H, W) ndarray of bool
    """
    h, w = cand.shape
    img = cand.view(np.uint8)
    mask = np.zeros((h + 2, w + 2), dtype=np.uint8)
    lut = np.zeros(256, dtype=np.uint8)
    label = 0
    top = cand[0]
    # each run of candidates along the top row lies in one component: its first pixel
    # stands for it (a pixel of a run filled before is skipped as before)
    starts = np.flatnonzero(top & np.concatenate(([True], ~top[:-1])))
    for j in starts.tolist():
        if mask[1, j + 1]:
            continue  # already part of a component filled from further left
        label += 1
        if label == 256:
            return _top_components_labelled(cand, min_pixels)
        flags = 4 | cv2.FLOODFILL_MASK_ONLY | (label << 8)
        area = cv2.floodFill(img, mask, (j, 0), 0, 0, 0, flags)[0]
        lut[label] = area >= min_pixels
    if not lut.any():
        return np.zeros(cand.shape, dtype=bool)
    return cv2.LUT(mask[1:-1, 1:-1], lut).view(bool)


def _top_components_labelled(cand: np.ndarray, min_pixels: float) -> np.ndarray:
    """:func:`_top_components` by labelling every component (many components at the top)."""
    n, comp, stats, _ = cv2.connectedComponentsWithStats(cand.view(np.uint8), connectivity=4)
    # the labels met in the top row, sorted (np.unique would import numpy.ma, ~20 ms)
    top = np.flatnonzero(np.bincount(comp[0][cand[0]], minlength=n))
    big = top[stats[top, cv2.CC_STAT_AREA] >= min_pixels]
    keep = np.zeros(n, dtype=bool)
    keep[big] = True
    return keep[comp]


def sky_bottom(sky: np.ndarray) -> np.ndarray:
    """Per column, the row boundary below the lowest sky pixel (0 where a column has none).

    Parameters
    ----------
    sky : (H, W) ndarray of bool

    Returns
    -------
    (W,) ndarray of int
        ``k`` such that rows ``>= k`` hold no sky in that column.
    """
    rows = np.flatnonzero(sky.any(axis=1))
    if rows.size == 0:
        return np.zeros(sky.shape[1], dtype=np.intp)
    top = sky[: rows[-1] + 1]  # the rows down to the lowest sky pixel: the same answer
    h = top.shape[0]
    has = top.any(axis=0)
    return np.where(has, h - np.argmax(top[::-1], axis=0), 0).astype(np.intp)
