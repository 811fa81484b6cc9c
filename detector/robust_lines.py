"""The line search of ``line-robust`` (:func:`detector.robust.search_line`), its fast parts.

* :func:`exhaustive_lines` / :func:`exhaustive_energies`: every line whose end rows lie
  on the coarse grid, scored on a table of column blocks. The gathers depend on the
  frame's size only and are built once per size. When the table's values make every
  sum of ``B`` of them exact in float64 (:func:`sums_are_exact`; true with a wide margin
  on all frames seen), the order of the additions cannot change a sum, and the
  energies come from one ``cv2.remap`` gather and one ``cv2.reduce`` (2x faster than
  numpy's take and sum); otherwise numpy's take and sum, as before.
* :func:`pick_lines`: the separated lowest-energy lines, greedily, without a sort.
* :func:`compass_search`: :func:`detector.global_line.pattern_search` on a memoised
  energy, with the grid and the memo in Python floats.
"""

from __future__ import annotations

import functools
import math

import cv2
import numpy as np

#: Lines per pass of the exhaustive stage (keeps its temporaries near 128 KiB).
_LINES_PER_PASS = 512


def _block_centres(first: np.ndarray, width: int) -> np.ndarray:
    """Centres of the column blocks starting at ``first``, as a share of ``width``, float32."""
    return ((0.5 * (first + np.append(first[1:], width))) / width).astype(np.float32)


def _block_index(yl: np.ndarray, yr: np.ndarray, t_b: np.ndarray, h: int) -> np.ndarray:
    """Flat indices ``(L, B)`` into an ``(H + 1, B)`` block table: each line's nearest row.

    Parameters
    ----------
    yl, yr : (L,) ndarray of float
        Lines through ``(0, yl)`` and ``(W, yr)``.
    t_b : (B,) ndarray of float32
        Block centres as a share of the width (:func:`_block_centres`).
    h : int
        Image height: rows are clipped to ``[0, H]``.
    """
    nb = t_b.size
    yl32 = np.asarray(yl, dtype=np.float32)[:, None]
    rows = yl32 + (np.asarray(yr, dtype=np.float32)[:, None] - yl32) * t_b
    rows += 0.5  # floor(y + 1/2) = nearest row boundary (y >= 0 after the clip)
    np.maximum(rows, 0.0, out=rows)  # np.clip's values, without its per-call overhead
    np.minimum(rows, h + 0.25, out=rows)
    idx = rows.astype(np.int32)
    idx *= nb
    idx += np.arange(nb, dtype=np.int32)
    return idx


def end_rows(h: int, coarse_step: float) -> np.ndarray:
    """The grid of line end rows: ``0, coarse_step, ...`` and ``h``, sorted, each once.

    ``np.unique``'s values, without its first call's import of ``numpy.ma`` (~20 ms of
    a command's start-up).
    """
    grid = np.sort(np.append(np.arange(0.0, h, coarse_step), float(h)))
    return grid[np.append(True, grid[1:] != grid[:-1])]


@functools.lru_cache(maxsize=2)
def exhaustive_lines(h: int, w: int, block: int, coarse_step: float):
    """The exhaustive stage's lines and gathers for an ``H x W`` frame: ``(yl, yr, idx)``.

    Every line whose end rows lie on the ``coarse_step`` grid (``(L,)`` each) and its
    flat indices ``(L, B)`` into the table of blocks of ``2 block`` columns. They depend
    on the frame's size and two parameters only, so they are built once per size
    (read-only arrays, shared by all frames and threads; 0.9 MB at 704x288, 10 MB at
    1280x720).
    """
    wide = np.arange(0, w, block)[::2]
    ends = end_rows(h, coarse_step)
    yl, yr = (g.ravel() for g in np.meshgrid(ends, ends, indexing="ij"))
    t_b = _block_centres(wide, w)
    idx = np.concatenate(
        [
            _block_index(yl[i : i + _LINES_PER_PASS], yr[i : i + _LINES_PER_PASS], t_b, h)
            for i in range(0, yl.size, _LINES_PER_PASS)
        ]
    )
    for a in (yl, yr, idx):
        a.flags.writeable = False
    return yl, yr, idx


