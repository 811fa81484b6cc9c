"""realdata.stats on hand-made arrays with expected values worked out by hand."""

import math

import numpy as np
import pytest

from detector.intrinsic import PAPER_ETA, PAPER_OFFSETS, analytic_range
from realdata import stats

BANK, SKY, WATER = (120, 100, 80), (200, 220, 250), (60, 50, 40)


def y601(rgb):
    return 0.298936 * rgb[0] + 0.587043 * rgb[1] + 0.114021 * rgb[2]


def eq5_level(rgb):
    """Eq. (5) on the fixed 0..255 map, computed from the formula."""
    lo, hi = analytic_range()
    v = (
        math.log(rgb[0] + PAPER_OFFSETS[0])
        + math.log(rgb[1] + PAPER_OFFSETS[1])
        - PAPER_ETA * math.log(rgb[2] + PAPER_OFFSETS[2])
    )
    return (v - lo) * 255.0 / (hi - lo)


def scene(width=20):
    """100 rows: sky rows 0..39, bank rows 40..49, water rows 50..99; line at y = 50."""
    img = np.zeros((100, width, 3), np.uint8)
    img[:40], img[40:50], img[50:] = SKY, BANK, WATER
    water = np.zeros((100, width), bool)
    water[50:] = True
    sky = np.zeros((100, width), bool)
    sky[:40] = True
    return img, water, sky, np.full(width, 50.0)


def test_luma_is_bt601_on_the_coded_values():
    img = np.array([[[100, 50, 200], [255, 255, 255]]], np.uint8)
    np.testing.assert_allclose(stats.luma(img), [[y601((100, 50, 200)), 255.0]], atol=1e-3)
    with pytest.raises(ValueError, match="uint8"):
        stats.luma(np.zeros((2, 2, 3), np.float32))


def test_bands_start_3_and_end_15_percent_of_the_height_from_the_line():
    above, below = stats.band_masks(np.array([50.0, 50.4, 50.6, np.nan]), 100)
    rows = [np.nonzero(below[:, j])[0] for j in range(4)]
    assert (rows[0][0], rows[0][-1]) == (53, 64)  # centres 53.5..64.5 lie 3.5..14.5 px below
    assert (rows[1][0], rows[1][-1]) == (53, 64)  # 53.5 - 50.4 = 3.1 >= 3
    assert (rows[2][0], rows[2][-1]) == (54, 65)  # 53.5 - 50.6 = 2.9 < 3: row 53 is out
    up = np.nonzero(above[:, 0])[0]
    assert (up[0], up[-1]) == (35, 46)  # mirror image: 50 - 46.5 = 3.5, 50 - 35.5 = 14.5
    assert not above[:, 3].any() and not below[:, 3].any()  # no truth, no band
    with pytest.raises(ValueError):
        stats.band_masks(np.array([50.0]), 100, 0.2, 0.1)


def test_premise_leaves_sky_out_of_the_bank_band_and_keeps_it_in_the_above_band():
    img, water, sky, y = scene()
    bands = stats.premise_bands(y, water, sky)
    # Bank band rows 35..46: rows 35..39 are sky, so 7 bank rows x 20 columns remain.
    assert bands["bank"].sum() == 7 * 20 and bands["above"].sum() == 12 * 20
    assert bands["water"].sum() == 12 * 20
    p = stats.premise_statistic(img, bands)
    assert p["ratio"] == pytest.approx(0.5)  # WATER is exactly half of BANK in every channel
    kept = (5 * y601(SKY) + 7 * y601(BANK)) / 12
    assert p["ratio_sky_kept"] == pytest.approx(y601(WATER) / kept)
    assert (p["diff_r"], p["diff_g"], p["diff_b"]) == pytest.approx((-60, -50, -40))
    assert p["darker_all"] == 1.0


def test_without_a_sky_class_the_two_ratios_agree():
    img, water, _, y = scene()
    p = stats.premise_statistic(img, stats.premise_bands(y, water, None))
    assert p["ratio"] == p["ratio_sky_kept"] < 0.5  # the bright sky joins the bank band


def test_ignored_pixels_do_not_count_and_water_brighter_in_one_channel_is_not_darker():
    img, water, sky, y = scene()
    img[55:58] = (255, 255, 255)  # inside the water band, but marked "ignore"
    ignore = np.zeros_like(water)
    ignore[55:58] = True
    p = stats.premise_statistic(img, stats.premise_bands(y, water, sky, ignore))
    assert p["ratio"] == pytest.approx(0.5) and p["n_water_px"] == 9 * 20
    img[50:, :, 2] = 90  # water bluer than the bank
    p = stats.premise_statistic(img, stats.premise_bands(y, water, sky, ignore))
    assert p["diff_b"] == pytest.approx(10.0) and p["darker_all"] == 0.0


