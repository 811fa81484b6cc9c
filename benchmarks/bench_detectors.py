"""Per-frame time of every registered detector, one thread, at 704 x 288 and 1280 x 720.

Run: ``.venv/bin/python benchmarks/bench_detectors.py [--frames 60] [--methods a,b]
[--sizes 704x288,1280x720] [--real DIR]``

Frames are synthetic shorelines (:mod:`detector.synthetic`: sky, textured bank, cast
shadow, water; random tilt, height, shadow length and noise), the kind the paper's
line model is made for. ``--curved`` adds a sine of 10-25 px to the waterline (the
gradient flow of ``wei2018`` needs many more iterations there). Each method runs
once per frame after two warm-up calls; the table shows the median and 90th
percentile of the wall time over frames, the median CPU time of this process (user +
system: what a frame costs, also on a machine shared with other jobs, where the wall
time holds the waits for a core), the targets of issues 5 and 12 (at 704 x 288), the
paper's 18 s per 279 x 695 image (MATLAB R2015b, 3.4 GHz) divided by our median (the
two images have nearly the same pixel count: 193,905 vs 202,752), the share of frames
with a detection, and their mean eq. (16) error against the synthetic truth.
``--rendered DIR`` times rendered samples instead (every ``DIR/*/image.png`` with its
``waterline.json``, e.g. a dataset written by ``render-scenes``), cycled to
``--frames`` frames; the error is then against the ray-cast truth.

Each size gets its own table (``--sizes``; default 704x288 and 1280x720, the synthetic
frames drawn at that size with every row scaled by ``H / 288``), with the median's
CPU-time ratio to the first size's beside the pixel ratio (4.55 from 704x288 to
1280x720), so the scaling with image size can be read off. ``--real DIR`` adds a table
on real photographs at their own size (every ``DIR/*.png`` and ``*.jpg`` that is not a
mask: names ending in ``m``, ``_mask`` or ``-annotation`` are skipped; e.g. the Garda
dev frames, 1280x720), cycled to ``--frames``; it is optional, so the benchmark runs on
a fresh clone without them. The header gives the CPU, the core count and the load
average.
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
from typing import NoReturn  # noqa: E402

import cv2  # noqa: E402
import numpy as np  # noqa: E402

cv2.setNumThreads(1)

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import machine_line  # noqa: E402

from detector import available_methods, detect  # noqa: E402
from detector.base import unavailable_reason  # noqa: E402
from detector.synthetic import Scene, make_scene  # noqa: E402

PAPER_SECONDS = 18.0  # Wei & He 2018, "Discussion and outlook": 279 x 695 px, MATLAB
#: Targets at 704 x 288 (issues 5 and 12).
TARGET_MS = {
    "wei2018": 30.0,
    "line-global": 10.0,
    "curve": 20.0,
    "line-robust": 5.0,
    "curve-robust": 20.0,
}
MASK_ENDINGS = ("m", "_mask", "-annotation")


def frames(n: int, curved: bool, seed: int = 0, size: tuple[int, int] = (704, 288)) -> list[Scene]:
    """``n`` random shoreline frames of ``size = (W, H)`` with their true waterlines.

    At 704 x 288 these are the frames of earlier rounds (same draws); at other sizes the
    rows (waterline, curvature, shadow length) scale with ``H / 288``, the noise does not.
    """
    width, height = size
    scale = height / 288.0
    rng = np.random.default_rng(seed)
    out = []
    for k in range(n):
        scene = make_scene(
            height,
            width,
            waterline_row=scale * rng.uniform(110, 200),
            slope=rng.uniform(-0.08, 0.08),
            curve_amplitude=scale * rng.uniform(10, 25) if curved else 0.0,
            shadow_length=scale * rng.uniform(20, 60),
            noise_sigma=rng.uniform(2, 8),
            seed=seed * 1000 + k,
        )
        out.append(scene)
    return out


def real_frames(root: Path, n: int) -> list[Scene]:
    """Photographs under ``root`` (no masks), cycled to ``n``; no truth (NaN)."""
    out = []
    for path in sorted(root.glob("*")):
        if path.suffix.lower() not in (".png", ".jpg", ".jpeg") or path.stem.endswith(MASK_ENDINGS):
            continue
        bgr = cv2.imread(str(path), cv2.IMREAD_COLOR)
        if bgr is not None:
            nan = np.full(bgr.shape[1], np.nan)
            out.append(Scene(np.ascontiguousarray(bgr[:, :, ::-1]), nan, nan))
    if not out:
        fail(f"no photographs (*.png, *.jpg) under {root}")
    return [out[k % len(out)] for k in range(n)]


def parse_sizes(text: str) -> list[tuple[int, int]]:
    """``"704x288,1280x720"`` -> ``[(704, 288), (1280, 720)]``."""
    sizes = []
    for part in text.split(","):
        try:
            w, h = (int(v) for v in part.lower().split("x"))
        except ValueError:
            fail(f"--sizes wants WxH[,WxH...], got {part!r}")
        if w < 64 or h < 64:
            fail(f"frames of at least 64x64 px, got {part!r}")
        sizes.append((w, h))
    return sizes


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
        fail(f"no rendered samples (image.png + waterline.json) under {root}")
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
    """Per-frame seconds ``(N, 2)`` (wall, CPU), the share of frames with status ok, and
    their mean error.

    The CPU time (``time.process_time``, user + system, this process) is what the frame
    cost; on a loaded machine the wall time also holds the waits for a core.

    The error is eq. (16), the mean absolute row error over the columns where both the
    detection and the truth exist, averaged over the ok frames with truth (NaN if none).
    """
    for sc in scenes[:2]:
        detect(sc.image, method)
    times, errors, ok = [], [], 0
    for sc in scenes:
        t0, c0 = time.perf_counter(), time.process_time()
        wl = detect(sc.image, method)
        times.append((time.perf_counter() - t0, time.process_time() - c0))
        if wl.ok:
            ok += 1
            both = np.isfinite(wl.y) & np.isfinite(sc.waterline)
            if both.any():
                errors.append(float(np.mean(np.abs(wl.y[both] - sc.waterline[both]))))
    err = float(np.mean(errors)) if errors else float("nan")
    return np.asarray(times), ok / len(scenes), err


def fail(message: str) -> NoReturn:
    """One line on stderr, exit status 2 (bad input)."""
    print(f"bench_detectors: {message}", file=sys.stderr)
    raise SystemExit(2)


def print_table(
    title: str, methods: list[str], scenes: list[Scene], base: dict[str, float] | None, target: bool
) -> dict[str, float]:
    """One markdown table of per-frame times; returns the CPU medians (ms) by method.

    The scaling column divides CPU medians (steadier than wall times on a shared machine).
    """
    pixels = scenes[0].image.shape[0] * scenes[0].image.shape[1]
    print(f"## {title}")
    print()
    print(
        "| method | median ms | p90 ms | CPU median ms | target ms | CPU x first size (pixels x"
        f"{pixels / BASE_PIXELS:.2f}) | paper 18 s / median | ok frames | mean error px |"
    )
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    medians = {}
    for method in methods:
        t, ok, err = time_method(method, scenes)
        med, p90 = 1e3 * np.median(t[:, 0]), 1e3 * np.percentile(t[:, 0], 90)
        cpu = 1e3 * np.median(t[:, 1])
        medians[method] = cpu
        tgt = f"{TARGET_MS[method]:.0f}" if target and method in TARGET_MS else "-"
        scale = f"{cpu / base[method]:.2f}" if base and method in base else "-"
        ratio = PAPER_SECONDS * 1e3 / med
        print(
            f"| {method} | {med:.2f} | {p90:.2f} | {cpu:.2f} | {tgt} | {scale} | {ratio:,.0f}x "
            f"| {100 * ok:.0f} % | {err:.2f} |"
        )
    print()
    return medians


BASE_PIXELS = 704 * 288


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__.splitlines()[0],
        epilog="examples:\n  bench_detectors.py --frames 60\n"
        "  bench_detectors.py --methods line-robust,curve-robust --sizes 704x288,1280x720\n"
        "  bench_detectors.py --frames 60 --real data/garda",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument("--frames", "--repeats", type=int, default=60, help="frames per method (>= 50)")
    ap.add_argument("--methods", default=",".join(available_methods()))
    ap.add_argument("--curved", action="store_true", help="curved waterlines")
    ap.add_argument("--rendered", type=Path, help="time rendered samples from this folder")
    ap.add_argument("--sizes", default="704x288,1280x720", help="synthetic frame sizes, WxH,...")
    ap.add_argument("--real", type=Path, help="also time the photographs in this folder")
    args = ap.parse_args()
    methods = args.methods.split(",")
    unknown = sorted(set(methods) - set(available_methods()))
    if unknown:
        fail(f"unknown method(s) {', '.join(unknown)}")
    reasons = {m: unavailable_reason(m) for m in methods}
    skipped = [(m, why) for m, why in reasons.items() if why]
    methods = [m for m in methods if not reasons[m]]
    if not methods:
        fail("no method can run: " + "; ".join(f"{m}: {why}" for m, why in skipped))
    if args.real is not None and not args.real.is_dir():
        fail(f"--real {args.real} is not a folder")
    sizes = parse_sizes(args.sizes)
    load = ", ".join(f"{v:.2f}" for v in os.getloadavg())
    print(
        f"# {args.frames} frames per method and size, one thread; {cpu_name()}; "
        f"{machine_line()}; load average {load}; numpy {np.__version__}, "
        f"OpenCV {cv2.__version__}"
    )
    print(f"# paper: {PAPER_SECONDS:.0f} s per 279x695 image (MATLAB R2015b, 3.4 GHz)")
    if args.frames < 50:
        print("# fewer than 50 frames: a smoke run, not a reference measurement")
    for method, why in skipped:
        print(f"# {method} left out: {why}")
    print()
    if args.rendered:
        scenes = rendered_frames(args.rendered, args.frames)
        print_table(f"rendered ({args.rendered.name}, cycled)", methods, scenes, None, True)
        return
    kind = "curved" if args.curved else "straight"
    base = None
    for w, h in sizes:
        scenes = frames(args.frames, args.curved, size=(w, h))
        title = f"synthetic {kind}, {w}x{h}"
        medians = print_table(title, methods, scenes, base, (w, h) == (704, 288))
        base = base or medians
    if args.real is not None:
        scenes = real_frames(args.real, args.frames)
        h, w = scenes[0].image.shape[:2]
        print_table(
            f"real photographs ({args.real.name}, {w}x{h}, cycled)", methods, scenes, base, False
        )


if __name__ == "__main__":
    main()
