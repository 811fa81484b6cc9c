"""``detect-waterline``: run a registered detector on image files.

Output: with ``--json OUT``, one JSON object per image (``image``, ``width``, ``height``,
``method``, ``status``, ``reason``, ``y`` with ``null`` where there is no waterline,
``model``, ``params``, ``elapsed_s``); a single image gives one object, several give a
JSON list in the order given. ``--json -`` writes to stdout. Without ``--json`` one
summary line per image is printed. Files are written atomically (temporary file,
then ``os.replace``) with the mode the umask gives; only regular files are
replaced (a device, FIFO, symbolic link or an input image at an output path is
refused). Every input is checked (exists, a regular file, size, PNG header)
and decoded once, one at a time, before any detection runs, so a bad input
leaves no partial output; detection then decodes them again one at a time,
so memory does not grow with their number. The JSON is written last.

Limits (:mod:`detector.limits`): at most 2048 x 2048 pixels and 256 MiB per file.

Errors (unreadable file, not 8-bit RGB, too large, unknown method or parameter)
print one line ``detect-waterline: error: ...`` on stderr and exit with status 2.
"""

from __future__ import annotations

import argparse
import json
import os
import stat
import sys
from pathlib import Path
from typing import Any, NoReturn

import cv2
import numpy as np

from . import available_methods, get_detector
from .base import MIN_SIZE, rgb_from_decoded, unavailable_reason
from .limits import (
    MAX_IMAGE_BYTES,
    MAX_IMAGE_PIXELS,
    ImageLimitError,
    check_image_file,
    check_pixels,
)
from .overlay import encode_png, label_for, overlay, write_atomic

PROG = "detect-waterline"

