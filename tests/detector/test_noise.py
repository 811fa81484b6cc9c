"""Sensor-noise estimate and what ``water-edge`` does with it."""

import numpy as np
import pytest

from detector import detect
from detector.noise import denoise_sigma, excess_share, noise_sigma
from detector.synthetic import make_reflection_scene
from detector.water_edge import WaterEdgeParams
from detector.water_model import pixel_features


def shaded_plane(height: int, width: int) -> np.ndarray:
    """A smooth quadratic shading from 60 to ~190 gray levels (no noise)."""
    r, c = np.mgrid[0:height, 0:width].astype(np.float64)
    return 60.0 + 80.0 * (r / height) ** 2 + 50.0 * c / width


@pytest.mark.parametrize(
    ("sigma", "shape"), [(2.0, (96, 128)), (5.0, (288, 704)), (9.0, (720, 1280))]
)
def test_noise_sigma_reads_white_noise_on_smooth_shading(sigma, shape):
    # Immerkaer's mask cancels the quadratic shading exactly, so only the noise is read
    rng = np.random.default_rng(int(sigma))
    gray = (shaded_plane(*shape) + rng.normal(0.0, sigma, shape)).astype(np.float32)
    assert noise_sigma(gray) == pytest.approx(sigma, rel=0.05)
    assert noise_sigma(shaded_plane(*shape).astype(np.float32)) < 1e-3


def test_noise_sigma_does_not_count_texture_as_noise():
    # three quarters of the frame strongly textured (foliage-like, std 30 levels), a
    # quarter smooth sky: the estimate is the noise, not the texture
    rng = np.random.default_rng(0)
    gray = shaded_plane(288, 704) + rng.normal(0.0, 3.0, (288, 704))
    gray[72:] += rng.normal(0.0, 30.0, (216, 704))
    est = noise_sigma(gray.astype(np.float32))
    assert 2.7 < est < 3.6
    rgb = np.clip(np.repeat(gray[..., None], 3, axis=2), 0, 255).astype(np.uint8)
    assert noise_sigma(rgb) == pytest.approx(est, rel=0.05)  # gray of RGB, 8-bit rounding


def test_noise_sigma_shapes():
    assert noise_sigma(np.zeros((10, 10), np.uint8)) == 0.0  # smaller than a block
    with pytest.raises(ValueError, match="must be"):
        noise_sigma(np.zeros((32, 32, 4), np.uint8))


def test_blur_and_share_are_zero_below_the_target_and_grow_above():
    assert denoise_sigma(1.0, 1.7) == 0.0 and excess_share(1.7, 1.7) == 0.0
    assert denoise_sigma(5.0, 0.0) == 0.0 and excess_share(5.0, 0.0) == 0.0
    # a Gaussian of sigma s divides white noise by about 2 sqrt(pi) s
    assert denoise_sigma(2 * np.sqrt(np.pi) * 1.7, 1.7) == pytest.approx(1.0)
    shares = [excess_share(n, 1.7) for n in (1.8, 3.4, 10.0)]
    assert shares == sorted(shares) and shares[1] == pytest.approx(0.75)
    assert 0.0 < shares[0] < 0.15 and shares[2] < 1.0


def streaked_water(noise: float, seed: int = 0) -> np.ndarray:
    """Wind-wave streaks (rows of lightness, 6-row period, drifting slowly along the row)
    of 8 levels, with white noise of ``noise`` levels per channel, 160x320 RGB."""
    rng = np.random.default_rng(seed)
    r, c = np.mgrid[0:160, 0:320].astype(np.float64)
    rows = 110.0 + 8.0 * np.sin(2 * np.pi * r / 6.0 + 0.02 * c + rng.uniform(0, 6))
    rgb = np.repeat(rows[..., None], 3, axis=2) + rng.normal(0.0, noise, (160, 320, 3))
    return np.clip(np.round(rgb), 0, 255).astype(np.uint8)


def test_the_noise_share_gives_noisy_streaks_their_anisotropy_back():
    # white noise adds the same energy to both tensor terms and pulls the streaks'
    # anisotropy towards 0 dB; taking the measured noise power off restores most of it
    clean = np.median(pixel_features(streaked_water(0.0), 320)[0][8:-8, 8:-8, 4])
    noisy_rgb = streaked_water(10.0)
    plain = np.median(pixel_features(noisy_rgb, 320)[0][8:-8, 8:-8, 4])
    share = excess_share(noise_sigma(noisy_rgb), 1.7)
    fixed = np.median(pixel_features(noisy_rgb, 320, noise_share=share)[0][8:-8, 8:-8, 4])
    assert clean > 10.0
    assert plain < 0.5 * clean  # the noise hides the streaks
    assert abs(fixed - clean) < 0.5 * abs(plain - clean)


def test_a_clean_frame_is_detected_as_without_the_noise_step():
    # the renders' noise is at most 1.4 gray levels, Lake Garda's 0.64: below the target,
    # nothing changes, bit for bit
    sc = make_reflection_scene(288, 704, seed=1)
    assert noise_sigma(sc.image) < WaterEdgeParams().noise_target
    on, off = detect(sc.image, "water-edge"), detect(sc.image, "water-edge", noise_target=0.0)
    assert np.array_equal(on.y, off.y)
    with pytest.raises(ValueError, match="noise_target"):
        WaterEdgeParams(noise_target=-1.0)
