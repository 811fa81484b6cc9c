"""Fast building blocks of ``line-robust``'s line search (:func:`detector.robust.search_line`).

* :func:`block_sums`: the evidence summed over blocks of columns, and over pairs of
  blocks, as sums of strided column slices (``np.add.reduceat`` costs ~4x more).
* :func:`max_over_rows`: the running maximum over ``reach`` rows (``cv2.dilate``; the
  same values as ``scipy.ndimage.maximum_filter1d`` in its default ``reflect`` mode,
  whose reflected rows never raise a maximum, without importing scipy).
* :class:`CubicRows`: :func:`detector.robust.interpolated_total` for many lines, with the
  Catmull-Rom coefficients of each pair of rows computed once, in a band of rows that
  follows the lines asked for, instead of once per line and column; the cubic is then
  evaluated by Horner's rule. The values agree with :func:`~detector.robust.interpolated_total` to
  float rounding (``tests/detector/test_detector_fast_cues.py``).
"""

from __future__ import annotations

import cv2
import numpy as np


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
    n_rows, w = score.shape
    full = w // block
    nb = full + (w % block > 0)
    out = np.empty((n_rows, nb), dtype=np.float32)
    if full:
        cols = score[:, : full * block].reshape(n_rows, full, block)
        np.copyto(out[:, :full], cols[..., 0])
        for t in range(1, block):
            out[:, :full] += cols[..., t]
    if nb > full:
        out[:, full] = score[:, full * block :].sum(axis=1)
    half = nb // 2
    pairs = np.empty((n_rows, nb - half), dtype=np.float32)
    np.add(out[:, 0 : 2 * half : 2], out[:, 1 : 2 * half : 2], out=pairs[:, :half])
    if nb % 2:
        pairs[:, half] = out[:, -1]
    return out, pairs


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
        self._base = np.clip(lo - self._margin, 0, self._n_rows - height)
        seg = self._base + np.arange(height)[:, None]  # (height, W) segments
        flat = self._padded.ravel()
        p0, p1, p2, p3 = (
            flat[(seg + t) * self._w + self._cols].astype(np.float64) for t in range(4)
        )
        coef = np.empty((4, height, self._w))
        coef[0] = p1
        coef[1] = 0.5 * (p2 - p0)
        coef[2] = p0 - 2.5 * p1 + 2.0 * p2 - 0.5 * p3
        coef[3] = 1.5 * (p1 - p2) + 0.5 * (p3 - p0)
        self._coef = coef

    def totals(self, y: np.ndarray) -> np.ndarray:
        """Summed interpolated evidence ``(L,)`` of boundaries ``y`` ``(L, W)`` (clipped)."""
        if y.ndim != 2 or y.shape[1] != self._w:
            raise ValueError(f"need boundaries (L, {self._w}), got {y.shape}")
        yc = np.minimum(np.maximum(y, 0.0), self._n_rows - 1.0)
        k = yc.astype(np.intp)  # segment: floor(yc), yc >= 0
        np.minimum(k, self._n_rows - 1, out=k)
        u = yc - k
        i = k - self._base
        if i.min() < 0 or i.max() >= self._coef.shape[1]:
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
        return c3.sum(axis=-1)


def _first_at_least(y: np.ndarray, offset: float, guess: np.ndarray) -> np.ndarray:
    """Smallest integer row ``i`` with ``(i + 0.5) - y >= offset`` in float64 arithmetic.

    ``guess`` is within one row of it; the float test itself decides, so the bound is
    exactly the one the elementwise comparison on every row would give.
    """
    i = np.where((guess - 0.5) - y >= offset, guess - 1, guess)
    return np.where((i + 0.5) - y < offset, i + 1, i)


def band_rows(y: np.ndarray, half_rows: float) -> tuple[np.ndarray, ...]:
    """Per column, the rows of the bands above and below a boundary, as half-open ranges.

    Row ``i`` is in a band when ``|(i + 0.5) - y| <= half_rows`` and above the boundary when
    ``i + 0.5 < y`` (float64 tests, the same as :func:`detector.robust.shadow_score`'s).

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
    first = _first_at_least(yf, -r, np.ceil(yf - r - 0.5).astype(np.int64))
    # (i + 0.5) - y <= r for i < stop: stop is the first row with (i + 0.5) - y > r
    stop = _first_at_least(yf, np.nextafter(r, np.inf), np.floor(yf + r - 0.5).astype(np.int64) + 1)
    mid = _first_at_least(yf, 0.0, np.ceil(yf - 0.5).astype(np.int64))  # first row not above
    first, stop = np.where(finite, first, 0), np.where(finite, stop, 0)
    return first, np.minimum(mid, stop), np.maximum(mid, first), stop
