"""Folders of real photographs with annotated masks: finding the pairs, decoding masks.

Layouts (``--layout``; detected when only one fits):

``mastr``
    MaSTr1325: ``NNNN.jpg`` (any image extension) beside ``NNNNm.png``; mask ids
    0 obstacle/land, 1 water, 2 sky, 4 ignore.
``lars``
    LaRS: ``images/NAME.jpg`` and ``semantic_masks/NAME.png``; ids 0 obstacle,
    1 water, 2 sky, 255 ignore.
``generic``
    ``images/`` + ``masks/`` folders paired by file stem, or one folder of
    ``NAME.ext`` + ``NAME<suffix>.png`` (``--mask-suffix``, default ``_mask``); the
    water is ``--water-value N`` (a grey id) or ``--water-colour R,G,B`` (colour
    annotations, within ``--colour-tolerance`` in RGB distance). Any other value
    or colour is "not water".

Every problem with one file pair is a :class:`BadInput` of a known kind, so the
evaluation can count it and go on.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from detector.base import MIN_SIZE, rgb_from_decoded

IMAGE_EXTS = (".jpg", ".jpeg", ".png", ".bmp", ".tif", ".tiff")
LAYOUTS = ("mastr", "lars", "generic")
BAD_KINDS = ("unreadable", "no_mask", "no_image", "size_mismatch", "unknown_values")


class LayoutError(ValueError):
    """The folder matches no layout, or more than one (a CLI error)."""


class BadInput(Exception):
    """One image/mask pair cannot be scored; ``kind`` is one of :data:`BAD_KINDS`."""

    def __init__(self, kind: str, message: str):
        super().__init__(message)
        self.kind = kind


@dataclass(frozen=True)
class MaskCoding:
    """How a layout's masks say water, sky and ignore."""

    layout: str
    water_values: tuple[int, ...] = ()
    sky_values: tuple[int, ...] = ()
    ignore_values: tuple[int, ...] = ()
    known_values: tuple[int, ...] | None = None  # None: any value is allowed
    water_colour: tuple[int, int, int] | None = None
    colour_tolerance: float = 0.0

    def describe(self) -> str:
        if self.water_colour is not None:
            return f"{self.layout}: water RGB {self.water_colour} +- {self.colour_tolerance:g}"
        return f"{self.layout}: water id {','.join(map(str, self.water_values))}"


MASTR = MaskCoding("mastr", (1,), (2,), (4,), (0, 1, 2, 4))
LARS = MaskCoding("lars", (1,), (2,), (255,), (0, 1, 2, 255))


@dataclass(frozen=True)
class Pair:
    """One image and its mask; ``None`` where a partner is missing."""

    key: str
    image: str | None
    mask: str | None


@dataclass(frozen=True)
class DecodedMask:
    """(H, W) bool arrays of a decoded annotation; ``sky`` is None without a sky class."""

    water: np.ndarray
    ignore: np.ndarray | None
    sky: np.ndarray | None


def _images_in(folder: Path) -> list[Path]:
    return sorted(p for p in folder.iterdir() if p.is_file() and p.suffix.lower() in IMAGE_EXTS)


def _pair_folders(images: Path, masks: Path) -> list[Pair]:
    imgs = {p.stem: p for p in _images_in(images)}
    msks = {p.stem: p for p in _images_in(masks)}
    return [
        Pair(stem, str(imgs[stem]) if stem in imgs else None, str(msks.get(stem) or "") or None)
        for stem in sorted(set(imgs) | set(msks))
    ]


def _pair_suffix(root: Path, suffix: str) -> list[Pair]:
    files = _images_in(root)
    masks = {p.stem[: -len(suffix)]: p for p in files if p.stem.endswith(suffix)}
    imgs = {p.stem: p for p in files if not p.stem.endswith(suffix)}
    return [
        Pair(
            stem,
            str(imgs[stem]) if stem in imgs else None,
            str(masks[stem]) if stem in masks else None,
        )
        for stem in sorted(set(imgs) | set(masks))
    ]


def _candidates(root: Path, mask_suffix: str) -> dict[str, list[Pair]]:
    """Pairs of every layout that fits ``root`` (at least one mask found)."""
    found: dict[str, list[Pair]] = {}
    if (root / "images").is_dir() and (root / "semantic_masks").is_dir():
        found["lars"] = _pair_folders(root / "images", root / "semantic_masks")
    if (root / "images").is_dir() and (root / "masks").is_dir():
        found["generic"] = _pair_folders(root / "images", root / "masks")
    mastr = [p for p in _pair_suffix(root, "m") if p.mask and Path(p.mask).suffix == ".png"]
    if any(p.image for p in mastr):
        found["mastr"] = [p for p in _pair_suffix(root, "m")]
    generic = _pair_suffix(root, mask_suffix)
    if "generic" not in found and any(p.image and p.mask for p in generic):
        found["generic"] = generic
    return found