EXAMPLES = f"""\
examples:
  detect-waterline frame.png
  detect-waterline frame.png --method line-global --json out.json
  detect-waterline data/*/image.png --method curve --overlay overlays/ --json -
  detect-waterline frame.png --param eps1=0.3 --param "L0=[0, 150]"
  detect-waterline --list-methods

limits: at most {MAX_IMAGE_PIXELS} pixels (2048x2048) and {MAX_IMAGE_BYTES >> 20} MiB per image.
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
    p.add_argument(
        "images",
        nargs="*",
        metavar="IMAGE",
        help="8-bit image files (PNG, JPEG, ...; grey is repeated, alpha dropped)",
    )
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
    """Read an 8-bit image file as ``(H, W, 3)`` uint8 RGB; ``UsageError`` otherwise.

    Grey is repeated into three channels and an alpha channel dropped, as
    ``waterline-eval`` reads its images (:func:`detector.base.rgb_from_decoded`).
    """
    try:
        check_image_file(path)
        img = cv2.imread(path, cv2.IMREAD_UNCHANGED)
    except ImageLimitError as err:
        raise UsageError(str(err)) from None
    except cv2.error:
        raise UsageError(f"cannot read {path!r}: OpenCV refused to decode it") from None
    if img is None:
        raise UsageError(f"cannot read {path!r}: not an image OpenCV can decode")
    if img.dtype != np.uint8:
        raise UsageError(f"{path!r} has {img.dtype} samples; expected 8-bit")
    channels = 1 if img.ndim == 2 else img.shape[2]
    if channels not in (1, 3, 4):
        raise UsageError(f"{path!r} has {channels} channel(s); expected grey, RGB or RGBA")
    h, w = img.shape[:2]
    if h < MIN_SIZE or w < MIN_SIZE:
        raise UsageError(f"{path!r} is {w}x{h}; detectors need at least {MIN_SIZE}x{MIN_SIZE}")
    try:
        check_pixels(w, h, repr(path))
    except ImageLimitError as err:
        raise UsageError(str(err)) from None
    return rgb_from_decoded(img)


def overlay_names(paths: list[str], method: str) -> list[str]:
    """Overlay file names ``<stem>.<method>.png``, unique: ``-<n>`` is added on any clash.

    Examples
    --------
    >>> overlay_names(["d1/a.png", "d2/a.png", "a-1.png"], "curve")
    ['a.curve.png', 'a-1.curve.png', 'a-1-1.curve.png']
    """
    names: list[str] = []
    taken: set[str] = set()
    for path in paths:
        stem = Path(path).stem
        name, n = f"{stem}.{method}.png", 0
        while name in taken:
            n += 1
            name = f"{stem}-{n}.{method}.png"
        taken.add(name)
        names.append(name)
    return names


def check_output_file(path: str | os.PathLike, inputs: list[str], what: str) -> None:
    """Refuse to replace anything but a regular file that is not one of the inputs."""
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        return
    except OSError as err:
        raise UsageError(f"{what} {str(path)!r}: {err.strerror}") from None
    if stat.S_ISLNK(st.st_mode):
        raise UsageError(f"{what} {str(path)!r} is a symbolic link; refusing to replace it")
    if not stat.S_ISREG(st.st_mode):
        raise UsageError(
            f"{what} {str(path)!r} exists and is not a regular file; refusing to replace it"
        )
    for image in inputs:
        try:
            same = os.path.samefile(path, image)
        except OSError:
            continue
        if same:
            raise UsageError(f"{what} {str(path)!r} is the input image {image!r}")


def check_params(spec: Any, params: dict[str, Any]) -> None:
    """Build the parameters once, naming the offending ``--param`` key in any error."""
    try:
        spec.make_params(**params)
        return
    except (ValueError, TypeError) as exc:
        message = str(exc)
    defaults = spec.make_params()
    for key, value in params.items():
        default = getattr(defaults, key, None)
        numeric = isinstance(default, (int, float)) and not isinstance(default, bool)
        if numeric and (isinstance(value, bool) or not isinstance(value, (int, float))):
            raise UsageError(f"--param {key}: expected a number, got {value!r}")
    raise UsageError(f"--param {', '.join(params)}: {message}")


def run(argv: list[str] | None = None) -> int:
    """Parse ``argv``, run, write outputs; return the exit status (``UsageError`` escapes)."""
    args = build_parser().parse_args(argv)
    if args.list_methods:
        for name in available_methods():
            why = unavailable_reason(name)
            note = f" [cannot run: {why}]" if why else ""
            print(f"{name:14s} {get_detector(name).summary}{note}")
        return 0
    if not args.images:
        raise UsageError("no IMAGE given (see --help)")
    try:
        spec = get_detector(args.method)
        params = parse_params(args.param)
    except (ValueError, TypeError) as exc:
        raise UsageError(str(exc)) from None
    check_params(spec, params)
    why = unavailable_reason(args.method, **params)
    if why:
        raise UsageError(why)
    for path in args.images:
        try:
            check_image_file(path)
        except ImageLimitError as err:
            raise UsageError(str(err)) from None
    for path in args.images:  # decode each once, keep none: a bad one stops all
        read_rgb(path)
    if args.json and args.json != "-":
        check_output_file(args.json, args.images, "--json")
    names = overlay_names(args.images, args.method)
    if args.overlay:
        out_dir = Path(args.overlay)
        if out_dir.exists() and not out_dir.is_dir():
            raise UsageError(f"--overlay {args.overlay!r} is not a directory")
        for name in names:
            check_output_file(out_dir / name, args.images, "--overlay file")
        out_dir.mkdir(parents=True, exist_ok=True)
    records = []
    for path, name in zip(args.images, names, strict=True):
        image = read_rgb(path)  # one image in memory at a time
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
        del image
    if args.json:
        payload = records[0] if len(records) == 1 else records
        text = json.dumps(payload, allow_nan=False) + "\n"
        if args.json == "-":
            sys.stdout.write(text)
        else:
            check_output_file(args.json, args.images, "--json")  # again: detection took time
            write_atomic(args.json, text.encode())
    return 0


def main(argv: list[str] | None = None) -> int:
    """Console entry point: exit status 0, or 2 with one ``error:`` line on stderr."""
    try:
        return run(argv)
    except UsageError as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # stdout closed by its reader (``| head``): stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except OSError as exc:
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"{PROG}: error: {where}{exc.strerror or exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
