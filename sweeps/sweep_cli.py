"""``waterline-sweep`` and ``waterline-report``: accuracy sweeps and their HTML report."""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path
from typing import NoReturn

from scenes.validation import SpecError
from sweeps import cli_errors
from sweeps.cli_errors import OneLineParser
from sweeps.config import WATER_STATES, SweepConfig, config_from_mapping, load_toml
from sweeps.dataset import DatasetBusyError
from sweeps.grid import GridError
from sweeps.render_cli import parse_set
from sweeps.suites import SUITES, get_suite

PROG = "waterline-sweep"
EXAMPLES = """\
examples:
  waterline-sweep                                   # the default demo: lake, elevation 5..60
  waterline-sweep --suite elevation --out out/elevation
  waterline-sweep --suite sunset --workers 2
  waterline-sweep --suite backlight --dask-local 2
  waterline-sweep --suite paper-tables
  waterline-sweep --suite paper-figures --workers 2   # the paper's Figs. 7-14 as scenes
  waterline-sweep --suite quality --reference-spp 256
  waterline-sweep --config grid.toml --scheduler tcp://10.0.0.5:8786
  waterline-sweep --scene lake,park --seed 0..2 --sun-elev 10,30 --sun-azim 0..180:90 \\
                  --water calm,wavy --detectors wei2018,line-global
  waterline-report out/demo                         # rebuild the report of a sweep folder

A rerun of the same command resumes: rendered samples and finished detections are reused.
"""


def fail(message: str, prog: str = PROG) -> NoReturn:
    cli_errors.fail(message, prog)


def build_parser() -> argparse.ArgumentParser:
    p = OneLineParser(
        prog=PROG,
        epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Render scenes over a grid of illumination and scene parameters, "
        "compute exact ground truth, run every detector, score it (paper eq. 16 and "
        "more), and write results.csv, summary.csv and report.html.",
    )
    g = p.add_argument_group("grid (each narrows or replaces the suite's axis)")
    g.add_argument(
        "--suite", default="default", help=f"one of {', '.join(SUITES)} (default: default)"
    )
    g.add_argument("--config", metavar="TOML", help="grid file ([grid] and [spec] tables)")
    g.add_argument("--scene", help="preset(s), comma-separated")
    g.add_argument("--seed", help="seed range, e.g. 0..3")
    g.add_argument("--sun-elev", help="elevation range, e.g. 5..60 or 0.5..8:1.5")
    g.add_argument("--sun-azim", help="azimuth range (0 = backlight, 180 = front-lit)")
    g.add_argument("--turbidity", help="turbidity range, 1..10")
    g.add_argument("--water", help=f"water state(s): {', '.join(WATER_STATES)}")
    g.add_argument("--detectors", help="detector names, comma-separated, or 'all'")
    g.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="FIELD=VALUE",
        help="base spec override by dotted path, repeatable",
    )
    g.add_argument("--spp", type=int, help="samples per pixel of the renders")
    e = p.add_argument_group("execution")
    e.add_argument("--out", help="sweep folder (default: out/<suite>)")
    e.add_argument("--samples", help="dataset folder to reuse across sweeps (default: OUT/samples)")
    e.add_argument("--workers", type=int, default=1, help="local worker processes (default: 1)")
    e.add_argument(
        "--recycle-every",
        type=int,
        default=20,
        metavar="N",
        help="restart each local worker after N samples (default: 20)",
    )
    e.add_argument("--dask-local", type=int, metavar="N", help="run on a Dask LocalCluster of N")
    e.add_argument(
        "--scheduler",
        metavar="ADDR",
        help="join a running Dask cluster "
        "(tcp://HOST:PORT); OUT must be on a filesystem all workers see",
    )
    e.add_argument("--variant", help="Mitsuba variant (default: auto)")
    e.add_argument("--sun-samples", type=int, default=64, help="shadow rays per pixel")
    e.add_argument("--reference-spp", type=int, help="with --suite quality: reference spp")
    e.add_argument("--no-report", action="store_true", help="skip report.html")
    e.add_argument("--dry-run", action="store_true", help="list the samples and exit")
    e.add_argument("--quiet", action="store_true", help="no progress bar")
    return p


def make_config(args: argparse.Namespace) -> SweepConfig:
    try:
        cfg = get_suite(args.suite)
    except KeyError as err:
        fail(f"--suite: {err.args[0]}")
    if args.config:
        cfg = load_toml(args.config, cfg)
    grid = {
        k: v
        for k, v in {
            "scenes": args.scene,
            "seeds": args.seed,
            "sun_elev": args.sun_elev,
            "sun_azim": args.sun_azim,
            "turbidity": args.turbidity,
            "water": args.water,
            "detectors": args.detectors,
        }.items()
        if v is not None
    }
    spec = parse_set(args.set)
    if args.spp is not None:
        spec["render.spp"] = args.spp
    return config_from_mapping(grid, spec, cfg)


