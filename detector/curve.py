"""``curve``: a non-straight waterline on the paper's two-region energy (its future work).

The paper models the waterline as a line and names "an adaptive mathematical
function" as future work. Here the boundary is one row per column, found by
dynamic programming on the same energy (eq. 9) plus a total-variation smoothness
term::

    E_curve(y) = E(y) / (c_u - c_d)^2  +  lam * sum_j |y_j - y_{j-1}|

``E(y)`` is eq. (9) for the per-column boundary ``y`` (see :mod:`detector.energy`);
dividing by ``(c_u - c_d)^2`` makes its unit "one pixel assigned to the wrong region",
so ``lam`` reads as: a one-row step between neighbouring columns costs as much as
``lam`` mis-assigned pixels. For fixed ``c_u, c_d`` the data term separates into
per-column costs of each integer boundary row (:func:`detector.energy.step_costs`),
which a Viterbi pass minimises exactly under the TV term.

Steps: ``c_u, c_d`` from the best line (``line-global``'s search, to 1 px); DP on
column blocks (costs summed over ``block`` adjacent columns, at most ``max_slope``
rows per column between blocks); region means re-estimated from the curve and the DP
repeated (``n_iter`` passes, alternating minimisation); the block path is
interpolated to every column and refined to sub-pixel by minimising each column's
continuous data term within +-1.5 rows (where the interpolated profile crosses
``(c_u + c_d) / 2``); a short moving average (``smooth`` columns) removes the
per-column noise of that last step. Shadow verification (eq. 6) as ``wei2018``
(``curve-strict``: as ``wei2018-strict``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

from .base import Outcome, register
from .energy import ColumnSums, RowSums, boundary_energy, column_integrals, row_sums, step_costs
from .global_line import LineGlobalParams, global_line
from .pipeline import PipelineParams, conclude, prepare


def box_mean_nearest(x: np.ndarray, size: int) -> np.ndarray:
    """Mean over ``size`` neighbours along the last axis, the edge values repeated.

    The values of ``scipy.ndimage.uniform_filter1d(x, size, axis=-1, mode="nearest")``,
    bit for bit (a running sum, each step's difference added, divided at the end),
    without importing ``scipy.ndimage`` (~0.3 s, more than a detection's start-up).

    Parameters
    ----------
    x : (..., N) ndarray
    size : int
        Window, >= 1; an even window reaches one more neighbour to the left.

    Returns
    -------
    (..., N) float64 ndarray

    Examples
    --------
    >>> box_mean_nearest(np.array([0.0, 3.0, 6.0, 3.0]), 3).tolist()
    [1.0, 3.0, 4.0, 4.0]
    """
    if size < 1:
        raise ValueError(f"size must be >= 1, got {size}")
    x = np.asarray(x, np.float64)
    left = size // 2
    pad = np.pad(x, [(0, 0)] * (x.ndim - 1) + [(left, size - 1 - left)], mode="edge")
    steps = np.concatenate(
        [np.add.accumulate(pad[..., :size], axis=-1)[..., -1:], pad[..., size:] - pad[..., :-size]],
        axis=-1,
    )
    return np.add.accumulate(steps, axis=-1) / size


@dataclass(frozen=True)
class CurveParams(PipelineParams):
    """Parameters of ``curve`` (preprocessing and verification as ``wei2018``).

    Parameters
    ----------
    lam : float
        TV weight, in mis-assigned pixels per row of vertical step. 2: a spurious
        excursion of ``d`` rows must explain ``4 d`` pixels better to be kept.
    max_slope : float
        Largest step between neighbouring columns, rows per column. 2.
    block : int or None
        Columns per DP block; None: ``ceil(W / 176)`` (4 on a 704-px frame).
    n_iter : int
        DP passes (region means re-estimated between them). 2.
    smooth : int
        Moving-average length of the sub-pixel refinement, columns (1: off). 5.
    """

    lam: float = 2.0
    max_slope: float = 2.0
    block: int | None = None
    n_iter: int = 2
    smooth: int = 5

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.lam < 0 or self.max_slope <= 0 or self.n_iter < 1 or self.smooth < 1:
            raise ValueError("need lam >= 0, max_slope > 0, n_iter >= 1, smooth >= 1")
        if self.block is not None and self.block < 1:
            raise ValueError(f"block must be >= 1, got {self.block}")


def viterbi_tv(cost: np.ndarray, lam: float, max_jump: int) -> np.ndarray:
    """Exact minimiser of ``sum_j cost[k_j, j] + lam sum_j |k_j - k_(j-1)|``.

    Steps between neighbouring columns are limited to ``|k_j - k_(j-1)| <= max_jump``.

    Parameters
    ----------
    cost : (K, N) ndarray of float
        Cost of state ``k`` (a boundary row) in column ``j``.
    lam : float
        Cost per unit of state change.
    max_jump : int
        Largest state change between neighbouring columns.

    Returns
    -------
    (N,) ndarray of int
        The optimal state per column.
    """
    n_states, n = cost.shape
    r = int(max_jump)
    pen = lam * np.abs(np.arange(-r, r + 1, dtype=np.float64))
    padded = np.full(n_states + 2 * r, np.inf)
    # window[k, t] = padded[k + t] = total[k + t - r]: every predecessor within max_jump of k
    window = sliding_window_view(padded, 2 * r + 1)
    cand = np.empty(window.shape)
    back = np.empty((n, n_states), dtype=np.intp)
    total = cost[:, 0].astype(np.float64)
    rows = np.arange(n_states)
    for j in range(1, n):
        padded[r : r + n_states] = total
        np.add(window, pen, out=cand)
        arg = cand.argmin(axis=1)
        total = cand[rows, arg] + cost[:, j]
        back[j] = arg
    path = np.empty(n, dtype=np.intp)
    path[-1] = int(np.argmin(total))
    for j in range(n - 1, 0, -1):
        path[j - 1] = path[j] + int(back[j, path[j]]) - r
    return path


def block_path(rs: RowSums, c_u: float, c_d: float, width: int, lam: float, jump: int):
    """DP boundary on column blocks, interpolated to every column: ``(W,)`` float rows."""
    cost = step_costs(rs, c_u, c_d) / max((c_u - c_d) ** 2, 1e-12)
    path = viterbi_tv(cost, lam, jump).astype(np.float64)
    return np.interp(np.arange(width) + 0.5, rs.centres, path)


def subpixel_columns(cs: ColumnSums, y: np.ndarray, c_u: float, c_d: float) -> np.ndarray:
    """Per column, the continuous row within ``y +- 1.5`` that minimises the data term.

    The column's part of eq. (9) with fixed means is ``2 (c_d - c_u) A(y) + (c_u^2 -
    c_d^2) N(y)`` (:func:`~detector.energy.step_costs` at continuous ``y``), sampled every
    1/16 row.
    """
    h, w = cs.shape
    offs = np.arange(-24, 25, dtype=np.float64) / 16.0
    cand = np.clip(y[None, :] + offs[:, None], 0.0, float(h))
    a, n = column_integrals(cs, cand)
    data = 2.0 * (c_d - c_u) * a + (c_u * c_u - c_d * c_d) * n
    return cand[np.argmin(data, axis=0), np.arange(w)]


def fit_curve(cs: ColumnSums, p: CurveParams) -> tuple[np.ndarray, dict]:
    """The ``curve`` optimiser on prefix sums: ``(W,)`` rows and model facts."""
    w = cs.shape[1]
    block = p.block or max(1, math.ceil(w / 176))
    coarse = LineGlobalParams(fine_step=1.0, polish=False)
    a, b, _ = global_line(cs, coarse)
    _, c_u, c_d = boundary_energy(cs, a * (np.arange(w) + 0.5) + b)
    rs = row_sums(cs, np.arange(0, w, block))
    jump = max(1, math.ceil(p.max_slope * block))
    y = np.zeros(w)
    for _ in range(p.n_iter):
        y = block_path(rs, c_u, c_d, w, p.lam, jump)
        _, c_u, c_d = boundary_energy(cs, y)
    y = subpixel_columns(cs, y, c_u, c_d)
    if p.smooth > 1:
        y = box_mean_nearest(y, p.smooth)
    e, c_u, c_d = boundary_energy(cs, y)
    tv = float(np.abs(np.diff(y)).sum())
    return y, {"kind": "curve", "c_u": c_u, "c_d": c_d, "energy": e, "tv": tv, "block": block}


def _curve(image: np.ndarray, p: CurveParams) -> Outcome:
    seg, model, early = prepare(image, p)
    if early is not None:
        return early
    y, facts = fit_curve(seg.sums, p)
    model.update(facts)
    # no waterline in columns that hold no segmented pixel at all
    y = np.where(seg.domain.any(axis=0), y, np.nan)
    return conclude(image, seg, y, p, model)


_SUMMARY = (
    "non-straight waterline: dynamic programming on the eq. (9) energy with a "
    "total-variation smoothness term, sub-pixel refinement"
)
register("curve", CurveParams, _SUMMARY)(_curve)
register(
    "curve-strict",
    CurveParams,
    f"{_SUMMARY}; strict reading: eq. (6) vetoes the final curve",
    verify="final",
)(_curve)


def viterbi_truncated_l1(cost: np.ndarray, lam: float, jump: float) -> np.ndarray:
    """Exact minimiser of ``sum_j cost[k_j, j] + sum_j min(lam |k_j - k_(j-1)|, jump)``.

    The truncated L1 step cost lets the path step by any number of rows for a fixed
    price ``jump`` (the side of a hull, a pier), while small steps cost ``lam`` per row.
    Each column costs O(K): the L1 part is a lower envelope from two running minima.

    Parameters
    ----------
    cost : (K, N) ndarray of float
        Cost of state ``k`` (a boundary row) in column ``j``.
    lam, jump : float
        Cost per row of step, and the most any step costs.

    Returns
    -------
    (N,) ndarray of int
        The optimal state per column.

    Examples
    --------
    >>> cost = np.array([[0.0, 9, 9, 0], [9, 0, 0, 9]])
    >>> viterbi_truncated_l1(cost, lam=1.0, jump=5.0).tolist()
    [0, 1, 1, 0]
    """
    if cost.ndim != 2 or lam < 0 or jump < 0:
        raise ValueError(f"need a (K, N) cost and lam, jump >= 0, got {cost.shape}, {lam}, {jump}")
    n_states, n = cost.shape
    lk = lam * np.arange(n_states)
    lk_rev = lk[::-1].copy()
    cost_t = np.ascontiguousarray(cost.T, dtype=np.float64)
    # forward: the path costs only (the lower envelope of the L1 cones from two running
    # minima, capped at the best state plus the jump), written in place
    totals = np.empty((n, n_states))
    totals[0] = cost_t[0]
    minacc = np.minimum.accumulate
    up, down = np.empty(n_states), np.empty(n_states)
    for j in range(1, n):
        total = totals[j - 1]
        np.subtract(total, lk, out=up)
        minacc(up, out=up)
        up += lk
        np.add(total[::-1], lk_rev, out=down)
        minacc(down, out=down)
        from_above = down[::-1]
        from_above -= lk
        np.minimum(up, from_above, out=up)
        np.minimum(up, total.min() + jump, out=up)
        np.add(up, cost_t[j], out=totals[j])
    pointers = _predecessors(totals[:-1], lk, jump)
    path = np.empty(n, dtype=np.intp)
    k = int(np.argmin(totals[-1]))
    path[-1] = k
    for j in range(n - 1, 0, -1):
        k = pointers[j - 1][k]
        path[j - 1] = k
    return path


def _predecessors(prev: np.ndarray, lk: np.ndarray, jump: float) -> list[list[int]]:
    """The best state before each state of each column, from the forward totals ``(N, K)``.

    The same arithmetic and tie rules as the forward pass: from below (states ``<= k``)
    the last state attaining the running minimum wins, from above the first; below wins
    a tie between the two; a step that costs more than the best state plus ``jump`` is
    replaced by a jump from the first best state. All columns at once, so the way back
    is one list lookup per column.
    """
    n_states = prev.shape[1]
    states = np.arange(n_states)
    minacc = np.minimum.accumulate
    below = prev - lk
    run_below = minacc(below, axis=1)
    # the last k' <= k where ``below`` equals its own running minimum attains run_below[k]
    arg_below = np.maximum.accumulate(np.where(below == run_below, states, -1), axis=1)
    above = prev + lk
    run_above = minacc(above[:, ::-1], axis=1)[:, ::-1]
    marks = np.where(above == run_above, states, n_states)[:, ::-1]
    arg_above = minacc(marks, axis=1)[:, ::-1]
    from_below, from_above = run_below + lk, run_above - lk
    take_below = from_below <= from_above
    best = np.where(take_below, from_below, from_above)
    arg = np.where(take_below, arg_below, arg_above)
    first_best = np.argmin(prev, axis=1)
    floor = prev[np.arange(prev.shape[0]), first_best] + jump
    return np.where(best > floor[:, None], first_best[:, None], arg).tolist()


def vertex_shift(below: np.ndarray, peak: np.ndarray, above: np.ndarray) -> np.ndarray:
    """Offset of the parabola's vertex through three samples at -1, 0, +1, within +-0.5.

    Zero where the samples do not curve downwards (no maximum at the middle one).
    """
    curv = above - 2.0 * peak + below
    shift = np.where(curv < 0, 0.5 * (below - above) / np.where(curv < 0, curv, -1.0), 0.0)
    return np.clip(shift, -0.5, 0.5)


def to_full_resolution(y_work: np.ndarray, work_rows: int, height_px: int, width_px: int):
    """Map working-resolution rows (at ``x = k + 0.5``) to the frame's columns ``x = j + 0.5``.

    Parameters
    ----------
    y_work : (w,) ndarray of float
        Rows in working pixels, NaN where none.
    work_rows, height_px, width_px : int
        Working rows and the full frame's size.

    Returns
    -------
    (width_px,) ndarray of float64
        Rows in full-resolution pixels; NaN where the nearest working column is NaN
        (no interpolation across a gap).
    """
    w = y_work.shape[0]
    x_work = (np.arange(width_px) + 0.5) * w / width_px - 0.5  # fractional working column
    x_work = np.clip(x_work, 0.0, w - 1.0)
    k0 = np.minimum(np.floor(x_work).astype(np.int64), w - 1)
    k1 = np.minimum(k0 + 1, w - 1)
    t = x_work - k0
    y0, y1 = y_work[k0], y_work[k1]
    # between two working columns with a line: linear; next to a gap: the nearer one's row
    y = np.where(np.isfinite(y0) & np.isfinite(y1), y0 + t * (y1 - y0), np.where(t < 0.5, y0, y1))
    return y * (height_px / work_rows)
