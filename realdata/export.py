"""``export-dataset``: our samples in the MaSTr1325 or LaRS layout.

MaSTr1325 (the layout WaSR-style trainers read): ``NNNN.png`` (or ``.jpg``)
plus ``NNNNm.png`` with ids 0 obstacle/land, 1 water, 2 sky. We never need
MaSTr's "ignore" id 4: every pixel's class is known exactly.

LaRS (what ``lars_evaluator`` reads, its config keys in brackets):
``images/NAME.png`` [IMAGE_SUBDIR], ``semantic_masks/NAME.png`` ids 0/1/2
[SEMANTIC_MASK_SUBDIR], ``panoptic_masks/NAME.png`` [PANOPTIC_MASK_SUBDIR],
``panoptic_annotations.json`` in COCO panoptic form [PANOPTIC_ANN_FILE] and
``image_list.txt``, one name per line [SUBSET_LIST]. A panoptic mask stores
segment id ``R + 256 G + 65536 B``; its R channel is the LaRS category (1
static obstacle, 3 water, 5 sky, 11 boat/ship), which the evaluator reads
directly. Each boat instance of ``instances.png`` becomes one "thing" segment,
so the evaluator's dynamic-obstacle metrics count our boats.

Both layouts also get ``export.json``: name -> source sample id, and the
legend. The export is built in a hidden sibling folder and moved into place
in one rename, so a killed export leaves OUT as it was.
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
import tempfile
from pathlib import Path
from typing import Any, NoReturn

import cv2
import numpy as np

from sweeps.io import atomic_write_json, atomic_write_text, encode_png

PROG = "export-dataset"
FORMATS = ("mastr", "lars")
BOAT_LABEL = 7  # scenes.semantics.SEMANTIC_IDS["boat"]
LARS_STUFF = {0: 1, 1: 3, 2: 5}  # MaSTr id -> LaRS category: static obstacle, water, sky
LARS_BOAT = 11
LARS_CATEGORIES = [
    {"id": 1, "name": "static_obstacle", "isthing": 0},
    {"id": 3, "name": "water", "isthing": 0},
    {"id": 5, "name": "sky", "isthing": 0},
    {"id": 11, "name": "boat", "isthing": 1},
    {"id": 12, "name": "row_boat", "isthing": 1},
    {"id": 13, "name": "paddle_board", "isthing": 1},
    {"id": 14, "name": "buoy", "isthing": 1},
    {"id": 15, "name": "swimmer", "isthing": 1},
    {"id": 16, "name": "animal", "isthing": 1},
    {"id": 17, "name": "float", "isthing": 1},
    {"id": 19, "name": "other", "isthing": 1},
]


class ExportError(ValueError):
    """Bad export input (one line, for the CLI)."""


def read_source(folder: Path) -> dict[str, np.ndarray]:
    """Image, MaSTr labels, semantic labels and instances of one sample folder."""
    out = {}
    for key, name, flags in (
        ("image", "image.png", cv2.IMREAD_COLOR),
        ("mastr", "labels_mastr.png", cv2.IMREAD_UNCHANGED),
        ("labels", "labels.png", cv2.IMREAD_UNCHANGED),
        ("instances", "instances.png", cv2.IMREAD_UNCHANGED),
    ):
        img = cv2.imread(str(folder / name), flags)
        if img is None:
            raise ExportError(f"sample {folder.name}: {name} is missing or unreadable")
        out[key] = img
    out["image"] = cv2.cvtColor(out["image"], cv2.COLOR_BGR2RGB)
    if any(out[k].shape[:2] != out["image"].shape[:2] for k in ("mastr", "labels", "instances")):
        raise ExportError(f"sample {folder.name}: label images differ in size from image.png")
    return out


def panoptic(mastr: np.ndarray, labels: np.ndarray, instances: np.ndarray):
    """LaRS panoptic mask and segments of one sample.

    Parameters
    ----------
    mastr, labels : (H, W) uint8 ndarrays
        MaSTr ids and our semantic ids.
    instances : (H, W) uint16 ndarray
        Object instance ids (boats are split by them).

    Returns
    -------
    mask : (H, W, 3) uint8 ndarray
        RGB with segment id ``R + 256 G + 65536 B`` (R = category).
    segments : list of dict
        COCO panoptic ``segments_info``: id, category_id, area, bbox [x, y, w, h], iscrowd.
    """
    if not mastr.shape == labels.shape == instances.shape or mastr.ndim != 2:
        raise ValueError(f"masks must share one (H, W) shape: {mastr.shape}, {labels.shape}")
    seg = np.zeros(mastr.shape, np.int64)
    for mid, cat in LARS_STUFF.items():
        seg[mastr == mid] = cat
    boats = (labels == BOAT_LABEL) & (mastr == 0)
    for k, inst in enumerate(np.unique(instances[boats]), start=1):
        seg[boats & (instances == inst)] = LARS_BOAT + 256 * k
    segments = []
    for sid in np.unique(seg):
        ys, xs = np.nonzero(seg == sid)
        x0, y0 = int(xs.min()), int(ys.min())
        bbox = [x0, y0, int(xs.max()) - x0 + 1, int(ys.max()) - y0 + 1]
        segments.append(
            {"id": int(sid), "category_id": int(sid % 256), "area": int(xs.size), "bbox": bbox}
            | {"iscrowd": 0}
        )
    rgb = np.stack([seg % 256, (seg // 256) % 256, seg // 65536], axis=-1).astype(np.uint8)
    return rgb, segments


def _encode(image: np.ndarray, image_format: str) -> bytes:
    if image_format == "png":
        return encode_png(image)
    ok, buf = cv2.imencode(
        ".jpg", cv2.cvtColor(image, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, 95]
    )
    if not ok:  # pragma: no cover
        raise OSError("JPEG encoding failed")
    return buf.tobytes()


def write_mastr(dst: Path, name: str, src: dict, image_format: str) -> None:
    (dst / f"{name}.{image_format}").write_bytes(_encode(src["image"], image_format))
    (dst / f"{name}m.png").write_bytes(encode_png(src["mastr"]))


def write_lars(dst: Path, name: str, src: dict, image_format: str) -> list[dict[str, Any]]:
    (dst / "images" / f"{name}.{image_format}").write_bytes(_encode(src["image"], image_format))
    (dst / "semantic_masks" / f"{name}.png").write_bytes(encode_png(src["mastr"]))
    rgb, segments = panoptic(src["mastr"], src["labels"], src["instances"])
    (dst / "panoptic_masks" / f"{name}.png").write_bytes(encode_png(rgb))
    return segments


def _replace_folder(tmp: Path, out: Path) -> None:
    """Move the finished ``tmp`` to ``out``; an old ``out`` goes only after that."""
    old = None
    if out.exists():
        old = out.with_name(f".{out.name}.old.{os.getpid()}")
        os.replace(out, old)
    os.replace(tmp, out)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


def export_dataset(
    src: Path, fmt: str, out: Path, image_format: str = "png", progress: bool = True
) -> int:
    """Export every complete sample of ``src``; returns the number exported."""
    from tqdm import tqdm

    from realdata.frames import SetError, synthetic_folders

    try:
        folders = synthetic_folders(src)
    except SetError as err:
        raise ExportError(f"{src}: not a render-scenes or waterline-sweep folder ({err})") from None
    if not folders:
        raise ExportError(f"{src}: no complete samples")
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".tmp", dir=out.parent))
    try:
        if fmt == "lars":
            for sub in ("images", "semantic_masks", "panoptic_masks"):
                (tmp / sub).mkdir()
        names, images, annotations = {}, [], []
        for k, folder in enumerate(tqdm(folders, unit="sample", disable=not progress)):
            name = f"{k:04d}"
            data = read_source(folder)
            names[name] = folder.name
            if fmt == "mastr":
                write_mastr(tmp, name, data, image_format)
                continue
            segments = write_lars(tmp, name, data, image_format)
            h, w = data["image"].shape[:2]
            images.append({"id": k, "file_name": f"{name}.{image_format}", "width": w, "height": h})
            annotations.append(
                {"image_id": k, "file_name": f"{name}.png", "segments_info": segments}
            )
        if fmt == "lars":
            atomic_write_text(tmp / "image_list.txt", "".join(f"{n}\n" for n in names))
            atomic_write_json(
                tmp / "panoptic_annotations.json",
                {"images": images, "annotations": annotations, "categories": LARS_CATEGORIES},
            )
        atomic_write_json(
            tmp / "export.json",
            {"format": fmt, "source": str(src), "samples": names, "semantic_ids": LARS_LEGEND},
        )
        _replace_folder(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return len(folders)


LARS_LEGEND = {"obstacle": 0, "water": 1, "sky": 2}

EXAMPLES = """\
examples:
  export-dataset out/dataset --format mastr out/mastr      # NNNN.png + NNNNm.png
  export-dataset out/demo --format lars out/lars           # a waterline-sweep folder
  export-dataset out/dataset --format mastr out/mastr --image-format jpg --overwrite
