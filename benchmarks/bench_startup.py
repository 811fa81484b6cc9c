"""Start-up time of ``detect-waterline`` (issue 12: <= 0.3 s), median of several runs.

    .venv/bin/python benchmarks/bench_startup.py [--repeats 7]

Times ``detect-waterline --list-methods`` (imports the registry, runs no detector)
and one detection of a 704x288 PNG by each of ``--methods`` (default ``line-robust``
and ``water-edge``, the line and the best curve method; the time includes the
detection, ~7 and ~150 ms), each as a fresh process. It also says how many
of ``detector/``'s modules have bytecode as new as their source: where Python may
not write bytecode (``PYTHONDONTWRITEBYTECODE=1``, as on the project's CI machines),
every start compiles the modules that have none, ~80 ms here, so
``scripts/install.sh`` compiles the project once (``make install``; after an edit,
``.venv/bin/python -m compileall -q detector`` again).
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import machine_line, median  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def wall(cmd: list[str]) -> float:
    t = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t


def cached_share(package: str = "detector") -> tuple[int, int]:
    """How many of ``package``'s modules have bytecode at least as new as their source."""
    sources = sorted((ROOT / package).rglob("*.py"))
    fresh = 0
    for src in sources:
        pyc = Path(importlib.util.cache_from_source(str(src)))
        fresh += pyc.exists() and pyc.stat().st_mtime >= src.stat().st_mtime
    return fresh, len(sources)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--methods", default="line-robust,water-edge")
    args = ap.parse_args(argv)
    exe = str(Path(sys.executable).with_name("detect-waterline"))
    fresh, total = cached_share()
    print(machine_line())
    print(
        f"bytecode of detector/: {fresh} of {total} modules cached; "
        f"PYTHONDONTWRITEBYTECODE={os.environ.get('PYTHONDONTWRITEBYTECODE', '')!r}"
    )
    with tempfile.TemporaryDirectory() as tmp:
        img = Path(tmp) / "frame.png"
        rng = np.random.default_rng(0)
        frame = np.full((288, 704, 3), 90, np.uint8)
        frame[160:] = 40
        cv2.imwrite(str(img), frame + rng.integers(0, 6, frame.shape, dtype=np.uint8))
        listing = [wall([exe, "--list-methods"]) for _ in range(args.repeats)]
        detect = {
            m: [wall([exe, str(img), "--method", m]) for _ in range(args.repeats)]
            for m in args.methods.split(",")
        }
    print(f"detect-waterline --list-methods: median {median(listing):.3f} s of {args.repeats}")
    for method, times in detect.items():
        print(f"detect-waterline on one 704x288 PNG ({method}): median {median(times):.3f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
