"""``line-global``: the paper's line energy (eq. 9) minimised over *all* lines.

The gradient flow of eq. (11) only finds the minimum of the basin that ``L0`` lies in.
Because eq. (9) of any line costs ``O(W)`` from per-column prefix sums (see
:mod:`detector.energy`), the whole space of lines can be searched instead:

1. *Coarse, exhaustive*: every line whose rows at ``x = 0`` and ``x = W`` lie on a grid of
   ``coarse_rows + 1`` values spanning ``[0, H]``, scored on column blocks (prefix sums
   summed over ``~W / coarse_blocks`` adjacent columns, the line's row taken at the block
   centre and rounded to a row boundary).
2. *Candidates*: the ``n_candidates`` best coarse lines that are more than two grid
   steps apart (a simple non-maximum suppression), so a second basin is not lost to
   the block approximation.
3. *Fine*: a compass search: a 3 x 3 grid of end-row offsets moves to its best
   neighbour, or halves its spacing when the centre is best. Every candidate is
   refined to 1 px on the block sums; the best one then on the exact energy at full
   column resolution, down to ``fine_step``.
4. *Sub-pixel polish*: a quadratic fitted to the last 3 x 3 grid gives the minimum
   (accepted only where its energy is lower; repeated on a 4x smaller grid).

Lines are parametrised by their end rows, so the search treats tilt and height alike,
in pixels. The preprocessing and the shadow verification are those of ``wei2018``
(``line-global-strict``: those of ``wei2018-strict``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .base import Outcome, register
from .energy import (
    ColumnSums,
    RowSums,
    boundary_energy,
    energy_from_sums,
    line_rows,
    lines_energy,
    row_sums,
)
from .pipeline import PipelineParams, conclude, prepare


@dataclass(frozen=True)
class LineGlobalParams(PipelineParams):
    """Parameters of ``line-global`` (preprocessing and verification as ``wei2018``).

    Parameters
    ----------
    coarse_rows : int
        The exhaustive stage's end-row grid has ``coarse_rows + 1`` values over
        ``[0, H]``: 36 gives an 8-px spacing on a 288-row frame (1369 lines).
    coarse_blocks : int
        Column blocks of the exhaustive stage (48: ~15 columns each on 704 px).
    n_candidates : int
        Coarse basins refined at full resolution. 3.
    fine_step : float
        Final spacing of the compass search, px. 1/16.
    polish : bool
        Finish with the quadratic sub-pixel step.
    """

    coarse_rows: int = 36
    coarse_blocks: int = 48
    n_candidates: int = 3
    fine_step: float = 1.0 / 16.0
    polish: bool = True

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.coarse_rows < 2 or self.coarse_blocks < 1 or self.n_candidates < 1:
            raise ValueError("coarse_rows >= 2, coarse_blocks >= 1, n_candidates >= 1 required")
        if not self.fine_step > 0:
            raise ValueError(f"fine_step must be > 0, got {self.fine_step}")


def block_energies(
    cs: ColumnSums, rs: RowSums, y_left: np.ndarray, y_right: np.ndarray
) -> np.ndarray:
    """Approximate eq. (9) of lines, each block's row taken at its centre and rounded.

    Parameters
    ----------
    cs : ColumnSums
    rs : RowSums
        Integer-row integrals pooled over column blocks.
    y_left, y_right : (L,) ndarray of float
        Rows of the lines at ``x = 0`` and ``x = W``.

    Returns
    -------
    (L,) ndarray of float64
    """
    h, w = cs.shape
    nb = rs.centres.size
    yl, yr = np.asarray(y_left, dtype=np.float64), np.asarray(y_right, dtype=np.float64)
    rows = np.rint(yl[:, None] + (yr - yl)[:, None] * (rs.centres / w)[None, :])
    idx = np.clip(rows, 0, h).astype(np.intp) * nb + np.arange(nb)
    a_u = rs.a.ravel()[idx].sum(axis=1)
    n_u = rs.n.ravel()[idx].sum(axis=1)
    return energy_from_sums(cs, a_u, n_u)[0]


def pick_candidates(
    yl: np.ndarray, yr: np.ndarray, energy: np.ndarray, k: int, min_gap: float
) -> list[tuple[float, float]]:
    """The ``k`` lowest-energy lines whose end rows differ by more than ``min_gap`` px."""
    chosen: list[tuple[float, float]] = []
    for i in np.argsort(energy, kind="stable"):
        if all(max(abs(yl[i] - a), abs(yr[i] - b)) > min_gap for a, b in chosen):
            chosen.append((float(yl[i]), float(yr[i])))
            if len(chosen) == k:
                break
    return chosen


EnergyFn = Callable[[np.ndarray, np.ndarray], np.ndarray]
_OFFS = np.array([(u, v) for u in (-1, 0, 1) for v in (-1, 0, 1)], dtype=np.float64)
_CENTRE = 4
# least-squares fit of c0 + c1 u + c2 v + c3 u^2 + c4 u v + c5 v^2 on the 3 x 3 grid
_QUAD_PINV = np.linalg.pinv(
    np.column_stack(
        [np.ones(9), _OFFS[:, 0], _OFFS[:, 1], _OFFS[:, 0] ** 2, _OFFS[:, 0] * _OFFS[:, 1]]
        + [_OFFS[:, 1] ** 2]
    )
)


def _grid(energy_fn: EnergyFn, yl: float, yr: float, step: float) -> np.ndarray:
    """Energies of the 3 x 3 end-row grid around ``(yl, yr)``, in ``_OFFS`` order."""
    return energy_fn(yl + step * _OFFS[:, 0], yr + step * _OFFS[:, 1])


def pattern_search(
    energy_fn: EnergyFn, yl: float, yr: float, step: float, stop: float
) -> tuple[float, float, float, float, np.ndarray]:
    """Compass search on the end rows: move to the best neighbour, halve at the centre.

    Parameters
    ----------
    energy_fn : callable
        ``(y_left (L,), y_right (L,)) -> (L,)`` energies.
    yl, yr : float
        Start line.
    step, stop : float
        Initial and final grid spacing, px.

    Returns
    -------
    y_left, y_right, energy, step : float
        Best line, its energy and the final grid spacing (``<= stop``).
    grid : (9,) ndarray
        Energies of the last 3 x 3 grid, centred on the best line.
    """
    while True:  # terminates: every pass either moves strictly downhill or halves step
        e = _grid(energy_fn, yl, yr, step)
        i = int(np.argmin(e))
        if e[i] < e[_CENTRE]:
            yl, yr = yl + step * _OFFS[i, 0], yr + step * _OFFS[i, 1]
            continue
        if step <= stop:
            return yl, yr, float(e[_CENTRE]), step, e
        step *= 0.5


def quadratic_polish(
    energy_fn: EnergyFn, yl: float, yr: float, energy: float, step: float, grid: np.ndarray
) -> tuple[float, float, float]:
    """Jump to the minimum of a quadratic fitted to the 3 x 3 grid, while that lowers ``E``."""
    for _ in range(3):
        c = _QUAD_PINV @ grid
        hess = np.array([[2.0 * c[3], c[4]], [c[4], 2.0 * c[5]]])
        if hess[0, 0] <= 0 or np.linalg.det(hess) <= 0:
            break  # not locally convex at this scale
        du, dv = np.linalg.solve(hess, -c[1:3])
        if max(abs(du), abs(dv)) > 1.5:
            break
        cand = float(energy_fn(np.array([yl + step * du]), np.array([yr + step * dv]))[0])
        if not cand < energy:
            break
        yl, yr, energy = yl + step * du, yr + step * dv, cand
        step *= 0.25
        grid = _grid(energy_fn, yl, yr, step)
    return yl, yr, energy


def global_line(cs: ColumnSums, p: LineGlobalParams) -> tuple[float, float, float]:
    """Global minimum of eq. (9) over lines: ``(a, b, E)`` for ``y = a x + b``.

    Parameters
    ----------
    cs : ColumnSums
        Prefix sums of the segmented image.
    p : LineGlobalParams

    Returns
    -------
    a, b, E : float
    """
    h, w = cs.shape
    n_blocks = max(1, min(p.coarse_blocks, w))
    rs = row_sums(cs, np.linspace(0, w, n_blocks + 1).astype(np.intp)[:-1])

    def coarse(yl: np.ndarray, yr: np.ndarray) -> np.ndarray:
        return block_energies(cs, rs, yl, yr)

    def exact(yl: np.ndarray, yr: np.ndarray) -> np.ndarray:
        return lines_energy(cs, yl, yr)

    ends = np.linspace(0.0, float(h), p.coarse_rows + 1)
    gap = float(ends[1] - ends[0])
    yl, yr = (g.ravel() for g in np.meshgrid(ends, ends, indexing="ij"))
    e = coarse(yl, yr)
    # each candidate basin refined to 1 px on the block sums, the best one exactly
    best = (0.0, 0.0, float("inf"))
    for cl, cr in pick_candidates(yl, yr, e, p.n_candidates, 2.0 * gap):
        res = pattern_search(coarse, cl, cr, 0.5 * gap, 1.0)[:3]
        if res[2] < best[2]:
            best = res
    left, right, energy, step, grid = pattern_search(exact, best[0], best[1], 1.0, p.fine_step)
    if p.polish:
        left, right, energy = quadratic_polish(exact, left, right, energy, step, grid)
    return (right - left) / w, left, energy


def _line_global(image: np.ndarray, p: LineGlobalParams) -> Outcome:
    seg, model, early = prepare(image, p)
    if early is not None:
        return early
    w = seg.domain.shape[1]
    a, b, energy = global_line(seg.sums, p)
    y = line_rows(a, b, w)
    _, c_u, c_d = boundary_energy(seg.sums, y)
    model.update(kind="line", a=a, b=b, c_u=c_u, c_d=c_d, energy=energy)
    return conclude(image, seg, y, p, model)


_SUMMARY = (
    "the paper's line energy (eq. 9) minimised over all lines "
    "(prefix sums, exhaustive coarse search, compass refinement, sub-pixel polish)"
)
register("line-global", LineGlobalParams, _SUMMARY)(_line_global)
register(
    "line-global-strict",
    LineGlobalParams,
    f"{_SUMMARY}; strict reading: eq. (6) vetoes the final line",
    verify="final",
)(_line_global)