"""


def fail(message: str) -> NoReturn:
    print(f"{PROG}: error: {message}", file=sys.stderr)
    sys.exit(2)


def build_parser() -> argparse.ArgumentParser:
    from sweeps.cli_errors import OneLineParser

    p = OneLineParser(
        prog=PROG,
        epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Write the samples of a render-scenes or waterline-sweep folder in the "
        "MaSTr1325 or LaRS layout (images + semantic masks 0 obstacle, 1 water, 2 sky).",
    )
    p.add_argument("src", help="render-scenes dataset or waterline-sweep folder")
    p.add_argument("--format", required=True, choices=FORMATS, help="target layout")
    p.add_argument("out", help="output folder (must be empty or absent)")
    p.add_argument("--image-format", default="png", choices=("png", "jpg"), help="(default: png)")
    p.add_argument("--overwrite", action="store_true", help="replace a non-empty OUT")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    src, out = Path(args.src), Path(args.out)
    if not src.is_dir():
        fail(f"{src} is not a folder")
    if out.exists() and not out.is_dir():
        fail(f"{out} exists and is not a folder")
    if out.is_dir() and any(out.iterdir()) and not args.overwrite:
        fail(f"{out} is not empty; pass --overwrite to replace it")
    s_abs, o_abs = src.resolve(), out.resolve()
    if o_abs == s_abs or s_abs in o_abs.parents or o_abs in s_abs.parents:
        fail(f"{out} and the source {src} overlap; export into a separate folder")
    try:
        n = export_dataset(src, args.format, out, args.image_format, not args.quiet)
    except ExportError as err:
        fail(str(err))
    print(f"{PROG}: {n} samples -> {out} ({args.format} layout)", file=sys.stderr)
    return 0
