"""Start-up time of ``detect-waterline`` (issue 12: <= 0.3 s), median of several runs.

    .venv/bin/python benchmarks/bench_startup.py [--repeats 7]

Times ``detect-waterline --list-methods`` (imports the registry, runs no detector)
and one detection of a 704x288 PNG, each as a fresh process.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import machine_line, median  # noqa: E402


def wall(cmd: list[str]) -> float:
    t = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args(argv)
    exe = str(Path(sys.executable).with_name("detect-waterline"))
    with tempfile.TemporaryDirectory() as tmp:
        img = Path(tmp) / "frame.png"
        rng = np.random.default_rng(0)
        frame = np.full((288, 704, 3), 90, np.uint8)
        frame[160:] = 40
        cv2.imwrite(str(img), frame + rng.integers(0, 6, frame.shape, dtype=np.uint8))
        listing = [wall([exe, "--list-methods"]) for _ in range(args.repeats)]
        detect = [wall([exe, str(img), "--method", "line-robust"]) for _ in range(args.repeats)]
    print(machine_line())
    print(f"detect-waterline --list-methods: median {median(listing):.3f} s of {args.repeats}")
    print(f"detect-waterline on one 704x288 PNG (line-robust): median {median(detect):.3f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
