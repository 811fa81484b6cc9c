"""Does the paper's energy put its minimum at the true waterline? A per-frame check.

``wei2018`` minimises the two-region energy of Wei & He 2018 (eq. 9) over straight
lines. Its error on a frame has three possible sources, which this module separates
using the frame's ground truth:

1. *The line model.* The truth follows hulls, buoys and a curved shoreline; no straight
   line fits it exactly. :func:`best_line_l1` is the straight line with the smallest
   eq. (16) error against the truth, so its error (``ceiling_px``) is the best any line
   method can reach on the frame.
2. *The energy.* If eq. (9) at that line is higher than eq. (9)'s global minimum over
   lines (:func:`detector.global_line.global_line`), no optimiser of eq. (9) can return
   the waterline: the paper's premise (a brighter ``R_u`` above a darker, shadowed
   ``R_d``, and no larger intensity step elsewhere in the segmented image) does not hold.
3. *The optimiser.* The gradient flow started *at* the truth's line (an oracle ``L0``)
   either stays (the truth is a local minimum, so a poor ``L0`` or a local minimum
   elsewhere is to blame) or walks away (it is not even a local minimum).

The segmentation is the pipeline's own (:func:`detector.pipeline.segment`); the shadow
gate is not applied (the check asks about the energy, whatever eq. (6) decides).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from detector.energy import line_energy, line_rows
from detector.global_line import LineGlobalParams, global_line
from detector.pipeline import domain_problem, segment
from detector.wei2018 import Wei2018Params, gradient_flow
from groundtruth.metrics import score_waterline


@dataclass(frozen=True)
class PremiseCheck:
    """Outcome of :func:`premise_check` (energies per domain pixel, errors eq. 16 in px).

    Attributes
    ----------
    ceiling_px : float
        Error of the best straight line (:func:`best_line_l1`).
    e_truth, e_global : float
        Eq. (9) at the best straight line and the lowest eq. (9) over lines found
        (``line-global``'s search, or the truth's line when that is lower).
    global_px : float
        Error of the global minimum's line.
    c_u, c_d : float
        Region means above and below the best straight line (eqs. 12-13).
    oracle_px : float
        Error of the gradient flow started at the best straight line.
    oracle_moved_px : float
        Mean over columns of how far that flow moved the line.
    domain_fraction : float
        Share of the image left after background removal.
    problem : str
        Why the segmented domain cannot hold a waterline (then the energies are NaN);
        empty otherwise.
    """

    ceiling_px: float
    e_truth: float
    e_global: float
    global_px: float
    c_u: float
    c_d: float
    oracle_px: float
    oracle_moved_px: float
    domain_fraction: float
    problem: str

    @property
    def energy_prefers_truth(self) -> bool:
        """True when eq. (9) at the truth's line is within 0.1 % of its global minimum."""
        return bool(self.e_truth <= self.e_global * 1.001 + 1e-9)

    def as_dict(self) -> dict:
        """Fields and :attr:`energy_prefers_truth` as a plain dict."""
        return {**asdict(self), "energy_prefers_truth": self.energy_prefers_truth}


def best_line_l1(y_truth: np.ndarray, n_iter: int = 100) -> tuple[float, float, float]:
    """The straight line ``y = a x + b`` closest to the truth in eq. (16)'s mean ``|dy|``.

    Iteratively reweighted least squares (weights ``1 / max(|r|, 1e-3)``, centred
    abscissa), keeping the best iterate; deterministic.

    Parameters
    ----------
    y_truth : (W,) ndarray of float
        Truth rows at ``x = j + 0.5``; NaN columns are ignored.
    n_iter : int
        Reweighting passes.

    Returns
    -------
    a, b, error : float
        The line and its mean absolute error over the truth's columns.

    Raises
    ------
    ValueError
        With fewer than two truth columns.
    """
    y = np.asarray(y_truth, dtype=np.float64)
    if y.ndim != 1:
        raise ValueError(f"y_truth must be (W,), got shape {y.shape}")
    x = np.arange(y.shape[0], dtype=np.float64) + 0.5
    ok = np.isfinite(y)
    if ok.sum() < 2:
        raise ValueError("need at least two truth columns")
    xc = x[ok] - 0.5 * y.shape[0]
    yv = y[ok]
    design = np.stack((xc, np.ones_like(xc)), axis=1)
    weights = np.ones_like(yv)
    best = (0.0, float(np.median(yv)), float(np.abs(yv - np.median(yv)).mean()))
    for _ in range(n_iter):
        sw = np.sqrt(weights)[:, None]
        (a, bc), *_ = np.linalg.lstsq(design * sw, yv * sw[:, 0], rcond=None)
        resid = np.abs(yv - (a * xc + bc))
        err = float(resid.mean())
        if err < best[2]:
            best = (float(a), float(bc - a * 0.5 * y.shape[0]), err)
        weights = 1.0 / np.maximum(resid, 1e-3)
    return best


def premise_check(
    image: np.ndarray, y_truth: np.ndarray, params: Wei2018Params | None = None
) -> PremiseCheck:
    """Separate line model, energy and optimiser as sources of ``wei2018``'s error.

    Parameters
    ----------
    image : (H, W, 3) ndarray of uint8
        RGB frame.
    y_truth : (W,) ndarray of float
        Its truth rows (NaN where none).
    params : Wei2018Params, optional
        Preprocessing and flow parameters (defaults: ``wei2018``'s).

    Returns
    -------
    PremiseCheck
    """
    p = params or Wei2018Params()
    a, b, ceiling = best_line_l1(y_truth)
    seg = segment(image, p)
    problem = domain_problem(seg, p)
    nan = float("nan")
    if problem:
        return PremiseCheck(
            ceiling, nan, nan, nan, nan, nan, nan, nan, seg.domain_fraction, problem
        )
    cs, w = seg.sums, seg.domain.shape[1]
    per_px = 1.0 / cs.total_n
    e_t, c_u, c_d = line_energy(cs, a, b)
    ga, gb, e_g = global_line(cs, LineGlobalParams())
    if e_t < e_g:  # the search missed a lower line: the truth's line is the lowest known
        ga, gb, e_g = a, b, e_t
    flow = gradient_flow(cs, a, b, a_t=p.a_t, b_t=p.b_t, epsilon=p.epsilon, max_iter=p.max_iter)
    y_line, y_flow = line_rows(a, b, w), line_rows(flow.a, flow.b, w)
    return PremiseCheck(
        ceiling_px=ceiling,
        e_truth=e_t * per_px,
        e_global=e_g * per_px,
        global_px=score_waterline(line_rows(ga, gb, w), y_truth).mae_px,
        c_u=c_u,
        c_d=c_d,
        oracle_px=score_waterline(y_flow, y_truth).mae_px,
        oracle_moved_px=float(np.abs(y_flow - y_line).mean()),
        domain_fraction=seg.domain_fraction,
        problem="",
    )
