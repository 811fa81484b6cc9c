"""The camera's sensor pipeline: linear radiance -> 8-bit RGB.

Stages, in order (all deterministic given the spec):

1. Sanitise: NaN/inf -> 0, negatives -> 0 (sunsky radiance can be slightly
   negative in sRGB for some sun colours).
2. Auto-exposure, a camera-like AGC with a fixed rule: luminance
   ``Y = 0.2126 R + 0.7152 G + 0.0722 B`` is clipped at its
   ``metering_clip_percentile`` (so a few sun glints or the sun disk do not
   dominate), averaged, and the image is scaled so that this mean maps to
   ``exposure_target * 2**ev_bias`` (0.18 would be mid grey; default 0.15). With auto-exposure
   off the scale is ``manual_exposure``.
3. Optional optical blur: a Gaussian of ``blur_sigma_px`` on linear values.
4. Response: clip to [0, 1] and apply the sRGB transfer curve.
5. Noise in the output domain, as measured on 8-bit video: Gaussian with
   variance ``read_noise_dn**2 + shot_noise_gain * value_dn``, drawn from the
   spec's ``sensor`` random stream.
6. Quantise: round to the nearest integer, clip to [0, 255], uint8.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from scenes.spec import SensorSpec

LUMA = np.array([0.2126, 0.7152, 0.0722], dtype=np.float64)


@dataclass(frozen=True)
class SensorOutput:
    """8-bit image and the exposure that produced it."""

    image: np.ndarray
    exposure: float
    metered_luminance: float


def srgb_oetf(linear: np.ndarray) -> np.ndarray:
    """sRGB transfer curve of values in [0, 1] (IEC 61966-2-1).

    Examples
    --------
    >>> srgb_oetf(np.array([0.0, 0.0031308, 0.18, 1.0])).round(4).tolist()
    [0.0, 0.0404, 0.4614, 1.0]
    """
    x = np.clip(linear, 0.0, 1.0)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1.0 / 2.4) - 0.055)


def metered_luminance(radiance: np.ndarray, clip_percentile: float) -> float:
    """Mean luminance after clipping at the given percentile, (H, W, 3) -> float."""
    lum = radiance.astype(np.float64) @ LUMA
    cap = float(np.percentile(lum, clip_percentile))
    return float(np.mean(np.minimum(lum, cap)))


def auto_exposure(radiance: np.ndarray, sensor: SensorSpec) -> tuple[float, float]:
    """(scale, metered value) applied to linear radiance by the AGC rule above."""
    metered = metered_luminance(radiance, sensor.metering_clip_percentile)
    if not sensor.auto_exposure:
        return sensor.manual_exposure, metered
    if metered <= 1e-12:
        return sensor.manual_exposure, metered
    return sensor.exposure_target * 2.0**sensor.ev_bias / metered, metered


def sanitize(radiance: np.ndarray) -> np.ndarray:
    """Float32 copy with NaN/inf and negative values set to 0."""
    out = np.nan_to_num(np.asarray(radiance, dtype=np.float32), nan=0.0, posinf=0.0, neginf=0.0)
    return np.maximum(out, 0.0)


def apply_sensor(
    radiance: np.ndarray, sensor: SensorSpec, rng: np.random.Generator
) -> SensorOutput:
    """Run the whole pipeline on an (H, W, 3) linear radiance image.

    Parameters
    ----------
    radiance : (H, W, 3) float ndarray
    sensor : SensorSpec
    rng : numpy Generator
        The spec's ``sensor`` stream; used for noise only.

    Returns
    -------
    SensorOutput
        ``image`` is (H, W, 3) uint8 RGB.
    """
    if radiance.ndim != 3 or radiance.shape[2] != 3:
        raise ValueError(f"radiance must have shape (H, W, 3), got {radiance.shape}")
    rad = sanitize(radiance)
    scale, metered = auto_exposure(rad, sensor)
    linear = rad * np.float32(scale)
    if sensor.blur_sigma_px > 0.0:
        linear = cv2.GaussianBlur(
            linear, (0, 0), sensor.blur_sigma_px, borderType=cv2.BORDER_REFLECT
        )
    value = srgb_oetf(linear.astype(np.float64)) * 255.0
    if sensor.read_noise_dn > 0.0 or sensor.shot_noise_gain > 0.0:
        std = np.sqrt(sensor.read_noise_dn**2 + sensor.shot_noise_gain * value)
        value = value + std * rng.standard_normal(value.shape)
    image = np.clip(np.rint(value), 0, 255).astype(np.uint8)
    return SensorOutput(image, float(scale), metered)
