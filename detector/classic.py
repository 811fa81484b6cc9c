"""Classic peers: Otsu's two-class boundary per column, and Canny + Hough line.

Neither uses shadows or the paper's energy; they give the test bed a baseline of the
kind the horizon-detection literature compares against (Gershikov et al. 2013).
Both work on the BT.601 gray image.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from .base import Outcome, check_plane, found, not_found, register
from .intrinsic import luma

#: Rows of the paper's camera (VS250DH): lengths in pixels are given for this image
#: height and scaled with an image's own height, so a method behaves alike at any size.
REFERENCE_ROWS = 288


def size_scale(height_px: int) -> float:
    """Factor from pixel lengths at :data:`REFERENCE_ROWS` rows to ``height_px`` rows.

    Examples
    --------
    >>> size_scale(288), size_scale(720)
    (1.0, 2.5)
    """
    return height_px / REFERENCE_ROWS


@dataclass(frozen=True)
class OtsuColumnParams:
    """Parameters of ``otsu-column``.

    Parameters
    ----------
    min_separation : float
        Smallest difference of the two Otsu class means in a column, gray levels;
        flatter columns have no boundary. 20: well above sensor noise, below any
        bank/shadow contrast worth the name.
    min_run : float
        The boundary is the top of the column's longest run of dark-class pixels; the
        run must span this share of the height. 0.05 (14 rows of 288).
    min_columns : float
        Share of columns that must have a boundary for the image to have one. 0.5.
    max_jump : float
        Neighbouring columns whose boundaries differ by at most this many rows (at
        288 rows; scaled with the image height) are coherent. 2.
    min_coherence : float
        Share of neighbouring valid column pairs that must be coherent; per-column
        noise gives boundaries at random rows. 0.5.
    """

    min_separation: float = 20.0
    min_run: float = 0.05
    min_columns: float = 0.5
    max_jump: float = 2.0
    min_coherence: float = 0.5


def column_otsu(gray: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Otsu's threshold of every column at once.

    Parameters
    ----------
    gray : (H, W) ndarray of float
        Gray image on 0..255.

    Returns
    -------
    threshold : (W,) ndarray of float64
        Pixels ``>= threshold`` are the bright class (bin edges, 1..255).
    separation : (W,) ndarray of float64
        Difference of the two class means (0 where a column has one level).
    """
    check_plane(gray, "gray")
    h, w = gray.shape
    levels = np.clip(gray, 0, 255).astype(np.intp)
    flat = (levels + 256 * np.arange(w)).ravel()
    hist = np.bincount(flat, minlength=256 * w).reshape(w, 256).astype(np.float64)
    v = np.arange(256, dtype=np.float64)
    counts = np.cumsum(hist, axis=1)
    sums = np.cumsum(hist * v, axis=1)
    n0, s0 = counts[:, :-1], sums[:, :-1]  # dark class = levels < t, for t = 1..255
    n1, s1 = h - n0, sums[:, -1:] - s0
    ok = (n0 > 0) & (n1 > 0)
    mu0 = np.divide(s0, n0, out=np.zeros_like(s0), where=ok)
    mu1 = np.divide(s1, n1, out=np.zeros_like(s1), where=ok)
    between = np.where(ok, n0 * n1 * (mu1 - mu0) ** 2, -1.0)  # Otsu's criterion
    t = np.argmax(between, axis=1)
    cols = np.arange(w)
    sep = np.where(ok[cols, t], mu1[cols, t] - mu0[cols, t], 0.0)
    return t + 1.0, sep


