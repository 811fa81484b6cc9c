"""Per-image sim-to-real statistics: pure functions on arrays.

Every statistic is measured the same way on a real photograph (truth from its
water mask) and on a rendered sample (exact truth), so the two sets can be put
side by side (``waterline-compare``).

Conventions
-----------
- Images are (H, W, 3) uint8 sRGB-coded RGB, measured as stored: no
  linearisation. Luma is Y' = 0.299 R' + 0.587 G' + 0.114 B' (ITU-R BT.601 on
  the 8-bit gamma-coded values, with the weights as MATLAB's ``rgb2gray`` rounds
  them, :data:`detector.intrinsic.LUMA_WEIGHTS`: the "traditional gray image"
  the detectors use). Units are DN (0..255).
- Truth rows follow DESIGN.md: ``y[j]`` is the continuous row of the waterline
  at x = j + 0.5, origin at the top-left corner, NaN where the column has none.
- The bands: pixel (i, j) has its centre at row ``i + 0.5``; its signed
  distance below the line is ``d = i + 0.5 - y[j]``. The *water band* holds
  the water pixels with ``near * H <= d < far * H``; the *bank band* the
  non-water pixels with ``near * H <= -d < far * H`` (mirror image above the
  line). Defaults: ``near = 0.03``, ``far = 0.15`` -- a band 12 % of the image
  high on each side, starting 3 % away from the line so that mixed edge pixels,
  annotation slips of a few pixels and the bank's reflection seam stay out of
  it. Pixels marked "ignore" never count. Where the mask has a sky class, sky
  pixels are left out of the bank band ("sky left out"); the same band with sky
  kept ("above the line") is measured too, because some annotations (Lake
  Garda) have no sky class and there the two are the same thing.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from detector.intrinsic import LUMA_WEIGHTS, intrinsic_image
from detector.noise import IMMERKAER_MASK

BAND_NEAR_FRAC = 0.03
BAND_FAR_FRAC = 0.15
#: A band with fewer pixels than this gives no premise statistic for the image.
MIN_BAND_PX = 50
#: Noise: the share of unclipped pixels (lowest smoothed gradient) taken as flat.
FLAT_SHARE = 0.2
#: Immerkaer's (1996) noise operator: the difference of two Laplacians; it
#: annihilates constant and linear intensity, and its L2 norm is 6.
IMMERKAER_KERNEL = IMMERKAER_MASK.astype(np.float64)
COLOUR_BINS = np.linspace(0.0, 256.0, 33)
GRADIENT_BINS = np.linspace(0.0, 64.0, 33)
REGIONS = ("water", "bank", "sky")


def _check_image(image: np.ndarray) -> np.ndarray:
    image = np.asarray(image)
    if image.ndim != 3 or image.shape[2] != 3 or image.dtype != np.uint8:
        raise ValueError(f"image must be (H, W, 3) uint8, got {image.shape} {image.dtype}")
    return image


def _check_mask(mask: np.ndarray | None, shape: tuple[int, int], name: str) -> np.ndarray:
    """A bool (H, W) mask; None gives all False."""
    if mask is None:
        return np.zeros(shape, bool)
    mask = np.asarray(mask)
    if mask.shape != shape:
        raise ValueError(f"{name} mask has shape {mask.shape}, expected {shape}")
    return mask.astype(bool)


def _check_rows(truth_rows: np.ndarray, width: int) -> np.ndarray:
    rows = np.asarray(truth_rows, dtype=np.float64)
    if rows.shape != (width,):
        raise ValueError(f"truth rows have shape {rows.shape}, expected ({width},)")
    return rows


def luma(image: np.ndarray) -> np.ndarray:
    """BT.601 luma of the 8-bit sRGB-coded values.

    Parameters
    ----------
    image : (H, W, 3) uint8 ndarray

    Returns
    -------
    (H, W) float64 ndarray, DN

    Examples
    --------
    >>> float(luma(np.full((1, 1, 3), (100, 50, 200), np.uint8))[0, 0])  # doctest: +ELLIPSIS
    82.0...
    """
    image = _check_image(image)
    return image.astype(np.float64) @ np.asarray(LUMA_WEIGHTS, dtype=np.float64)


def band_masks(
    truth_rows: np.ndarray,
    height: int,
    near_frac: float = BAND_NEAR_FRAC,
    far_frac: float = BAND_FAR_FRAC,
) -> tuple[np.ndarray, np.ndarray]:
    """Geometric bands above and below the truth line (class not yet applied).

    Parameters
    ----------
    truth_rows : (W,) float ndarray
        Truth row per column, NaN where none.
    height : int
        Image height H in pixels.
    near_frac, far_frac : float
        The band spans distances ``[near_frac * H, far_frac * H)`` from the line.

    Returns
    -------
    above, below : (H, W) bool ndarrays
        Pixels whose centre lies in the band above / below the line; all False in
        columns without truth.

    Examples
    --------
    >>> above, below = band_masks(np.array([50.0]), 100, 0.03, 0.15)
    >>> np.nonzero(below[:, 0])[0][[0, -1]], np.nonzero(above[:, 0])[0][[0, -1]]
    (array([53, 64]), array([35, 46]))
    """
    rows = np.asarray(truth_rows, dtype=np.float64)
    if rows.ndim != 1 or height < 1 or not 0 <= near_frac < far_frac:
        raise ValueError(
            f"need (W,) truth rows, height >= 1 and 0 <= near < far; got {rows.shape}, "
            f"{height}, {near_frac}, {far_frac}"
        )
    d = (np.arange(height, dtype=np.float64) + 0.5)[:, None] - rows[None, :]
    near, far = near_frac * height, far_frac * height
    with np.errstate(invalid="ignore"):
        below = (d >= near) & (d < far)
        above = (-d >= near) & (-d < far)
    return above, below


def premise_bands(
    truth_rows: np.ndarray,
    water: np.ndarray,
    sky: np.ndarray | None = None,
    ignore: np.ndarray | None = None,
    near_frac: float = BAND_NEAR_FRAC,
    far_frac: float = BAND_FAR_FRAC,
) -> dict[str, np.ndarray]:
    """The water band, the bank band (sky left out) and the band above (sky kept).

    Parameters
    ----------
    truth_rows : (W,) float ndarray
    water : (H, W) bool ndarray
    sky, ignore : (H, W) bool ndarray, optional
        None: the mask has no such class.
    near_frac, far_frac : float
        As :func:`band_masks`.

    Returns
    -------
    dict of (H, W) bool ndarrays
        ``water`` (water pixels below the line), ``bank`` (non-water, non-sky
        pixels above it), ``above`` (non-water pixels above it, sky included).
    """
    water = np.asarray(water)
    if water.ndim != 2:
        raise ValueError(f"water mask must be (H, W), got {water.shape}")
    shape = water.shape
    water = water.astype(bool)
    rows = _check_rows(truth_rows, shape[1])
    sky = _check_mask(sky, shape, "sky")
    valid = ~_check_mask(ignore, shape, "ignore")
    above, below = band_masks(rows, shape[0], near_frac, far_frac)
    above_line = above & ~water & valid
    return {"water": below & water & valid, "bank": above_line & ~sky, "above": above_line}


def premise_statistic(image: np.ndarray, bands: dict[str, np.ndarray]) -> dict[str, float]:
    """The paper's premise: is the water just below the line darker than the bank?

    Parameters
    ----------
    image : (H, W, 3) uint8 ndarray
    bands : dict of (H, W) bool ndarrays
        From :func:`premise_bands`.

    Returns
    -------
    dict
        ``ratio`` (mean water luma / mean bank luma, sky left out), ``ratio_sky_kept``
        (the same against the band above the line, sky kept), ``diff_r``,
        ``diff_g``, ``diff_b`` (water - bank channel means, DN), ``darker_all``
        (1.0 when the water mean is below the bank mean in all three channels,
        else 0.0) and the pixel counts. Values are NaN when a band has fewer
        than :data:`MIN_BAND_PX` pixels.
    """
    image = _check_image(image)
    shape = image.shape[:2]
    masks = {k: _check_mask(bands[k], shape, k) for k in ("water", "bank", "above")}
    y = luma(image)
    out: dict[str, float] = {f"n_{k}_px": float(m.sum()) for k, m in masks.items()}

    def mean_of(mask: np.ndarray) -> tuple[float, np.ndarray]:
        if mask.sum() < MIN_BAND_PX:
            return math.nan, np.full(3, np.nan)
        return float(y[mask].mean()), image[mask].astype(np.float64).mean(axis=0)

    (w_luma, w_rgb), (b_luma, b_rgb), (a_luma, _) = (mean_of(masks[k]) for k in masks)
    out["ratio"] = w_luma / b_luma if b_luma > 0 else math.nan
    out["ratio_sky_kept"] = w_luma / a_luma if a_luma > 0 else math.nan
    diff = w_rgb - b_rgb
    for name, v in zip("rgb", diff):
        out[f"diff_{name}"] = float(v)
    out["darker_all"] = float(np.all(diff < 0)) if np.all(np.isfinite(diff)) else math.nan
    return out


def column_contrast(
    values: np.ndarray, upper: np.ndarray, lower: np.ndarray, min_px: int = 2
) -> float:
    """Median over columns of |mean above - mean below| of a per-pixel quantity.

    Parameters
    ----------
    values : (H, W) float ndarray
        Luma, eq. (5) intrinsic value, ...
    upper, lower : (H, W) bool ndarrays
        The pixels above and below the line (e.g. the ``above`` and ``water``
        bands of :func:`premise_bands`).
    min_px : int
        A column counts only with at least this many pixels in each band.

    Returns
    -------
    float
        In the unit of ``values``; NaN when no column qualifies.

    Examples
    --------
    >>> v = np.array([[10.0, 10.0], [4.0, 16.0]])
    >>> up, lo = np.array([[1, 1], [0, 0]], bool), np.array([[0, 0], [1, 1]], bool)
    >>> column_contrast(v, up, lo, min_px=1)
    6.0
    """
    values = np.asarray(values, dtype=np.float64)
    if values.ndim != 2:
        raise ValueError(f"values must be (H, W), got {values.shape}")
    upper = _check_mask(upper, values.shape, "upper")
    lower = _check_mask(lower, values.shape, "lower")
    n_up, n_lo = upper.sum(axis=0), lower.sum(axis=0)
    ok = (n_up >= min_px) & (n_lo >= min_px)
    if not ok.any():
        return math.nan
    m_up = np.where(upper, values, 0.0).sum(axis=0)[ok] / n_up[ok]
    m_lo = np.where(lower, values, 0.0).sum(axis=0)[ok] / n_lo[ok]
    return float(np.median(np.abs(m_up - m_lo)))


def contrast_statistics(image: np.ndarray, bands: dict[str, np.ndarray]) -> dict[str, float]:
    """Contrast across the waterline in luma (DN) and in eq. (5) chromaticity.

    The chromaticity is the paper's intrinsic image, eq. (5)
    ``log((R + 20)(G + 15) / (B + 11)^2)`` on the fixed 0..255 map of
    :func:`detector.intrinsic.intrinsic_image` (the detector's own input). Both
    contrasts compare the band above the line with sky kept (what a detector
    sees) with the water band.

    Parameters
    ----------
    image : (H, W, 3) uint8 ndarray
    bands : dict of (H, W) bool ndarrays, from :func:`premise_bands`

    Returns
    -------
    dict
        ``contrast_luma`` (DN) and ``contrast_intrinsic`` (eq. 5 levels).
    """
    image = _check_image(image)
    return {
        "contrast_luma": column_contrast(luma(image), bands["above"], bands["water"]),
        "contrast_intrinsic": column_contrast(
            intrinsic_image(image), bands["above"], bands["water"]
        ),
    }


def gradient_magnitude(gray: np.ndarray) -> np.ndarray:
    """Sobel gradient magnitude, normalised to DN per pixel.

    Parameters
    ----------
    gray : (H, W) float ndarray

    Returns
    -------
    (H, W) float64 ndarray; a ramp of slope s DN/px gives s (away from the border).
    """
    gray = np.asarray(gray, dtype=np.float64)
    if gray.ndim != 2:
        raise ValueError(f"gray image must be (H, W), got {gray.shape}")
    gx = cv2.Sobel(gray, cv2.CV_64F, 1, 0, ksize=3, borderType=cv2.BORDER_REFLECT) / 8.0
    gy = cv2.Sobel(gray, cv2.CV_64F, 0, 1, ksize=3, borderType=cv2.BORDER_REFLECT) / 8.0
    return np.hypot(gx, gy)


def noise_sigma(image: np.ndarray, flat_share: float = FLAT_SHARE) -> float:
    """Sensor noise standard deviation of the luma in flat regions, DN.

    Immerkaer's method (Fast noise variance estimation, CVIU 64(2), 1996): the
    kernel :data:`IMMERKAER_KERNEL` removes constant and linear image content and
    leaves ``6 sigma`` times unit white noise, so for Gaussian noise
    ``sigma = sqrt(pi / 2) * mean|r| / 6``. Structure is kept out: only the
    ``flat_share`` of usable pixels with the smallest gradient magnitude after a
    Gaussian blur (sigma 1.5 px) count, and a pixel is usable when it is off the
    border and no value of its 3x3 neighbourhood is clipped (0 or 255 in any
    channel). The mean absolute residual (not a median) is kept on purpose:
    codec-smoothed frames have a majority of exactly-zero residuals, where a
    median would report 0; the mean reports the small noise that is left
    (about 0.2 DN for the rounding to 8 bits alone).

    Parameters
    ----------
    image : (H, W, 3) uint8 ndarray
    flat_share : float
        Share (0..1] of the usable pixels taken as flat.

    Returns
    -------
    float
        Sigma in DN; NaN when fewer than 100 pixels are usable.
    """
    image = _check_image(image)
    if not 0 < flat_share <= 1:
        raise ValueError(f"flat_share must be in (0, 1], got {flat_share}")
    gray = luma(image)
    residual = cv2.filter2D(gray, cv2.CV_64F, IMMERKAER_KERNEL, borderType=cv2.BORDER_REFLECT)
    clipped = ((image == 0) | (image == 255)).any(axis=2).astype(np.uint8)
    usable = cv2.dilate(clipped, np.ones((3, 3), np.uint8)) == 0
    usable[[0, -1], :] = False
    usable[:, [0, -1]] = False
    if usable.sum() < 100:
        return math.nan
    smooth = cv2.GaussianBlur(gray, (0, 0), 1.5, borderType=cv2.BORDER_REFLECT)
    grad = gradient_magnitude(smooth)[usable]
    keep = grad <= np.quantile(grad, flat_share)
    r = residual[usable][keep]
    if r.size < 100:
        return math.nan
    return float(math.sqrt(math.pi / 2.0) * np.abs(r).mean() / 6.0)


def region_masks(
    water: np.ndarray, sky: np.ndarray | None = None, ignore: np.ndarray | None = None
) -> dict[str, np.ndarray]:
    """Water, bank (everything else but sky) and sky pixels of a mask.

    Parameters
    ----------
    water : (H, W) bool ndarray
    sky, ignore : (H, W) bool ndarray, optional
        Without a sky class the sky is counted in the bank and ``sky`` is empty.

    Returns
    -------
    dict of (H, W) bool ndarrays, keys :data:`REGIONS`
    """
    water = np.asarray(water)
    if water.ndim != 2:
        raise ValueError(f"water mask must be (H, W), got {water.shape}")
    water = water.astype(bool)
    sky = _check_mask(sky, water.shape, "sky") & ~water
    valid = ~_check_mask(ignore, water.shape, "ignore")
    return {"water": water & valid, "bank": ~water & ~sky & valid, "sky": sky & valid}


def region_histograms(image: np.ndarray, regions: dict[str, np.ndarray]) -> dict[str, dict]:
    """Normalised colour and gradient-magnitude histograms of each region.

    Parameters
    ----------
    image : (H, W, 3) uint8 ndarray
    regions : dict of (H, W) bool ndarrays, from :func:`region_masks`

    Returns
    -------
    dict
        Per region: ``r``, ``g``, ``b`` (32 bins of :data:`COLOUR_BINS`) and
        ``gradient`` (32 bins of :data:`GRADIENT_BINS`, larger values in the
        last bin), each summing to 1, or None for an empty region; plus the
        scalars ``luma_mean`` (DN) and ``gradient_median`` (DN/px).
    """
    image = _check_image(image)
    y = luma(image)
    grad = gradient_magnitude(y)
    out: dict[str, dict] = {}
    for name, mask in regions.items():
        mask = _check_mask(mask, image.shape[:2], name)
        n = int(mask.sum())
        if n == 0:
            out[name] = {k: None for k in ("r", "g", "b", "gradient", "luma_mean")}
            out[name]["gradient_median"] = None
            continue
        entry = {
            c: (np.histogram(image[..., k][mask], COLOUR_BINS)[0] / n).tolist()
            for k, c in enumerate("rgb")
        }
        g = np.minimum(grad[mask], GRADIENT_BINS[-1] - 1e-9)
        entry["gradient"] = (np.histogram(g, GRADIENT_BINS)[0] / n).tolist()
        entry["luma_mean"] = float(y[mask].mean())
        entry["gradient_median"] = float(np.median(grad[mask]))
        out[name] = entry
    return out


def median_iqr(values) -> dict[str, float | int | None]:
    """Median, quartiles and count of the finite values (None when there are none).

    Examples
    --------
    >>> median_iqr([1.0, 2.0, 3.0, 4.0, 5.0, float("nan")])
    {'median': 3.0, 'q1': 2.0, 'q3': 4.0, 'n': 5}
    """
    arr = np.asarray([np.nan if v is None else v for v in values], dtype=np.float64)
    arr = arr[np.isfinite(arr)]
    if arr.size == 0:
        return {"median": None, "q1": None, "q3": None, "n": 0}
    q1, med, q3 = np.percentile(arr, (25, 50, 75))
    return {"median": float(med), "q1": float(q1), "q3": float(q3), "n": int(arr.size)}


def wilson_interval(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """Wilson score interval of a share (95 % with the default z).

    Examples
    --------
    >>> [round(v, 3) for v in wilson_interval(5, 10)]
    [0.237, 0.763]
    """
    if n <= 0 or not 0 <= successes <= n:
        raise ValueError(f"need 0 <= successes <= n and n > 0, got {successes}, {n}")
    p = successes / n
    den = 1 + z * z / n
    mid = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return mid - half, mid + half
