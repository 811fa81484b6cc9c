"""Sets of annotated images as :class:`Frame` records, for ``waterline-compare``.

Two folder kinds are read here, kept deliberately small: a MaSTr1325-layout
folder (``NNNN.jpg|png`` + ``NNNNm.png``; ids 0 land, 1 water, 2 sky, 4 ignore;
truth by the mask rule of :mod:`groundtruth.mask_truth`) and a ``render-scenes``
or ``waterline-sweep`` folder (``image.png``, ``labels_mastr.png``, exact
``waterline.json``). Any other reader only has to yield :class:`Frame` or
:class:`Skipped` records.
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import NamedTuple

import cv2
import numpy as np

from groundtruth.mask_truth import waterline_from_mask

MASTR_WATER, MASTR_SKY, MASTR_IGNORE = 1, 2, 4
MASTR_VALUES = {0, MASTR_WATER, MASTR_SKY, MASTR_IGNORE}
IMAGE_SUFFIXES = (".jpg", ".jpeg", ".png")


class Frame(NamedTuple):
    """One annotated image; ``sky`` and ``ignore`` are None where the set has no such class."""

    name: str
    image: np.ndarray  # (H, W, 3) uint8 RGB
    water: np.ndarray  # (H, W) bool
    sky: np.ndarray | None  # (H, W) bool
    truth: np.ndarray  # (W,) float rows, NaN where none
    ignore: np.ndarray | None = None


class Skipped(NamedTuple):
    """A record a reader could not turn into a :class:`Frame`, and why."""

    name: str
    reason: str


class SetError(ValueError):
    """A folder that is not a readable set (one line, for the CLI)."""


def _read_rgb(path: Path) -> np.ndarray:
    img = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if img is None:
        raise OSError(f"cannot read image {path.name}")
    return cv2.cvtColor(img, cv2.COLOR_BGR2RGB)


def _read_mask(path: Path) -> np.ndarray:
    mask = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if mask is None:
        raise OSError(f"cannot read mask {path.name}")
    if mask.ndim == 3:
        raise OSError(f"mask {path.name} has colour channels; expected one channel of ids")
    return mask


def mastr_pairs(folder: Path) -> list[tuple[Path, Path]]:
    """(image, mask) paths of a MaSTr1325-layout folder, sorted by name."""
    images = [
        p
        for p in Path(folder).iterdir()
        if p.suffix.lower() in IMAGE_SUFFIXES and not re.search(r"m$", p.stem)
    ]
    return [(p, p.with_name(f"{p.stem}m.png")) for p in sorted(images)]


def read_mastr_frame(image_path: Path, mask_path: Path) -> Frame | Skipped:
    """One MaSTr1325 pair (ids 0 land, 1 water, 2 sky, 4 ignore) as a :class:`Frame`."""
    name = image_path.name
    try:
        if not mask_path.exists():
            return Skipped(name, f"no mask {mask_path.name}")
        image, mask = _read_rgb(image_path), _read_mask(mask_path)
    except OSError as err:
        return Skipped(name, str(err))
    if mask.shape != image.shape[:2]:
        mw, mh = mask.shape[1], mask.shape[0]
        iw, ih = image.shape[1], image.shape[0]
        return Skipped(name, f"mask is {mw}x{mh} px but the image is {iw}x{ih} px")
    unknown = set(np.unique(mask).tolist()) - MASTR_VALUES
    if unknown:
        return Skipped(name, f"unknown mask values {sorted(unknown)[:5]} (MaSTr: 0, 1, 2, 4)")
    water, ignore = mask == MASTR_WATER, mask == MASTR_IGNORE
    sky = mask == MASTR_SKY
    return Frame(
        name,
        image,
        water,
        sky if sky.any() else None,
        waterline_from_mask(water, ignore if ignore.any() else None),
        ignore if ignore.any() else None,
    )


def synthetic_folders(folder: Path) -> list[Path]:
    """Sample folders of a ``render-scenes`` dataset or a ``waterline-sweep`` folder."""
    from sweeps.dataset import MANIFEST, completed_samples

    folder = Path(folder)
    if (folder / "sweep.json").exists():
        meta = json.loads((folder / "sweep.json").read_text(encoding="utf-8"))
        samples = Path(meta["samples_dir"])
        # A relative samples_dir was relative to the sweep's working directory;
        # fall back on the default OUT/samples when that is not here.
        folder = samples if samples.exists() else folder / "samples"
    if not (folder / MANIFEST).exists():
        raise SetError(f"{folder} has no {MANIFEST}")
    return [folder / sid for sid in sorted(completed_samples(folder))]


def read_synthetic_frame(folder: Path) -> Frame | Skipped:
    """A rendered sample (image.png, labels_mastr.png, waterline.json) as a :class:`Frame`."""
    try:
        image = _read_rgb(folder / "image.png")
        labels = _read_mask(folder / "labels_mastr.png")
        data = json.loads((folder / "waterline.json").read_text(encoding="utf-8"))
        truth = np.array([np.nan if v is None else float(v) for v in data["y"]], np.float64)
    except (OSError, ValueError, KeyError, TypeError) as err:
        return Skipped(folder.name, f"unreadable sample: {err}")
    if labels.shape != image.shape[:2] or truth.shape != (image.shape[1],):
        return Skipped(folder.name, "labels_mastr.png or waterline.json does not fit image.png")
    return Frame(folder.name, image, labels == MASTR_WATER, labels == MASTR_SKY, truth)


def open_set(folder: str | Path) -> tuple[str, list[Callable[[], Frame | Skipped]]]:
    """Recognise a folder and return (kind, one loader per record).

    Raises
    ------
    SetError
        The folder is missing, or holds neither layout, or no record.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise SetError(f"{folder} is not a folder")
    if (folder / "sweep.json").exists() or (folder / "manifest.jsonl").exists():
        kind = "synthetic"
        loaders = [lambda f=f: read_synthetic_frame(f) for f in synthetic_folders(folder)]
    else:
        kind = "mastr"
        loaders = [lambda p=p, m=m: read_mastr_frame(p, m) for p, m in mastr_pairs(folder)]
    if not loaders:
        raise SetError(
            f"{folder} holds no samples: expected a MaSTr-layout folder (NNNN.jpg + "
            "NNNNm.png) or a render-scenes / waterline-sweep folder (manifest.jsonl)"
        )
    return kind, loaders


def rescale_frame(frame: Frame, height_px: int) -> Frame:
    """Resize a frame to ``height_px`` rows (area filter; masks nearest; rows scaled)."""
    h, w = frame.image.shape[:2]
    if h == height_px:
        return frame
    s = height_px / h
    size = (max(1, round(w * s)), height_px)
    width_px = size[0]

    def nearest(mask):
        if mask is None:
            return None
        return cv2.resize(mask.astype(np.uint8), size, interpolation=cv2.INTER_NEAREST) > 0

    cols = np.clip(((np.arange(width_px) + 0.5) / s).astype(int), 0, w - 1)
    return Frame(
        frame.name,
        cv2.resize(frame.image, size, interpolation=cv2.INTER_AREA),
        nearest(frame.water),
        nearest(frame.sky),
        frame.truth[cols] * s,
        nearest(frame.ignore),
    )


def iter_frames(folder: str | Path) -> Iterator[Frame | Skipped]:
    """Every record of a folder :func:`open_set` recognises, loaded one at a time."""
    for load in open_set(folder)[1]:
        yield load()
