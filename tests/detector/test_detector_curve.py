"""curve: dynamic programming on the two-region energy with a TV smoothness term."""

import itertools

import numpy as np
import pytest

from detector import detect
from detector.curve import viterbi_tv
from detector.synthetic import SKY_RGB, make_scene


def mean_error(y, truth):
    return float(np.nanmean(np.abs(y - truth)))


@pytest.mark.parametrize("seed", range(4))
def test_viterbi_equals_brute_force(seed):
    rng = np.random.default_rng(seed)
    k, n, lam, jump = 5, 5, rng.uniform(0, 2), int(rng.integers(1, 3))
    cost = rng.uniform(0, 5, (k, n))
    best = np.inf
    for path in itertools.product(range(k), repeat=n):
        steps = np.abs(np.diff(path))
        if steps.max(initial=0) <= jump:
            best = min(best, cost[list(path), range(n)].sum() + lam * steps.sum())
    got = viterbi_tv(cost, lam, jump)
    assert np.abs(np.diff(got)).max(initial=0) <= jump
    got_total = cost[got, range(n)].sum() + lam * np.abs(np.diff(got)).sum()
    assert got_total == pytest.approx(best)


@pytest.mark.parametrize("seed", range(3))
def test_curve_beats_the_straight_line_methods_on_a_curved_waterline(seed):
    # sine of amplitude 20 rows, 1.5 periods: the best line's mean abs deviation is about
    # 2 * 20 / pi = 12.7 px; the curve follows within a fraction of a pixel
    sc = make_scene(192, 480, curve_amplitude=20, curve_periods=1.5, noise_sigma=5, seed=seed)
    curve = detect(sc.image, "curve")
    assert curve.ok and mean_error(curve.y, sc.waterline) <= 0.5
    for method in ("line-global", "wei2018"):
        line = detect(sc.image, method)
        assert line.ok and mean_error(line.y, sc.waterline) >= 8.0
    assert curve.model["kind"] == "curve" and curve.model["tv"] > 80  # ~ 6 * 20 rows of travel


def test_curve_on_a_straight_waterline_is_nearly_as_good_as_the_line():
    sc = make_scene(192, 480, slope=0.05, noise_sigma=5, seed=4)
    curve = detect(sc.image, "curve")
    assert curve.ok and mean_error(curve.y, sc.waterline) <= 0.3


def test_columns_without_domain_have_no_waterline():
    sc = make_scene(192, 480, curve_amplitude=20, curve_periods=1.5, noise_sigma=5, seed=0)
    img = sc.image.copy()
    img[:, 200:230] = SKY_RGB  # a strip of background through bank and shadow
    wl = detect(img, "curve")
    assert wl.ok
    assert np.isnan(wl.y[200:230]).all() and np.isfinite(wl.y[:200]).all()
    assert mean_error(wl.y, sc.waterline) <= 0.5


def test_smoothness_weight_matters():
    # with no smoothness the boundary follows the texture; a large weight flattens it
    sc = make_scene(96, 240, curve_amplitude=10, curve_periods=1.0, noise_sigma=20, seed=5)
    rough = detect(sc.image, "curve", lam=0.0, smooth=1)
    stiff = detect(sc.image, "curve", lam=50.0)
    assert rough.model["tv"] > stiff.model["tv"]
    with pytest.raises(ValueError):
        detect(sc.image, "curve", lam=-1.0)


@pytest.mark.parametrize("shape", [(257,), (7, 331), (3, 5)])
def test_box_mean_equals_scipy_uniform_filter1d(shape):
    """``box_mean_nearest`` gives scipy's values bit for bit, even and oversized windows too."""
    from scipy.ndimage import uniform_filter1d

    from detector.curve import box_mean_nearest

    rng = np.random.default_rng(shape[-1])
    x = rng.normal(0.0, 50.0, shape) ** 2
    for size in (1, 2, 3, 8, 21, shape[-1] + 6):
        expected = uniform_filter1d(x, size, axis=-1, mode="nearest")
        np.testing.assert_array_equal(box_mean_nearest(x, size), expected)
    with pytest.raises(ValueError, match="size must be >= 1"):
        box_mean_nearest(x, 0)
