"""Shadow verification, eq. (6) of Wei & He 2018, and the HSV ablation's shadow detector.

Eq. (6) as interpreted here
---------------------------
The paper accepts a region pair as (non-shadow, shadow) when the difference of their
mean colours lies in ``[eps1 * R, eps2 * R]`` and prints
``R = [(beta_1 - 1) r + alpha_1, (beta_2 - 1) g + alpha_2, (beta_3 - 1) b + alpha_3]``.
That vector has alpha and beta swapped: Tian et al.'s tricolor attenuation model,
in the linear form the paper itself uses as eq. (1), says a surface lit by daylight
has ``T_H = alpha_H t_H + beta_H`` where ``t_H`` is its value in shadow, so the
attenuation a real shadow causes is::

    D_H = T_H - t_H = (alpha_H - 1) t_H + beta_H        (H = R, G, B)

which is what ``R`` must be: with ``alpha ~ (2.2, 2.0, 1.7)`` and ``beta ~ (25, 15, 8)``
the printed form predicts ``24 r + 2.2`` for red, a shadow 24 times darker than the
lit surface, which no 8-bit image can show.
We evaluate ``R`` at the mean colour ``t`` of the candidate shadow region ``R_d`` and
read ``subset of [eps1 R, eps2 R]`` channel-wise: with ``d = mean(R_u) - mean(R_d)``,

    verified  <=>  eps1 * R_H <= d_H <= eps2 * R_H   for H = R, G, B.

The box constrains both the size and the direction of ``d`` (each channel's
``d_H / R_H`` in ``[eps1, eps2]``): the shadow must be darker in every channel, by an
amount and with a red/green/blue balance that a blocked sun can explain (blue is
attenuated least because skylight is blue). Tian et al. give no numbers for
``eps1, eps2`` (the paper calls them empirical). Defaults ``eps1 = 0.25, eps2 = 4``
accept a quarter to four times the model's attenuation, symmetric in log: wide,
because ``R_u`` (the lit bank) and ``R_d`` (shadow on water) are different surfaces,
so the single-surface model can only hold roughly. Uniform, noisy or unshadowed
scenes give ``d ~ 0`` or a negative channel and fail the lower bound; a bright blue
sky above a dark band fails the blue upper bound.

HSV ablation (paper, "Comparison with other methods")
------------------------------------------------------
The paper replaces shadow verification by "shadow detection based on HSV colour space
transformation" without details. We use the classic single-image HSV criterion of
Tsai (2006): shadows have low value and relatively high hue, so the ratio
``(H + 1) / (V + 1)`` (both on 0..255) is thresholded with Otsu's method.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from .base import check_plane, validate_image


@dataclass(frozen=True)
class ShadowCheck:
    """Outcome of :func:`verify_shadow`.

    Attributes
    ----------
    ok : bool
        True when the pair is a verified (non-shadow, shadow) pair.
    ratio : (3,) tuple of float
        ``d_H / R_H`` per channel (R, G, B).
    reason : str
        Why verification failed; empty when ``ok``.
    """

    ok: bool
    ratio: tuple[float, float, float]
    reason: str


def tam_attenuation(
    shadow_rgb: np.ndarray, alpha: tuple[float, float, float], beta: tuple[float, float, float]
) -> np.ndarray:
    """Attenuation vector ``R`` of eq. (6) (corrected), ``(alpha_H - 1) t_H + beta_H``.

    Parameters
    ----------
    shadow_rgb : (3,) array_like
        Mean colour ``t`` of the shadow region.

    Returns
    -------
    (3,) ndarray of float64
        Expected non-shadow minus shadow difference per channel.
    """
    t = np.asarray(shadow_rgb, dtype=np.float64).reshape(3)
    return (np.asarray(alpha, dtype=np.float64) - 1.0) * t + np.asarray(beta, dtype=np.float64)


def verify_shadow(
    nonshadow_rgb: np.ndarray,
    shadow_rgb: np.ndarray,
    alpha: tuple[float, float, float],
    beta: tuple[float, float, float],
    eps1: float,
    eps2: float,
) -> ShadowCheck:
    """Eq. (6): is ``shadow_rgb`` a cast shadow relative to ``nonshadow_rgb``?

    Parameters
    ----------
    nonshadow_rgb, shadow_rgb : (3,) array_like
        Mean colours of ``R_u`` (above the line) and ``R_d`` (below).
    alpha, beta : 3 floats
        Linear shadow model of eq. (1).
    eps1, eps2 : float
        Bounds on ``d_H / R_H`` (see module docstring).

    Returns
    -------
    ShadowCheck
    """
    d = np.asarray(nonshadow_rgb, dtype=np.float64).reshape(3) - np.asarray(
        shadow_rgb, dtype=np.float64
    ).reshape(3)
    expected = tam_attenuation(shadow_rgb, alpha, beta)
    if not np.all(expected > 0):
        return ShadowCheck(False, (0.0, 0.0, 0.0), "attenuation model is not positive")
    ratio = d / expected
    rt = tuple(round(float(r), 4) for r in ratio)
    names = "RGB"
    if np.all((ratio >= eps1) & (ratio <= eps2)):
        return ShadowCheck(True, rt, "")
    if np.all(d <= 0):
        why = "the region below the line is not darker than the region above"
    elif np.any(ratio < eps1):
        weak = "".join(n for n, r in zip(names, ratio, strict=True) if r < eps1)
        why = f"too little attenuation in channel(s) {weak} for a cast shadow"
    else:
        strong = "".join(n for n, r in zip(names, ratio, strict=True) if r > eps2)
        why = f"more attenuation in channel(s) {strong} than a cast shadow explains"
    return ShadowCheck(
        False, rt, f"no verified shadow below the line (eq. 6): {why}; d/R = {list(rt)}"
    )


def region_rgb_means(
    image: np.ndarray, domain: np.ndarray, y: np.ndarray
) -> tuple[np.ndarray, np.ndarray, int, int]:
    """Mean colours of the domain above and below a per-column boundary.

    Parameters
    ----------
    image : (H, W, 3) ndarray of uint8
        RGB image.
    domain : (H, W) ndarray of bool
        Pixels taking part (the segmented image's support).
    y : (W,) ndarray of float
        Boundary rows; a pixel is above when its centre ``i + 0.5 < y[j]``.

    Returns
    -------
    mean_u, mean_d : (3,) ndarray of float64
        Mean RGB above and below (zeros for an empty side).
    n_u, n_d : int
        Pixel counts.
    """
    validate_image(image)
    check_plane(domain, "domain")
    centres = np.arange(image.shape[0], dtype=np.float64)[:, None] + 0.5
    above = centres < y[None, :]
    out = []
    for part in (above & domain, ~above & domain):
        mask = part.view(np.uint8)
        n = cv2.countNonZero(mask)
        mean = np.array(cv2.mean(image, mask)[:3]) if n else np.zeros(3)
        out += [mean, n]
    return out[0], out[2], out[1], out[3]


def hsv_shadow_mask(image: np.ndarray) -> np.ndarray:
    """Single-image HSV shadow detection (Tsai 2006 ratio map, Otsu threshold).

    Parameters
    ----------
    image : (H, W, 3) ndarray of uint8
        RGB image.

    Returns
    -------
    (H, W) ndarray of bool
        True where the pixel is classified as shadow; all False when the ratio map is
        flat (nothing to separate).
    """
    validate_image(image)
    hsv = cv2.cvtColor(image, cv2.COLOR_RGB2HSV)
    hue = hsv[..., 0].astype(np.float32) * (255.0 / 179.0)
    val = hsv[..., 2].astype(np.float32)
    ratio = (hue + 1.0) / (val + 1.0)
    lo, hi = float(ratio.min()), float(ratio.max())
    if not hi > lo:
        return np.zeros(image.shape[:2], dtype=bool)
    r8 = np.round((ratio - lo) * (255.0 / (hi - lo))).astype(np.uint8)
    t, _ = cv2.threshold(r8, 0, 255, cv2.THRESH_BINARY | cv2.THRESH_OTSU)
    return r8 > t


def check_hsv_shadow(
    shadow: np.ndarray, domain: np.ndarray, y: np.ndarray, min_contrast: float
) -> tuple[bool, float, str]:
    """HSV ablation's acceptance test: more detected shadow below the line than above.

    Parameters
    ----------
    shadow, domain : (H, W) ndarray of bool
        HSV shadow mask and the segmented domain.
    y : (W,) ndarray of float
        Candidate boundary.
    min_contrast : float
        Required difference of the shadow fractions below and above the line.

    Returns
    -------
    ok : bool
    contrast : float
        Shadow fraction below minus above.
    reason : str
    """
    check_plane(shadow, "shadow")
    centres = np.arange(shadow.shape[0], dtype=np.float64)[:, None] + 0.5
    above = centres < y[None, :]
    up, down = above & domain, ~above & domain
    f_u = float((shadow & up).sum()) / max(int(up.sum()), 1)
    f_d = float((shadow & down).sum()) / max(int(down.sum()), 1)
    contrast = f_d - f_u
    if contrast >= min_contrast:
        return True, contrast, ""
    return (
        False,
        contrast,
        f"HSV shadow detection found no shadow region below the line "
        f"(shadow fraction below {f_d:.2f}, above {f_u:.2f})",
    )