@functools.lru_cache(maxsize=2)
def _exhaustive_map(h: int, w: int, block: int, coarse_step: float) -> np.ndarray:
    """The gathers of :func:`exhaustive_lines` as a ``cv2.remap`` map: ``(L, B, 2)`` int16.

    Entry ``[l, b]`` is ``(b, row)``: line ``l``'s row in block ``b`` (5 MB at 1280x720).
    """
    idx = exhaustive_lines(h, w, block, coarse_step)[2]
    nb = idx.shape[1]
    xy = np.empty(idx.shape + (2,), dtype=np.int16)
    np.remainder(idx, nb, out=xy[..., 0], casting="unsafe")
    np.floor_divide(idx, nb, out=xy[..., 1], casting="unsafe")
    xy.flags.writeable = False
    return xy


def sums_are_exact(table: np.ndarray, n_terms: int) -> bool:
    """Whether every sum of ``n_terms`` entries of the float32 ``table`` is exact in float64.

    With ``m`` the smallest nonzero magnitude, ``2^(E-1) <= m < 2^E``, every float32 entry
    is an integer multiple of ``2^(E-24)`` (the unit in the last place of ``m``, or of the
    subnormals); if ``n_terms`` times the largest magnitude is below ``2^(E+29)``, every
    partial sum is such a multiple below ``2^53`` of them, so float64 holds it exactly
    and any order of the additions gives the same (exact) sum. False with a NaN or inf.
    """
    mag = np.abs(table)
    top = float(mag.max()) if mag.size else 0.0
    if top == 0.0:
        return True
    smallest = float(mag[mag > 0].min())
    return n_terms * top < math.ldexp(1.0, math.frexp(smallest)[1] + 29)


def exhaustive_energies(table: np.ndarray, h: int, w: int, block: int, coarse_step: float):
    """Minus the summed ``table`` entries (float64) of every line of :func:`exhaustive_lines`.

    ``table`` ``(H + 1, B)`` float32 holds the blocks of ``2 block`` columns. The sums are
    those of ``np.take(...).sum(axis=1, dtype=np.float64)``, bit for bit: computed by that
    when :func:`sums_are_exact` does not hold, else in another order (exact either way).
    """
    yl, yr, idx = exhaustive_lines(h, w, block, coarse_step)
    if not sums_are_exact(table, idx.shape[1]):
        flat = table.ravel()
        return np.concatenate(
            [
                -np.take(flat, idx[i : i + _LINES_PER_PASS]).sum(axis=1, dtype=np.float64)
                for i in range(0, yl.size, _LINES_PER_PASS)
            ]
        )
    return _gathered_sums(table, _exhaustive_map(h, w, block, coarse_step))


