"""Per-frame time of every registered detector, one thread, 704 x 288 synthetic frames.

Run: ``.venv/bin/python benchmarks/bench_detectors.py [--frames 60] [--methods a,b]``

Frames are synthetic shorelines (:mod:`detector.synthetic`: sky, textured bank, cast
shadow, water; random tilt, height, shadow length and noise), the kind the paper's
line model is made for. ``--curved`` adds a sine of 10-25 px to the waterline (the
gradient flow of ``wei2018`` needs many more iterations there). Each method runs
once per frame after two warm-up calls; the table shows the median and 90th
percentile over frames, the target of issue 5, the paper's 18 s per 279 x 695 image
(MATLAB R2015b, 3.4 GHz) divided by our median (the two images have nearly the same
pixel count: 193,905 vs 202,752), the share of frames with a detection, and their
mean eq. (16) error against the synthetic truth. ``--rendered DIR`` times rendered
samples instead (every ``DIR/*/image.png`` with its ``waterline.json``, e.g. a dataset
written by ``render-scenes``), cycled to ``--frames`` frames; the error is then against
the ray-cast truth.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMEXPR_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import json  # noqa: E402
import platform  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import cv2  # noqa: E402
import numpy as np  # noqa: E402

cv2.setNumThreads(1)

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import machine_line  # noqa: E402

from detector import available_methods, detect  # noqa: E402
from detector.synthetic import Scene, make_scene  # noqa: E402

PAPER_SECONDS = 18.0  # Wei & He 2018, "Discussion and outlook": 279 x 695 px, MATLAB
TARGET_MS = {"wei2018": 30.0, "line-global": 10.0, "curve": 20.0}


def frames(n: int, curved: bool, seed: int = 0) -> list[Scene]:
    """``n`` random 704 x 288 shoreline frames with their true waterlines."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(n):
        scene = make_scene(
            288,
            704,
            waterline_row=rng.uniform(110, 200),
            slope=rng.uniform(-0.08, 0.08),
            curve_amplitude=rng.uniform(10, 25) if curved else 0.0,
            shadow_length=rng.uniform(20, 60),
            noise_sigma=rng.uniform(2, 8),
            seed=seed * 1000 + k,
        )
        out.append(scene)
    return out


def rendered_frames(root: Path, n: int) -> list[Scene]:
    """Rendered samples under ``root`` (``*/image.png`` + ``*/waterline.json``), cycled to ``n``."""
    out = []
    for truth in sorted(root.glob("*/waterline.json")):
        bgr = cv2.imread(str(truth.parent / "image.png"), cv2.IMREAD_COLOR)
        if bgr is None:
            continue
        y = [np.nan if v is None else float(v) for v in json.loads(truth.read_text())["y"]]
        out.append(Scene(np.ascontiguousarray(bgr[:, :, ::-1]), np.asarray(y), np.asarray(y)))
    if not out:
        raise SystemExit(f"no rendered samples (image.png + waterline.json) under {root}")
    return [out[k % len(out)] for k in range(n)]


def cpu_name() -> str:
    """CPU model from /proc/cpuinfo where available."""
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def time_method(method: str, scenes: list[Scene]) -> tuple[np.ndarray, float, float]:
    """Per-frame seconds, the share of frames with status ok, and their mean error.

    The error is eq. (16), the mean absolute row error over the columns where both the
    detection and the truth exist, averaged over the ok frames (NaN if none).
    """
    for sc in scenes[:2]:
        detect(sc.image, method)
    times, errors = [], []
    for sc in scenes:
        t0 = time.perf_counter()
        wl = detect(sc.image, method)
        times.append(time.perf_counter() - t0)
        if wl.ok:
            both = np.isfinite(wl.y) & np.isfinite(sc.waterline)
            if both.any():
                errors.append(float(np.mean(np.abs(wl.y[both] - sc.waterline[both]))))
    err = float(np.mean(errors)) if errors else float("nan")
    return np.asarray(times), len(errors) / len(scenes), err


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=60, help="frames per method (>= 50)")
    ap.add_argument("--methods", default=",".join(available_methods()))
    ap.add_argument("--curved", action="store_true", help="curved waterlines")
    ap.add_argument("--rendered", type=Path, help="time rendered samples from this folder")
    args = ap.parse_args()
    if args.rendered:
        scenes = rendered_frames(args.rendered, args.frames)
        kind = f"rendered ({args.rendered.name}, cycled)"
    else:
        scenes = frames(args.frames, args.curved)
        kind = f"synthetic {'curved' if args.curved else 'straight'}"
    print(
        f"# {args.frames} {kind} frames, 704x288, "
        f"one thread; {cpu_name()}; {machine_line()}; numpy {np.__version__}, "
        f"OpenCV {cv2.__version__}"
    )
    print(f"# paper: {PAPER_SECONDS:.0f} s per 279x695 image (MATLAB R2015b, 3.4 GHz)")
    if args.frames < 50:
        print("# fewer than 50 frames: a smoke run, not a reference measurement")
    print()
    print(
        "| method | median ms | p90 ms | target ms | paper 18 s / median | ok frames "
        "| mean error px |"
    )
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: |")
    for method in args.methods.split(","):
        t, ok, err = time_method(method, scenes)
        med, p90 = 1e3 * np.median(t), 1e3 * np.percentile(t, 90)
        target = TARGET_MS.get(method)
        tgt = f"{target:.0f}" if target else "-"
        ratio = PAPER_SECONDS * 1e3 / med
        print(
            f"| {method} | {med:.2f} | {p90:.2f} | {tgt} | {ratio:,.0f}x | {100 * ok:.0f} % "
            f"| {err:.2f} |"
        )


if __name__ == "__main__":
    main()
