"""Atomic file writes and image I/O (PNG via OpenCV, EXR via Mitsuba's Bitmap).

Every write goes to a temporary file in the target's folder and is moved
into place with :func:`os.replace`, so a killed run never leaves a
half-written file under its final name. Files get the mode a plain
``open()`` gives (0666 minus the umask, normally 0644), not the 0600 of
:func:`tempfile.mkstemp`, so datasets can be shared with other users and
with Dask workers.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any

import cv2
import numpy as np


def current_umask() -> int:
    """The process umask, read from /proc where possible (``os.umask`` is not thread-safe).

    ``detector.overlay.current_umask`` is the same function: detector/ imports
    nothing of ours, and importing it here would load every detector.
    """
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


def file_mode() -> int:
    """Mode of new files: 0666 minus the process umask."""
    return 0o666 & ~current_umask()


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (same-folder temp file + rename)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        os.fchmod(fd, file_mode())
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def atomic_write_text(path: str | os.PathLike, text: str) -> None:
    atomic_write_bytes(path, text.encode("utf-8"))


def atomic_write_json(path: str | os.PathLike, data: Any) -> None:
    atomic_write_text(path, json.dumps(data, indent=2, allow_nan=False) + "\n")


def encode_png(image: np.ndarray) -> bytes:
    """PNG bytes of an (H, W, 3) RGB or (H, W) uint8/uint16 array (deterministic)."""
    if image.ndim == 3:
        if image.shape[2] != 3:
            raise ValueError(f"expected (H, W, 3) RGB, got {image.shape}")
        image = cv2.cvtColor(np.ascontiguousarray(image), cv2.COLOR_RGB2BGR)
    ok, buf = cv2.imencode(".png", image, [cv2.IMWRITE_PNG_COMPRESSION, 6])
    if not ok:  # pragma: no cover
        raise OSError("PNG encoding failed")
    return buf.tobytes()


def write_png(path: str | os.PathLike, image: np.ndarray) -> None:
    atomic_write_bytes(path, encode_png(image))


def read_png(path: str | os.PathLike, rgb: bool = True) -> np.ndarray:
    """Read a PNG; (H, W, 3) RGB uint8 for colour files, (H, W) for grey ones."""
    img = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if img is None:
        raise OSError(f"cannot read image {path}")
    if img.ndim == 3 and rgb:
        img = cv2.cvtColor(img[..., :3], cv2.COLOR_BGR2RGB)
    return img


def write_exr(path: str | os.PathLike, array: np.ndarray) -> None:
    """Write a float32 (H, W) or (H, W, C) array as OpenEXR, atomically."""
    from render.backend import mitsuba

    mi = mitsuba()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    arr = np.ascontiguousarray(np.asarray(array, dtype=np.float32))
    if arr.ndim == 2:
        arr = arr[..., None]
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=".exr", dir=path.parent)
    os.close(fd)
    try:
        mi.Bitmap(arr).write(tmp)
        os.chmod(tmp, file_mode())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def read_exr(path: str | os.PathLike) -> np.ndarray:
    """Read an OpenEXR file as float32 (H, W, C)."""
    from render.backend import mitsuba

    mi = mitsuba()
    arr = np.array(mi.Bitmap(str(path)), dtype=np.float32)
    return arr[..., None] if arr.ndim == 2 else arr