def _gathered_sums(table: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """Minus ``sum_b table[row, b]`` per line of the map ``xy`` ``(L, B, 2)``: float64 ``(L,)``.

    Sums in OpenCV's order: the same values as numpy's only where they are exact.
    """
    table = np.ascontiguousarray(table, dtype=np.float32)
    out = np.empty((xy.shape[0], 1), dtype=np.float64)
    for i in range(0, xy.shape[0], _GATHER_LINES):
        part = cv2.remap(table, xy[i : i + _GATHER_LINES], None, cv2.INTER_NEAREST)
        cv2.reduce(part, 1, cv2.REDUCE_SUM, dst=out[i : i + _GATHER_LINES], dtype=cv2.CV_64F)
    return np.negative(out[:, 0], out=out[:, 0])


#: Lines per ``cv2.remap`` of :func:`exhaustive_energies`.
_GATHER_LINES = 2048


def pick_lines(
    yl: np.ndarray, yr: np.ndarray, energy: np.ndarray, k: int, min_gap: float
) -> list[tuple[float, float]]:
    """:func:`~detector.global_line.pick_candidates` without sorting every line.

    The ``k`` lowest-energy lines whose end rows differ by more than ``min_gap`` px,
    chosen greedily: the first minimum (a stable sort's first element) among the lines
    not yet excluded, then everything within ``min_gap`` of it is excluded. Same
    choices, same order.
    """
    left = np.ones(energy.shape, dtype=bool)
    chosen: list[tuple[float, float]] = []
    while len(chosen) < k and left.any():
        i = int(np.argmin(np.where(left, energy, np.inf)))
        if not left[i]:  # only +inf energies remain: take the first line left
            i = int(np.argmax(left))
        chosen.append((float(yl[i]), float(yr[i])))
        left &= np.maximum(np.abs(yl - yl[i]), np.abs(yr - yr[i])) > min_gap
    return chosen


@functools.lru_cache(maxsize=2)
def _exhaustive_cells(h: int, w: int, block: int, coarse_step: float):
    """Cells of 3 x 3 neighbouring lines of :func:`exhaustive_lines`: ``(cell, reps)``.

    ``cell`` ``(L,)``: each line's cell; ``reps`` ``(C,)``: the line at each cell's centre
    (or the nearest one inside at the last, narrower cells), within one grid step
    (``<= coarse_step`` px) of every line of the cell at both ends.
    """
    n = end_rows(h, coarse_step).size
    i = np.arange(n) // 3  # cell of each end-row index
    nc = int(i[-1]) + 1
    cell = (i[:, None] * nc + i[None, :]).ravel()  # lines are (left index) * n + right index
    centre = np.minimum(3 * np.arange(nc) + 1, n - 1)
    reps = (centre[:, None] * n + centre[None, :]).ravel()
    for a in (cell, reps):
        a.flags.writeable = False
    return cell, reps


def exhaustive_picks(
    table: np.ndarray, h: int, w: int, block: int, coarse_step: float, k: int, min_gap: float
) -> list[tuple[float, float]]:
    """``pick_lines(yl, yr, exhaustive_energies(table, ...), k, min_gap)``, most lines skipped.

    Every line of a cell (:func:`_exhaustive_cells`) lies within ``coarse_step`` px of
    the cell's centre line at both ends, so in every block within ``ceil(coarse_step) + 1``
    rows of it (the rounding to the nearest row included): the centre line's sum of the
    block maxima over that reach bounds the cell's energies from below. With exact sums
    (:func:`sums_are_exact`; the maxima are entries of ``table``) the bounds are exact,
    and a line of a cell whose bound exceeds the lowest energy known among the lines
    left cannot be the greedy choice (nor tie with it): only the cells whose bound does
    not are evaluated, until none is left. Same choices, same order.
    """
    yl, yr, idx = exhaustive_lines(h, w, block, coarse_step)
    if not sums_are_exact(table, idx.shape[1]):
        return pick_lines(yl, yr, exhaustive_energies(table, h, w, block, coarse_step), k, min_gap)
    xy = _exhaustive_map(h, w, block, coarse_step)
    cell, reps = _exhaustive_cells(h, w, block, coarse_step)
    # |row difference| <= floor(coarse_step + float32 error) + 1 (the nearest row) <= this
    reach = 2 * (math.ceil(coarse_step) + 1) + 1
    bound = _gathered_sums(_row_maxima(table, reach), xy[reps])
    energy = np.full(yl.size, np.inf)
    opened = np.zeros(reps.size, dtype=bool)
    known = np.zeros(yl.size, dtype=bool)  # lines left whose energy is computed
    left = np.ones(yl.size, dtype=bool)
    chosen: list[tuple[float, float]] = []
    while len(chosen) < k and left.any():
        while True:
            if known.any():
                new = ~opened & (bound <= energy[known].min())
            else:  # nothing known yet: the most promising cell first
                new = np.zeros_like(opened)
                if not opened.all():
                    new[np.argmin(np.where(opened, np.inf, bound))] = True
            if not new.any():
                break
            opened |= new
            lines = np.flatnonzero(new[cell])
            energy[lines] = _gathered_sums(table, xy[lines])
            known[lines] = left[lines]
        i = int(np.argmin(np.where(known, energy, np.inf)))
        if not known[i]:  # only +inf energies (not with exact sums): the plain way
            energies = exhaustive_energies(table, h, w, block, coarse_step)
            return pick_lines(yl, yr, energies, k, min_gap)
        chosen.append((float(yl[i]), float(yr[i])))
        keep = np.maximum(np.abs(yl - yl[i]), np.abs(yr - yr[i])) > min_gap
        left &= keep
        known &= keep
    return chosen


def _row_maxima(table: np.ndarray, reach: int) -> np.ndarray:
    """Maximum over the ``reach`` rows centred on each row (odd), clipped at the ends."""
    return cv2.dilate(table, np.ones((reach, 1), dtype=np.uint8), borderType=cv2.BORDER_REPLICATE)


#: The 3 x 3 grid of :func:`detector.global_line.pattern_search`, in its order.
_GRID = [(u, v) for u in (-1.0, 0.0, 1.0) for v in (-1.0, 0.0, 1.0)]


def _evaluate(energy_fn, memo: dict, lines: list[tuple[float, float]]) -> None:
    """Energies of ``lines`` (one call, in their order) into ``memo``."""
    yl = np.array([q[0] for q in lines])
    yr = np.array([q[1] for q in lines])
    memo.update(zip(lines, energy_fn(yl, yr).tolist(), strict=True))


def _first_minimum(e: list[float]) -> int:
    """``np.argmin(e)``: the first minimum (the first NaN if any)."""
    i = e.index(min(e))
    if any(v != v for v in e):  # NaN: min() is unordered there, argmin takes the first NaN
        i = int(np.argmin(e))
    return i


def compass_search(
    energy_fn, memo: dict, yl: float, yr: float, step: float, stop: float
) -> tuple[float, float, float]:
    """:func:`~detector.global_line.pattern_search` on a memoised energy: ``(yl, yr, E)``.

    The same moves as ``pattern_search(memoised(energy_fn), ...)`` (the same grid points
    in the same order, the lines not yet in ``memo`` evaluated together in grid order,
    the first minimum taken), with the grid and the memo kept in Python floats.

    Parameters
    ----------
    energy_fn : callable
        ``(y_left (L,), y_right (L,)) -> (L,)`` energies; a line's energy must not depend
        on the batch it is evaluated in.
    memo : dict
        ``(y_left, y_right) -> energy``, shared by the searches on one energy.
    yl, yr, step, stop : float
        Start line, initial and final grid spacing.
    """
    while True:  # terminates: every pass either moves strictly downhill or halves step
        pts = [(yl + step * u, yr + step * v) for u, v in _GRID]
        todo = [q for q in pts if q not in memo]
        if todo:
            _evaluate(energy_fn, memo, todo)
        e = [memo[q] for q in pts]
        i = _first_minimum(e)
        if e[i] < e[4]:
            yl, yr = yl + step * _GRID[i][0], yr + step * _GRID[i][1]
            continue
        if step <= stop:
            return yl, yr, float(e[4])
        step *= 0.5


def compass_searches(
    energy_fn, memo: dict, starts: list[tuple[float, float]], step: float, stop: float
) -> list[tuple[float, float, float]]:
    """:func:`compass_search` from each of ``starts``, side by side: ``[(yl, yr, E), ...]``.

    Each search makes the same moves as on its own (a search's moves depend only on the
    energies of its grids, and a line's energy not on its batch), but the lines that
    the searches still running lack are evaluated in one call per round.
    """
    state = [[float(yl), float(yr), step] for yl, yr in starts]
    out: list = [None] * len(starts)
    running = list(range(len(starts)))
    while running:
        grids, todo = {}, {}
        for s in running:
            yl, yr, st = state[s]
            grids[s] = pts = [(yl + st * u, yr + st * v) for u, v in _GRID]
            todo.update((q, None) for q in pts if q not in memo)  # ordered, no repeats
        if todo:
            _evaluate(energy_fn, memo, list(todo))
        still = []
        for s in running:
            e = [memo[q] for q in grids[s]]
            i = _first_minimum(e)
            yl, yr, st = state[s]
            if e[i] < e[4]:
                state[s][:2] = yl + st * _GRID[i][0], yr + st * _GRID[i][1]
            elif st <= stop:
                out[s] = (yl, yr, float(e[4]))
                continue
            else:
                state[s][2] = st * 0.5
            still.append(s)
        running = still
    return out
