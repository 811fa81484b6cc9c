"""Drawing detections on images, and atomic file writes.

Rows are drawn at sub-pixel precision (OpenCV ``shift`` of 4 bits): a point
``(x, y)`` in continuous image coordinates is OpenCV's ``(x - 0.5, y - 0.5)``, since
OpenCV puts pixel centres on integers.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Sequence
from pathlib import Path

import cv2
import numpy as np

from .base import validate_image

_SHIFT = 4
RED = (255, 40, 40)
GREEN = (40, 220, 40)
YELLOW = (255, 220, 0)


def draw_rows(
    image: np.ndarray, y: np.ndarray, colour: tuple[int, int, int] = RED, thickness: int = 1
) -> np.ndarray:
    """Draw a per-column waterline onto a copy of ``image``.

    Parameters
    ----------
    image : (H, W, 3) ndarray of uint8
        RGB image.
    y : (W,) ndarray of float
        Rows at ``x = j + 0.5``; NaN columns break the polyline.
    colour : RGB triple
    thickness : int

    Returns
    -------
    (H, W, 3) ndarray of uint8
    """
    validate_image(image)
    out = np.ascontiguousarray(image).copy()
    y = np.asarray(y, dtype=np.float64)
    finite = np.isfinite(y)
    if not finite.any():
        return out
    x = np.arange(y.size, dtype=np.float64)  # = (j + 0.5) - 0.5
    pts = np.stack([x, y - 0.5], axis=1) * (1 << _SHIFT)
    # split into runs of consecutive finite columns
    edges = np.flatnonzero(np.diff(np.concatenate(([0], finite.view(np.int8), [0]))))
    runs = [
        np.rint(pts[s:e]).astype(np.int32) for s, e in zip(edges[::2], edges[1::2], strict=True)
    ]
    cv2.polylines(out, runs, False, colour, thickness, cv2.LINE_AA, _SHIFT)
    return out


def overlay(
    image: np.ndarray,
    y: np.ndarray,
    label: str = "",
    truth: np.ndarray | None = None,
) -> np.ndarray:
    """Image with the detection (red), optional truth (green) and a text label.

    Parameters
    ----------
    image : (H, W, 3) ndarray of uint8
    y : (W,) ndarray of float
        Detected rows (NaN where none).
    label : str
        Drawn at the top-left (e.g. method and status).
    truth : (W,) ndarray of float, optional

    Returns
    -------
    (H, W, 3) ndarray of uint8
        RGB.
    """
    validate_image(image)
    out = image
    if truth is not None:
        out = draw_rows(out, truth, GREEN)
    out = draw_rows(out, y, RED)
    if label:
        font, scale = cv2.FONT_HERSHEY_SIMPLEX, max(0.4, image.shape[0] / 600.0)
        (tw, th), base = cv2.getTextSize(label, font, scale, 1)
        cv2.rectangle(out, (0, 0), (tw + 8, th + base + 6), (0, 0, 0), cv2.FILLED)
        cv2.putText(out, label, (4, th + 3), font, scale, YELLOW, 1, cv2.LINE_AA)
    return out


def current_umask() -> int:
    """The process umask, read without changing it where Linux allows (thread-safe)."""
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def write_atomic(path: str | os.PathLike, data: bytes) -> None:
    """Write ``data`` to ``path`` via a temporary file in the same folder and ``os.replace``.

    The file gets the mode a plain ``open()`` would give it (0666 minus the umask),
    not the 0600 of the temporary file.
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        os.fchmod(fd, 0o666 & ~current_umask())
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def encode_png(image: np.ndarray) -> bytes:
    """PNG bytes of an RGB ``(H, W, 3)`` uint8 image."""
    validate_image(image)
    ok, buf = cv2.imencode(".png", cv2.cvtColor(image, cv2.COLOR_RGB2BGR))
    if not ok:
        raise ValueError("PNG encoding failed")
    return buf.tobytes()


def label_for(method: str, status: str, extra: Sequence[str] = ()) -> str:
    """Short overlay label: ``"wei2018: ok"`` plus any extra words."""
    return " ".join([f"{method}: {status}", *extra])
