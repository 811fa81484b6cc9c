"""Eq. (4)/(5) intrinsic image, its 0..255 mapping, and the gray image."""

import math

import numpy as np
import pytest

from detector.intrinsic import (
    PAPER_ALPHA,
    PAPER_BETA,
    analytic_range,
    eta_from_alpha,
    intrinsic_image,
    log_chromaticity,
    luma,
    offsets_from_linear_model,
    to_byte_range,
)


def image_with(pixels: list[tuple[int, int, int]]) -> np.ndarray:
    """16 x 16 grey image whose first row starts with ``pixels``."""
    img = np.full((16, 16, 3), 128, dtype=np.uint8)
    for k, rgb in enumerate(pixels):
        img[0, k] = rgb
    return img


# ln((R + 20)(G + 15) / (B + 11)^2), worked out by hand:
#   (0, 0, 0):        ln(300 / 121)       =  0.907992
#   (255, 255, 255):  ln(74250 / 70756)   =  0.048200
#   (100, 50, 200):   ln(7800 / 44521)    = -1.741837
#   (200, 150, 20):   ln(36300 / 961)     =  3.631599
EQ5_CASES = [
    ((0, 0, 0), 0.907992),
    ((255, 255, 255), 0.048200),
    ((100, 50, 200), -1.741837),
    ((200, 150, 20), 3.631599),
]


def test_eq5_on_known_pixels():
    img = image_with([rgb for rgb, _ in EQ5_CASES])
    got = log_chromaticity(img)
    for k, (_, expected) in enumerate(EQ5_CASES):
        # float32 look-up tables: ~1e-6 absolute on values of order 1
        assert got[0, k] == pytest.approx(expected, abs=2e-6)


def test_eq5_is_brightness_ratio_not_brightness():
    # a grey ramp: eq. (5) depends on R, G vs B ratios, so equal channels stay near
    # ln(1) once the offsets stop mattering, and decrease monotonically towards it
    img = image_with([(v, v, v) for v in (0, 50, 100, 200, 255)])
    row = log_chromaticity(img)[0, :5]
    assert np.all(np.diff(row) < 0)
    assert row[-1] == pytest.approx(0.048200, abs=2e-6)


def test_offsets_and_eta_from_the_linear_model():
    # eq. (2): -beta / (1 - alpha); the paper rounds these to 20, 15, 11 and eta to 2
    o = offsets_from_linear_model(PAPER_ALPHA, PAPER_BETA)
    assert o == pytest.approx((20.8333333, 15.0, 11.4285714), abs=1e-6)
    assert eta_from_alpha(PAPER_ALPHA) == pytest.approx(2.443780, abs=1e-6)
    with pytest.raises(ValueError):
        offsets_from_linear_model((1.0, 2.0, 1.7), PAPER_BETA)


def test_fixed_range_is_the_extremes_of_eq5_over_uint8():
    lo, hi = analytic_range()
    assert lo == pytest.approx(math.log(300 / 266**2))  # R = G = 0, B = 255
    assert hi == pytest.approx(math.log(275 * 270 / 121))  # R = G = 255, B = 0
    img = image_with([(0, 0, 255), (255, 255, 0), (0, 0, 0), (100, 50, 200)])
    mapped = intrinsic_image(img)
    assert mapped[0, 0] == pytest.approx(0.0, abs=1e-3)
    assert mapped[0, 1] == pytest.approx(255.0, abs=1e-3)
    # (0.907992 - lo) / (hi - lo) * 255 and (-1.741837 - lo) / (hi - lo) * 255
    assert mapped[0, 2] == pytest.approx(136.7255, abs=2e-3)
    assert mapped[0, 3] == pytest.approx(79.8604, abs=2e-3)
    assert mapped.min() >= 0 and mapped.max() <= 255


def test_minmax_mapping_and_flat_images():
    img = np.zeros((16, 16, 3), dtype=np.uint8)
    img[:8] = (0, 0, 255)
    img[8:] = (255, 255, 0)
    mm = intrinsic_image(img, mode="minmax")
    assert mm.min() == pytest.approx(0.0) and mm.max() == pytest.approx(255.0)
    flat = np.full((16, 16, 3), 77, dtype=np.uint8)
    assert np.all(intrinsic_image(flat, mode="minmax") == 0)
    with pytest.raises(ValueError, match="mode"):
        to_byte_range(np.zeros((2, 2)), mode="bogus")


def test_sky_darker_than_vegetation_and_shadow_in_between():
    # the property the background threshold relies on (paper, after eq. 5)
    sky, bank, shadow = (140, 180, 230), (90, 130, 60), (30, 42, 32)
    v = intrinsic_image(image_with([sky, bank, shadow]))[0, :3]
    assert v[0] < v[2] < v[1]


def test_luma_bt601():
    img = image_with([(255, 0, 0), (10, 20, 30), (255, 255, 255)])
    g = luma(img)
    assert g[0, 0] == pytest.approx(0.298936 * 255, abs=1e-4)
    assert g[0, 1] == pytest.approx(18.15085, abs=1e-4)
    assert g[0, 2] == pytest.approx(255.0, abs=1e-3)
