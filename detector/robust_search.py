"""Fast building blocks of ``line-robust``'s line search (:func:`detector.robust.search_line`).

* :func:`block_sums`: the evidence summed over blocks of columns, and over pairs of
  blocks, as sums of strided column slices (``np.add.reduceat`` costs ~4x more).
* :func:`max_over_rows`: the running maximum over ``reach`` rows (``cv2.dilate``; the
  same values as ``scipy.ndimage.maximum_filter1d`` in its default ``reflect`` mode,
  whose reflected rows never raise a maximum, without importing scipy).
* :func:`shadow_score`: the soft eq. (6) score of ``line-robust`` on bands given as
  per-column row ranges (:func:`shadow_band_rows`), memoised per image; the band means
  are exact integer sums over the pixel count, as ``cv2.mean`` forms them.
* :class:`CubicRows`: :func:`detector.robust.interpolated_total` for many lines, with the
  Catmull-Rom coefficients of each pair of rows computed once, in a band of rows that
  follows the lines asked for, instead of once per line and column; the cubic is then
  evaluated by Horner's rule. The values agree with :func:`~detector.robust.interpolated_total` to
  float rounding (``tests/detector/test_detector_fast_cues.py``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import cv2
import numpy as np

from .shadow import tam_attenuation

if TYPE_CHECKING:
    from .robust import RobustParams


def block_sums(score: np.ndarray, block: int) -> tuple[np.ndarray, np.ndarray]:
    """Sums over blocks of ``block`` columns and over pairs of such blocks.

    Parameters
    ----------
    score : (R, W) ndarray of float32
    block : int
        Columns per block; the last block holds the ``W % block`` columns left, if any.

    Returns
    -------
    blocks : (R, ceil(W / block)) ndarray of float32
        Block ``b`` sums columns ``b block .. (b + 1) block - 1``.
    pairs : (R, ceil(B / 2)) ndarray of float32
        Sums of blocks ``2 i`` and ``2 i + 1`` (the last block alone when ``B`` is odd).
    """
    n_rows = score.shape[0]
    out, _ = pooled_columns(score, block)
    nb = out.shape[1]
    half = nb // 2
    pairs = np.empty((n_rows, nb - half), dtype=np.float32)
    np.add(out[:, 0 : 2 * half : 2], out[:, 1 : 2 * half : 2], out=pairs[:, :half])
    if nb % 2:
        pairs[:, half] = out[:, -1]
    return out, pairs


def pooled_columns(score: np.ndarray, pool: int) -> tuple[np.ndarray, np.ndarray]:
    """Sums over groups of ``pool`` neighbouring columns and their centres as a share of ``W``.

    Parameters
    ----------
    score : (R, W) ndarray of float32
    pool : int
        Columns per group; the last group holds the ``W % pool`` columns left, if any.

    Returns
    -------
    sums : (R, ceil(W / pool)) ndarray of float32
    centres : (ceil(W / pool),) ndarray of float64
        The middle of each group's columns, ``(first + stop) / 2 / W``.
    """
    n_rows, w = score.shape
    full = w // pool
    out = np.empty((n_rows, -(-w // pool)), dtype=np.float32)
    cols = score[:, : full * pool]
    np.copyto(out[:, :full], cols[:, 0::pool])
    for t in range(1, pool):
        out[:, :full] += cols[:, t::pool]
    if out.shape[1] > full:
        out[:, full] = score[:, full * pool :].sum(axis=1)
    first = np.arange(out.shape[1]) * pool
    centres = 0.5 * (first + np.minimum(first + pool, w)) / w
    return out, centres


def max_over_rows(table: np.ndarray, reach: int) -> np.ndarray:
    """Maximum over the ``reach`` rows centred on each row (odd ``reach``), clipped at the ends.

    Parameters
    ----------
    table : (R, B) ndarray of float32
    reach : int
        Odd window length.

    Returns
    -------
    (R, B) ndarray of float32
    """
    if reach % 2 != 1:
        raise ValueError(f"reach must be odd, got {reach}")
    if reach == 1:
        return table.copy()
    kernel = np.ones((reach, 1), dtype=np.uint8)
    return cv2.dilate(table, kernel, borderType=cv2.BORDER_REPLICATE)


class CubicRows:
    """``sum_j score_j(y_j)`` with Catmull-Rom interpolation between rows, for many boundaries.

    The coefficients are held for a band of rows that follows the boundaries asked for
    (``margin`` rows on each side of them, per column), and the band is rebuilt around
    the new boundaries when one leaves it; a coefficient's value does not depend on the
    band it is computed in, so neither do the totals.

    Parameters
    ----------
    score : (H + 1, W) ndarray of float32
        Per-column evidence of each row boundary.
    margin : int
        Rows kept on each side of the boundaries a band is built for.
    """

    def __init__(self, score: np.ndarray, margin: int = 4) -> None:
        n_rows, w = score.shape
        # first row repeated once above, last row twice below (as detector.robust.pad_rows)
        self._padded = np.concatenate((score[:1], score, score[-1:], score[-1:]), axis=0)
        self._n_rows, self._w, self._margin = n_rows, w, int(margin)
        self._cols = np.arange(w)
        self._base = np.zeros(w, dtype=np.intp)
        self._coef = np.empty((4, 0, w))  # coefficient, band row i, column j: segment base_j + i

    def _build(self, k: np.ndarray) -> None:
        """Band covering segments ``k`` ``(L, W)`` with ``margin`` rows to spare."""
        lo, hi = k.min(axis=0), k.max(axis=0)
        height = min(int((hi - lo).max()) + 2 * self._margin + 1, self._n_rows)
        self._base = np.minimum(np.maximum(lo - self._margin, 0), self._n_rows - height)
        # segment base_j + i uses padded rows base_j + i .. base_j + i + 3: one gather of
        # the height + 3 rows, the four samples are its row-shifted views
        rows = self._base + np.arange(height + 3)[:, None]
        band = self._padded.ravel().take(rows * self._w + self._cols).astype(np.float64)
        p0, p1, p2, p3 = (band[t : t + height] for t in range(4))
        coef = np.empty((4, height, self._w))
        coef[0] = p1
        np.multiply(0.5, p2 - p0, out=coef[1])
        np.subtract(p0 - 2.5 * p1 + 2.0 * p2, 0.5 * p3, out=coef[2])
        np.add(1.5 * (p1 - p2), 0.5 * (p3 - p0), out=coef[3])
        self._coef = coef

    @property
    def padded(self) -> np.ndarray:
        """``score`` with its first row repeated once above and its last row twice below."""
        return self._padded

    def line_totals(self, yl: np.ndarray, yr: np.ndarray, t: np.ndarray) -> np.ndarray:
        """:meth:`totals` of the lines ``y_j = yl + (yr - yl) t_j`` ``(L,)``, bit for bit.

        ``t`` ``(W,)`` holds the columns' places as shares of the width, increasing
        (``(j + 1/2) / W``, or the centres of :func:`pooled_columns`).
        A line's rows are monotone in ``j`` (each rounding is), so its first and last
        columns bound them: the clip is skipped when those lie inside ``[0, H]``, where it
        changes nothing.
        """
        yl = np.asarray(yl, dtype=np.float64)[:, None]
        y = np.asarray(yr, dtype=np.float64)[:, None] - yl
        y = y * t
        y += yl
        ends = y[:, :: y.shape[1] - 1] if y.shape[1] > 1 else y
        if ends.min() < 0.0 or ends.max() > self._n_rows - 1.0:
            return self.totals(y)
        return self._totals_inside(y)

    def totals(self, y: np.ndarray) -> np.ndarray:
        """Summed interpolated evidence ``(L,)`` of boundaries ``y`` ``(L, W)`` (clipped)."""
        if y.ndim != 2 or y.shape[1] != self._w:
            raise ValueError(f"need boundaries (L, {self._w}), got {y.shape}")
        return self._totals_inside(np.minimum(np.maximum(y, 0.0), self._n_rows - 1.0))

    def _totals_inside(self, yc: np.ndarray) -> np.ndarray:
        """:meth:`totals` of boundaries already inside ``[0, H]``."""
        k = yc.astype(np.intp)  # segment: floor(yc) <= H, yc >= 0
        u = yc - k
        i = k - self._base
        if i.view(np.uint64).max() >= self._coef.shape[1]:  # some i < 0 or past the band
            self._build(k)
            i = k - self._base
        i *= self._w
        i += self._cols
        c0, c1, c2, c3 = (plane.ravel().take(i) for plane in self._coef)
        c3 *= u  # Horner: c0 + u (c1 + u (c2 + u c3))
        c3 += c2
        c3 *= u
        c3 += c1
        c3 *= u
        c3 += c0
        return np.add.reduce(c3, axis=-1)


def rank_lines(
    image: np.ndarray, domain: np.ndarray, lines: list, p: RobustParams, cache: dict | None = None
) -> tuple[list, list]:
    """Lines ``(left, right, evidence)`` ranked by ``evidence * (1 + shadow_weight * s)``.

    ``s`` is :func:`shadow_score` of the line through ``(0, left)`` and ``(W, right)`` at the
    column centres. Returns ``(ranked, unscored)``: ``(rank, left, right, evidence, s)`` by
    decreasing rank (ties in the order of ``lines``), and the lines whose shadow score was
    not needed: ``s <= 1``, so a line whose rank with ``s = 1`` stays below a rank already
    reached can neither come first nor tie, and its bands are not scored. The lines are
    scored in order of decreasing evidence, so the first usually decides.
    """
    w = image.shape[1]
    t = (np.arange(w) + 0.5) / w
    ranked, unscored, top = [], [], -np.inf
    for i in sorted(range(len(lines)), key=lambda i: -lines[i][2]):
        left, right, evidence = lines[i]
        if max(evidence, evidence * (1.0 + p.shadow_weight)) < top:
            unscored.append((i, lines[i]))
            continue
        s, _ = shadow_score(image, domain, left + (right - left) * t, p, cache)
        rank = evidence * (1.0 + p.shadow_weight * s)
        top = max(top, rank)
        ranked.append((i, (rank, left, right, evidence, s)))
    ranked.sort(key=lambda r: (-r[1][0], r[0]))  # by rank, ties in the order of the lines
    unscored.sort(key=lambda u: u[0])
    return [r for _, r in ranked], [u for _, u in unscored]


def _first_at_least(y: np.ndarray, offset: float, guess: np.ndarray) -> np.ndarray:
    """Smallest integer row ``i`` with ``(i + 0.5) - y >= offset`` in float64 arithmetic.

    ``guess`` is within one row of it; the float test itself decides, so the bound is
    exactly the one the elementwise comparison on every row would give.
    """
    i = np.where((guess - 0.5) - y >= offset, guess - 1, guess)
    return np.where((i + 0.5) - y < offset, i + 1, i)


def shadow_band_rows(y: np.ndarray, half_rows: float) -> tuple[np.ndarray, ...]:
    """Per column, the rows of the bands above and below a boundary, as half-open ranges.

    Row ``i`` is in a band when ``|(i + 0.5) - y| <= half_rows`` and above the boundary when
    ``i + 0.5 < y`` (the float64 tests that defined the bands of :func:`shadow_score`).

    Parameters
    ----------
    y : (W,) ndarray of float64
        Boundary rows; a NaN column has empty bands.
    half_rows : float
        Rows of each band.

    Returns
    -------
    up_first, up_stop, down_first, down_stop : (W,) ndarray of int64
        Rows ``up_first .. up_stop - 1`` above, ``down_first .. down_stop - 1`` below.
    """
    finite = np.isfinite(y)
    yf = np.where(finite, y, 0.0)
    r = float(half_rows)
    # the three bounds at once (rows: first, stop, mid), each the float64 arithmetic of
    # its own test: first row with (i + 0.5) - y >= -r; first with (i + 0.5) - y > r
    # (stop: (i + 0.5) - y <= r below it); first row not above the boundary
    ends = yf + np.array([[-r], [r], [0.0]])  # y - r, y + r, y (+ 0 changes no value)
    ends -= 0.5
    guess = np.ceil(ends)
    np.floor(ends[1], out=guess[1])
    guess[1] += 1.0
    offsets = np.array([[-r], [np.nextafter(r, np.inf)], [0.0]])
    first, stop, mid = _first_at_least(yf, offsets, guess.astype(np.int64))
    first, stop = np.where(finite, first, 0), np.where(finite, stop, 0)
    return first, np.minimum(mid, stop), np.maximum(mid, first), stop


def shadow_score(
    image: np.ndarray,
    domain: np.ndarray,
    y: np.ndarray,
    p: RobustParams,
    cache: dict | None = None,
) -> tuple[float, list[float]]:
    """Soft eq. (6) on bands of ``shadow_rows`` rows on each side of ``y``: ``(s, d/R)``.

    ``s`` is 1 when every channel's ``d/R`` lies in ``[eps1, eps2]``, ``2 ** -(log2 distance
    to the box)`` for the worst channel otherwise, and 0 when a channel of the lower
    band is not darker (``d <= 0``) or a band is empty. A row ``i`` is in a band when
    ``|i + 1/2 - y| <= shadow_rows``, above the boundary when ``i + 1/2 < y``. With a
    ``cache`` (one per image and domain), boundaries whose bands hold the same rows are
    scored once (the score depends on those rows only).
    """
    first, up_stop, down_first, stop = shadow_band_rows(y, p.shadow_rows)
    key = None
    if cache is not None:
        key = b"".join(a.tobytes() for a in (first, up_stop, down_first, stop))
        if key in cache:
            return cache[key]
    out = _shadow_from_bands(image, domain, (first, up_stop, down_first, stop), p)
    if key is not None:
        cache[key] = out
    return out


def _shadow_from_bands(image, domain, bounds, p: RobustParams) -> tuple[float, list[float]]:
    """:func:`shadow_score` of the bands ``bounds`` (:func:`shadow_band_rows`)."""
    first, up_stop, down_first, stop = (a.astype(np.int32) for a in bounds)
    h = image.shape[0]
    has = stop > first
    if not has.any():
        return 0.0, [0.0, 0.0, 0.0]
    # only the rows the bands reach take part: the same pixels as on the whole frame
    top, bottom = min(max(int(first[has].min()), 0), h), min(max(int(stop[has].max()), 0), h)
    if bottom <= top:
        return 0.0, [0.0, 0.0, 0.0]
    means, counts = _band_means(image, domain, (first, up_stop, down_first, stop), top, bottom)
    (mean_u, mean_d), (n_u, n_d) = means, counts
    if min(n_u, n_d) == 0:
        return 0.0, [0.0, 0.0, 0.0]
    ratio = (mean_u - mean_d) / tam_attenuation(mean_d, p.alpha, p.beta)
    if np.any(ratio <= 0):
        return 0.0, [round(float(r), 4) for r in ratio]
    lo = np.log2(max(p.eps1, 1e-12) / ratio)
    dist = np.maximum(np.maximum(lo, np.log2(ratio / p.eps2)), 0.0)
    return float(2.0 ** -dist.max()), [round(float(r), 4) for r in ratio]


def _band_means(image, domain, bounds, top: int, bottom: int):
    """RGB means (``cv2.mean``) and pixel counts of the two bands: ``([up, down], [n_u, n_d])``.

    ``cv2.mean`` of uint8 pixels is their exact integer sum times ``1 / n``, so the means
    are formed that way from ``cv2.sumElems`` of the masked crop (3x faster), with the
    masks compared in int16 (the bounds clipped to ``[-1, H + 1]``, which changes no
    test on the rows ``0 .. H - 1``; 3.5x faster than in int32). The bands hold at most
    ``2 shadow_rows + 1`` rows per column, far fewer than the rows ``top .. bottom - 1``
    they span on a steep line; there each column's rows from its band's first row on
    are gathered (``cv2.remap``) into a short sheared crop first. The pixels are the
    same (their order does not change an exact sum): the same means.
    """
    h, w = domain.shape
    small = max(h, w) < 32000
    kind = np.int16 if small else np.int32
    limited = np.stack(bounds)
    np.maximum(limited, -1, out=limited)
    np.minimum(limited, h + 1, out=limited)
    first, up_stop, down_first, stop = limited.astype(kind)
    inside = np.minimum(np.maximum(limited, 0), h).astype(kind)  # the bounds on the frame
    lo = inside[0]
    height = int((np.maximum(inside[3], lo) - lo).max())
    if height == 0:  # no band reaches into the frame
        return [np.zeros(3), np.zeros(3)], [0, 0]
    if _SHEAR * height < bottom - top and small:  # a steep line: the sheared crop
        shift = np.arange(height, dtype=np.int16)[:, None]
        columns = np.broadcast_to(np.arange(w, dtype=np.int16), (height, w))
        rows = np.minimum(lo + shift, h - 1).astype(np.int16)  # rows past a band: masked out
        xy = cv2.merge([np.ascontiguousarray(columns), rows])
        crop = cv2.remap(image, xy, None, cv2.INTER_NEAREST)
        dom = cv2.remap(domain.view(np.uint8), xy, None, cv2.INTER_NEAREST).view(bool)
        rows = shift
        bands = ((np.zeros_like(lo), inside[1] - lo), (inside[2] - lo, inside[3] - lo))
    else:  # the rows the bands reach: the same pixels as on the whole frame
        rows = np.arange(top, bottom, dtype=kind)[:, None]
        dom, crop = domain[top:bottom], image[top:bottom]
        bands = ((first, up_stop), (down_first, stop))
    means, counts = [], []
    for a, b in bands:
        mask = ((rows >= a) & (rows < b) & dom).view(np.uint8)
        n = cv2.countNonZero(mask)
        if n:
            total = cv2.sumElems(cv2.copyTo(crop, mask, np.zeros_like(crop)))[:3]
            means.append(np.array(total) * (1.0 / n))
        else:
            means.append(np.zeros(3))
        counts.append(n)
    return means, counts


#: The sheared crop of :func:`_band_means` when the bands span over this many times their rows.
_SHEAR = 6
