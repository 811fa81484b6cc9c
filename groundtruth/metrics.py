"""Waterline error metrics: a detected row array against the ground truth.

Paper eq. (16): mean absolute vertical error over the waterline's points,
here the columns where both truth and detection exist. Also reported: the
median and 95th percentile of the absolute error, the share of those columns
within 2 px, the share of ground-truth columns the detector covered, and
whether the detection failed outright (no waterline at all). An image with
no ground-truth waterline is skipped, not scored as zero error.

Takes plain arrays (no import of :mod:`detector`).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

WITHIN_PX = 2.0


@dataclass(frozen=True)
class WaterlineScore:
    """Scores of one detection; NaN where undefined (e.g. failure)."""

    mae_px: float  # eq. (16)
    median_px: float
    p95_px: float
    max_px: float
    within_2px: float  # share of scored columns with |error| <= 2 px
    coverage: float  # scored columns / ground-truth columns
    n_scored: int
    n_truth: int
    failed: bool  # the detector returned no waterline at all

    def as_dict(self) -> dict:
        return asdict(self)


def _check(y: np.ndarray, name: str) -> np.ndarray:
    y = np.asarray(y, dtype=np.float64)
    if y.ndim != 1:
        raise ValueError(f"{name} must be a 1-D array of rows, got shape {y.shape}")
    return y


def score_waterline(y_detected: np.ndarray, y_truth: np.ndarray) -> WaterlineScore | None:
    """Compare per-column rows (NaN = none). None if the truth has no waterline.

    Parameters
    ----------
    y_detected, y_truth : (W,) float ndarray
        Rows at x = j + 0.5; NaN where there is no waterline.

    Examples
    --------
    >>> s = score_waterline(np.array([10.0, 12.0, np.nan, 9.0]),
    ...                     np.array([10.5, 11.0, 20.0, np.nan]))
    >>> s.mae_px, s.n_scored, s.coverage
    (0.75, 2, 0.6666666666666666)
    """
    det = _check(y_detected, "y_detected")
    gt = _check(y_truth, "y_truth")
    if det.shape != gt.shape:
        raise ValueError(f"detected ({det.shape[0]}) and truth ({gt.shape[0]}) widths differ")
    truth = np.isfinite(gt)
    n_truth = int(truth.sum())
    if n_truth == 0:
        return None
    both = truth & np.isfinite(det)
    n = int(both.sum())
    if n == 0:
        nan = float("nan")
        return WaterlineScore(nan, nan, nan, nan, 0.0, 0.0, 0, n_truth, True)
    err = np.abs(det[both] - gt[both])
    return WaterlineScore(
        mae_px=float(err.mean()),
        median_px=float(np.median(err)),
        p95_px=float(np.percentile(err, 95)),
        max_px=float(err.max()),
        within_2px=float(np.mean(err <= WITHIN_PX)),
        coverage=n / n_truth,
        n_scored=n,
        n_truth=n_truth,
        failed=False,
    )


def summarize_scores(scores: list[WaterlineScore | None]) -> dict:
    """Aggregate per-image scores: means over scored images, failure rate.

    Skipped images (None) are counted but not averaged; failed detections
    count in the failure rate, not in the error means.
    """
    scored = [s for s in scores if s is not None]
    ok = [s for s in scored if not s.failed]

    def mean(key):
        return float(np.mean([getattr(s, key) for s in ok])) if ok else float("nan")

    return {
        "n_images": len(scores),
        "n_skipped": len(scores) - len(scored),
        "n_failed": len(scored) - len(ok),
        "failure_rate": (len(scored) - len(ok)) / len(scored) if scored else float("nan"),
        "mae_px": mean("mae_px"),
        "median_px": mean("median_px"),
        "p95_px": mean("p95_px"),
        "within_2px": mean("within_2px"),
        "coverage": mean("coverage"),
    }
