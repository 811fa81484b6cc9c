"""Full-resolution refinement of a coarse water edge: the water model fitted again in a strip.

``water-edge`` finds its path on a working copy a few hundred pixels wide, where one
row is several image rows (four at 1280x720). On chop, the strongest colour step near
that path is often not the water's edge: a white hull over its shaded, wet lower strip,
or a fender over its reflection, steps harder than the strip does into the water. The
edge is where *water* starts, so this module asks the water model again, at full
resolution, and only near the path:

1. **Unwarp** a strip of ``2 * half_rows`` image rows centred, per column, on the coarse
   path (:func:`unwarp_strip`), so the edge runs roughly along the strip's middle.
2. **Seeds**: the strip's rows more than ``radius`` below its middle are water, those more
   than ``radius`` above are not (the coarse path is assumed within ``radius`` rows).
3. **Models**: colour and texture mixtures of both seed sets
   (:func:`detector.water_model.water_log_ratio`), on the strip's own full-resolution
   features, so texture is measured at the scale it is classified at.
4. **Boundary**: band evidence (water below minus water above, ``radius / 2`` rows per
   side) for every boundary within ``radius`` of the middle, an exact truncated-L1
   Viterbi path across columns (it may step down a hull's side), and a parabola vertex
   for the sub-row position.

:func:`refine_on_water_model` runs it twice, the second time centred on the first
result with half the radius. :func:`refine_on_contrast` snaps a line to the nearest colour
step, and :func:`running_median` removes excursions a few columns wide.
"""

from __future__ import annotations

import cv2
import numpy as np

from .curve import vertex_shift, viterbi_truncated_l1
from .mirror import mirror_axis_scores, parabola_peak
from .water_model import pixel_features, water_log_ratio

FEATURE_SIGMAS = (0.5, 0.5)  # colour blur and structure-tensor window, image pixels
MIN_STRIP_ROWS = 16  # pixel_features keeps at least 16 rows; a thinner strip would be resized


def band_evidence(ratio: np.ndarray, band: int, gap: int = 0) -> np.ndarray:
    """Summed log-ratio of ``band`` rows below each boundary minus ``band`` rows above.

    Parameters
    ----------
    ratio : (h, w) ndarray
        Water log-ratio per pixel.
    band : int
        Rows per side (cut at the image edges).
    gap : int
        Rows skipped on each side next to the boundary: the blur and gradient windows of
        the features smear the edge itself over them.

    Returns
    -------
    (h + 1, w) ndarray
        Entry ``[b, j]`` for the boundary between rows ``b - 1`` and ``b``.

    Examples
    --------
    >>> ratio = np.array([[-1.0], [-1.0], [1.0], [1.0]])
    >>> band_evidence(ratio, 2)[:, 0].tolist()
    [-2.0, 1.0, 4.0, 1.0, -2.0]
    """
    if ratio.ndim != 2 or band < 1 or gap < 0:
        raise ValueError(f"ratio must be (h, w), band >= 1, gap >= 0, got {ratio.shape}, {band}")
    rows = ratio.shape[0]
    cum = np.vstack([np.zeros((1, ratio.shape[1])), np.cumsum(ratio, axis=0)])
    b = np.arange(rows + 1)
    near_lo, near_hi = np.clip(b - gap, 0, rows), np.clip(b + gap, 0, rows)
    lo, hi = np.clip(b - gap - band, 0, rows), np.clip(b + gap + band, 0, rows)
    return (cum[hi] - cum[near_hi]) - (cum[near_lo] - cum[lo])