def dark_run_boundary(dark: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Top of the longest dark run of each column of a binary image.

    Parameters
    ----------
    dark : (H, W) ndarray of bool
        The dark class (Otsu's lower class).

    Returns
    -------
    rows : (W,) ndarray of int
        Row boundary ``k`` where the longest run of dark pixels starts (rows ``< k`` are
        above it); 0 when the run starts at the top or the column has no dark pixel.
    length : (W,) ndarray of int
        Length of that run in rows (0: no dark pixel).
    """
    check_plane(dark, "dark")
    h, w = dark.shape
    rows = np.arange(h)[:, None]
    # first bright row at or below each row: reverse running minimum
    nxt = np.where(dark, h, rows)
    nxt = np.minimum.accumulate(nxt[::-1], axis=0)[::-1]
    start = dark.copy()
    start[1:] &= ~dark[:-1]
    length = np.where(start, nxt - rows, 0)
    top = np.argmax(length, axis=0)
    return top, length[top, np.arange(w)]


def _otsu_column(image: np.ndarray, p: OtsuColumnParams) -> Outcome:
    gray = luma(image)
    h, w = gray.shape
    t, sep = column_otsu(gray)
    rows, run = dark_run_boundary(gray < t[None, :])
    valid = (sep >= p.min_separation) & (run >= p.min_run * h) & (rows > 0)
    pairs = valid[1:] & valid[:-1]
    jumps = np.abs(np.diff(rows))[pairs]
    max_jump = p.max_jump * max(1.0, size_scale(h))
    coherence = float((jumps <= max_jump).mean()) if jumps.size else 0.0
    model = {
        "kind": "columns",
        "valid_columns": int(valid.sum()),
        "coherence": coherence,
        "median_separation": float(np.median(sep)),
        "median_run": float(np.median(run)),
    }
    if valid.mean() < p.min_columns:
        return not_found(
            w,
            f"only {100 * valid.mean():.0f} % of the columns show a clear bright-over-dark "
            f"two-class boundary (< {100 * p.min_columns:.0f} %)",
            model,
        )
    if coherence < p.min_coherence:
        return not_found(
            w,
            f"the column boundaries are incoherent: only {100 * coherence:.0f} % of "
            f"neighbouring columns agree within {max_jump:g} rows",
            model,
        )
    y = np.where(valid, rows.astype(np.float64), np.nan)
    return found(y, model, {"gray": gray, "threshold": t})


@dataclass(frozen=True)
class CannyHoughParams:
    """Parameters of ``canny-hough``.

    Parameters
    ----------
    blur_sigma : float
        Gaussian pre-blur, px at 288 rows (scaled with the image height, as are the
        Hough distance resolution and ``band_px``). 1.5.
    canny_high : float or None
        Canny's upper threshold on the L2 Sobel gradient magnitude; None: the
        ``non_edge_fraction`` quantile of that magnitude (MATLAB ``edge(I, 'canny')``'s
        rule), floored at ``min_canny_high``. (The earlier automatic choice, Otsu's
        threshold of the *intensity* histogram, is an intensity, not a gradient: it
        scaled with scene brightness, ~110 on the rendered frames whose 90th gradient
        percentile is 20-66, so dark backlit waterlines produced no edge.)
    non_edge_fraction : float
        Share of pixels below the automatic upper threshold. 0.7 (MATLAB's default).
    low_ratio : float
        Lower hysteresis threshold as a share of the upper. 0.4 (MATLAB's default).
    min_canny_high : float
        Floor of the automatic threshold: flat or barely textured images give no edges.
        40 (a step of ~19 gray levels after the 1.5-px blur) at 288 rows, divided by the
        size scale (the blur widens with it, so a step's gradient peak falls).
    max_tilt_deg : float
        Only lines within this angle of horizontal. 30.
    min_votes : float
        Votes the line needs, as a share of the image width. 0.4.
    chance_factor : float
        ... and at least this many times the votes a random line gets from the image's
        edge density (``density * W``). 3.
    band_px : float
        Edge pixels within this distance of the Hough line are fitted by least squares
        (sub-pixel line). 2.
    """

    blur_sigma: float = 1.5
    canny_high: float | None = None
    non_edge_fraction: float = 0.7
    low_ratio: float = 0.4
    min_canny_high: float = 40.0
    max_tilt_deg: float = 30.0
    min_votes: float = 0.4
    chance_factor: float = 3.0
    band_px: float = 2.0


def auto_canny_high(blurred: np.ndarray, non_edge_fraction: float) -> float:
    """Canny's upper threshold as a quantile of the gradient magnitude (MATLAB's rule).

    Parameters
    ----------
    blurred : (H, W) ndarray of uint8
        The pre-blurred gray image Canny runs on.
    non_edge_fraction : float
        Share of pixels whose L2 Sobel magnitude lies below the threshold.

    Returns
    -------
    float
        The ``non_edge_fraction`` quantile of ``hypot(Sobel_x, Sobel_y)`` (the magnitude
        ``cv2.Canny(..., L2gradient=True)`` thresholds).
    """
    check_plane(blurred, "blurred")
    gx = cv2.Sobel(blurred, cv2.CV_32F, 1, 0, ksize=3)
    gy = cv2.Sobel(blurred, cv2.CV_32F, 0, 1, ksize=3)
    return float(np.quantile(cv2.magnitude(gx, gy), non_edge_fraction))


def hough_to_line(rho: float, theta: float) -> tuple[float, float]:
    """OpenCV ``(rho, theta)`` (pixel-index coordinates) to ``y = a x + b`` (continuous).

    OpenCV puts pixel centres at integer coordinates, so ``x_cv = x - 0.5`` and
    ``y_cv = y - 0.5``: from ``x_cv cos(theta) + y_cv sin(theta) = rho``.
    """
    s, c = math.sin(theta), math.cos(theta)
    a = -c / s
    return a, (rho + 0.5 * c) / s + 0.5


def _canny_hough(image: np.ndarray, p: CannyHoughParams) -> Outcome:
    gray8 = cv2.cvtColor(image, cv2.COLOR_RGB2GRAY)
    h, w = gray8.shape
    scale = max(1.0, size_scale(h))
    blurred = cv2.GaussianBlur(gray8, (0, 0), p.blur_sigma * scale)
    if p.canny_high is None:
        # a step's Sobel peak falls as 1 / blur width: the floor is scaled to match
        high = max(auto_canny_high(blurred, p.non_edge_fraction), p.min_canny_high / scale)
    else:
        high = float(p.canny_high)
    edges = cv2.Canny(blurred, p.low_ratio * high, high, L2gradient=True)
    diags = {"edges": edges}
    n_edges = int(np.count_nonzero(edges))
    model: dict = {"kind": "line", "canny_high": high, "edge_pixels": n_edges}
    if n_edges == 0:
        return not_found(w, "Canny found no edges", model, diags)
    # a line must also beat chance: in a random edge field of density rho a 1-px line
    # collects ~rho W votes, so noise (edges everywhere) gives no line
    density = n_edges / float(h * w)
    votes = max(1, int(p.min_votes * w), int(math.ceil(p.chance_factor * density * w)))
    model["min_votes_px"] = votes
    tilt = math.radians(p.max_tilt_deg)
    lines = cv2.HoughLines(
        edges,
        scale,  # distance resolution: one row at 288 rows
        math.pi / 360,
        votes,
        min_theta=0.5 * math.pi - tilt,
        max_theta=0.5 * math.pi + tilt,
    )
    if lines is None or len(lines) == 0:
        return not_found(
            w,
            f"no near-horizontal Hough line with >= {votes} votes (max of {p.min_votes:.0%} "
            f"of W and {p.chance_factor:g} x the edge density {density:.1%} x W)",
            model,
            diags,
        )
    rho, theta = (float(v) for v in lines[0, 0])  # OpenCV sorts by votes
    a, b = hough_to_line(rho, theta)
    # least-squares refit on the edge pixels near the Hough line (continuous coordinates)
    ys, xs = np.nonzero(edges)
    xc, yc = xs + 0.5, ys + 0.5
    near = np.abs(yc - (a * xc + b)) <= p.band_px * scale
    if near.sum() >= 2 and np.ptp(xc[near]) > 0:
        a, b = (float(v) for v in np.polyfit(xc[near], yc[near], 1))
    model.update(a=a, b=b, rho=rho, theta_deg=math.degrees(theta), fitted_pixels=int(near.sum()))
    y = a * (np.arange(w) + 0.5) + b
    inside = (y >= 0) & (y <= h)
    if not inside.any():
        return not_found(w, "the Hough line lies outside the image", model, diags)
    return found(np.where(inside, y, np.nan), model, diags)


register(
    "otsu-column",
    OtsuColumnParams,
    "classic: Otsu two-class threshold per column, top of the longest dark run",
)(_otsu_column)
register(
    "canny-hough",
    CannyHoughParams,
    "classic: Canny edges + strongest near-horizontal Hough line (OpenCV), LS refit",
)(_canny_hough)
