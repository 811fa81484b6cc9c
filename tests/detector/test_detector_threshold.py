"""Histogram trough detection and background segmentation."""

import numpy as np
import pytest

from detector.threshold import (
    background_mask,
    find_trough,
    histogram,
    smooth_histogram,
)


def values_image(values: np.ndarray) -> np.ndarray:
    return np.asarray(values, dtype=np.float64).reshape(100, -1)


def trough_of(values: np.ndarray, **kw):
    return find_trough(smooth_histogram(histogram(values_image(values)), 2.0), **kw)


def test_histogram_bins_and_mask():
    v = np.array([[0.0, 0.5, 1.0, 254.9, 255.0, 300.0, -1.0, 7.2]])
    h = histogram(v)
    assert h.shape == (256,)
    assert h[0] == 2 and h[1] == 1 and h[254] == 1 and h[255] == 1 and h[7] == 1
    assert h.sum() == 6  # 300 and -1 lie outside [0, 256)
    m = np.array([[True, False, False, False, False, False, False, True]])
    assert histogram(v, m).sum() == 2


def test_trough_in_the_middle_of_an_empty_gap():
    # two uniform modes with nothing in 100..150: with sigma = 2 bins the smoothed
    # histogram is exactly zero over ~109..141, whose middle run bin is 125
    rng = np.random.default_rng(0)
    v = np.concatenate([rng.uniform(60, 100, 6000), rng.uniform(150, 190, 4000)])
    t = trough_of(v)
    assert t.threshold == pytest.approx(125.5, abs=1.0)
    assert t.reason == ""


def test_trough_of_a_bimodal_gaussian_mixture():
    # 60 % N(80, 6) and 40 % N(170, 8): the mixture density has its minimum where
    # 0.6 N(x; 80, 6) = 0.4 N(x; 170, 8), at x ~ 120 (solved numerically); the
    # smoothed histogram is flat (~0) over ~110..135, so the threshold lands there
    rng = np.random.default_rng(1)
    v = np.concatenate([rng.normal(80, 6, 12000), rng.normal(170, 8, 8000)])
    hist = smooth_histogram(histogram(values_image(np.clip(v, 0, 255))), 2.0)
    t = find_trough(hist)
    assert 108 <= t.threshold <= 138
    assert t.peaks[0] == pytest.approx(80, abs=3) and t.peaks[1] == pytest.approx(170, abs=3)
    assert hist[int(t.threshold)] < 0.01 * hist.max()


def test_no_trough_cases():
    rng = np.random.default_rng(2)
    one = trough_of(rng.normal(120, 10, 10000).clip(0, 255))
    assert one.threshold is None and "single mode" in one.reason
    # two modes 30 apart with sigma 15: the valley is far above half the lower peak
    shallow = trough_of(np.concatenate([rng.normal(100, 15, 5000), rng.normal(130, 15, 5000)]))
    assert shallow.threshold is None
    # a clear gap but the second mode holds 2 % of the pixels (< min_mode_fraction 5 %)
    small = trough_of(np.concatenate([rng.uniform(60, 100, 9800), rng.uniform(160, 170, 200)]))
    assert small.threshold is None and "too small" in small.reason
    empty = find_trough(np.zeros(256))
    assert empty.threshold is None


def test_background_side():
    v = np.array([[10.0, 120.0, 200.0]])
    assert background_mask(v, 120.0, "low").tolist() == [[True, False, False]]
    assert background_mask(v, 120.0, "high").tolist() == [[False, True, True]]
    with pytest.raises(ValueError):
        background_mask(v, 1.0, "middle")
