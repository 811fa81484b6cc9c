"""Waterline metrics (paper eq. 16 and the rest of DESIGN.md's list)."""

from __future__ import annotations

import numpy as np
import pytest

from groundtruth.metrics import score_waterline, summarize_scores


def test_eq16_mean_absolute_error_over_common_columns():
    gt = np.array([100.0, 101.0, 102.0, 103.0, np.nan, 105.0])
    det = np.array([101.0, 100.0, 102.0, 106.0, 50.0, np.nan])
    s = score_waterline(det, gt)
    assert s.mae_px == pytest.approx((1 + 1 + 0 + 3) / 4)
    assert s.median_px == pytest.approx(1.0)
    assert s.max_px == 3.0
    assert s.within_2px == pytest.approx(0.75)
    assert s.n_scored == 4 and s.n_truth == 5
    assert s.coverage == pytest.approx(0.8)
    assert not s.failed


def test_p95_is_the_95th_percentile():
    gt = np.zeros(100)
    det = np.arange(100, dtype=float)
    assert score_waterline(det, gt).p95_px == pytest.approx(94.05)


def test_no_detection_is_a_failure_not_zero_error():
    s = score_waterline(np.full(5, np.nan), np.arange(5.0))
    assert s.failed and s.coverage == 0.0 and np.isnan(s.mae_px)


def test_image_without_truth_is_skipped():
    assert score_waterline(np.arange(5.0), np.full(5, np.nan)) is None


def test_summary_skips_and_counts_failures():
    gt = np.arange(10.0)
    scores = [
        score_waterline(gt + 1.0, gt),
        score_waterline(gt + 3.0, gt),
        score_waterline(np.full(10, np.nan), gt),
        score_waterline(gt, np.full(10, np.nan)),
    ]
    summary = summarize_scores(scores)
    assert summary["n_images"] == 4 and summary["n_skipped"] == 1 and summary["n_failed"] == 1
    assert summary["failure_rate"] == pytest.approx(1 / 3)
    assert summary["mae_px"] == pytest.approx(2.0)


def test_shape_errors():
    with pytest.raises(ValueError, match="widths differ"):
        score_waterline(np.zeros(4), np.zeros(5))
    with pytest.raises(ValueError, match="1-D"):
        score_waterline(np.zeros((2, 2)), np.zeros(4))
