"""Synthetic shoreline images with a known waterline, for tests and benchmarks.

No renderer: a few flat-shaded, textured layers per column, top to bottom -- sky, lit
bank, cast shadow on the water, lit water -- with area anti-aliasing at each layer
boundary, so the true waterline ``y[j]`` is exactly the continuous row (at
``x = j + 0.5``) where the bank's coverage of column ``j`` ends.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def gaussian_filter(*args, **kwargs):
    """``scipy.ndimage.gaussian_filter``, imported on first use (fast start-up)."""
    from scipy.ndimage import gaussian_filter as impl

    return impl(*args, **kwargs)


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


def make_reflection_scene(
    height: int = 288,
    width: int = 704,
    *,
    waterline_row: float | None = None,
    slope: float = 0.0,
    bank_height: float = 90.0,
    bank_rgb: tuple[float, float, float] = (22.0, 36.0, 22.0),
    sky_rgb: tuple[float, float, float] = (200.0, 220.0, 240.0),
    gain: float = 0.7,
    body_rgb: tuple[float, float, float] = (24.0, 30.0, 30.0),
    bank_texture: float = 0.35,
    noise_sigma: float = 2.0,
    seed: int = 0,
) -> Scene:
    """Draw calm water mirroring a bank, as the renders show it: no darker cast shadow.

    Top to bottom: sky, a textured (backlit, dark) bank of ``bank_height`` rows above the
    waterline, its mirror image in the water, the mirrored sky. Water pixels are ``gain``
    times the mirrored radiance plus the water's ``body_rgb`` (scattering in the water
    body), so with the default dark bank the water is *brighter* than the bank just
    above it. Each row is the mean of 4 sub-rows (area anti-aliasing), so the waterline
    ``y[j]`` is exact to the sub-row sampling.

    Parameters
    ----------
    height, width : int
    waterline_row : float, optional
        Waterline row at ``x = W/2``; default ``0.55 H``.
    slope : float
        Tilt, rows per column.
    bank_height : float
        Height of the bank above the waterline, rows (the sky starts above it).
    bank_rgb, sky_rgb, body_rgb : 3 floats
        Mean bank colour, sky colour, the water body's additive colour.
    gain : float
        Reflectance of the water surface (Fresnel), applied to the mirrored radiance.
    bank_texture : float
        Relative amplitude of the bank's texture (varies along rows and columns).
    noise_sigma : float
        Gaussian sensor noise, gray levels.
    seed : int

    Returns
    -------
    Scene
        ``skyline`` is the top of the bank.
    """
    rng = np.random.default_rng(seed)
    h, w = height, width
    x = np.arange(w, dtype=np.float64) + 0.5
    y0 = 0.55 * h if waterline_row is None else float(waterline_row)
    wl = y0 + slope * (x - 0.5 * w)
    tex = texture(4 * h, w, rng, 3.0)  # indexed by height above the waterline, 1/4 rows
    sub = (np.arange(4 * h, dtype=np.float64)[:, None] + 0.5) / 4.0  # sub-row centres
    above = wl[None, :] - sub  # height above the waterline (negative in the water)
    dist = np.abs(above)  # mirror: the water shows the point as far above the waterline
    k = np.clip((4.0 * dist).astype(np.intp), 0, 4 * h - 1)
    bank_px = np.asarray(bank_rgb) * (1.0 + bank_texture * tex[k, np.arange(w)])[..., None]
    sky_px = np.broadcast_to(np.asarray(sky_rgb), bank_px.shape)
    radiance = np.where((dist < bank_height)[..., None], bank_px, sky_px)
    water = (above < 0)[..., None]
    img = np.where(water, gain * radiance + np.asarray(body_rgb), radiance)
    img = img.reshape(h, 4, w, 3).mean(axis=1)
    img += noise_sigma * rng.standard_normal(img.shape)
    image = np.clip(np.rint(img), 0, 255).astype(np.uint8)
    return Scene(image, wl, wl - bank_height)