def unwarp_strip(
    image: np.ndarray, y0: np.ndarray, half_rows: int
) -> tuple[np.ndarray, np.ndarray]:
    """Rows ``round(y0[j]) - half_rows ... + half_rows - 1`` of each column, stacked.

    Parameters
    ----------
    image : (H, W, 3) ndarray
    y0 : (W,) ndarray
        Boundary rows to centre on (``y = b`` lies between pixel rows ``b - 1`` and ``b``).
    half_rows : int

    Returns
    -------
    strip : (2 * half_rows, W, 3) ndarray
        Strip row ``i`` of column ``j`` is image row ``top[j] + i``, clamped to the image.
    top : (W,) int ndarray
        ``round(y0) - half_rows``.

    Examples
    --------
    >>> img = np.arange(6)[:, None, None] * np.ones((6, 2, 3), np.uint8)
    >>> strip, top = unwarp_strip(img, np.array([2.0, 4.0]), 1)
    >>> strip[..., 0].tolist(), top.tolist()
    ([[1, 3], [2, 4]], [1, 3])
    """
    if image.ndim != 3 or y0.shape != (image.shape[1],):
        raise ValueError(f"image must be (H, W, 3) and y0 (W,), got {image.shape}, {y0.shape}")
    if half_rows < 1:
        raise ValueError(f"half_rows must be >= 1, got {half_rows}")
    top = np.round(y0).astype(np.intp) - half_rows
    rows = np.clip(top[None, :] + np.arange(2 * half_rows)[:, None], 0, image.shape[0] - 1)
    return image[rows, np.arange(image.shape[1])[None, :]], top


def strip_boundary(
    evidence: np.ndarray, lo: int, hi: int, step_cost: float, max_cost: float
) -> np.ndarray:
    """Best boundary per column among strip boundaries ``lo..hi``, with sub-row vertex.

    Parameters
    ----------
    evidence : (R + 1, W) ndarray
        Band evidence per strip boundary (:func:`band_evidence`).
    lo, hi : int
        Inclusive range of boundaries searched, ``hi - lo >= 2``.
    step_cost, max_cost : float
        Truncated-L1 step costs of the path across columns.

    Returns
    -------
    (W,) ndarray
        Strip boundary (fractional) per column.
    """
    if evidence.ndim != 2 or not 0 <= lo <= hi - 2 < evidence.shape[0] - 2:
        raise ValueError(f"need 0 <= lo <= hi - 2 < R - 1, got {lo}, {hi}, {evidence.shape}")
    sub = evidence[lo : hi + 1]
    path = viterbi_truncated_l1(-sub, step_cost, max_cost)
    k = np.clip(path, 1, sub.shape[0] - 2)
    cols = np.arange(sub.shape[1])
    return lo + k + vertex_shift(sub[k - 1, cols], sub[k, cols], sub[k + 1, cols])


