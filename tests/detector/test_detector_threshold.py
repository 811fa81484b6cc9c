"""Histogram trough detection and background segmentation."""

import numpy as np
import pytest

from detector.threshold import (
    MIN_SIGMA_BINS,
    background_mask,
    find_trough,
    histogram,
    relative_sigma,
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


def test_three_modes_threshold_at_the_lowest_clear_trough():
    # sky (8 %, lowest, least prominent), water (46 %), vegetation (46 %): the background
    # is the low end, so the threshold separates the sky from the rest; the two most
    # prominent peaks (water, vegetation) would put it at ~150 and remove the water
    rng = np.random.default_rng(4)
    v = np.concatenate(
        [rng.normal(100, 3, 800), rng.normal(130, 3, 4600), rng.normal(170, 3, 4600)]
    )
    t = trough_of(v)
    assert 106 <= t.threshold <= 124 and abs(t.peaks[0] - 100) <= 3
    # a low mode below min_mode_fraction is skipped, the next clear trough is used
    tiny = np.concatenate([rng.normal(60, 2, 200), v[800:]])
    t2 = trough_of(tiny)
    assert 136 <= t2.threshold <= 164


def test_bright_background_takes_the_highest_clear_trough():
    # the gray ablation: background is the bright end, the rule is mirrored
    rng = np.random.default_rng(5)
    v = np.concatenate([rng.normal(40, 3, 3000), rng.normal(110, 3, 6200), rng.normal(180, 3, 800)])
    hist = smooth_histogram(histogram(values_image(v)), 2.0)
    assert 50 <= find_trough(hist).threshold <= 100  # low background: dark mode cut off
    high = find_trough(hist, background="high")
    assert 120 <= high.threshold <= 170 and abs(high.peaks[1] - 180) <= 3
    with pytest.raises(ValueError, match="background side"):
        find_trough(hist, background="middle")


def test_relative_sigma_scales_with_the_used_range():
    h = np.zeros(256)
    h[100:150] = 10.0  # used range: 50 bins
    assert relative_sigma(h, 2.0) == pytest.approx(2.0 * 50 / 255)
    assert relative_sigma(h, 0.0) == 0.0 and relative_sigma(np.zeros(256), 2.0) == 0.0
    h1 = np.zeros(256)
    h1[120] = 5.0  # one level: the floor
    assert relative_sigma(h1, 2.0) == MIN_SIGMA_BINS


def test_relative_smoothing_keeps_modes_a_few_bins_apart():
    # the rendered-lake histogram: sky ~116 (narrow), water ~124, vegetation ~140 in a
    # used range of ~45 bins; 2 absolute bins merge sky and water, 2 bins of the used
    # range (~0.3 absolute) keep them apart
    rng = np.random.default_rng(3)
    v = np.concatenate(
        [rng.normal(116, 1.0, 3000), rng.normal(124, 2.0, 9000), rng.normal(140, 5, 8000)]
    )
    raw = histogram(values_image(v))
    merged = find_trough(smooth_histogram(raw, 2.0))
    assert merged.threshold > 128  # between (sky + water) and vegetation
    kept = find_trough(smooth_histogram(raw, relative_sigma(raw, 2.0)))
    assert 117 <= kept.threshold <= 121  # between sky and water
