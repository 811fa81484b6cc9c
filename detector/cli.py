"""``detect-waterline``: run a registered detector on image files.

Output: with ``--json OUT``, one JSON object per image (``image``, ``width``, ``height``,
``method``, ``status``, ``reason``, ``y`` with ``null`` where there is no waterline,
``model``, ``params``, ``elapsed_s``); a single image gives one object, several give a
JSON list in the order given. ``--json -`` writes to stdout. Without ``--json`` one
summary line per image is printed. Files are written atomically (temporary file,
then ``os.replace``). All images are read and checked before any detection runs, so
a bad input leaves no partial output.

Errors (unreadable file, not 8-bit RGB, unknown method or parameter) print one line
``detect-waterline: error: ...`` on stderr and exit with status 2.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any, NoReturn

import cv2
import numpy as np

from . import available_methods, get_detector
from .base import MIN_SIZE
from .overlay import encode_png, label_for, overlay, write_atomic

PROG = "detect-waterline"

EXAMPLES = """\
examples:
  detect-waterline frame.png
  detect-waterline frame.png --method line-global --json out.json
  detect-waterline data/*/image.png --method curve --overlay overlays/ --json -
  detect-waterline frame.png --param eps1=0.3 --param "L0=[0, 150]"
  detect-waterline --list-methods
"""


class UsageError(Exception):
    """A problem with the command line or its inputs (exit status 2)."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:  # one line, no usage dump
        raise UsageError(message)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (exposed for documentation and tests)."""
    p = _Parser(
        prog=PROG,
        description="Detect the waterline in RGB images with a registered detector.",
        epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("images", nargs="*", metavar="IMAGE", help="8-bit RGB image files (PNG, ...)")
    p.add_argument("--method", default="wei2018", help="detector name (default: wei2018)")
    p.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a parameter; VALUE is parsed as JSON if it can be (repeatable)",
    )
    p.add_argument("--json", metavar="OUT", help="write results as JSON to OUT ('-': stdout)")
    p.add_argument("--overlay", metavar="DIR", help="write <image stem>.<method>.png overlays here")
    p.add_argument("--list-methods", action="store_true", help="list detectors and exit")
    return p


def parse_params(items: list[str]) -> dict[str, Any]:
    """``["k=v", ...]`` to a dict, values parsed as JSON where possible."""
    out: dict[str, Any] = {}
    for item in items:
        key, sep, raw = item.partition("=")
        if not sep or not key:
            raise UsageError(f"--param expects KEY=VALUE, got {item!r}")
        try:
            out[key] = json.loads(raw)
        except json.JSONDecodeError:
            out[key] = raw
    return out


def read_rgb(path: str) -> np.ndarray:
    """Read an 8-bit RGB image file as ``(H, W, 3)`` uint8 RGB; ``UsageError`` otherwise."""
    if not Path(path).is_file():
        raise UsageError(f"cannot read {path!r}: no such file")
    img = cv2.imread(path, cv2.IMREAD_UNCHANGED)
    if img is None:
        raise UsageError(f"cannot read {path!r}: not an image OpenCV can decode")
    if img.dtype != np.uint8:
        raise UsageError(f"{path!r} has {img.dtype} samples; expected 8-bit")
    channels = 1 if img.ndim == 2 else img.shape[2]
    if channels != 3:
        raise UsageError(f"{path!r} has {channels} channel(s); expected 3 (RGB)")
    h, w = img.shape[:2]
    if h < MIN_SIZE or w < MIN_SIZE:
        raise UsageError(f"{path!r} is {w}x{h}; detectors need at least {MIN_SIZE}x{MIN_SIZE}")
    return cv2.cvtColor(img, cv2.COLOR_BGR2RGB)


def overlay_names(paths: list[str], method: str) -> list[str]:
    """Overlay file names, ``<stem>.<method>.png``, made unique with ``-<n>`` when stems repeat."""
    names: list[str] = []
    seen: dict[str, int] = {}
    for path in paths:
        stem = Path(path).stem
        n = seen.get(stem, 0)
        seen[stem] = n + 1
        names.append(f"{stem}{'' if n == 0 else f'-{n}'}.{method}.png")
    return names


def run(argv: list[str] | None = None) -> int:
    """Parse ``argv``, run, write outputs; return the exit status (``UsageError`` escapes)."""
    args = build_parser().parse_args(argv)
    if args.list_methods:
        for name in available_methods():
            print(f"{name:14s} {get_detector(name).summary}")
        return 0
    if not args.images:
        raise UsageError("no IMAGE given (see --help)")
    try:
        spec = get_detector(args.method)
        params = parse_params(args.param)
        spec.make_params(**params)
    except (ValueError, TypeError) as exc:
        raise UsageError(str(exc)) from None
    images = [read_rgb(path) for path in args.images]
    if args.overlay:
        out_dir = Path(args.overlay)
        if out_dir.exists() and not out_dir.is_dir():
            raise UsageError(f"--overlay {args.overlay!r} is not a directory")
        out_dir.mkdir(parents=True, exist_ok=True)
    records = []
    names = overlay_names(args.images, args.method)
    for path, image, name in zip(args.images, images, names, strict=True):
        wl = spec(image, **params)
        h, w = image.shape[:2]
        records.append({"image": path, "width": w, "height": h, **wl.to_json_dict()})
        if args.overlay:
            words = [] if wl.ok else [wl.reason[:60]]
            picture = overlay(image, wl.y, label_for(args.method, wl.status, words))
            write_atomic(Path(args.overlay) / name, encode_png(picture))
        if args.json != "-":
            finite = wl.y[np.isfinite(wl.y)]
            where = f"mean row {finite.mean():.2f}" if finite.size else wl.reason
            print(f"{path}: {args.method} {wl.status} ({where}) {1e3 * wl.elapsed_s:.1f} ms")
    if args.json:
        payload = records[0] if len(records) == 1 else records
        text = json.dumps(payload, allow_nan=False) + "\n"
        if args.json == "-":
            sys.stdout.write(text)
        else:
            write_atomic(args.json, text.encode())
    return 0


def main(argv: list[str] | None = None) -> int:
    """Console entry point: exit status 0, or 2 with one ``error:`` line on stderr."""
    try:
        return run(argv)
    except UsageError as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
