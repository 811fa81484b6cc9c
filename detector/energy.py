"""The two-region energy of Wei & He 2018, eqs. (7)-(9) and (12)-(13), on prefix sums.

Discretisation
--------------
Eq. (7) integrates a continuous image ``I_s(x, y)``; eq. (11) samples it on the line,
``I_s(x, a x + b)``. Both are made concrete with one reconstruction of the sampled image:
down each column, ``I_s`` is the *linear interpolation* between pixel centres (rows
``i + 0.5``), held constant over the outer half pixels; across a column it is constant
(the line is taken at the column centre ``x = j + 0.5``). With this choice eq. (11) is
the exact gradient of eq. (9), so the flow, the global search and the curve all
minimise literally the same function. The minimiser of an area-sampled step edge
(its boundary pixel a mix of the two sides) lies where the interpolated profile
crosses ``(c_u + c_d) / 2``, within about 0.09 px of the true edge (``3/2 - sqrt(2)``
for large regions); a piecewise-constant image would put it on a row boundary, up to
0.5 px off.

The integrals of eq. (9) run over the segmented domain ``Omega`` (background pixels
are *excluded*, not given a value). ``Omega`` enters as a binary weight ``M``
interpolated like the image: the energy is ``int m(t) (J(t)/m(t) - c)^2`` with
``J = interp(I M)``, ``m = interp(M)``. Writing ``A_u = int_above J``, ``N_u = int_above m``
(and ``A_d, N_d`` below),

    E = Q - A_u^2 / N_u - A_d^2 / N_d,   c_u = A_u / N_u,  c_d = A_d / N_d   (eqs. 9, 12-13)

where ``Q = int_Omega J^2 / m`` does not depend on the boundary. ``A`` and ``N`` at any
continuous row follow from per-column prefix sums plus the partial interpolation
segment (a quadratic in the fractional position), so a line costs ``O(W)``: six
gathers per column. ``c_u`` is the mean of ``R_u`` (above the line, image y smaller:
the lit bank) and ``c_d`` of ``R_d`` (below: the cast shadow); eq. (9) is symmetric, so
the paper's ``c_1, c_2`` labelling does not change ``E``. An empty region contributes
0 and its "mean" is reported as the other region's mean.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from .base import check_plane


@dataclass(frozen=True)
class ColumnSums:
    """Per-column prefix sums of the segmented image and its padded samples.

    Padded arrays have one extra row above and below (copies of the first and last
    row), so padded row ``r`` has its centre at ``y = r - 0.5``; the reconstruction is
    linear on ``[s - 0.5, s + 0.5]`` between padded rows ``s`` and ``s + 1``. With
    ``P_s = sum_{i < s} J_i`` and ``u = y + 0.5 - s`` in ``[0, 1)``, the integral above ``y`` is::

        A(y) = P_s + (u - 1/2) J'_s + (u^2 / 2) (J'_{s+1} - J'_s)

    Attributes
    ----------
    pj, pm : (H + 1, W) ndarray of float64
        Column prefix sums of ``J = I M`` and of ``M`` (``pj[0] = 0``).
    jp, mp : (H + 2, W) ndarray of float32
        Padded ``J`` and ``M`` (exact: ``J`` is the float32 intensity, ``M`` is 0 or 1).
    total_a, total_n, total_q : float
        ``int J``, ``int m`` and ``Q = int J^2 / m`` over the whole image.
    """

    pj: np.ndarray
    pm: np.ndarray
    jp: np.ndarray
    mp: np.ndarray
    total_a: float
    total_n: float
    total_q: float

    @property
    def shape(self) -> tuple[int, int]:
        """``(H, W)`` of the image."""
        return self.pj.shape[0] - 1, self.pj.shape[1]


def _column_prefix(a: np.ndarray) -> np.ndarray:
    """``(H + 1, W)`` float64 prefix sums down the columns (via OpenCV's integral image)."""
    return np.diff(cv2.integral(a, sdepth=cv2.CV_64F), axis=1)


def _sumsq(x: np.ndarray) -> float:
    """``sum(x ** 2)`` accumulated in float64 (einsum, not BLAS: see column_sums)."""
    return float(np.einsum("i,i->", x, x, dtype=np.float64))


def column_sums(intensity: np.ndarray, domain: np.ndarray | None = None) -> ColumnSums:
    """Prefix sums of ``intensity`` restricted to ``domain``, down each column.

    Parameters
    ----------
    intensity : (H, W) ndarray of float
        ``I_s`` (e.g. luma on 0..255).
    domain : (H, W) ndarray of bool, optional
        Segmented domain ``Omega`` (binary); all pixels when omitted.

    Returns
    -------
    ColumnSums
    """
    check_plane(intensity, "intensity")
    if domain is None:
        domain = np.ones(intensity.shape, dtype=bool)
    m = np.asarray(domain, dtype=bool).astype(np.float32)
    j = np.asarray(intensity, dtype=np.float32) * m
    jp = np.concatenate((j[:1], j, j[-1:]), axis=0)
    mp = np.concatenate((m[:1], m, m[-1:]), axis=0)
    pj, pm = _column_prefix(j), _column_prefix(m)
    # Q = int J^2 / m. Per interpolation segment between rows i and i + 1 (binary M):
    # both inside, (J0^2 + J0 J1 + J1^2) / 3 = (J0^2 + J1^2) / 2 - (J1 - J0)^2 / 6; one
    # inside, J^2 / 2 of that one; with the two constant half-pixel ends this sums to
    # sum J^2 - sum_{both inside} (J1 - J0)^2 / 6.
    # (einsum, not a BLAS dot: a threaded BLAS can stall next to OpenCV's thread pool)
    diff = ((j[1:] - j[:-1]) * (m[1:] * m[:-1])).ravel()
    q = _sumsq(j.ravel()) - _sumsq(diff) / 6.0
    return ColumnSums(pj, pm, jp, mp, float(pj[-1].sum()), float(pm[-1].sum()), q)


def line_rows(a: float, b: float, width: int) -> np.ndarray:
    """``(W,)`` rows ``a * x + b`` of a line at the column centres ``x = j + 0.5``."""
    return a * (np.arange(width, dtype=np.float64) + 0.5) + b


def _locate(cs: ColumnSums, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Flat index of the segment holding each ``y`` (clipped to ``[0, H]``) and the local ``u``."""
    h, w = cs.shape
    pos = np.clip(y, 0.0, float(h)) + 0.5
    s = np.minimum(pos.astype(np.intp), h)  # pos > 0, so astype floors
    return s * w + np.arange(w), pos - s


def _integrals(cs: ColumnSums, idx: np.ndarray, u: np.ndarray):
    """Per-column ``A``, ``N`` above the located boundary and ``J``, ``m`` on it."""
    w = cs.shape[1]
    jp, mp = cs.jp.ravel(), cs.mp.ravel()
    j0, m0 = jp[idx], mp[idx]
    dj, dm = jp[idx + w] - j0, mp[idx + w] - m0
    v = u - 0.5
    half_u2 = 0.5 * u * u
    a = cs.pj.ravel()[idx] + v * j0 + half_u2 * dj
    n = cs.pm.ravel()[idx] + v * m0 + half_u2 * dm
    return a, n, j0 + u * dj, m0 + u * dm


def column_integrals(cs: ColumnSums, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per-column ``A = int_above J`` and ``N = int_above m`` for boundaries ``y``.

    Parameters
    ----------
    cs : ColumnSums
    y : (..., W) ndarray of float
        Boundary rows per column, any leading shape (e.g. one row per candidate line);
        clipped to ``[0, H]``.

    Returns
    -------
    A, N : (..., W) ndarray of float64
    """
    a, n, _, _ = _integrals(cs, *_locate(cs, y))
    return a, n


def above_sums(cs: ColumnSums, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``A_u`` and ``N_u``: :func:`column_integrals` summed over the columns, shape ``(...)``."""
    a, n = column_integrals(cs, y)
    return a.sum(axis=-1), n.sum(axis=-1)


def energy_from_sums(
    cs: ColumnSums, a_u: np.ndarray, n_u: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eq. (9) with eqs. (12)-(13) from the integrals above a boundary.

    Parameters
    ----------
    cs : ColumnSums
    a_u, n_u : ndarray of float
        Output of :func:`above_sums` (any shape).

    Returns
    -------
    E, c_u, c_d : ndarray of float64
        Energy (>= 0) and the two region means, shaped like ``a_u``.
    """
    a_u = np.asarray(a_u, dtype=np.float64)
    n_u = np.asarray(n_u, dtype=np.float64)
    a_d = cs.total_a - a_u
    n_d = cs.total_n - n_u
    tiny = 1e-9
    mean_all = cs.total_a / cs.total_n if cs.total_n > 0 else 0.0
    c_u = np.divide(a_u, n_u, out=np.full(a_u.shape, mean_all), where=n_u > tiny)
    c_d = np.divide(a_d, n_d, out=np.full(a_u.shape, mean_all), where=n_d > tiny)
    explained = np.where(n_u > tiny, a_u * c_u, 0.0) + np.where(n_d > tiny, a_d * c_d, 0.0)
    return np.maximum(cs.total_q - explained, 0.0), c_u, c_d


def boundary_energy(cs: ColumnSums, y: np.ndarray) -> tuple[float, float, float]:
    """``(E, c_u, c_d)`` of eq. (9) for one per-column boundary ``y`` of shape ``(W,)``."""
    e, cu, cd = energy_from_sums(cs, *above_sums(cs, y))
    return float(e), float(cu), float(cd)


def line_energy(cs: ColumnSums, a: float, b: float) -> tuple[float, float, float]:
    """``(E, c_u, c_d)`` of eq. (9) for the line ``y = a x + b``."""
    return boundary_energy(cs, line_rows(a, b, cs.shape[1]))


def lines_energy(
    cs: ColumnSums, y_left: np.ndarray, y_right: np.ndarray, chunk: int = 2048
) -> np.ndarray:
    """Energies of many lines given by their rows at ``x = 0`` and ``x = W``.

    Parameters
    ----------
    cs : ColumnSums
    y_left, y_right : (L,) ndarray of float
        Line ``y = y_left + (y_right - y_left) x / W``.
    chunk : int
        Lines evaluated per batch (bounds memory at ``chunk * W`` floats).

    Returns
    -------
    (L,) ndarray of float64
    """
    w = cs.shape[1]
    t = (np.arange(w, dtype=np.float64) + 0.5) / w
    y_left = np.asarray(y_left, dtype=np.float64).ravel()
    y_right = np.asarray(y_right, dtype=np.float64).ravel()
    out = np.empty(y_left.size)
    for s in range(0, y_left.size, chunk):
        yl, yr = y_left[s : s + chunk, None], y_right[s : s + chunk, None]
        out[s : s + chunk] = energy_from_sums(cs, *above_sums(cs, yl + (yr - yl) * t))[0]
    return out


def sample_on_boundary(cs: ColumnSums, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eq. (11)'s ``I_s(x, a x + b)`` and the domain weight on a boundary.

    Parameters
    ----------
    cs : ColumnSums
    y : (W,) ndarray of float
        Boundary rows (clipped to ``[0, H]``).

    Returns
    -------
    I_line : (W,) ndarray of float64
        ``J / m`` of the reconstruction on the boundary (0 where ``m = 0``).
    m_line : (W,) ndarray of float64
        Domain weight ``m`` in ``[0, 1]`` on the boundary.
    """
    return evaluate(cs, y)[3:]


def evaluate(cs: ColumnSums, y: np.ndarray) -> tuple[float, float, float, np.ndarray, np.ndarray]:
    """Energy and samples of one boundary in a single pass (what the flow needs per step).

    Parameters
    ----------
    cs : ColumnSums
    y : (W,) ndarray of float

    Returns
    -------
    E, c_u, c_d : float
        Eq. (9) and eqs. (12)-(13).
    I_line, m_line : (W,) ndarray of float64
        As :func:`sample_on_boundary`.
    """
    a, n, j, m = _integrals(cs, *_locate(cs, y))
    e, cu, cd = energy_from_sums(cs, a.sum(), n.sum())
    i_line = np.divide(j, m, out=np.zeros(j.shape), where=m > 1e-6)
    return float(e), float(cu), float(cd), i_line, m


@dataclass(frozen=True)
class RowSums:
    """``A`` and ``N`` at every integer row boundary, summed over blocks of columns.

    At ``y = k`` the local position is ``u = 1/2``, so ``A_j(k) = P_k + (J'_(k+1) - J'_k) / 8``.

    Attributes
    ----------
    a, n : (H + 1, B) ndarray of float64
        Per block, ``sum over its columns of A_j(k)`` and of ``N_j(k)``.
    centres : (B,) ndarray of float64
        Block centres, continuous x.
    """

    a: np.ndarray
    n: np.ndarray
    centres: np.ndarray


def row_sums(cs: ColumnSums, starts: np.ndarray) -> RowSums:
    """Pool the integer-row integrals over column blocks beginning at ``starts`` (ascending)."""
    w = cs.shape[1]
    starts = np.asarray(starts, dtype=np.intp)
    stops = np.append(starts[1:], w)
    pj, jp, pm, mp = (np.add.reduceat(arr, starts, axis=1) for arr in (cs.pj, cs.jp, cs.pm, cs.mp))
    a = pj + 0.125 * (jp[1:] - jp[:-1])
    n = pm + 0.125 * (mp[1:] - mp[:-1])
    return RowSums(a, n, 0.5 * (starts + stops))


def step_costs(rs: RowSums, c_u: float, c_d: float) -> np.ndarray:
    """Cost of every integer boundary row in every block, for fixed region means.

    ``C[k, b] = sum_{j in b} int_0^k m ((J/m - c_u)^2 - (J/m - c_d)^2) dt
    = 2 (c_d - c_u) A_b(k) + (c_u^2 - c_d^2) N_b(k)``: the block's part of eq. (9), up to
    a constant, when its boundary is at row ``k``.

    Returns
    -------
    (H + 1, B) ndarray of float64
        ``C[0] = 0``.
    """
    return 2.0 * (c_d - c_u) * rs.a + (c_u * c_u - c_d * c_d) * rs.n