def test_too_few_band_pixels_give_nan():
    img, water, sky, y = scene(width=5)  # bank band: 7 rows x 5 = 35 px < MIN_BAND_PX
    p = stats.premise_statistic(img, stats.premise_bands(y, water, sky))
    assert math.isnan(p["ratio"]) and math.isnan(p["darker_all"])
    assert p["ratio_sky_kept"] == pytest.approx(
        y601(WATER) / ((5 * y601(SKY) + 7 * y601(BANK)) / 12)
    )


def test_column_contrast_takes_the_median_over_columns_that_have_both_bands():
    v = np.array([[10.0, 10.0, 50.0], [4.0, 16.0, 0.0], [4.0, 16.0, 0.0]])
    up = np.array([[1, 1, 1], [0, 0, 0], [0, 0, 0]], bool)
    lo = np.array([[0, 0, 0], [1, 1, 1], [1, 1, 0]], bool)
    # column 2 has one lower pixel only: with min_px=2 it is left out
    assert stats.column_contrast(v, up, lo, min_px=1) == pytest.approx(6.0)  # |6|, |-6|, |50|
    up[1] = False
    assert math.isnan(stats.column_contrast(v, up, lo, min_px=2))


def test_contrast_in_luma_and_eq5_across_a_two_colour_line():
    img, water, _, y = scene()
    img[:50] = BANK
    c = stats.contrast_statistics(img, stats.premise_bands(y, water))
    assert c["contrast_luma"] == pytest.approx(y601(BANK) - y601(WATER), abs=1e-3)
    assert c["contrast_intrinsic"] == pytest.approx(
        abs(eq5_level(BANK) - eq5_level(WATER)), abs=1e-3
    )


@pytest.mark.parametrize("sigma", [1.0, 2.0, 4.0])
def test_noise_sigma_recovers_gaussian_noise_on_a_flat_image(sigma):
    rng = np.random.default_rng(1)
    noise = rng.normal(0.0, sigma, (200, 200, 1))  # same noise in R, G, B: luma sigma = sigma
    img = np.clip(np.round(120 + noise) * np.ones(3), 0, 255).astype(np.uint8)
    assert stats.noise_sigma(img) == pytest.approx(sigma, rel=0.08)


def test_noise_sigma_ignores_ramps_and_edges_and_clipped_pixels():
    x = np.arange(200)[None, :, None] * np.ones((200, 1, 3))
    assert stats.noise_sigma((20 + x).astype(np.uint8)) < 0.05  # linear ramp: zero residual
    # A diagonal edge (an axis-aligned one is annihilated by the separable kernel anyway).
    step = np.where((np.arange(200)[:, None] > np.arange(200)[None, :])[..., None], 200, 40)
    step = (step * np.ones(3)).astype(np.uint8)
    assert stats.noise_sigma(step) < 0.05  # the edge is not in the flattest 20 %
    assert stats.noise_sigma(step, flat_share=1.0) > 1.0  # ... but would count without the rule
    rng = np.random.default_rng(2)
    noisy = np.clip(step + np.round(rng.normal(0, 3, (200, 200, 1))), 0, 255).astype(np.uint8)
    assert stats.noise_sigma(noisy) == pytest.approx(3.0, rel=0.1)
    assert math.isnan(stats.noise_sigma(np.full((50, 50, 3), 255, np.uint8)))  # all clipped


def test_gradient_magnitude_is_in_dn_per_pixel():
    ramp = np.arange(30.0)[None, :] * 2.0 * np.ones((10, 1))
    g = stats.gradient_magnitude(ramp)
    np.testing.assert_allclose(g[1:-1, 1:-1], 2.0)


def test_region_histograms_sum_to_one_and_report_means():
    img = np.zeros((4, 4, 3), np.uint8)
    img[:2], img[2:] = (200, 100, 50), (10, 20, 30)
    water = np.zeros((4, 4), bool)
    water[2:] = True
    h = stats.region_histograms(img, stats.region_masks(water))
    assert h["water"]["r"][1] == 1.0 and sum(h["water"]["b"]) == pytest.approx(1.0)  # 10 // 8
    assert h["bank"]["g"][100 // 8] == 1.0
    assert h["water"]["luma_mean"] == pytest.approx(y601((10, 20, 30)), abs=1e-3)
    assert sum(h["bank"]["gradient"]) == pytest.approx(1.0)
    assert h["sky"]["r"] is None and h["sky"]["gradient_median"] is None  # no sky class


def test_median_iqr_and_wilson_interval():
    assert stats.median_iqr([4, 1, 3, 2, 5, None]) == {"median": 3.0, "q1": 2.0, "q3": 4.0, "n": 5}
    assert stats.median_iqr([math.nan])["median"] is None
    lo, hi = stats.wilson_interval(0, 12)
    assert lo == pytest.approx(0.0, abs=1e-12) and hi == pytest.approx(3.8416 / 15.8416, rel=1e-4)
    with pytest.raises(ValueError):
        stats.wilson_interval(3, 2)
