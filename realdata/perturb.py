"""Perturbed copies of an annotated set, to measure how a detector holds up off its dev set.

A detector tuned on one camera meets others: noisier sensors, harder JPEG compression,
under- or overexposure, another white balance, other frame sizes and a rolling boat.
This module writes a copy of a set (MaSTr1325 or LaRS; out in the MaSTr1325 layout,
``<key>.png`` and its mask ``<key>m.png``, LaRS' ignore id 255 written as 4) with one or
more of these applied, in order, so that ``waterline-eval`` scores the same frames under
each. Geometric changes move the mask with the image (nearest neighbour, so the ids
survive); the others copy it unchanged.

Usage::

    python -m realdata.perturb data/garda out/garda_noise8 --apply noise:8
    python -m realdata.perturb data/garda out/garda_512 --apply size:512x384 --apply noise:8
    waterline-eval out/garda_noise8 --detectors water-edge --out out/eval_noise8

Kinds (``KIND:ARG``): ``noise:SIGMA`` (white Gaussian noise, levels per channel),
``blur:SIGMA`` (a Gaussian blur of that many pixels: defocus, a shaking boat),
``jpeg:QUALITY`` (1-100), ``exposure:STOPS`` (in linear light, e.g. -1), ``gains:R,G,B``
(per-channel gains in linear light), ``size:WxH`` (centre crop to that aspect, then an
area resize), ``roll:DEG`` (rotation about the centre, zoomed so no corner is empty).
Random numbers come from ``numpy.random.default_rng([seed, index])``: the same command
gives the same bytes.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable
from pathlib import Path

import cv2
import numpy as np

KINDS = ("noise", "blur", "jpeg", "exposure", "gains", "size", "roll")
GAMMA = 2.2  # the sRGB curve, approximately, for the changes made in linear light

Change = Callable[[np.ndarray, np.ndarray, np.random.Generator], tuple[np.ndarray, np.ndarray]]


class PerturbError(ValueError):
    """A perturbation that cannot be parsed or applied."""


def _linear(rgb: np.ndarray) -> np.ndarray:
    return (rgb.astype(np.float64) / 255.0) ** GAMMA


def _encoded(linear: np.ndarray) -> np.ndarray:
    return np.round(255.0 * np.clip(linear, 0.0, 1.0) ** (1.0 / GAMMA)).astype(np.uint8)


def parse_change(spec: str) -> Change:
    """One ``KIND:ARG`` (module docstring) as a function ``(rgb, mask, rng) -> (rgb, mask)``.

    Raises
    ------
    PerturbError
        Unknown kind or a bad argument.

    Examples
    --------
    >>> change = parse_change("exposure:-1")
    >>> rgb, mask = change(np.full((4, 4, 3), 200, np.uint8), np.ones((4, 4), np.uint8), None)
    >>> int(rgb[0, 0, 0]), int(mask.sum())
    (146, 16)
    """
    kind, _, arg = spec.partition(":")
    if kind not in KINDS or not arg:
        raise PerturbError(f"bad perturbation {spec!r}: use KIND:ARG, KIND one of {KINDS}")
    try:
        if kind == "noise":
            return _noise(float(arg))
        if kind == "blur":
            sigma = float(arg)
            if not 0.0 < sigma <= 20.0:
                raise ValueError("sigma in (0, 20]")
            return lambda rgb, mask, rng: (cv2.GaussianBlur(rgb, (0, 0), sigma), mask)
        if kind == "jpeg":
            return _jpeg(int(arg))
        if kind == "exposure":
            gain = 2.0 ** float(arg)
            return lambda rgb, mask, rng: (_encoded(_linear(rgb) * gain), mask)
        if kind == "gains":
            gains = np.array([float(v) for v in arg.split(",")])
            if gains.shape != (3,) or (gains <= 0).any():
                raise ValueError("three positive gains")
            return lambda rgb, mask, rng: (_encoded(_linear(rgb) * gains), mask)
        if kind == "size":
            w, h = (int(v) for v in arg.lower().split("x"))
            if w < 16 or h < 16:
                raise ValueError("at least 16x16")
            return _size(w, h)
        return _roll(float(arg))
    except ValueError as err:
        raise PerturbError(f"bad perturbation {spec!r}: {err}") from None


def _noise(sigma: float) -> Change:
    if not 0.0 < sigma <= 128.0:
        raise ValueError("sigma in (0, 128]")

    def change(rgb, mask, rng):
        noisy = rgb + rng.normal(0.0, sigma, rgb.shape)
        return np.clip(np.round(noisy), 0, 255).astype(np.uint8), mask

    return change


def _jpeg(quality: int) -> Change:
    if not 1 <= quality <= 100:
        raise ValueError("quality in 1..100")

    def change(rgb, mask, rng):
        ok, buf = cv2.imencode(".jpg", rgb[..., ::-1], [cv2.IMWRITE_JPEG_QUALITY, quality])
        return cv2.imdecode(buf, cv2.IMREAD_COLOR)[..., ::-1].copy(), mask

    return change


def _size(width: int, height: int) -> Change:
    def change(rgb, mask, rng):
        h, w = mask.shape
        if w * height > h * width:  # too wide: crop the sides
            cw = int(round(h * width / height))
            x0, y0, ch = (w - cw) // 2, 0, h
        else:
            ch = int(round(w * height / width))
            x0, y0, cw = 0, (h - ch) // 2, w
        rgb, mask = rgb[y0 : y0 + ch, x0 : x0 + cw], mask[y0 : y0 + ch, x0 : x0 + cw]
        return (
            cv2.resize(rgb, (width, height), interpolation=cv2.INTER_AREA),
            cv2.resize(mask, (width, height), interpolation=cv2.INTER_NEAREST_EXACT),
        )

    return change


def _roll(degrees: float) -> Change:
    if abs(degrees) > 30.0:
        raise ValueError("at most 30 degrees")

    def change(rgb, mask, rng):
        h, w = mask.shape
        c, s = math.cos(math.radians(degrees)), abs(math.sin(math.radians(degrees)))
        zoom = max(c + s * w / h, c + s * h / w)  # the rotated frame covers the old one
        m = cv2.getRotationMatrix2D((w / 2.0, h / 2.0), degrees, zoom)
        return (
            cv2.warpAffine(rgb, m, (w, h), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT),
            cv2.warpAffine(mask, m, (w, h), flags=cv2.INTER_NEAREST, borderMode=cv2.BORDER_REFLECT),
        )

    return change


def perturb_pair(
    rgb: np.ndarray, mask: np.ndarray, changes: list[Change], rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """``changes`` applied in order to an (H, W, 3) uint8 RGB image and its (H, W) mask."""
    if rgb.ndim != 3 or rgb.shape[2] != 3 or mask.shape != rgb.shape[:2]:
        raise PerturbError(f"need (H, W, 3) RGB and an (H, W) mask, got {rgb.shape}, {mask.shape}")
    for change in changes:
        rgb, mask = change(rgb, mask, rng)
    return rgb, mask


def perturb_set(src: Path, out: Path, specs: list[str], seed: int = 0, log=print) -> int:
    """Write the perturbed copy of every image/mask pair of ``src`` to ``out``; the count."""
    from realdata.layouts import LARS, MASTR, LayoutError, find_pairs
    from sweeps.io import atomic_write_json, write_png

    changes = [parse_change(s) for s in specs]
    if not changes:
        raise PerturbError("give at least one --apply KIND:ARG")
    try:
        layout, pairs = find_pairs(src)
    except LayoutError as err:
        raise PerturbError(str(err)) from None
    if layout not in ("mastr", "lars"):
        raise PerturbError(
            f"{src}: a {layout} layout; perturb reads MaSTr1325 or LaRS masks (their ids are "
            "known), so convert the set first"
        )
    pairs = [p for p in pairs if p.image and p.mask]
    if not pairs:
        raise PerturbError(f"{src} has no image with a mask")
    if out.resolve() == src.resolve():
        raise PerturbError("the output folder must not be the source folder")
    out.mkdir(parents=True, exist_ok=True)
    from tqdm import tqdm

    for index, pair in enumerate(tqdm(pairs, desc="perturb", unit="frame", disable=None)):
        bgr = cv2.imread(pair.image, cv2.IMREAD_COLOR)
        mask = cv2.imread(pair.mask, cv2.IMREAD_UNCHANGED)
        if bgr is None or mask is None:
            raise PerturbError(f"cannot read {pair.image} or {pair.mask}")
        if mask.ndim != 2:
            raise PerturbError(f"{pair.mask}: a mask of ids has one channel, got {mask.shape}")
        if layout == "lars":  # the same ids as MaSTr1325 but for ignore: 255 -> 4
            ignore = mask == LARS.ignore_values[0]
            mask = np.where(ignore, MASTR.ignore_values[0], mask).astype(mask.dtype)
        rgb, mask = perturb_pair(
            bgr[..., ::-1].copy(), mask, changes, np.random.default_rng([seed, index])
        )
        write_png(out / f"{pair.key}.png", rgb)
        write_png(out / f"{pair.key}m.png", mask)
    recipe = {"source": str(src), "apply": specs, "seed": seed, "frames": len(pairs)}
    atomic_write_json(out / "perturb.json", recipe)
    log(f"{len(pairs)} frames -> {out} ({', '.join(specs)}, seed {seed})")
    return len(pairs)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m realdata.perturb",
        description="Write a perturbed copy of an annotated set (MaSTr1325 layout out).",
        epilog="examples:\n"
        "  python -m realdata.perturb data/garda out/garda_noise8 --apply noise:8\n"
        "  python -m realdata.perturb data/garda out/g512 --apply size:512x384 --apply jpeg:60",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("src", type=Path, help="set folder (MaSTr1325, LaRS or generic layout)")
    parser.add_argument("out", type=Path, help="output folder")
    parser.add_argument(
        "--apply", action="append", default=[], metavar="KIND:ARG",
        help=f"a perturbation, repeatable, applied in order; KIND one of {', '.join(KINDS)}",
    )  # fmt: skip
    parser.add_argument("--seed", type=int, default=0, help="seed of the noise (default 0)")
    args = parser.parse_args(argv)
    try:
        perturb_set(args.src, args.out, args.apply, args.seed)
    except PerturbError as err:
        print(f"perturb: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
