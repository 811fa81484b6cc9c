"""Underexposed frames: a gamma that lifts the water half of the frame to a minimum level.

The cues of ``water-edge`` carry noise floors in absolute units (L*, squared L*): a
mirror NCC's variance floor, the mixtures' covariance floor. A bank at sunset with the
sun behind it, exposed for the sky, lies at L* 1.5-3 together with its reflection, under
those floors, so the bank, its mirror image and the water all look alike, and the path
takes the skyline (the backlit Fig. 8 frames of ``paper-figures``: 105-121 px). A gamma
makes the same frame readable (0.2-0.3 px) without touching a well-exposed one.

The level is measured on the lower half of the frame, where a camera on a boat sees
water (and the reflection of the bank), so a bright sky above it does not hide the
darkness. The gamma maps that half's median gray level to ``level`` exactly, so a frame
just under the level changes by a hair and nothing jumps at the threshold.
"""

from __future__ import annotations

import cv2
import numpy as np


def dark_frame_gamma(image: np.ndarray, level: float) -> float:
    """The gamma (``<= 1``) that lifts the median gray of the lower half to ``level``.

    Parameters
    ----------
    image : (H, W, 3) uint8 ndarray
        RGB.
    level : float
        Gray level (0-255) below which the lower half's median counts as underexposed;
        0 turns the lift off.

    Returns
    -------
    float
        ``log(level / 255) / log(median / 255)`` when the median (at least 1) is below
        ``level``, else 1.0.

    Examples
    --------
    >>> img = np.full((4, 4, 3), 8, np.uint8)
    >>> round(dark_frame_gamma(img, 30.0), 3)
    0.618
    >>> dark_frame_gamma(np.full((4, 4, 3), 90, np.uint8), 30.0)
    1.0
    """
    if image.ndim != 3 or image.shape[2] != 3 or image.dtype != np.uint8:
        raise ValueError(f"image must be (H, W, 3) uint8, got {image.shape} {image.dtype}")
    if not 0.0 <= level < 255.0:
        raise ValueError(f"level must be in [0, 255), got {level}")
    if level == 0.0:
        return 1.0
    lower = image[image.shape[0] // 2 :]
    median = max(1.0, float(np.median(cv2.cvtColor(lower, cv2.COLOR_RGB2GRAY))))
    if median >= level:
        return 1.0
    return float(np.log(level / 255.0) / np.log(median / 255.0))


def lifted_darks(image: np.ndarray, level: float) -> tuple[np.ndarray, float]:
    """``image`` with :func:`dark_frame_gamma` applied to every channel, and the gamma.

    The frame itself (not a copy) comes back when the gamma is 1.
    """
    gamma = dark_frame_gamma(image, level)
    if gamma == 1.0:
        return image, gamma
    codes = np.arange(256) / 255.0
    lut = np.clip(np.rint(255.0 * codes**gamma), 0, 255).astype(np.uint8)
    return cv2.LUT(np.ascontiguousarray(image), lut), gamma
