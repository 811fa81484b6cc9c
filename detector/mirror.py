"""Mirror cue of calm water: the image below the waterline repeats the image above it.

A calm surface reflects the bank about the waterline itself, so the column profile
just above a candidate boundary row ``b``, read upwards, matches the profile below it,
read downwards, up to a gain (the Fresnel reflectance) and an offset (the water body's
own light). The normalised cross-correlation (NCC) of the two profiles is invariant to
both. It is exact at the foot of anything standing in the water, where the object meets
its own image.

On chop the reflection breaks up and the NCC peaks at random rows; so the per-column
peaks are first tested for lying on one line (:func:`mirror_line`), and the cue is used
only when a large share of columns agree; where the peaks scatter about several axes of
nearly equal NCC (a facade's floors, boats in front of a quay), the line along which the
median NCC is largest (:func:`strongest_line`) is tried as well.
"""

from __future__ import annotations

import cv2
import numpy as np

from .corridor import corridor_mask, own_axis_rows
from .curve import box_mean_nearest, vertex_shift


def mirror_ncc(luma: np.ndarray, depth: int, var_floor: float, cols: int = 1) -> np.ndarray:
    """NCC of the mirrored profile above and the profile below each boundary row.

    Parameters
    ----------
    luma : (h, w) ndarray
        Lightness.
    depth : int
        Rows compared on each side.
    var_floor : float
        Added to both variances (squared lightness units), so flat profiles score ~0.
    cols : int
        The NCC of a 2-D window: the sums of ``cols`` adjacent columns (box, odd) are
        pooled before normalising. 1: one column.

    Returns
    -------
    (h + 1, w) float64 ndarray
        Entry ``[b, j]``: boundary between rows ``b - 1`` and ``b`` of column ``j``;
        rows beyond the image repeat the edge row.
    """
    if luma.ndim != 2 or depth < 1:
        raise ValueError(f"luma must be (h, w) and depth >= 1, got {luma.shape}, {depth}")
    rows = luma.shape[0]
    padded = np.pad(luma.astype(np.float64), ((depth, depth), (0, 0)), mode="edge")
    # boundary b compares padded rows b .. b + depth - 1 (above, mirrored) with
    # b + depth .. b + 2 depth - 1 (below): the plain sums are differences of running
    # sums, only the cross term needs the pairs (row slices, views)
    run = np.zeros((padded.shape[0] + 1, padded.shape[1]))
    np.cumsum(padded, axis=0, out=run[1:])
    run_sq = np.zeros_like(run)
    np.cumsum(padded * padded, axis=0, out=run_sq[1:])
    top, mid, end = slice(0, rows + 1), slice(depth, depth + rows + 1), slice(2 * depth, None)
    sab = np.zeros((rows + 1, luma.shape[1]))
    for d in range(depth):
        sab += padded[depth - 1 - d : depth - d + rows] * padded[depth + d : depth + d + rows + 1]
    return _normalise(
        run[mid] - run[top],
        run[end] - run[mid],
        run_sq[mid] - run_sq[top],
        run_sq[end] - run_sq[mid],
        sab,
        depth,
        var_floor,
        cols,
    )


def mirror_ncc_on(
    luma: np.ndarray, bounds: np.ndarray, depth: int, var_floor: float, cols: int = 1
) -> np.ndarray:
    """:func:`mirror_ncc` at one boundary per column only, ``bounds`` ``(w,)`` (ints).

    The ``cols``-column window pools each column's sums at its own boundary: the same as
    :func:`mirror_ncc` on a level line, a row of shift per window on a tilted one.
    """
    if luma.ndim != 2 or bounds.shape != (luma.shape[1],) or depth < 1:
        raise ValueError(f"luma must be (h, w), bounds (w,), depth >= 1, got {bounds.shape}")
    padded = np.pad(luma.astype(np.float64), ((depth, depth), (0, 0)), mode="edge")
    b = np.clip(np.asarray(bounds, np.intp), 0, luma.shape[0]) + depth
    j = np.arange(luma.shape[1])
    return _ncc(padded, b[None, :], j[None, :], depth, var_floor, cols)[0]


def _ncc(padded, b, cols, depth: int, floor: float, window: int = 1) -> np.ndarray:
    pairs = ((padded[b - 1 - d, cols], padded[b + d, cols]) for d in range(depth))
    sums = _pair_sums(pairs, np.broadcast(b, cols).shape)
    return _normalise(*sums, depth, floor, window)


def _pair_sums(pairs, shape: tuple[int, ...]) -> list[np.ndarray]:
    """Sums of ``a``, ``b``, ``a^2``, ``b^2`` and ``a b`` over (above, below) pairs."""
    sums = [np.zeros(shape) for _ in range(5)]
    for above, below in pairs:
        sums[0] += above
        sums[1] += below
        sums[2] += above * above
        sums[3] += below * below
        sums[4] += above * below
    return sums


