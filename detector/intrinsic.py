"""Intrinsic (shadow-invariant) gray image of Wei & He 2018, eqs. (1)-(5).

Tian et al.'s linear shadow model, eq. (1), relates a channel value ``T_H`` outside a
shadow to the same surface's value ``t_H`` inside it: ``T_H = alpha_H t_H + beta_H``.
Subtracting the fixed point ``beta_H / (1 - alpha_H)`` (eq. 2) and taking logarithms
(eq. 3) turns the shadow into an additive ``log(alpha_H)`` per channel, which the
combination of eq. (4) cancels::

    log(R - beta_1/(1-alpha_1)) + log(G - beta_2/(1-alpha_2)) - eta log(B - beta_3/(1-alpha_3))

With the paper's alpha ~ (2.2, 2.0, 1.7) and beta ~ (25, 15, 8) the offsets are
``-beta/(1-alpha) ~ (20, 15, 11)`` and ``eta ~ 2``, which gives eq. (5)::

    log((R + 20) (G + 15) / (B + 11)^2)

Mapping to 0..255
-----------------
The paper thresholds a histogram over 0..255 (its Fig. 3) but does not say how the
real-valued eq. (5) reaches that range. The default here is the *fixed analytic
range* of eq. (5) over all uint8 inputs: ``lo = log(o1 o2 / (255 + o3)^eta)`` (black
R, G, white B) maps to 0 and ``hi = log((255 + o1)(255 + o2) / o3^eta)`` maps to 255.
It is image-independent, so a threshold keeps one meaning across frames, one
saturated pixel cannot stretch the histogram, and a one-colour image needs no
special case. The price is that natural images use only a band of ~40-80 of the 256
bins, which is plenty for the ~10^5 pixels of a frame. ``mode="minmax"`` (what
MATLAB's ``mat2gray`` would do) stretches each image's own 0.5-99.5 percentile range
instead.
"""

from __future__ import annotations

import functools
import math

import cv2
import numpy as np

from .base import validate_image

#: Paper values (Section "Intrinsic transformation"), after Tian et al. 2009.
PAPER_ALPHA = (2.2, 2.0, 1.7)
PAPER_BETA = (25.0, 15.0, 8.0)
#: The rounded offsets and exponent the paper actually uses in eq. (5).
PAPER_OFFSETS = (20.0, 15.0, 11.0)
PAPER_ETA = 2.0
#: ITU-R BT.601 luma weights (MATLAB ``rgb2gray``), the "traditional gray image".
LUMA_WEIGHTS = (0.298936, 0.587043, 0.114021)


def offsets_from_linear_model(
    alpha: tuple[float, float, float], beta: tuple[float, float, float]
) -> tuple[float, float, float]:
    """Offsets ``-beta_H / (1 - alpha_H)`` of eq. (2), one per channel.

    ``(2.2, 2.0, 1.7)`` and ``(25, 15, 8)`` give ``(20.83, 15.0, 11.43)``; the paper rounds
    them to ``(20, 15, 11)``.
    """
    if any(a == 1.0 for a in alpha):
        raise ValueError(f"alpha must differ from 1 in every channel, got {alpha}")
    return tuple(-b / (1.0 - a) for a, b in zip(alpha, beta, strict=True))


def eta_from_alpha(alpha: tuple[float, float, float]) -> float:
    """Exponent of eq. (4): ``log(a1)/log(a2) + log(a2)/log(a3)`` (2.44 for the paper's alpha)."""
    la = [math.log(a) for a in alpha]
    if la[1] == 0.0 or la[2] == 0.0:
        raise ValueError(f"alpha_2 and alpha_3 must differ from 1, got {alpha}")
    return la[0] / la[1] + la[1] / la[2]


def _log_luts(offsets: tuple[float, float, float]) -> np.ndarray:
    """``log(v + o_c)`` for every uint8 value ``v`` and channel ``c``: (1, 256, 3) float32."""
    offs = np.asarray(offsets, dtype=np.float64)
    if offs.shape != (3,) or not np.all(offs > 0):
        raise ValueError(
            f"intrinsic offsets must be 3 values > 0 (eq. 4 takes logs), got {offsets}"
        )
    return np.log(np.arange(256, dtype=np.float64)[:, None] + offs)[None].astype(np.float32)


@functools.lru_cache(maxsize=8)
def _channel_log_luts(offsets: tuple[float, float, float]) -> tuple[np.ndarray, ...]:
    """The three tables of :func:`_log_luts`, each ``(256,)`` float32, contiguous, read-only."""
    luts = _log_luts(offsets)
    out = tuple(np.ascontiguousarray(luts[0, :, c]) for c in range(3))
    for a in out:
        a.flags.writeable = False
    return out


def _combine(image: np.ndarray, offsets, weights: list[float]) -> np.ndarray:
    """``w0 log(R + o1) + w1 log(G + o2) + w2 log(B + o3) [+ w3]`` per pixel, float32."""
    logs = cv2.LUT(image, _log_luts(offsets))
    return cv2.transform(logs, np.array([weights], dtype=np.float32))


