"""Synthetic shoreline images with a known waterline, for tests and benchmarks.

No renderer: a few flat-shaded, textured layers per column, top to bottom -- sky, lit
bank, cast shadow on the water, lit water -- with area anti-aliasing at each layer
boundary, so the true waterline ``y[j]`` is exactly the continuous row (at
``x = j + 0.5``) where the bank's coverage of column ``j`` ends.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.ndimage import gaussian_filter

SKY_RGB = (140.0, 180.0, 230.0)
BANK_RGB = (90.0, 130.0, 60.0)
SHADOW_RGB = (30.0, 42.0, 32.0)
WATER_RGB = (95.0, 135.0, 165.0)


@dataclass(frozen=True)
class Scene:
    """A synthetic image and its truth.

    Attributes
    ----------
    image : (H, W, 3) ndarray of uint8
    waterline : (W,) ndarray of float64
        True waterline row at ``x = j + 0.5`` (may lie outside ``[0, H]``).
    skyline : (W,) ndarray of float64
        Top of the bank.
    """

    image: np.ndarray
    waterline: np.ndarray
    skyline: np.ndarray


def coverage(top: np.ndarray, bottom: np.ndarray, height: int) -> np.ndarray:
    """Fraction of each pixel covered by the band ``[top_j, bottom_j)`` of each column.

    Parameters
    ----------
    top, bottom : (W,) ndarray of float
        Band limits per column (continuous rows).
    height : int

    Returns
    -------
    (H, W) ndarray of float64 in [0, 1]
    """
    rows = np.arange(height, dtype=np.float64)[:, None]
    return np.clip(np.minimum(bottom[None, :], rows + 1.0) - np.maximum(top[None, :], rows), 0, 1)


def texture(height: int, width: int, rng: np.random.Generator, scale: float) -> np.ndarray:
    """Zero-mean, unit-variance smooth random field ``(H, W)`` with correlation ~``scale`` px."""
    field = gaussian_filter(rng.standard_normal((height, width)), scale, mode="wrap")
    return field / max(float(field.std()), 1e-12)


def make_scene(
    height: int = 288,
    width: int = 704,
    *,
    waterline_row: float | None = None,
    slope: float = 0.0,
    curve_amplitude: float = 0.0,
    curve_periods: float = 1.0,
    sky_fraction: float = 0.3,
    shadow_length: float | None = 40.0,
    bank_rgb: tuple[float, float, float] = BANK_RGB,
    shadow_rgb: tuple[float, float, float] = SHADOW_RGB,
    sky_rgb: tuple[float, float, float] = SKY_RGB,
    water_rgb: tuple[float, float, float] = WATER_RGB,
    bank_texture: float = 0.15,
    noise_sigma: float = 3.0,
    seed: int = 0,
) -> Scene:
    """Draw a shoreline: sky, textured lit bank, dark cast shadow, lit water.

    Parameters
    ----------
    height, width : int
    waterline_row : float, optional
        Waterline row at the image centre ``x = W/2``; default ``0.55 H``.
    slope : float
        Tilt of the waterline, rows per column.
    curve_amplitude, curve_periods : float
        A sine of this amplitude (rows) and number of periods across the image is
        added to the line (0: straight).
    sky_fraction : float
        Mean height of the sky as a share of the space above the waterline (0: no sky);
        the skyline undulates (tree tops).
    shadow_length : float or None
        Height of the cast shadow below the waterline, rows; None: down to the bottom.
    bank_texture : float
        Relative amplitude of the bank's multiplicative texture.
    noise_sigma : float
        Gaussian sensor noise, gray levels.
    seed : int

    Returns
    -------
    Scene
    """
    rng = np.random.default_rng(seed)
    h, w = height, width
    x = np.arange(w, dtype=np.float64) + 0.5
    y0 = 0.55 * h if waterline_row is None else float(waterline_row)
    phase = rng.uniform(0, 2 * np.pi)
    wl = (
        y0
        + slope * (x - 0.5 * w)
        + curve_amplitude * np.sin(2 * np.pi * curve_periods * x / w + phase)
    )
    undulation = 0.08 * h * np.abs(np.sin(2 * np.pi * 3 * x / w + rng.uniform(0, 6.3)))
    sky = np.clip(sky_fraction * wl - undulation, 0, None) if sky_fraction > 0 else np.zeros(w)
    sky = np.minimum(sky, wl)
    shadow_bottom = np.full(w, np.inf) if shadow_length is None else wl + shadow_length
    rows = np.arange(h, dtype=np.float64)[:, None] + 0.5

    bank = np.asarray(bank_rgb)[None, None, :] * (
        1.0 + bank_texture * texture(h, w, rng, 1.5)[..., None]
    )
    sky_img = np.asarray(sky_rgb)[None, None, :] * (1.0 - 0.15 * rows[..., None] / h)
    ripple = 1.0 + 0.04 * np.sin(rows * 0.9 + 0.3 * texture(h, w, rng, 4.0))[..., None]
    water = np.asarray(water_rgb)[None, None, :] * ripple
    shadow = np.asarray(shadow_rgb)[None, None, :] * np.ones((h, w, 1))

    img = np.zeros((h, w, 3))
    bands = (
        (np.full(w, -np.inf), sky, sky_img),
        (sky, wl, bank),
        (wl, shadow_bottom, shadow),
        (shadow_bottom, np.full(w, np.inf), water),
    )
    for top, bottom, colour in bands:
        img += coverage(top, bottom, h)[..., None] * colour
    img += noise_sigma * rng.standard_normal(img.shape)
    image = np.clip(np.rint(img), 0, 255).astype(np.uint8)
    return Scene(image, wl, sky)