def _normalise(sa, sb, saa, sbb, sab, depth: int, floor: float, window: int) -> np.ndarray:
    """NCC from the sums over ``depth`` pairs, pooled over ``window`` columns first."""
    if window > 1:
        sa, sb, saa, sbb, sab = (box_mean_nearest(s, window | 1) for s in (sa, sb, saa, sbb, sab))
    cov = sab / depth - sa * sb / depth**2
    var_a = saa / depth - (sa / depth) ** 2
    var_b = sbb / depth - (sb / depth) ** 2
    return cov / np.sqrt((var_a + floor) * (var_b + floor))


def mirror_line(
    ncc: np.ndarray, tol_rows: float = 2.0, n_anchors: int = 24
) -> tuple[float, float, float]:
    """Line through the per-column NCC peaks by least median of residuals.

    Parameters
    ----------
    ncc : (h + 1, w) ndarray
        :func:`mirror_ncc`.
    tol_rows : float
        A column agrees when its peak lies within this many rows of the line.
    n_anchors : int
        Columns, evenly spaced, whose pairs are tried as lines (deterministic).

    Returns
    -------
    a, b, agreement, strength : float
        The line ``row = a * (j + 0.5) + b``, the share of columns that agree, and the
        median NCC on the line (a flat image agrees everywhere, at an NCC of 0).
    """
    if ncc.ndim != 2:
        raise ValueError(f"ncc must be (h + 1, w), got {ncc.shape}")
    inner = ncc.copy()
    inner[:3] = -np.inf
    inner[-3:] = -np.inf
    peak = np.argmax(inner, axis=0).astype(np.float64)
    width = peak.shape[0]
    a, b = lmeds_line(peak, n_anchors)
    line = a * (np.arange(width) + 0.5) + b
    agreement = share_within(peak, line, tol_rows)
    on_line = np.clip(np.round(line).astype(np.intp), 0, ncc.shape[0] - 1)
    strength = float(np.median(ncc[on_line, np.arange(width)]))
    return a, b, agreement, strength


def share_within(rows: np.ndarray, line: np.ndarray, tol_rows: float) -> float:
    """Share of the columns whose ``rows`` lie within ``tol_rows`` of ``line`` (both ``(W,)``)."""
    if rows.shape != line.shape or rows.ndim != 1:
        raise ValueError(f"rows and line must both be (W,), got {rows.shape}, {line.shape}")
    return float(np.mean(np.abs(rows - line) <= tol_rows))


def lmeds_line(
    rows: np.ndarray, n_anchors: int = 24, x: np.ndarray | None = None
) -> tuple[float, float]:
    """Line ``row = a * x + b`` through per-column rows, by least median of residuals.

    Candidates are the lines through two of ``n_anchors`` evenly spaced columns at least
    an eighth of the width apart (deterministic); the one whose median absolute residual
    over all columns is smallest wins, so up to half of the columns may be outliers.

    Parameters
    ----------
    rows : (W,) ndarray of float
        A row per column, ``W >= 16``.
    n_anchors : int
    x : (W,) ndarray of float, optional
        The columns' positions; ``j + 0.5`` by default.

    Returns
    -------
    a, b : float

    Examples
    --------
    >>> rows = 0.5 * (np.arange(40) + 0.5) + 3.0
    >>> rows[5:15] = 99.0  # a quarter of the columns off the line
    >>> [round(v, 6) for v in lmeds_line(rows)]
    [0.5, 3.0]
    """
    if rows.ndim != 1 or rows.shape[0] < 16:
        raise ValueError(f"rows must be (W,) with W >= 16, got {rows.shape}")
    width = rows.shape[0]
    x = np.arange(width) + 0.5 if x is None else x
    if x.shape != rows.shape:
        raise ValueError(f"x must be {rows.shape}, got {x.shape}")
    anchors = np.linspace(0, width - 1, n_anchors).astype(np.intp)
    i, j = np.meshgrid(anchors, anchors, indexing="ij")
    keep = j > i + width // 8
    i, j = i[keep], j[keep]
    a = (rows[j] - rows[i]) / (x[j] - x[i])
    b = rows[i] - a * x[i]
    resid = np.median(np.abs(rows[None, :] - (a[:, None] * x[None, :] + b[:, None])), axis=1)
    best = int(np.argmin(resid))
    return float(a[best]), float(b[best])