def log_chromaticity(
    image: np.ndarray,
    offsets: tuple[float, float, float] = PAPER_OFFSETS,
    eta: float = PAPER_ETA,
) -> np.ndarray:
    """Eq. (4) / eq. (5) per pixel, natural logarithm, unmapped.

    Parameters
    ----------
    image : (H, W, 3) ndarray of uint8
        RGB image.
    offsets : 3 floats
        ``-beta_H / (1 - alpha_H)`` added to R, G, B (paper: 20, 15, 11).
    eta : float
        Weight of the blue term (paper: 2).

    Returns
    -------
    (H, W) ndarray of float32
        ``log(R + o1) + log(G + o2) - eta * log(B + o3)``.
    """
    validate_image(image)
    if float(eta) == 2.0:
        # the same sums as the transform below, (log R + log G) - 2 log B in float32 (the
        # product by 2 is exact), on per-channel planes: 1.4x faster (the 3-channel look-up
        # into float32 is OpenCV's slow path); equal on all 2^24 RGB triples
        # (tests/detector/test_detector_robust_fast.py)
        lut_r, lut_g, lut_b = _channel_log_luts(tuple(float(o) for o in offsets))
        r, g, b = cv2.split(image)
        logs_rg = cv2.add(cv2.LUT(r, lut_r), cv2.LUT(g, lut_g))
        return cv2.scaleAdd(cv2.LUT(b, lut_b), -2.0, logs_rg)
    # eq. (4): one table look-up per channel, then a per-pixel linear combination
    return _combine(image, offsets, [1.0, 1.0, -eta])


def analytic_range(
    offsets: tuple[float, float, float] = PAPER_OFFSETS, eta: float = PAPER_ETA
) -> tuple[float, float]:
    """Smallest and largest value of eq. (4) over all uint8 RGB triples (``eta >= 0``)."""
    o1, o2, o3 = offsets
    lo = math.log(o1) + math.log(o2) - eta * math.log(255.0 + o3)
    hi = math.log(255.0 + o1) + math.log(255.0 + o2) - eta * math.log(o3)
    return lo, hi


def to_byte_range(
    values: np.ndarray,
    offsets: tuple[float, float, float] = PAPER_OFFSETS,
    eta: float = PAPER_ETA,
    mode: str = "fixed",
) -> np.ndarray:
    """Map eq. (4) values onto the paper's 0..255 histogram axis.

    Parameters
    ----------
    values : (H, W) ndarray of float
        Output of :func:`log_chromaticity`.
    mode : {"fixed", "minmax"}
        ``"fixed"``: the analytic range of :func:`analytic_range` (default, see module
        docstring). ``"minmax"``: the image's 0.5 and 99.5 percentiles; a flat image
        maps to all zeros.

    Returns
    -------
    (H, W) ndarray of float32
        Values in ``[0, 255]``.
    """
    if mode == "fixed":
        lo, hi = analytic_range(offsets, eta)
    elif mode == "minmax":
        lo, hi = (float(v) for v in np.percentile(values, (0.5, 99.5)))
    else:
        raise ValueError(f"intrinsic mapping mode must be 'fixed' or 'minmax', got {mode!r}")
    if not hi > lo:
        return np.zeros(values.shape, dtype=np.float32)
    return np.clip((values - lo) * (255.0 / (hi - lo)), 0.0, 255.0).astype(np.float32)


def intrinsic_image(
    image: np.ndarray,
    offsets: tuple[float, float, float] = PAPER_OFFSETS,
    eta: float = PAPER_ETA,
    mode: str = "fixed",
) -> np.ndarray:
    """The paper's intrinsic gray image on 0..255 (eq. 5 then :func:`to_byte_range`).

    Parameters
    ----------
    image : (H, W, 3) ndarray of uint8
        RGB image.
    offsets, eta
        As :func:`log_chromaticity`.
    mode : {"fixed", "minmax"}
        As :func:`to_byte_range`.

    Returns
    -------
    (H, W) ndarray of float32
        Bluish pixels (sky, bright water) dark, reddish/greenish ones (banks) bright.
    """
    validate_image(image)
    if mode != "fixed":
        return to_byte_range(log_chromaticity(image, offsets, eta), offsets, eta, mode)
    lo, hi = analytic_range(offsets, eta)
    k = 255.0 / (hi - lo)
    # eq. (5) and the fixed linear map in one pass; clip only absorbs float rounding
    out = _combine(image, offsets, [k, k, -eta * k, -lo * k])
    return np.clip(out, 0.0, 255.0, out=out)


def luma(image: np.ndarray) -> np.ndarray:
    """BT.601 gray image, ``(H, W) float32`` on 0..255 (the energy's intensity ``I_s``)."""
    validate_image(image)
    return cv2.transform(image.astype(np.float32), np.array([LUMA_WEIGHTS], dtype=np.float32))
