"""Sets of annotated images as :class:`Frame` records, for ``waterline-compare``.

Two folder kinds are read here: a real set in any layout ``waterline-eval``
reads (:mod:`realdata.layouts`: MaSTr1325, LaRS, generic; truth by the mask
rule of :mod:`groundtruth.mask_truth`) and a ``render-scenes`` or
``waterline-sweep`` folder (``image.png``, ``labels_mastr.png``, exact
``waterline.json``). Any other reader only has to yield :class:`Frame` or
:class:`Skipped` records.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import NamedTuple

import cv2
import numpy as np

from groundtruth.mask_truth import waterline_from_mask

MASTR_WATER, MASTR_SKY, MASTR_IGNORE = 1, 2, 4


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


def read_pair_frame(image_path: Path, mask_path: Path | None, coding=None) -> Frame | Skipped:
    """One image/mask pair, decoded by a :class:`realdata.layouts.MaskCoding` (MaSTr default)."""
    from realdata.layouts import MASTR, BadInput, decode_mask, read_mask, read_rgb

    coding = coding or MASTR
    name = Path(image_path).name
    try:
        if mask_path is None or not Path(mask_path).exists():
            return Skipped(name, "no mask")
        image, mask = read_rgb(str(image_path)), read_mask(str(mask_path))
    except (OSError, BadInput) as err:
        return Skipped(name, str(err))
    if mask.shape[:2] != image.shape[:2]:
        mw, mh = mask.shape[1], mask.shape[0]
        iw, ih = image.shape[1], image.shape[0]
        return Skipped(name, f"mask is {mw}x{mh} px but the image is {iw}x{ih} px")
    try:
        decoded = decode_mask(mask, coding, Path(mask_path).name)
    except BadInput as err:
        return Skipped(name, str(err))
    sky = decoded.sky if decoded.sky is not None and decoded.sky.any() else None
    ignore = decoded.ignore if decoded.ignore is not None and decoded.ignore.any() else None
    return Frame(
        name, image, decoded.water, sky, waterline_from_mask(decoded.water, ignore), ignore
    )


def read_mastr_frame(image_path: Path, mask_path: Path) -> Frame | Skipped:
    """One MaSTr1325 pair (ids 0 land, 1 water, 2 sky, 4 ignore) as a :class:`Frame`."""
    return read_pair_frame(image_path, mask_path)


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


def open_set(
    folder: str | Path, coding=None, layout: str | None = None, mask_suffix: str = "_mask"
) -> tuple[str, list[Callable[[], Frame | Skipped]]]:
    """Recognise a folder and return (kind, one loader per record).

    A ``render-scenes`` / ``waterline-sweep`` folder is ``synthetic``; anything
    else is read with :func:`realdata.layouts.find_pairs` (MaSTr1325, LaRS or
    generic, as ``waterline-eval`` reads it) and decoded with ``coding`` (by
    default the layout's own ids; the generic layout needs one).

    Raises
    ------
    SetError
        The folder is missing, or holds no layout, or no record.
    """
    from realdata.layouts import LARS, MASTR, LayoutError, find_pairs

    folder = Path(folder)
    if not folder.is_dir():
        raise SetError(f"{folder} is not a folder")
    if (folder / "sweep.json").exists() or (folder / "manifest.jsonl").exists():
        loaders = [lambda f=f: read_synthetic_frame(f) for f in synthetic_folders(folder)]
        if not loaders:
            raise SetError(f"{folder} holds no complete samples")
        return "synthetic", loaders
    try:
        kind, pairs = find_pairs(folder, layout, mask_suffix)
    except LayoutError as err:
        raise SetError(str(err)) from None
    if coding is None:
        if kind == "generic":
            raise SetError(f"{folder}: generic layout; give --water-value or --water-colour")
        coding = MASTR if kind == "mastr" else LARS
    loaders = [
        lambda p=p: read_pair_frame(Path(p.image), p.mask and Path(p.mask), coding)
        for p in pairs
        if p.image
    ]
    if not loaders:
        raise SetError(f"{folder} holds no images")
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