def strongest_line(ncc: np.ndarray, lo: int, hi: int, step: int = 2) -> tuple[float, float, float]:
    """The straight line along which the median NCC is largest, end rows in ``[lo, hi]``.

    :func:`mirror_line` fits a line to each column's NCC *peak*, which scatters where a
    column has several mirror axes of nearly equal NCC: a facade's repeated floors, or
    boats moored in front of a quay, each with its own axis. Along the true axis most
    columns still score high, so here every line whose end rows (at ``x = 0`` and
    ``x = w``) lie on a grid of ``step`` rows in ``[lo, hi]`` is scored by its median NCC.

    Parameters
    ----------
    ncc : (h + 1, w) ndarray
        :func:`mirror_ncc`.
    lo, hi : int
        Range of the end rows, ``0 <= lo <= hi <= h``.
    step : int
        Grid spacing of the end rows.

    Returns
    -------
    a, b, strength : float
        The line ``row = a * (j + 0.5) + b`` and its median NCC.

    Examples
    --------
    >>> ncc = np.zeros((11, 8)); ncc[6, :] = 1.0; ncc[2, :3] = 2.0
    >>> a, b, strength = strongest_line(ncc, 0, 10, 1)
    >>> round(a, 6), round(b, 6), strength
    (0.0, 6.0, 1.0)
    """
    if ncc.ndim != 2 or not 0 <= lo <= hi < ncc.shape[0] or step < 1:
        raise ValueError(f"need a 2-D ncc and 0 <= lo <= hi < {ncc.shape[0]}, step >= 1")
    width = ncc.shape[1]
    ends = np.arange(lo, hi + 1, step, dtype=np.float64)
    left, right = (e.ravel() for e in np.meshgrid(ends, ends, indexing="ij"))
    t = (np.arange(width) + 0.5) / width
    rows = np.round(left[:, None] + (right - left)[:, None] * t[None, :]).astype(np.intp)
    median = np.median(ncc[rows, np.arange(width)[None, :]], axis=1)
    best = int(np.argmax(median))
    a = (right[best] - left[best]) / width
    return float(a), float(left[best]), float(median[best])


def refine_on_mirror(
    image: np.ndarray, y0: np.ndarray, radius: int, depth: int, smooth_cols: int
) -> np.ndarray:
    """Sub-pixel rows: the best mirror axis within ``radius`` rows of ``y0``, per column.

    Parameters
    ----------
    image : (H, W, 3) uint8 ndarray
    y0 : (W,) ndarray
        Starting rows (boundary rows: ``y = b`` between pixel rows ``b - 1`` and ``b``).
    radius, depth, smooth_cols : int
        Search half-window, rows compared per side, horizontal box blur (columns).

    Returns
    -------
    (W,) ndarray
        The NCC maximum per column, refined by a parabola through it and its neighbours.
    """
    return parabola_peak(*mirror_axis_scores(image, y0, radius, depth, smooth_cols))


def mirror_axis_scores(
    image: np.ndarray, y0: np.ndarray, radius: int, depth: int, smooth_cols: int
) -> tuple[np.ndarray, np.ndarray]:
    """The NCC of :func:`refine_on_mirror` and its boundary rows, both ``(2 radius + 1, W)``."""
    if y0.shape != (image.shape[1],):
        raise ValueError(f"y0 must be ({image.shape[1]},), got {y0.shape}")
    luma = cv2.cvtColor(image.astype(np.float32) / 255.0, cv2.COLOR_RGB2Lab)[..., 0]
    if smooth_cols > 1:
        luma = cv2.blur(luma, (smooth_cols, 1))
    pad = depth + radius + 2
    padded = np.pad(luma.astype(np.float64), ((pad, pad), (0, 0)), mode="edge")
    offsets = np.arange(-radius, radius + 1)
    rows = np.clip(np.round(y0).astype(np.intp), 0, image.shape[0])[None, :] + offsets[:, None]
    cols = np.arange(image.shape[1])[None, :]
    return _ncc(padded, rows + pad, cols, depth, 0.5), rows


