"""Ground truth per 704x288 sample (64 sun-disk samples per pixel), per preset.

Median of ``--repeats`` runs of :func:`groundtruth.compute.compute_groundtruth`
on an already loaded scene, with the per-stage split. Target: <= 2 s.

    .venv/bin/python benchmarks/bench_groundtruth.py [--repeats 5]
"""

from __future__ import annotations

import argparse
import sys
import time
from collections import defaultdict
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import machine_line, median  # noqa: E402

from groundtruth.compute import compute_groundtruth  # noqa: E402
from render.backend import mitsuba  # noqa: E402
from render.mitsuba_scene import load_scene  # noqa: E402
from scenes.build import build_scene  # noqa: E402
from scenes.presets import preset_names  # noqa: E402
from scenes.spec import SceneSpec  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--sun-samples", type=int, default=64)
    ap.add_argument("--variant", default=None)
    args = ap.parse_args()
    variant = mitsuba(args.variant).variant()
    print(machine_line())
    print(f"variant: {variant}; 704x288, {args.sun_samples} sun samples per pixel")
    print(f"{'preset':12s} {'median s':>9s}  stages (median s)")
    for name in preset_names():
        spec = SceneSpec.from_dict(
            {"content": {"preset": name}, "sun": {"elevation_deg": 30, "azimuth_deg": 30}}
        )
        loaded = load_scene(spec, build_scene(spec), variant)
        compute_groundtruth(loaded, args.sun_samples)  # warm-up: JIT kernels
        totals, stages = [], defaultdict(list)
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            gt = compute_groundtruth(loaded, args.sun_samples)
            totals.append(time.perf_counter() - t0)
            for k, v in gt.timings_s.items():
                stages[k].append(v)
        split = ", ".join(f"{k} {median(v):.2f}" for k, v in stages.items())
        print(f"{name:12s} {median(totals):9.2f}  {split}")


if __name__ == "__main__":
    main()
