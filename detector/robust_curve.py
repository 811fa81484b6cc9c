"""``curve-robust``: ``line-robust``'s evidence, a Viterbi curve near the best line.

Same steps 1, 2, 4 and 5 as :mod:`detector.robust` (sky removal, local evidence, soft
shadow score, acceptance on the best line's evidence). The boundary is then one row
per column: an exact Viterbi pass (:func:`detector.curve.viterbi_tv`) over column blocks
maximises the summed evidence minus ``lam`` per row of step between neighbouring
blocks, restricted to a corridor of ``corridor`` rows around the best line (re-centred
once on the path's own least-squares line, in case the best line was a tangent to part
of a bend). The corridor
is what makes the curve robust: a free path can thread together the strongest local
maxima anywhere (the jagged reflected treeline, ripples), a line cannot, so the line
decides *where* and the curve only *how* the waterline bends (a bay, a boat's hull).
Each column is then refined to sub-pixel (the parabola through the evidence of the
best row within +-1 of the path and its two neighbours) and smoothed by a moving
average of ``smooth`` columns.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .base import Outcome, register
from .curve import vertex_shift, viterbi_tv
from .robust import (
    FORBIDDEN,
    Evidence,
    RobustParams,
    conclude_robust,
    prepare_evidence,
    search_line,
)


@dataclass(frozen=True)
class RobustCurveParams(RobustParams):
    """Parameters of ``curve-robust``: those of ``line-robust`` plus the curve's.

    Parameters
    ----------
    lam : float
        Total-variation cost per row of step between neighbouring blocks, in units of
        one column's evidence. 8 (a one-row step costs the evidence of 8 columns).
    max_slope : float
        Largest step, rows per column. 2.
    corridor : float
        The curve stays within this many rows of the best line. 24.
    smooth : int
        Moving average of the sub-pixel curve, columns. 5.
    """

    lam: float = 8.0
    max_slope: float = 2.0
    corridor: float = 24.0
    smooth: int = 5

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.lam < 0 or self.max_slope <= 0 or self.corridor < 0 or self.smooth < 1:
            raise ValueError("need lam >= 0, max_slope > 0, corridor >= 0, smooth >= 1")


def corridor_path(
    ev: Evidence, centre: np.ndarray, p: RobustCurveParams
) -> tuple[np.ndarray, float]:
    """Viterbi path on blocks within ``corridor`` rows of ``centre``: ``(W,)`` rows, objective.

    The objective is the path's summed block evidence minus ``lam`` per row of step
    (what the Viterbi pass maximises), so two corridors can be compared. Only the rows
    the corridor can reach enter the DP (the others are forbidden anyway).
    """
    score = ev.score
    n_rows, w = score.shape
    starts = np.arange(0, w, p.block)
    centres = 0.5 * (starts + np.append(starts[1:], w))
    centre_rows = np.interp(centres, np.arange(w) + 0.5, centre)
    lo = int(np.clip(np.floor(centre_rows.min() - p.corridor), 0, n_rows - 1))
    hi = int(np.clip(np.ceil(centre_rows.max() + p.corridor), lo, n_rows - 1))
    cost = -_block_sums_as_reduceat(score[lo : hi + 1], starts, p.block).astype(np.float64)
    ks = np.arange(lo, hi + 1)[:, None]
    cost[np.abs(ks - centre_rows[None, :]) > p.corridor] = -FORBIDDEN * p.block * 4
    jump = max(1, math.ceil(p.max_slope * p.block))
    path = viterbi_tv(cost, p.lam, jump)
    objective = -float(cost[path, np.arange(starts.size)].sum()) - p.lam * float(
        np.abs(np.diff(path)).sum()
    )
    rows = (path + lo).astype(np.float64)
    return np.interp(np.arange(w) + 0.5, centres, rows), objective


def _block_sums_as_reduceat(a: np.ndarray, starts: np.ndarray, block: int) -> np.ndarray:
    """``np.add.reduceat(a, starts, axis=1)`` for blocks of ``block`` columns, bit for bit.

    For a block of ``n <= 8`` columns numpy adds the first column to the plain running sum
    of the others (its pairwise summation starts at 8 terms), so the same order on
    strided columns gives the same float32 sums (3-5x faster). Wider blocks: numpy.
    """
    if block > 8:
        return np.add.reduceat(a, starts, axis=1)
    out = a[:, ::block].copy()  # first column of each block
    inner = None
    for t in range(1, block):
        cols = a[:, t::block]  # the blocks holding a column at offset t: a prefix
        if cols.shape[1] == 0:
            break
        if inner is None:
            inner = cols.copy()
        else:
            inner[:, : cols.shape[1]] += cols
    if inner is not None:
        out[:, : inner.shape[1]] += inner
    return out


def subpixel(score: np.ndarray, y: np.ndarray, smooth: int) -> np.ndarray:
    """Per column, the parabola vertex at the best row within +-1 of ``y``, then smoothed."""
    n_rows, w = score.shape
    cols = np.arange(w)
    base = np.rint(y).astype(np.intp)
    cand = np.clip(base[None, :] + np.arange(-1, 2)[:, None], 1, n_rows - 2)
    k = cand[np.argmax(score[cand, cols], axis=0), cols]
    out = k + vertex_shift(score[k - 1, cols], score[k, cols], score[k + 1, cols])
    if smooth > 1:
        kernel = np.ones(smooth) / smooth
        out = np.convolve(np.pad(out, smooth // 2, mode="edge"), kernel, mode="valid")[:w]
    return out


def fit_curve_robust(ev: Evidence, line_y: np.ndarray, p: RobustCurveParams) -> np.ndarray:
    """Corridor Viterbi around ``line_y``, re-centred once, refined to sub-pixel: ``(W,)``.

    On a bent waterline the best *line* can be a tangent to part of it, and the
    corridor around it then cuts the rest off. So the path's least-squares line becomes
    the centre of a second corridor, and the path with the larger objective is kept.
    Bends much larger than ``corridor`` are still out of reach (see ``docs/detectors.md``).
    """
    w = line_y.shape[0]
    x = np.arange(w) + 0.5
    path, best = corridor_path(ev, line_y, p)
    a, b = np.polyfit(x, path, 1)
    path2, obj2 = corridor_path(ev, a * x + b, p)
    if obj2 > best:
        path = path2
    return subpixel(ev.score, path, p.smooth)


def _curve_robust(image: np.ndarray, p: RobustCurveParams) -> Outcome:
    ev, early = prepare_evidence(image, p)
    if early is not None:
        return early
    w = image.shape[1]
    left, right, facts = search_line(image, ev, p)
    line_y = left + (right - left) * (np.arange(w) + 0.5) / w
    y = fit_curve_robust(ev, line_y, p)
    model = {"kind": "curve", "line_a": (right - left) / w, "line_b": left, **facts}
    model["tv"] = float(np.abs(np.diff(y)).sum())
    return conclude_robust(image, ev, y, p, model)


register(
    "curve-robust",
    RobustCurveParams,
    "beyond the paper: line-robust's evidence, Viterbi curve in a corridor around "
    "the best line, sub-pixel refinement",
)(_curve_robust)