def check_args(args: argparse.Namespace) -> None:
    for name in ("workers", "recycle_every", "dask_local", "sun_samples", "reference_spp"):
        v = getattr(args, name)
        if v is not None and v < 1:
            fail(f"--{name.replace('_', '-')}: must be >= 1, got {v}")
    if args.scheduler and args.dask_local:
        fail("--scheduler and --dask-local exclude each other")
    if args.reference_spp and args.suite != "quality":
        fail("--reference-spp goes with --suite quality")


def run(args: argparse.Namespace) -> int:
    from render.backend import BackendError, mitsuba
    from sweeps.sweep import ExecutorOptions, run_sweep

    check_args(args)
    cfg = make_config(args)
    specs = cfg.specs()
    from detector import available_methods

    detectors = cfg.detector_names(available_methods())
    if args.dry_run:
        from sweeps.dataset import sample_id

        for s in specs:
            print(sample_id(s))
        print(f"{len(specs)} samples x {len(detectors)} detectors", file=sys.stderr)
        return 0
    try:
        variant = mitsuba(args.variant).variant()
    except BackendError as err:
        fail(str(err))
    out = Path(args.out or f"out/{cfg.name}")
    opts = ExecutorOptions(args.workers, args.recycle_every, args.scheduler, args.dask_local)
    kwargs = dict(
        executor=opts,
        variant=variant,
        sun_samples=args.sun_samples,
        progress=not args.quiet,
        log=lambda *a, **k: print(f"{PROG}:", *a, file=sys.stderr),
    )
    if args.suite == "quality":
        from sweeps.quality import run_quality

        summary = run_quality(cfg, out, args.reference_spp or 256, **kwargs)

        def px(v):
            return "n/a" if v is None else f"{v:.3f} px"

        print(
            f"{PROG}: detections at {summary['spp']} spp vs {summary['reference_spp']} spp: "
            f"mean |diff| {px(summary['mean_abs_diff_px_working'])} over the "
            f"{summary['pairs_working']} pairs within {summary['working_px']:g} px of the truth, "
            f"{px(summary['mean_abs_diff_px'])} over all {summary['pairs_compared']} compared "
            f"({summary['status_changes']} status changes) -> {out / 'quality.csv'}",
            file=sys.stderr,
        )
        return 0
    outcome = run_sweep(
        cfg, out, samples_dir=Path(args.samples) if args.samples else None, **kwargs
    )
    split = ", ".join(f"{k} {v:.1f} s" for k, v in sorted(outcome.stage_s.items()))
    print(
        f"{PROG}: {outcome.n_samples} samples ({outcome.n_rendered} rendered, "
        f"{outcome.n_detected} detected, {outcome.n_skipped} reused) in {outcome.wall_s:.1f} s"
        f" [{split}] -> {out / 'results.csv'}",
        file=sys.stderr,
    )
    if not args.no_report and outcome.rows:
        from sweeps.report import build_report

        print(f"{PROG}: report -> {build_report(out)}", file=sys.stderr)
    if outcome.errors:
        print(
            f"{PROG}: {len(outcome.errors)} samples failed (rerun to retry): "
            + "; ".join(outcome.errors[:3]),
            file=sys.stderr,
        )
        return 1
    return 0


def main(argv: list[str] | None = None) -> int:
    logging.basicConfig(level=logging.WARNING, format=f"{PROG}: %(message)s")
    args = build_parser().parse_args(argv)
    try:
        return run(args)
    except (SpecError, GridError, DatasetBusyError, ValueError, RuntimeError) as err:
        fail(str(err))
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted; rerun the same command to resume", file=sys.stderr)
        return 130


def report_main(argv: list[str] | None = None) -> int:
    """``waterline-report RESULTS_DIR``: rebuild report.html from a sweep folder."""
    p = OneLineParser(prog="waterline-report", description="Rebuild report.html of a sweep folder.")
    p.add_argument("sweep_dir", help="folder written by waterline-sweep")
    args = p.parse_args(argv)
    folder = Path(args.sweep_dir)
    if not (folder / "sweep.json").exists() or not (folder / "results.csv").exists():
        fail(f"{folder} is not a sweep folder (no sweep.json/results.csv)", "waterline-report")
    from sweeps.report import build_report

    print(build_report(folder))
    return 0


if __name__ == "__main__":
    sys.exit(main())