def parabola_peak(score: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """Per column: the row of the largest ``score``, moved to the parabola's vertex.

    ``score`` and ``rows`` are ``(R, W)``, rows consecutive along axis 0; the shift is
    bounded to half a row, and an edge maximum is moved inwards first.
    """
    if score.shape != rows.shape or score.shape[0] < 3:
        raise ValueError("score and rows must be the same (R >= 3, W) shape")
    cols = np.arange(score.shape[1])
    k = np.clip(np.argmax(score, axis=0), 1, score.shape[0] - 2)
    return rows[k, cols] + vertex_shift(score[k - 1, cols], score[k, cols], score[k + 1, cols])


MIN_MIRROR_ROWS = 8  # an NCC over fewer rows per side agrees by chance on small frames
MIRROR_FLOOR = 0.5  # variance floor of the mirror NCC, squared L* units
# along a given line no maximum is taken, and a 2-D window pools ~400 pixels: a tenth of
# the floor keeps dark banks (L* 2-10) from being floored to NCC ~0.1
MIRROR_FLOOR_LINE = 0.05
# test (c) takes the best of ~10^3 lines: with few pixels per 2-D window the best median
# NCC of a lit shore is high by chance (0.51 at 88 x 36, 33 pixels; 0.15-0.30 from 110)
MIN_LINE_NCC_PIXELS = 128


def calm_water_test(
    luma: np.ndarray, p
) -> tuple[np.ndarray, np.ndarray, bool, dict, np.ndarray | None, np.ndarray | None]:
    """Step 1 of ``water-edge``: ``(ncc, line, calm, fields, corridor, own_rows)``.

    The per-column mirror NCC of ``luma`` (working copy, L*), the mirror line (rows per
    column), whether the water is calm, and the model's fields. On calm water also the
    boundaries the path may take (:func:`detector.corridor.corridor_mask`; ``None`` on
    chop), and the objects' own mirror axes (:func:`detector.corridor.own_axis_rows`)
    where tests (a) or (b) found the line, for the evidence cap of ``water-edge``'s step
    3. The own axes are ``None`` on chop and where test (c) found the line: its line is the
    strongest through a facade's floors or moored boats' axes, not necessarily the
    bank's, and on ``open-water``'s marinas calm by (c) the cap moved frames both ways
    (by 0.2-0.5 px). ``p`` holds the ``WaterEdgeParams`` of :mod:`detector.water_edge`,
    whose docstring gives tests (a)-(c).
    """
    rows, cols = luma.shape
    if p.mirror_highpass > 0:
        luma = luma - cv2.GaussianBlur(luma, (0, 0), p.mirror_highpass)
    depth = int(round(p.mirror_depth * rows))
    ncc_depth = max(3, depth)
    ncc = mirror_ncc(luma, ncc_depth, MIRROR_FLOOR)
    across = luma
    if p.mirror_xsigma > 0:
        # only what varies along the row: horizontal bands are symmetric in open water too
        blur = cv2.GaussianBlur(luma, (0, 0), sigmaX=p.mirror_xsigma * cols, sigmaY=0.01)
        across = luma - blur
    window = max(1, int(round(p.mirror_cols * cols))) | 1
    ncc_2d = mirror_ncc(across, ncc_depth, MIRROR_FLOOR, window)
    x = np.arange(cols) + 0.5
    enough = depth >= MIN_MIRROR_ROWS
    # (a) the per-column test, verified: along its line the 2-D NCC of the row-varying
    # part must reach mirror_min_row_ncc
    a, b, agreement, strength = mirror_line(ncc)
    line = a * x + b
    on_line = np.round(line).astype(np.intp)
    row_ncc = mirror_ncc_on(across, on_line, ncc_depth, MIRROR_FLOOR_LINE, window)
    row_ncc = float(np.median(row_ncc))
    model = {"mirror_agreement": agreement, "mirror_ncc": strength, "mirror_row_ncc": row_ncc}
    calm = enough and agreement >= p.calm_agreement and strength >= p.mirror_min_ncc
    calm = calm and row_ncc >= p.mirror_min_row_ncc
    # (b) the same test on the 2-D NCC of the row-varying part
    a2, b2, agreement_2d, strength_2d = mirror_line(ncc_2d)
    model.update(mirror_agreement_2d=agreement_2d, mirror_ncc_2d=strength_2d)
    if not calm and enough and agreement_2d >= p.calm_agreement:
        calm = strength_2d >= p.mirror_min_ncc
        line = a2 * x + b2
        if calm and p.mirror_2d_evidence:
            # the evidence sees the reflection where either NCC does: the 2-D one found
            # this line, the per-column one is sharper at a hull's side
            ncc = np.maximum(ncc, ncc_2d)
    # (c) the peaks scatter about several axes (a facade's floors, boats before a quay):
    # the line of the largest median 2-D NCC, among lines with full windows on both sides
    pooled = ncc_depth * window >= MIN_LINE_NCC_PIXELS
    by_line = False
    if not calm and enough and pooled and p.mirror_min_line_ncc <= 1.0 and rows >= 2 * depth:
        a3, b3, strength_line = strongest_line(ncc_2d, depth, rows - depth)
        model["mirror_line_ncc"] = strength_line
        if strength_line >= p.mirror_min_line_ncc:
            calm, line, by_line = True, a3 * x + b3, True
    corridor, own_rows = None, None
    if calm:
        half = p.corridor_frac * rows
        own_rows = own_axis_rows(ncc, ncc_2d, line, half, p.corridor_reach * rows, p.mirror_min_ncc)
        corridor = corridor_mask(ncc.shape, line, half, own_rows)
    return ncc, line, bool(calm), model, corridor, None if by_line else own_rows
