"""A detector's eq. (16) error on a set resized to other widths (the README's "Frame size").

Each frame is resized to each width, keeping its aspect (an area resize down, a linear
one up), its per-column truth is resampled at the new column centres, and the error is
given in the frame's own rows, so the widths compare directly. Prints, per width, the
median and mean error over the frames and how many failed (a failure counts as
infinite in the median and is left out of the mean).

Usage::

    python scripts/frame_size.py out/suite_open-water/samples --widths 384,704,1280,1920
    python scripts/frame_size.py data/garda --widths 384,1920 --detector line-robust

``SET`` is anything ``waterline-eval`` reads (a ``waterline-sweep`` or ``render-scenes``
folder, MaSTr1325, LaRS).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import cv2
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from detector import available_methods, detect  # noqa: E402
from groundtruth.metrics import score_waterline  # noqa: E402
from realdata.frames import Frame, SetError, iter_frames  # noqa: E402


def resized_truth(truth: np.ndarray, width: int, row_scale: float) -> np.ndarray:
    """``(W,)`` truth rows at the centres of ``width`` columns, in rows scaled by ``row_scale``.

    A column whose nearest source columns hold no truth has none (NaN).
    """
    if truth.ndim != 1:
        raise ValueError(f"truth must be (W,), got {truth.shape}")
    source = np.arange(truth.size)
    x = (np.arange(width) + 0.5) * truth.size / width - 0.5
    finite = np.isfinite(truth)
    if not finite.any():
        return np.full(width, np.nan)
    rows = np.interp(x, source[finite], truth[finite]) * row_scale
    lo = np.clip(np.floor(x).astype(np.intp), 0, truth.size - 1)
    hi = np.clip(lo + 1, 0, truth.size - 1)
    return np.where(finite[lo] & finite[hi], rows, np.nan)


def frame_error(frame: Frame, width: int, method: str) -> float | None:
    """The error in the frame's own rows at ``width`` (inf: failed; None: no truth)."""
    h, w = frame.image.shape[:2]
    height = max(1, int(round(h * width / w)))
    kind = cv2.INTER_AREA if width < w else cv2.INTER_LINEAR
    image = (
        frame.image if width == w else cv2.resize(frame.image, (width, height), interpolation=kind)
    )
    row_scale = height / h
    score = score_waterline(
        np.asarray(detect(image, method).y, float), resized_truth(frame.truth, width, row_scale)
    )
    if score is None:
        return None
    return float("inf") if score.failed else score.mae_px / row_scale


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0],
        epilog="example: frame_size.py out/suite_open-water/samples --widths 384,704,1920",
    )
    ap.add_argument("set", help="a folder waterline-eval reads")
    ap.add_argument("--widths", default="384,704,1280,1920", help="comma-separated widths, px")
    ap.add_argument("--detector", default="water-edge", help="a registered method")
    args = ap.parse_args(argv)
    try:
        widths = [int(v) for v in args.widths.split(",")]
    except ValueError:
        ap.exit(2, f"frame_size.py: --widths must be integers, got {args.widths!r}\n")
    if min(widths) < 16:
        ap.exit(2, f"frame_size.py: widths must be >= 16 px, got {min(widths)}\n")
    if args.detector not in available_methods():
        ap.exit(2, f"frame_size.py: unknown detector {args.detector!r}\n")
    try:
        frames = [f for f in iter_frames(args.set) if isinstance(f, Frame)]
    except SetError as exc:
        ap.exit(2, f"frame_size.py: {exc}\n")
    if not frames:
        ap.exit(2, f"frame_size.py: {args.set} holds no frame with a waterline\n")
    print(f"# {args.detector} on {len(frames)} frames of {args.set}")
    print("| width | frames | median px | mean px | failed |")
    print("| ---: | ---: | ---: | ---: | ---: |")
    for width in widths:
        errs = [e for f in frames if (e := frame_error(f, width, args.detector)) is not None]
        e = np.array(errs)
        ok = e[np.isfinite(e)]
        mean = f"{ok.mean():.2f}" if ok.size else "-"
        print(f"| {width} | {e.size} | {np.median(e):.3f} | {mean} | {e.size - ok.size} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