def refine_once(
    image: np.ndarray,
    y0: np.ndarray,
    radius: int,
    clip: float = 6.0,
    lam: float = 0.5,
    jump: float = 3.0,
    noise_blur: float = 0.0,
) -> np.ndarray:
    """One refinement pass within ``radius`` rows of ``y0`` (module docstring, steps 1-4).

    Parameters
    ----------
    image : (H, W, 3) uint8 ndarray
    y0 : (W,) ndarray
        Coarse boundary rows.
    radius : int
        Search half-window and seed gap, image rows (>= 4).
    clip : float
        Log-ratio clip per pixel, nats.
    lam, jump : float
        Step cost per row (units of ``band * clip / 10``) and its cap (``band * clip``).
    noise_blur : float
        The least blur of the features against sensor noise, image pixels
        (:func:`detector.water_model.pixel_features`).

    Returns
    -------
    (W,) ndarray
        Refined boundary rows; ``y0`` itself where a seed set is too small to fit.
    """
    if radius < 4:
        raise ValueError(f"radius must be >= 4 rows, got {radius}")
    half = max(2 * radius, MIN_STRIP_ROWS // 2)
    strip, top = unwarp_strip(image, np.asarray(y0, np.float64), half)
    # half-pixel blurs: the working copy's 1 px blurs, at full resolution, smear the bank's
    # colour and texture 1.5-2.5 rows into the water; none at all leaves JPEG blocks and
    # sensor noise to decide single pixels (Lake Garda median 6.0 px against 5.4)
    feats, _ = pixel_features(
        np.ascontiguousarray(strip), strip.shape[1], *FEATURE_SIGMAS, noise_blur=noise_blur
    )
    offset = np.arange(2 * half)[:, None] - half
    water = np.broadcast_to(offset >= radius, feats.shape[:2])
    land = np.broadcast_to(offset < -radius, feats.shape[:2])
    try:
        ratio = water_log_ratio(feats, water, land, clip=clip)
    except ValueError:  # too few seed pixels in a tiny frame: keep the coarse rows
        return np.asarray(y0, np.float64).copy()
    band = max(2, radius // 2)
    unit = band * clip
    b = strip_boundary(band_evidence(ratio, band), half - radius, half + radius,
                       lam * unit / 10.0, jump * unit)  # fmt: skip
    return top + b


def refine_on_water_model(
    image: np.ndarray,
    y0: np.ndarray,
    radius: int,
    noise_blur: float = 0.0,
) -> np.ndarray:
    """Sub-pixel water edge near ``y0``: :func:`refine_once` at ``radius``, then at half.

    Parameters
    ----------
    image : (H, W, 3) uint8 ndarray
    y0 : (W,) ndarray
        Coarse boundary rows (the working-copy path mapped to the image).
    radius : int
        Image rows within which the coarse path is trusted (values under 4 count as 4).
    noise_blur : float
        As :func:`refine_once`.

    Returns
    -------
    (W,) ndarray
        Boundary rows, clipped to ``[0, H]``.
    """
    if image.ndim != 3 or y0.shape != (image.shape[1],):
        raise ValueError(f"image must be (H, W, 3) and y0 (W,), got {image.shape}, {y0.shape}")
    y = refine_once(image, y0, max(4, radius), noise_blur=noise_blur)
    y = refine_once(image, y, max(4, radius // 2), noise_blur=noise_blur)
    return np.clip(y, 0.0, float(image.shape[0]))


def refine_on_contrast(image: np.ndarray, y0: np.ndarray, radius: int, band: int) -> np.ndarray:
    """Sub-pixel rows: the largest L*a*b* step between ``band`` rows above and below.

    Columns are box-blurred over 5 pixels first. Shapes as
    :func:`detector.mirror.refine_on_mirror`.
    """
    return parabola_peak(*contrast_scores(image, y0, radius, band))


def contrast_scores(
    image: np.ndarray, y0: np.ndarray, radius: int, band: int
) -> tuple[np.ndarray, np.ndarray]:
    """The L*a*b* steps of :func:`refine_on_contrast` and their rows, ``(2 radius + 1, W)``.

    A step is the Euclidean distance of the mean L*a*b* of the ``band`` rows below a
    boundary from that of the ``band`` rows above it, times ``band``.
    """
    if y0.shape != (image.shape[1],):
        raise ValueError(f"y0 must be ({image.shape[1]},), got {y0.shape}")
    height, width = image.shape[:2]
    offsets = np.arange(-radius, radius + 1)
    rows = np.round(y0).astype(np.intp)[None, :] + offsets[:, None]
    rows = np.clip(rows, band, height - band)
    # only the rows the sums reach (the colour conversion of a whole 1280x720 frame was
    # 13 % of the method's time); the horizontal blur is row-local, so nothing changes
    lo, hi = int(rows.min()) - band, int(rows.max()) + band
    window = image[lo:hi].astype(np.float32) / 255.0
    lab = cv2.blur(cv2.cvtColor(window, cv2.COLOR_RGB2Lab), (5, 1))
    cum = np.concatenate([np.zeros((1, width, 3), np.float32), np.cumsum(lab, axis=0)])
    rows_w = rows - lo
    cols = np.arange(width)[None, :]
    below = cum[rows_w + band, cols] - cum[rows_w, cols]
    above = cum[rows_w, cols] - cum[rows_w - band, cols]
    return np.linalg.norm(below - above, axis=-1), rows


def refine_calm(
    image: np.ndarray,
    y0: np.ndarray,
    radius: int,
    depth: int,
    band: int,
    flat_ncc: float,
    edge_ratio: float,
    reach: int = 0,
    residual: float = 0.0,
) -> np.ndarray:
    """Sub-pixel rows on calm water: the mirror axis, or the colour step where nothing mirrors.

    Per column, the best mirror axis within ``radius`` rows of ``y0``
    (:func:`detector.mirror.refine_on_mirror`, ``depth`` rows per side, 5-column blur),
    except where its NCC stays below ``flat_ncc`` and the largest L*a*b* step in the same
    rows (``band`` rows per side, :func:`contrast_scores`) is more than ``edge_ratio``
    times their median step: a uniform hull and its reflection have no structure for
    the NCC to match, and one clear colour edge where they meet. Shapes as
    :func:`detector.mirror.refine_on_mirror`.

    With ``reach > radius``, a column whose NCC reaches ``flat_ncc`` near ``y0`` takes
    the best axis within ``reach`` rows instead when that axis leaves at most
    ``residual`` of the near one's mismatch ``1 - NCC``: over a uniform hull and its
    reflection the coarse path may lie several rows inside either, where the NCC of a
    window that spans the hull's top and its reflection's bottom is only fair, and it
    is nearly 1 about their contact.
    """
    span = max(radius, reach)  # one NCC table; the near search is its middle rows
    score_all, rows_all = mirror_axis_scores(image, y0, span, depth, 5)
    near = slice(span - radius, span + radius + 1)
    score, rows = score_all[near], rows_all[near]
    y = parabola_peak(score, rows)
    best = score.max(axis=0)
    if span > radius:
        far = (best >= flat_ncc) & (1.0 - score_all.max(axis=0) <= residual * (1.0 - best))
        if far.any():
            y = np.where(far, parabola_peak(score_all, rows_all), y)
    flat = best < flat_ncc
    if not flat.any():
        return y
    steps, step_rows = contrast_scores(image, y0, radius, band)
    edge = steps.max(axis=0) > edge_ratio * np.median(steps, axis=0)
    use = flat & edge
    if not use.any():
        return y
    return np.where(use, parabola_peak(steps, step_rows), y)


def running_median(y: np.ndarray, width_frac: float) -> np.ndarray:
    """Running median of ``y`` over ``width_frac * W`` columns (odd; edges repeated).

    Parameters
    ----------
    y : (W,) ndarray
        Rows per column, finite.
    width_frac : float
        Window as a fraction of ``W``; under 3 columns ``y`` is returned unchanged.

    Returns
    -------
    (W,) float64 ndarray

    Examples
    --------
    >>> y = np.full(100, 50.0); y[40:42] = 10.0; y[60:] = 70.0
    >>> running_median(y, 0.05)[[41, 59, 60]].tolist()
    [50.0, 50.0, 70.0]
    """
    if y.ndim != 1:
        raise ValueError(f"y must be (W,), got {y.shape}")
    k = int(round(width_frac * y.shape[0])) | 1
    if k < 3:
        return np.asarray(y, np.float64)
    # the median of each window of k values, the edges repeated (scipy.ndimage's
    # median_filter with mode="nearest" gives the same values, but importing scipy.ndimage
    # costs ~0.3 s, more than detect-waterline's whole start-up budget)
    half = k // 2
    padded = np.pad(np.asarray(y, np.float64), half, mode="edge")
    return np.median(np.lib.stride_tricks.sliding_window_view(padded, k), axis=1)


def rises_removed(y: np.ndarray, width_frac: float, rise_frac: float) -> np.ndarray:
    """:func:`running_median` over ``width_frac``, and over ``rise_frac`` for rises only.

    The larger row, per column, of the two medians: a stretch *above* its neighbours
    (smaller rows) goes if it is narrower than half of ``rise_frac * W``, one below them
    only if narrower than half of ``width_frac * W``. On calm water the path rises where
    it climbs a hull's end or a mast, and dips where a hull nearer than the bank meets
    the water lower down.

    Examples
    --------
    >>> y = np.full(200, 50.0)
    >>> y[40:48], y[120:128] = 40.0, 60.0  # a rise and a dip, 8 columns each
    >>> out = rises_removed(y, 0.05, 0.1)  # windows of 11 and 21 columns
    >>> float(out[44]), float(out[124])
    (50.0, 60.0)
    """
    narrow = running_median(y, width_frac)
    if rise_frac <= 0:
        return narrow
    return np.maximum(narrow, running_median(y, rise_frac))
