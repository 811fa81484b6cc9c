"""Shadow verification (eq. 6, corrected R vector) and the HSV ablation's detector."""

import numpy as np
import pytest

from detector.intrinsic import PAPER_ALPHA, PAPER_BETA
from detector.shadow import (
    check_hsv_shadow,
    hsv_shadow_mask,
    region_rgb_means,
    tam_attenuation,
    verify_shadow,
)

A, B = PAPER_ALPHA, PAPER_BETA


def test_attenuation_vector_is_eq1_difference():
    # R = (alpha - 1) t + beta: (1.2 * 30 + 25, 1.0 * 40 + 15, 0.7 * 50 + 8)
    assert tam_attenuation((30, 40, 50), A, B) == pytest.approx([61.0, 55.0, 43.0])


def test_exact_tricolor_shadow_is_verified_with_ratio_one():
    shadow = np.array([30.0, 40.0, 50.0])
    lit = np.array(A) * shadow + np.array(B)  # eq. (1): T = alpha t + beta
    check = verify_shadow(lit, shadow, A, B, 0.25, 4.0)
    assert check.ok and check.reason == ""
    assert check.ratio == pytest.approx((1.0, 1.0, 1.0))


def test_bounds_are_inclusive_and_channelwise():
    shadow = np.array([30.0, 40.0, 50.0])
    r = tam_attenuation(shadow, A, B)
    # on the bounds (up to float rounding of alpha - 1) passes
    assert verify_shadow(shadow + (0.25 + 1e-9) * r, shadow, A, B, 0.25, 4.0).ok
    assert verify_shadow(shadow + (4.0 - 1e-9) * r, shadow, A, B, 0.25, 4.0).ok
    just_below = shadow + r * np.array([1.0, 0.24, 1.0])
    weak = verify_shadow(just_below, shadow, A, B, 0.25, 4.0)
    assert not weak.ok and "channel(s) G" in weak.reason and "eq. 6" in weak.reason
    too_blue = shadow + r * np.array([1.0, 1.0, 4.5])
    strong = verify_shadow(too_blue, shadow, A, B, 0.25, 4.0)
    assert not strong.ok and "more attenuation in channel(s) B" in strong.reason


def test_blue_tinted_skylight_shadows_are_verified():
    # a shadow is lit by the blue sky alone, so it is relatively bluer than the lit
    # surface (Tian et al.); with a high and with a low (reddish, blue-poor) sun the
    # channel-wise box of eq. (6) accepts it -- the bounds do not reject blue tints
    albedo = np.array([0.3, 0.4, 0.3])
    sky = np.array([40.0, 60.0, 110.0])
    for sun in (np.array([250.0, 230.0, 200.0]), np.array([250.0, 180.0, 60.0])):
        shadow, lit = albedo * sky, albedo * (sky + sun)
        assert shadow[2] / shadow[0] > lit[2] / lit[0]  # bluer in shadow
        check = verify_shadow(lit, shadow, A, B, 0.25, 4.0)
        assert check.ok, check.reason
    # only a shadow with (almost) no blue attenuation at all fails the lower bound
    shadow = albedo * sky
    lit = shadow + tam_attenuation(shadow, A, B) * np.array([1.0, 1.0, 0.2])
    assert (
        "too little attenuation in channel(s) B" in verify_shadow(lit, shadow, A, B, 0.25, 4).reason
    )


def test_brighter_below_and_no_difference_are_rejected():
    a, b = np.array([100.0, 100.0, 100.0]), np.array([120.0, 130.0, 125.0])
    assert "not darker" in verify_shadow(a, b, A, B, 0.25, 4.0).reason
    same = verify_shadow(a, a, A, B, 0.25, 4.0)
    assert not same.ok and same.ratio == (0.0, 0.0, 0.0)


def test_region_means_follow_the_pixel_centre_rule():
    img = np.zeros((16, 20, 3), dtype=np.uint8)
    img[:8] = (200, 10, 0)
    img[8:] = (0, 20, 100)
    domain = np.ones((16, 20), dtype=bool)
    domain[:, :5] = False  # excluded columns carry other colours
    img[:, :5] = 255
    # y = 8.5: the centre of row 8 is 8.5, not above it -> rows 0..7 above
    mu, md, nu, nd = region_rgb_means(img, domain, np.full(20, 8.5))
    assert (nu, nd) == (8 * 15, 8 * 15)
    assert mu == pytest.approx([200, 10, 0]) and md == pytest.approx([0, 20, 100])
    # y = 8.51 takes row 8 above
    _, _, nu2, _ = region_rgb_means(img, domain, np.full(20, 8.51))
    assert nu2 == 9 * 15


def test_hsv_mask_finds_dark_bluish_region():
    img = np.zeros((32, 32, 3), dtype=np.uint8)
    img[:16] = (180, 190, 120)  # lit, bright
    img[16:] = (20, 30, 60)  # dark, bluish: high hue, low value
    mask = hsv_shadow_mask(img)
    assert mask[16:].mean() == 1.0 and mask[:16].mean() == 0.0
    ok, contrast, _ = check_hsv_shadow(mask, np.ones((32, 32), bool), np.full(32, 16.0), 0.2)
    assert ok and contrast == pytest.approx(1.0)
    flat = np.full((32, 32, 3), 90, dtype=np.uint8)
    assert not hsv_shadow_mask(flat).any()
    ok, _, reason = check_hsv_shadow(
        np.zeros((32, 32), bool), np.ones((32, 32), bool), np.full(32, 16.0), 0.2
    )
    assert not ok and "no shadow region below" in reason


def _field(shadow_rgb, lit_rgb=(120.0, 150.0, 90.0), size=(60, 80)):
    img = np.empty((*size, 3), np.uint8)
    img[:] = lit_rgb
    img[20:40, 20:60] = shadow_rgb
    return img


def test_candidate_region_verified_against_its_ring():
    from detector.intrinsic import luma
    from detector.shadow_regions import verify_candidates

    # a tricolor-model shadow of the lit surface: T = alpha t + beta  =>  t = (T - beta) / alpha
    lit = np.array([120.0, 150.0, 90.0])
    shadow = (lit - np.array(PAPER_BETA)) / np.array(PAPER_ALPHA)
    img = _field(shadow, lit)
    dom = np.ones(img.shape[:2], bool)
    check = verify_candidates(img, luma(img), dom, PAPER_ALPHA, PAPER_BETA, 0.25, 4.0)
    assert check.ok and check.n_candidates == 1 and check.n_verified == 1
    assert np.allclose(check.best_ratio, 1.0, atol=0.05)
    # the mask is thresholded on smoothed luma: its edge may move by a pixel
    assert check.verified_fraction == pytest.approx(20 * 40 / (60 * 80), rel=0.15)
    # a faint darkening (5 %) is below eps1 of the model's attenuation
    faint = _field(lit * 0.95, lit)
    check = verify_candidates(faint, luma(faint), dom, PAPER_ALPHA, PAPER_BETA, 0.25, 4.0)
    assert not check.ok and "none of the 1 candidate" in check.reason
    flat = np.full((40, 40, 3), 100, np.uint8)
    check = verify_candidates(
        flat, luma(flat), np.ones((40, 40), bool), PAPER_ALPHA, PAPER_BETA, 0.25, 4.0
    )
    assert not check.ok and check.n_candidates == 0 and "no dark region" in check.reason
    with pytest.raises(ValueError, match="differ"):
        verify_candidates(img, luma(img)[:10], dom, PAPER_ALPHA, PAPER_BETA, 0.25, 4.0)
