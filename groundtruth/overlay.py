"""Pictures for eyes: the image with the waterline(s) drawn and shadows tinted."""

from __future__ import annotations

import cv2
import numpy as np

from groundtruth.shadows import SHADOW_CLASSES

GT_COLOUR = (40, 255, 40)
DETECTION_COLOURS = [(255, 60, 60), (255, 200, 0), (0, 200, 255), (255, 0, 255), (255, 255, 255)]
TINT = {
    "umbra": (255, 140, 0),
    "umbra_water": (255, 40, 40),
    "penumbra": (255, 220, 0),
    "penumbra_water": (255, 0, 200),
    "self_shadow": (140, 0, 255),
}
SHIFT = 4  # cv2 fixed-point bits: sub-pixel polylines


def _polylines(y: np.ndarray) -> list[np.ndarray]:
    """Runs of finite rows as (K, 1, 2) int32 point arrays in 1/16 px units."""
    x = np.arange(len(y)) + 0.5
    ok = np.isfinite(y)
    runs, start = [], None
    for j in range(len(y) + 1):
        if j < len(y) and ok[j]:
            start = j if start is None else start
        elif start is not None:
            pts = np.stack([x[start:j], y[start:j]], axis=1) * (1 << SHIFT)
            runs.append(np.round(pts).astype(np.int32).reshape(-1, 1, 2))
            start = None
    return runs


def draw_waterline(image: np.ndarray, y: np.ndarray, colour, thickness: int = 1) -> np.ndarray:
    """Draw a per-column waterline (NaN = gap) on a copy of an (H, W, 3) RGB image.

    Points are placed at (j + 0.5, y[j]) in the image convention; cv2's pixel
    (x, y) integer coordinate is the pixel centre, hence the -0.5 shift.
    """
    out = np.ascontiguousarray(image.copy())
    for run in _polylines(np.asarray(y, dtype=np.float64) - 0.5):
        run[:, 0, 0] -= 1 << (SHIFT - 1)  # x: j + 0.5 -> j in cv2 centre coordinates
        if len(run) == 1:
            cv2.circle(out, tuple(run[0, 0]), 1 << SHIFT, colour, -1, cv2.LINE_AA, SHIFT)
        else:
            cv2.polylines(out, [run], False, colour, thickness, cv2.LINE_AA, SHIFT)
    return out


def tint_shadows(image: np.ndarray, shadow: np.ndarray, alpha: float = 0.35) -> np.ndarray:
    """Blend shadow-class colours into the image (lit and sky untouched)."""
    out = image.astype(np.float32)
    for name, rgb in TINT.items():
        sel = shadow == SHADOW_CLASSES[name]
        out[sel] = (1 - alpha) * out[sel] + alpha * np.asarray(rgb, np.float32)
    return np.clip(np.rint(out), 0, 255).astype(np.uint8)


def groundtruth_overlay(
    image: np.ndarray,
    y_truth: np.ndarray,
    shadow: np.ndarray | None = None,
    detections: dict[str, np.ndarray] | None = None,
    legend: bool = True,
) -> np.ndarray:
    """The sample's ``overlay.png``: shadows tinted, GT in green, detections in colours."""
    out = tint_shadows(image, shadow) if shadow is not None else image.copy()
    for k, (name, y) in enumerate((detections or {}).items()):
        colour = DETECTION_COLOURS[k % len(DETECTION_COLOURS)]
        out = draw_waterline(out, y, colour)
        if legend:
            cv2.putText(
                out, name, (4, 24 + 12 * k), cv2.FONT_HERSHEY_SIMPLEX, 0.35, colour, 1, cv2.LINE_AA
            )
    out = draw_waterline(out, y_truth, GT_COLOUR)
    if legend:
        cv2.putText(
            out, "ground truth", (4, 12), cv2.FONT_HERSHEY_SIMPLEX, 0.35, GT_COLOUR, 1, cv2.LINE_AA
        )
    return out
