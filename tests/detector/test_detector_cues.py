"""Local waterline evidence: mirror symmetry and band contrast (detector.cues)."""

import numpy as np
import pytest

from detector.cues import band_contrast, mirror_symmetry


def mirrored(gain: float, offset: float, seed: int = 0) -> tuple[np.ndarray, int]:
    """Textured upper half, its mirror image (gain, offset) below row boundary 40."""
    rng = np.random.default_rng(seed)
    top = 100.0 + 30.0 * rng.standard_normal((40, 64))
    return np.vstack([top, gain * top[::-1] + offset]), 40


def test_exact_mirror_scores_one_at_its_axis_only():
    img, axis = mirrored(1.0, 0.0)
    m = mirror_symmetry(img, k_rows=8, win=16, floor=1.0)
    assert m.shape == (81, 64)
    assert m[axis].min() > 0.99
    off = np.delete(m[8:73], axis - 8, axis=0)
    assert off.max(axis=0).mean() < 0.5  # no other axis of symmetry


def test_mirror_of_gain_g_scores_two_g_over_one_plus_g_squared():
    g = 0.5
    img, axis = mirrored(g, 37.0)  # an offset (the water body) does not matter
    m = mirror_symmetry(img, k_rows=8, win=16, floor=1e-3)
    assert np.median(m[axis]) == pytest.approx(2 * g / (1 + g * g), abs=0.02)


def test_ramps_and_flat_regions_are_not_mirrors():
    rows = np.arange(80, dtype=np.float64)[:, None] * np.ones((1, 64))
    assert mirror_symmetry(3.0 * rows, k_rows=8).max() < 1e-3  # linear ramp (odd)
    assert mirror_symmetry(np.full((80, 64), 90.0), k_rows=8).max() < 1e-6
    # a textured bank above a flat band: no mirror although they may correlate by chance
    img, axis = mirrored(1.0, 0.0)
    img[axis:] = 60.0
    assert mirror_symmetry(img, k_rows=8)[axis].max() < 0.05


def test_band_contrast_of_a_step_peaks_at_the_step():
    img = np.full((60, 50), 40.0)
    img[33:] = 90.0
    c = band_contrast([img], [2.0], h_rows=4, win=8)
    assert c.shape == (61, 50)
    assert np.all(np.argmax(c, axis=0) == 33)
    assert c[33].min() > 0.99 and c[:4].max() == 0.0 and c[57:].max() == 0.0
    # sign-agnostic: the inverted step scores the same
    c2 = band_contrast([130.0 - img], [2.0], h_rows=4, win=8)
    assert np.allclose(c, c2, atol=1e-5)


def test_band_contrast_of_noise_is_small_and_features_add():
    rng = np.random.default_rng(1)
    noise = 100 + 10 * rng.standard_normal((60, 200))
    assert np.median(band_contrast([noise], [1.0], 4, 16)[4:57]) < 0.05
    img = np.full((40, 30), 10.0)
    img[20:] = 12.0  # a weak step: e = 4 / (0 + 0 + 1) per feature
    one = band_contrast([img], [1.0], 4, 8)[20, 15]
    two = band_contrast([img, img], [1.0, 1.0], 4, 8)[20, 15]
    assert one == pytest.approx(4 / 5, abs=1e-4) and two == pytest.approx(8 / 9, abs=1e-4)