def find_pairs(
    root: str | Path, layout: str | None = None, mask_suffix: str = "_mask"
) -> tuple[str, list[Pair]]:
    """The layout of ``root`` and its image/mask pairs, sorted by key.

    Parameters
    ----------
    root : folder
    layout : {"mastr", "lars", "generic"}, optional
        Force a layout; by default the one layout that fits.
    mask_suffix : str
        Mask file stem suffix of the flat generic layout.

    Raises
    ------
    LayoutError
        ``root`` is not a folder, no layout fits, or several fit and none was chosen.
    """
    root = Path(root)
    if not root.is_dir():
        raise LayoutError(f"{root} is not a folder")
    if layout is not None and layout not in LAYOUTS:
        raise LayoutError(f"unknown layout {layout!r}; known: {', '.join(LAYOUTS)}")
    found = _candidates(root, mask_suffix)
    if layout is not None:
        if layout not in found:
            raise LayoutError(f"{root} has no image/mask pairs in the {layout} layout")
        return layout, found[layout]
    if not found:
        raise LayoutError(
            f"{root}: no image/mask pairs found (MaSTr NNNN.jpg + NNNNm.png, LaRS images/ + "
            f"semantic_masks/, or images/ + masks/, or NAME{mask_suffix}.png)"
        )
    if len(found) > 1:
        raise LayoutError(
            f"{root} fits several layouts ({', '.join(sorted(found))}); choose with --layout"
        )
    ((name, pairs),) = found.items()
    return name, pairs


def read_rgb(path: str) -> np.ndarray:
    """An image file as (H, W, 3) uint8 RGB (grey repeated, alpha dropped); else BadInput."""
    img = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if img is None:
        raise BadInput("unreadable", f"{path}: cannot be decoded as an image")
    if img.dtype != np.uint8:
        raise BadInput("unreadable", f"{path}: {img.dtype} samples, expected 8-bit")
    if img.ndim == 3 and img.shape[2] not in (3, 4):
        raise BadInput("unreadable", f"{path}: {img.shape[2]} channels, expected grey or RGB")
    h, w = img.shape[:2]
    if h < MIN_SIZE or w < MIN_SIZE:
        raise BadInput(
            "unreadable", f"{path}: {w}x{h}, detectors need at least {MIN_SIZE}x{MIN_SIZE}"
        )
    return rgb_from_decoded(img)


def read_mask(path: str) -> np.ndarray:
    """A mask file as (H, W) integer ids or (H, W, 3) RGB; BadInput when unreadable."""
    m = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if m is None:
        raise BadInput("unreadable", f"{path}: cannot be decoded as a mask image")
    if m.ndim == 3:
        m = cv2.cvtColor(m[..., :3], cv2.COLOR_BGR2RGB)
        if np.array_equal(m[..., 0], m[..., 1]) and np.array_equal(m[..., 0], m[..., 2]):
            m = m[..., 0]
    return m


def decode_mask(mask: np.ndarray, coding: MaskCoding, name: str = "mask") -> DecodedMask:
    """Water, ignore and sky of a mask under ``coding``.

    Parameters
    ----------
    mask : (H, W) integer or (H, W, 3) uint8 RGB ndarray
    coding : MaskCoding

    Raises
    ------
    BadInput
        ``unknown_values``: ids outside the layout's set, or colour where ids are expected.
    """
    if mask.ndim not in (2, 3):
        raise BadInput("unknown_values", f"{name}: shape {mask.shape} is not a mask")
    if coding.water_colour is not None:
        rgb = mask if mask.ndim == 3 else np.repeat(mask[..., None], 3, axis=2)
        dist = np.linalg.norm(
            rgb.astype(np.float32) - np.asarray(coding.water_colour, np.float32), axis=2
        )
        return DecodedMask(dist <= coding.colour_tolerance, None, None)
    if mask.ndim == 3:
        raise BadInput(
            "unknown_values", f"{name}: colour mask, the {coding.layout} layout has grey ids"
        )
    if coding.known_values is not None:
        values = np.unique(mask)
        unknown = np.setdiff1d(values, coding.known_values)
        if unknown.size:
            shown = ", ".join(map(str, unknown[:6].tolist())) + (
                ", ..." if unknown.size > 6 else ""
            )
            raise BadInput(
                "unknown_values",
                f"{name}: values {shown} are not {coding.layout} ids "
                f"({', '.join(map(str, coding.known_values))})",
            )

    def member(values: tuple[int, ...]) -> np.ndarray | None:
        return np.isin(mask, values) if values else None

    return DecodedMask(
        np.isin(mask, coding.water_values), member(coding.ignore_values), member(coding.sky_values)
    )
