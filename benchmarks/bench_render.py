"""The main job's speed and memory: ``render-scenes --sun-elev 5..60`` on the default scene.

Prints (1) the wall time of the 12-sample job (render + ground truth, default
quality), median of ``--repeats`` runs, with the per-stage split, and (2) the
resident-memory growth over ``--memory-samples`` samples rendered in one
process (target: < 300 MB over 50).

    .venv/bin/python benchmarks/bench_render.py [--repeats 3] [--memory-samples 50]
"""

from __future__ import annotations

import argparse
import gc
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import machine_line, median, rss_mb  # noqa: E402

from render.backend import mitsuba  # noqa: E402
from render.renderer import render_spec  # noqa: E402
from scenes.spec import SceneSpec  # noqa: E402
from sweeps.dataset import DatasetWriter  # noqa: E402
from sweeps.grid import grid_specs, parse_range  # noqa: E402
from sweeps.sample import produce_rendered  # noqa: E402


def time_job(variant: str) -> tuple[float, dict[str, float]]:
    specs = grid_specs(SceneSpec(), {"sun.elevation_deg": parse_range("5..60")})
    stages: dict[str, float] = defaultdict(float)
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        with DatasetWriter(tmp) as writer:
            for spec in specs:
                entry = writer.write(spec, lambda s, f: produce_rendered(s, f, variant))
                for k, v in entry["timings_s"].items():
                    stages[k] += v
                stages["truth"] += sum(entry["timings_truth_s"].values())
        wall = time.perf_counter() - t0
    return wall, dict(stages)


def memory_growth(variant: str, n: int) -> tuple[float, float, float]:
    specs = grid_specs(
        SceneSpec().replace(**{"render.spp": 4}),
        {"seed": list(range(n // 12 + 1)), "sun.elevation_deg": parse_range("5..60")},
    )[:n]
    first = None
    for k, spec in enumerate(specs):
        render_spec(spec, variant)
        gc.collect()
        if k == 0:
            first = rss_mb()
    return first, rss_mb(), rss_mb() - first


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--memory-samples", type=int, default=50)
    ap.add_argument("--variant", default=None)
    args = ap.parse_args()
    variant = mitsuba(args.variant).variant()
    spec = SceneSpec()
    print(machine_line())
    print(
        f"variant: {variant}; default quality: {spec.render.spp} spp, max_depth "
        f"{spec.render.max_depth}, {spec.camera.width_px}x{spec.camera.height_px}; "
        "ground truth with 64 sun samples"
    )
    walls, stage_runs = [], defaultdict(list)
    for _ in range(args.repeats):
        wall, stages = time_job(variant)
        walls.append(wall)
        for k, v in stages.items():
            stage_runs[k].append(v)
    print(
        f"render-scenes --sun-elev 5..60 (12 samples): median {median(walls):.1f} s over "
        f"{len(walls)} runs ({', '.join(f'{w:.1f}' for w in walls)}); target <= 180 s"
    )
    print(
        "  per-stage total over the 12 samples (median): "
        + ", ".join(f"{k} {median(v):.1f} s" for k, v in sorted(stage_runs.items()))
    )
    if args.memory_samples > 0:
        first, last, growth = memory_growth(variant, args.memory_samples)
        print(
            f"memory: RSS after 1st sample {first:.0f} MB, after {args.memory_samples} "
            f"{last:.0f} MB, growth {growth:.0f} MB; target < 300 MB"
        )


if __name__ == "__main__":
    main()
