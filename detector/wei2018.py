"""Wei & He 2018, faithful: the gradient flow of eqs. (11)/(15) and the whole pipeline.

The paper's algorithm (its steps 1-6): choose steps ``a_t, b_t`` and the stop
threshold ``epsilon``; intrinsic image (eq. 5); background segmentation by histogram
trough; initial line ``L0``; update ``c_1, c_2`` (eqs. 12-13); move the line along
``dL/dt = -E'(L)`` (eq. 15) until ``sqrt(da^2 + db^2) <= epsilon``. Shadow verification
(eq. 6) decides after preprocessing whether there are shadows to work with (the
paper's flow, ``wei2018``); ``wei2018-strict`` instead vetoes the final line with it
(see :mod:`detector.pipeline`).

The gradient flow, eq. (11), as implemented
------------------------------------------
Moving the line down by ``dy`` in column ``x`` moves an area ``dy`` of the pixel on the
line from ``R_d`` to ``R_u``; with the region means at their optimum (eqs. 12-13, so
``dE/dc = 0``)::

    dE/db = int_0^W [(I(x, ax+b) - c_u)^2 - (I(x, ax+b) - c_d)^2] dx
    dE/da = int_0^W [(I(x, ax+b) - c_u)^2 - (I(x, ax+b) - c_d)^2] x dx

and ``da/dt = -dE/da, db/dt = -dE/db`` is eq. (11) with ``c_1 = c_u``, the mean of the
region *above* the line (image y smaller, the lit bank ``R_u``), and ``c_2 = c_d``. That is
the only labelling under which eq. (11) descends eq. (9); the printed eq. (12) puts
``c_1`` on ``H(y - ax - b)``, i.e. below the line in image coordinates, which would make
eq. (11) climb. We follow eq. (15) (descent) and eq. (11)'s form. The printed
``I_s(x, a(t) + b)`` is read as ``I_s(x, a(t) x + b)``. ``I_s`` on the line is the linear
interpolation between the two nearest pixel centres of the column.

Integration is explicit Euler in the centred form ``y = a (x - W/2) + b_c``, which only
re-expresses the same line (``b = b_c - a W/2`` is reported) but decouples the two
equations (``int (x - W/2) dx = 0``). The paper gives no values for ``a_t, b_t``, and the
raw gradient scales with the image's contrast and width, so both integrals are
divided by ``W (c_u - c_d)^2`` and clipped to ``[-1, 1]``: ``b_t`` is then the largest move
of the line per iteration in pixels and ``a_t`` the largest change of slope. A step
that would raise ``E`` is halved (both steps) and retried, and a step that lowered it
lets the next one grow by 1.25 again, up to ``a_t, b_t``; the paper does not say how
it avoided oscillation, and this keeps the flow a descent. The loop stops when the
step's ``sqrt(da^2 + db^2) <= epsilon`` (the paper's step 6) or after ``max_iter``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .base import Outcome, register
from .energy import ColumnSums, evaluate, line_rows
from .pipeline import PipelineParams, conclude, prepare


@dataclass(frozen=True)
class Wei2018Params(PipelineParams):
    """Parameters of ``wei2018`` (and of its ablations ``wei2018-gray``, ``wei2018-hsv``).

    Parameters
    ----------
    L0 : (a0, b0) or None
        Initial line ``y = a0 x + b0`` (continuous image coordinates). None: the
        horizontal line through the median row of the segmented domain, so that the
        flow starts where eq. (11) has support (the paper leaves L0 open).
    a_t : float
        Largest change of slope per iteration. 0.002 moves the ends of a 704-px-wide
        line by at most 0.7 px per iteration, comparable to ``b_t``.
    b_t : float
        Largest move of the line per iteration, pixels. 1 px: the line crosses a
        288-row image in a few hundred iterations; near the optimum the halving
        safeguard shrinks it.
    epsilon : float
        Stop when ``sqrt(da^2 + db^2) <= epsilon`` (paper's step 6). 1e-3: a thousandth
        of a pixel, far below any error that matters.
    max_iter : int
        Iteration cap. 2000.
    """

    L0: tuple[float, float] | None = None
    a_t: float = 0.002
    b_t: float = 1.0
    epsilon: float = 1e-3
    max_iter: int = 2000

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.L0 is not None:
            l0 = tuple(float(v) for v in self.L0)
            if len(l0) != 2 or not all(math.isfinite(v) for v in l0):
                raise ValueError(f"L0 must be (a0, b0) finite, got {self.L0!r}")
            object.__setattr__(self, "L0", l0)
        if not (self.a_t > 0 and self.b_t > 0 and self.epsilon > 0 and self.max_iter >= 1):
            raise ValueError("a_t, b_t, epsilon must be > 0 and max_iter >= 1")


@dataclass(frozen=True)
class FlowResult:
    """Where the gradient flow stopped.

    Attributes
    ----------
    a, b : float
        Final line ``y = a x + b``.
    energy, c_u, c_d : float
        Eq. (9) and eqs. (12)-(13) at the final line.
    energy_start : float
        Eq. (9) at ``L0``.
    iterations : int
    converged : bool
        True when the epsilon test stopped it (False: ``max_iter`` reached).
    """

    a: float
    b: float
    energy: float
    c_u: float
    c_d: float
    energy_start: float
    iterations: int
    converged: bool


def normalised_gradient(
    i_line: np.ndarray, m_line: np.ndarray, c_u: float, c_d: float
) -> tuple[float, float]:
    """Eq. (11)'s two integrals, normalised: ``(g_a, g_b)``, each clipped to ``[-1, 1]``.

    Parameters
    ----------
    i_line, m_line : (W,) ndarray of float
        ``I_s`` and the domain weight on the line (:func:`~detector.energy.sample_on_boundary`).
    c_u, c_d : float
        Current region means (eqs. 12-13).

    Returns
    -------
    g_a, g_b : float
        ``g_b = sum_j m_j [(I_j - c_u)^2 - (I_j - c_d)^2] / (W (c_u - c_d)^2)`` (``dE/db``) and
        ``g_a`` the same weighted by ``(x_j - W/2) / (W/2)`` (``dE/da`` in the centred form).
    """
    w = i_line.shape[0]
    half = 0.5 * w
    dx = np.arange(w, dtype=np.float64) + 0.5 - half
    delta = m_line * ((i_line - c_u) ** 2 - (i_line - c_d) ** 2)  # eq. (11) integrand
    scale = w * max((c_u - c_d) ** 2, 1e-12)
    g_b = float(np.clip(delta.sum() / scale, -1.0, 1.0))
    g_a = float(np.clip((delta * dx).sum() / (scale * half), -1.0, 1.0))
    return g_a, g_b


def gradient_flow(
    cs: ColumnSums,
    a0: float,
    b0: float,
    *,
    a_t: float = 0.002,
    b_t: float = 1.0,
    epsilon: float = 1e-3,
    max_iter: int = 2000,
) -> FlowResult:
    """Minimise eq. (9) over lines by the gradient flow of eqs. (11) and (15).

    Parameters
    ----------
    cs : ColumnSums
        Prefix sums of the segmented image.
    a0, b0 : float
        Initial line ``L0: y = a0 x + b0``.
    a_t, b_t, epsilon, max_iter
        See :class:`Wei2018Params`.

    Returns
    -------
    FlowResult
    """
    w = cs.shape[1]
    half = 0.5 * w
    dx = np.arange(w, dtype=np.float64) + 0.5 - half
    a, bc = float(a0), float(a0) * half + float(b0)
    energy, c_u, c_d, i_line, m_line = evaluate(cs, a * dx + bc)
    e_start = energy
    step_a, step_b = a_t, b_t
    converged = False
    it = 0
    for it in range(1, max_iter + 1):  # noqa: B007 (the count is reported)
        g_a, g_b = normalised_gradient(i_line, m_line, c_u, c_d)  # step 5: current c_u, c_d
        while True:  # eq. (15): explicit Euler step, halved while it would raise E
            a_new, bc_new = a - step_a * g_a, bc - step_b * g_b
            step = math.hypot(a_new - a, (bc_new - a_new * half) - (bc - a * half))
            trial = evaluate(cs, a_new * dx + bc_new)
            if trial[0] <= energy or step <= epsilon:
                break
            step_a, step_b = 0.5 * step_a, 0.5 * step_b
        if trial[0] <= energy:
            a, bc = a_new, bc_new
            energy, c_u, c_d, i_line, m_line = trial
            # a step that went well may lengthen again, up to a_t, b_t ("bold driver")
            step_a, step_b = min(a_t, 1.25 * step_a), min(b_t, 1.25 * step_b)
        if step <= epsilon:  # step 6
            converged = True
            break
    return FlowResult(a, bc - a * half, energy, c_u, c_d, e_start, it, converged)


def default_start(domain: np.ndarray) -> tuple[float, float]:
    """Horizontal ``L0`` through the median row of the domain: ``(0, k)``, ``k`` a row boundary."""
    rows = np.cumsum(domain.sum(axis=1))
    if rows[-1] <= 0:
        return 0.0, 0.5 * domain.shape[0]
    return 0.0, float(np.searchsorted(rows, 0.5 * rows[-1]) + 1)


def _wei2018(image: np.ndarray, p: Wei2018Params) -> Outcome:
    """Body of the ``wei2018`` family (registered three times with different defaults)."""
    seg, model, early = prepare(image, p)
    if early is not None:
        return early
    w = seg.domain.shape[1]
    a0, b0 = p.L0 if p.L0 is not None else default_start(seg.domain)
    flow = gradient_flow(
        seg.sums, a0, b0, a_t=p.a_t, b_t=p.b_t, epsilon=p.epsilon, max_iter=p.max_iter
    )
    model.update(
        kind="line",
        a=flow.a,
        b=flow.b,
        a0=a0,
        b0=b0,
        c_u=flow.c_u,
        c_d=flow.c_d,
        energy=flow.energy,
        energy_L0=flow.energy_start,
        iterations=flow.iterations,
        converged=flow.converged,
    )
    return conclude(image, seg, line_rows(flow.a, flow.b, w), p, model)


_SUMMARY = {
    "wei2018": "Wei & He 2018: intrinsic-image background removal, shadow verification "
    "(eq. 6) of the preprocessed image, gradient flow on the line energy (eqs. 9, 11, 15)",
    "wei2018-gray": "ablation (paper Table 3): gray image instead of the intrinsic image for "
    "the background threshold",
    "wei2018-hsv": "ablation (paper Table 4): HSV shadow detection instead of shadow verification",
}
_ABLATION = {
    "wei2018": {},
    "wei2018-gray": {"background": "gray"},
    "wei2018-hsv": {"shadow_test": "hsv"},
}
for _name, _summary in _SUMMARY.items():
    register(_name, Wei2018Params, _summary, **_ABLATION[_name])(_wei2018)
for _name, _summary in _SUMMARY.items():
    register(
        f"{_name}-strict",
        Wei2018Params,
        f"{_summary}; strict reading: eq. (6) vetoes the final line",
        verify="final",
        **_ABLATION[_name],
    )(_wei2018)
