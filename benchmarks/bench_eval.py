"""Wall time of ``waterline-eval`` over 50 images of 1280 x 720 with 3 detectors.

Run: ``.venv/bin/python benchmarks/bench_eval.py [FOLDER] [--images 50] [--workers 2]
[--repeats 3] [--detectors line-robust,curve-robust,wei2018]``

Without ``FOLDER`` the images are synthetic shorelines (:func:`detector.synthetic.make_scene`,
1280 x 720, random tilt, height and curvature from a seeded generator) with their masks
in the MaSTr layout (water where a pixel centre lies below the line), so the script
runs on a fresh clone. ``FOLDER`` takes a MaSTr-layout folder instead (e.g. the
converted Lake Garda set); its first ``--images`` pairs are linked into a temporary
folder. Each repeat is a full fresh run of the command's work (pairs, truth, detectors,
tables, overlays, report) into an empty output folder; the median is printed with the
core count. Target (issue 9): <= 60 s on 2 cores.
"""

from __future__ import annotations

import argparse
import os
import resource
import sys
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import machine_line, median  # noqa: E402

from detector.synthetic import make_scene  # noqa: E402

TARGET_S = 60.0


def synthetic_folder(folder: Path, n: int, seed: int = 0) -> None:
    """``n`` 1280 x 720 synthetic pairs ``NNNN.png`` + ``NNNNm.png`` (1 water, 0 other)."""
    rng = np.random.default_rng(seed)
    rows = np.arange(720)[:, None] + 0.5
    for k in range(n):
        scene = make_scene(
            720,
            1280,
            waterline_row=rng.uniform(250, 500),
            slope=rng.uniform(-0.06, 0.06),
            curve_amplitude=rng.uniform(0, 20),
            shadow_length=rng.uniform(30, 120),
            seed=int(rng.integers(1 << 31)),
        )
        water = (rows > scene.waterline[None, :]).astype(np.uint8)
        cv2.imwrite(str(folder / f"{k:04d}.png"), cv2.cvtColor(scene.image, cv2.COLOR_RGB2BGR))
        cv2.imwrite(str(folder / f"{k:04d}m.png"), water)


def linked_folder(src: Path, folder: Path, n: int) -> int:
    """Symlink the first ``n`` MaSTr pairs of ``src`` into ``folder``; return how many."""
    from realdata.layouts import find_pairs

    layout, pairs = find_pairs(src, "mastr")
    pairs = [p for p in pairs if p.image and p.mask][:n]
    for k, p in enumerate(pairs):
        os.symlink(os.path.abspath(p.image), folder / f"{k:04d}{Path(p.image).suffix}")
        os.symlink(os.path.abspath(p.mask), folder / f"{k:04d}m.png")
    return len(pairs)


def cpu_s() -> float:
    """CPU seconds of this process and its reaped children (the worker processes)."""
    me, kids = (
        resource.getrusage(resource.RUSAGE_SELF),
        resource.getrusage(resource.RUSAGE_CHILDREN),
    )
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def one_run(data: Path, out: Path, detectors: str, workers: int) -> tuple[float, float]:
    """(wall s, CPU s) of one fresh run."""
    from realdata import eval_cli

    args = eval_cli.build_parser().parse_args(
        [
            str(data),
            "--out",
            str(out),
            "--detectors",
            detectors,
            "--workers",
            str(workers),
            "--quiet",
        ]  # fmt: skip
    )
    t0, c0 = time.perf_counter(), cpu_s()
    result = eval_cli.run(args)
    wall, cpu = time.perf_counter() - t0, cpu_s() - c0
    assert result["outcome"].n_run > 0 and not result["outcome"].bad
    return wall, cpu


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("folder", nargs="?", help="a MaSTr-layout folder (default: synthetic)")
    p.add_argument("--images", type=int, default=50)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--detectors", default="line-robust,curve-robust,wei2018")
    args = p.parse_args()
    print(machine_line())
    with tempfile.TemporaryDirectory(prefix="bench-eval-") as tmp:
        data = Path(tmp) / "data"
        data.mkdir()
        if args.folder:
            n = linked_folder(Path(args.folder), data, args.images)
            what = f"{n} pairs of {args.folder}"
        else:
            synthetic_folder(data, args.images)
            n, what = args.images, f"{args.images} synthetic 1280x720 pairs"
        runs = [
            one_run(data, Path(tmp) / f"out{r}", args.detectors, args.workers)
            for r in range(args.repeats)
        ]
    walls = [w for w, _ in runs]
    med, cpu = median(walls), median([c for _, c in runs])
    print(
        f"waterline-eval, {what} x 3 detectors ({args.detectors}), {args.workers} workers, "
        f"{os.cpu_count()} cores: median {med:.1f} s over {args.repeats} runs "
        f"({', '.join(f'{w:.1f}' for w in walls)}); {1e3 * med / n:.0f} ms per image; "
        f"target <= {TARGET_S:.0f} s: {'met' if med <= TARGET_S else 'NOT met'}"
    )
    load = os.getloadavg()[0]
    print(
        f"CPU time per run (median): {cpu:.1f} s, i.e. >= {cpu / args.workers:.1f} s of wall "
        f"time on {args.workers} idle cores; 1-min load average now {load:.1f} "
        "(a loaded machine inflates the wall time)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
