"""Sensor noise of a photograph, and the blur that brings it down to a level.

The water models of ``water-edge`` read colour and texture per pixel. Noise adds texture
energy everywhere and spreads the colour of the water seeds, so on a noisy frame a smooth
near band of water and the wave field above it stop looking alike: on the Lake Garda dev
frames with white noise of 8 levels per channel added, the method's median error goes
3.8 -> 5.5 px, and at 512x384 2.1 -> 2.8 px (mean 7.5 -> 11.2 px, the path taken through
the near chop on some frames). Acting only on the images that need it keeps the clean
ones unchanged.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

#: Immerkaer's mask: the difference of two Laplacians, zero on any plane and on any
#: quadratic surface, so smooth shading does not count as noise (also used by
#: :func:`realdata.stats.noise_sigma`).
IMMERKAER_MASK = np.array([[1.0, -2.0, 1.0], [-2.0, 4.0, -2.0], [1.0, -2.0, 1.0]], np.float32)

#: Blocks (pixels per side) whose mean response is one noise sample.
BLOCK_PX = 16

#: The quantile of the block means taken: the flattest tenth of the frame (a sky, a calm
#: patch of water) measures the noise; texture only raises the other blocks.
BLOCK_QUANTILE = 10.0

#: On white noise the low decile of the block means is this share of their mean (it was
#: 0.904, 0.896 and 0.891 at 128x96, 704x288 and 1280x720, for any noise level); the
#: estimate is divided by it.
DECILE_BIAS = 0.895


def noise_sigma(image: np.ndarray) -> float:
    """Standard deviation of the white noise of an image's gray levels (0-255 scale).

    Immerkaer's estimate (the mean absolute response of a mask that cancels every
    quadratic surface, times ``sqrt(pi / 2) / 6``) computed per block of
    :data:`BLOCK_PX` pixels, and the low decile of the blocks taken (corrected for its
    bias, :data:`DECILE_BIAS`), so that texture (waves, foliage, edges) is not counted
    as noise. Clipped blocks count, so a blown-out sky reads as clean. Leaving them out
    lifted four renders of the suites above 1.7 (to 1.83; at most 1.39 with them), and a
    frame read as too clean only keeps the detector as it was.

    :func:`realdata.stats.noise_sigma` is the same estimator over the flattest fifth of
    the pixels (by their blurred gradient), for the sim-to-real statistics: 0.40
    against 0.35 on a Lake Garda frame, but 83 ms against 4 ms at 1280x720, too slow
    for a detector.

    Parameters
    ----------
    image : (H, W, 3) uint8 ndarray or (H, W) ndarray
        RGB (uint8), or one plane (uint8, float32 or float64) in any unit.

    Returns
    -------
    float
        In the image's unit (BT.601 gray levels for RGB); 0 for a frame smaller than
        one block.

    References
    ----------
    J. Immerkaer, "Fast noise variance estimation", Computer Vision and Image
    Understanding 64(2), 300-302, 1996 (eq. 3, the mask; the mean absolute response).

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> flat = np.clip(128 + rng.normal(0, 5, (96, 128)), 0, 255).astype(np.uint8)
    >>> round(noise_sigma(flat))
    5
    """
    if image.ndim not in (2, 3) or (image.ndim == 3 and image.shape[2] != 3):
        raise ValueError(f"image must be (H, W) or (H, W, 3), got {image.shape}")
    gray = cv2.cvtColor(image, cv2.COLOR_RGB2GRAY) if image.ndim == 3 else image
    h, w = gray.shape
    n_r, n_c = (h - 2) // BLOCK_PX, (w - 2) // BLOCK_PX
    if n_r < 1 or n_c < 1:
        return 0.0
    depth = cv2.CV_32F if gray.dtype in (np.uint8, np.float32) else cv2.CV_64F
    response = cv2.filter2D(gray, depth, IMMERKAER_MASK)
    blocks = response[1 : 1 + n_r * BLOCK_PX, 1 : 1 + n_c * BLOCK_PX]
    np.abs(blocks, out=blocks)
    # block means (an area resize by an integer factor averages each block exactly)
    means = cv2.resize(blocks, (n_c, n_r), interpolation=cv2.INTER_AREA)
    low = float(np.percentile(means, BLOCK_QUANTILE)) / DECILE_BIAS
    return math.sqrt(math.pi / 2.0) / 6.0 * low


def denoise_sigma(noise: float, target: float) -> float:
    """Gaussian blur (pixels) that brings white noise of std ``noise`` down to ``target``.

    A 2-D Gaussian of standard deviation ``s`` multiplies white noise by about
    ``1 / (2 sqrt(pi) s)``; 0 where the noise is already at or below ``target``
    (``target <= 0``: never blur).

    Examples
    --------
    >>> denoise_sigma(1.0, 2.0), round(denoise_sigma(7.09, 2.0), 2)
    (0.0, 1.0)
    """
    if target <= 0.0 or noise <= target:
        return 0.0
    return noise / (2.0 * math.sqrt(math.pi) * target)


def excess_share(noise: float, target: float) -> float:
    """Share of a noise power ``noise ** 2`` that lies above ``target ** 2``, in [0, 1).

    What a texture measure takes off where the noise is above ``target``: nothing on a
    clean frame, nearly all of it on a very noisy one, and no jump in between.

    Examples
    --------
    >>> excess_share(1.0, 1.5), excess_share(3.0, 1.5)
    (0.0, 0.75)
    """
    if target <= 0.0 or noise <= target:
        return 0.0
    return 1.0 - (target / noise) ** 2
