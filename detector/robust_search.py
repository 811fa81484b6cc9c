"""Fast building blocks of ``line-robust``'s line search (:func:`detector.robust.search_line`).

* :func:`block_sums`: the evidence summed over blocks of columns, and over pairs of
  blocks, as sums of strided column slices (``np.add.reduceat`` costs ~4x more).
* :func:`max_over_rows`: the running maximum over ``reach`` rows (``cv2.dilate``; the
  same values as ``scipy.ndimage.maximum_filter1d`` in its default ``reflect`` mode,
  whose reflected rows never raise a maximum, without importing scipy).
* :class:`CubicRows`: :func:`detector.robust.interpolated_total` for many lines, with the
  Catmull-Rom coefficients of each pair of rows computed once (in chunks of rows, on
  first use) instead of once per line and column; the cubic is then evaluated by
  Horner's rule. The values agree with :func:`~detector.robust.interpolated_total` to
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

    Parameters
    ----------
    score : (H + 1, W) ndarray of float32
        Per-column evidence of each row boundary.
    chunk : int
        Rows whose coefficients are computed together on first use.
    """

    def __init__(self, score: np.ndarray, chunk: int = 16) -> None:
        n_rows, w = score.shape
        # first row repeated once above, last row twice below (as detector.robust.pad_rows)
        self._padded = np.concatenate((score[:1], score, score[-1:], score[-1:]), axis=0)
        self._coef = np.empty((n_rows, w, 4), dtype=np.float64)
        self._done = np.zeros(-(-n_rows // chunk), dtype=bool)
        self._chunk, self._n_rows, self._w = chunk, n_rows, w
        self._cols = np.arange(w)

    def _fill(self, first: int, last: int) -> None:
        """Coefficients of segments ``first .. last`` (segment ``k``: rows ``k - 1 .. k + 2``)."""
        c = self._chunk
        for i in np.flatnonzero(~self._done[first // c : last // c + 1]) + first // c:
            a, b = i * c, min((i + 1) * c, self._n_rows)
            p = self._padded[a : b + 3].astype(np.float64)
            p0, p1, p2, p3 = p[:-3], p[1:-2], p[2:-1], p[3:]
            coef = self._coef[a:b]
            coef[..., 0] = p1
            coef[..., 1] = 0.5 * (p2 - p0)
            coef[..., 2] = p0 - 2.5 * p1 + 2.0 * p2 - 0.5 * p3
            coef[..., 3] = 1.5 * (p1 - p2) + 0.5 * (p3 - p0)
            self._done[i] = True

    def totals(self, y: np.ndarray) -> np.ndarray:
        """Summed interpolated evidence ``(L,)`` of boundaries ``y`` ``(L, W)`` (clipped)."""
        if y.ndim != 2 or y.shape[1] != self._w:
            raise ValueError(f"need boundaries (L, {self._w}), got {y.shape}")
        yc = np.clip(y, 0.0, self._n_rows - 1.0)
        k = np.minimum(yc.astype(np.intp), self._n_rows - 1)  # floor (yc >= 0)
        u = yc - k
        self._fill(int(k.min()), int(k.max()))
        c = self._coef.reshape(-1, 4)[k * self._w + self._cols]  # (L, W, 4)
        val = c[..., 3] * u
        val += c[..., 2]
        val *= u
        val += c[..., 1]
        val *= u
        val += c[..., 0]
        return val.sum(axis=-1)
