"""``render-scenes``: render a grid of shoreline samples into a dataset folder."""

from __future__ import annotations

import argparse
import json
import logging
import sys
import time
from pathlib import Path
from typing import Any, NoReturn

from scenes.presets import get_preset, preset_names
from scenes.spec import SceneSpec
from scenes.validation import SpecError
from sweeps import cli_errors
from sweeps.cli_errors import OneLineParser
from sweeps.dataset import DatasetBusyError, DatasetWriter, sample_id
from sweeps.grid import GridError, grid_specs, parse_range

PROG = "render-scenes"

EXAMPLES = """\
examples:
  render-scenes --sun-elev 5..60                      # 12 elevations, default lake scene
  render-scenes --scene calibration --sun-elev 30 --out out/calib
  render-scenes --scene lake --seed 0..3 --sun-elev 10,30 --sun-azim 0..90:45
  render-scenes --sun-elev 20 --set camera.pitch_deg=-2 --set content.params.bank_distance_m=40
  render-scenes --spec my_spec.json --sun-elev 5..15:2.5 --spp 16 --variant scalar_rgb
  render-scenes --sun-elev 5..60 --dry-run           # list the samples, render nothing

ranges: A (one value), A..B (step 5; step 1 for --seed), A..B:STEP, and comma lists.
A rerun with the same arguments resumes: completed samples are skipped.
"""


def fail(message: str) -> NoReturn:
    """One-line error and exit code 2."""
    cli_errors.fail(message, PROG)


def build_parser() -> argparse.ArgumentParser:
    p = OneLineParser(
        prog=PROG,
        description="Render procedural shorelines lit by sun and sky through "
        "the USV camera (VS250DH) into a dataset folder: one folder per sample "
        "(image.png, radiance.exr, spec.json, camera.json, ...) and manifest.jsonl.",
        epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument(
        "--scene", default="lake", help=f"preset: {', '.join(preset_names())} (default: lake)"
    )
    p.add_argument("--seed", default="0", help="seed or range of seeds (default: 0)")
    p.add_argument(
        "--sun-elev",
        default="30",
        metavar="RANGE",
        help="sun elevation(s) in degrees above the horizon, -5..90 (default: 30)",
    )
    p.add_argument(
        "--sun-azim",
        default=None,
        metavar="RANGE",
        help="sun azimuth(s) from the camera heading, clockwise; 0 = backlight, "
        "180 = behind the camera (default: the spec's, 40)",
    )
    p.add_argument("--spp", type=int, default=None, help="samples per pixel (default: 32)")
    p.add_argument(
        "--variant",
        default=None,
        help="Mitsuba variant: auto, cuda_ad_rgb, llvm_ad_rgb, scalar_rgb "
        "(default: $SHORELINE_VARIANT or auto)",
    )
    p.add_argument("--out", default="out/dataset", help="dataset folder (default: out/dataset)")
    p.add_argument("--spec", default=None, metavar="FILE", help="base SceneSpec JSON")
    p.add_argument(
        "--no-groundtruth",
        action="store_true",
        help="skip waterline/labels/shadow ground truth (render only)",
    )
    p.add_argument(
        "--sun-samples",
        type=int,
        default=64,
        metavar="N",
        help="sun-disk shadow rays per pixel for the shadow truth (default: 64)",
    )
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="FIELD=VALUE",
        help="override a spec field by dotted path (JSON value), repeatable",
    )
    p.add_argument(
        "--overwrite",
        action="store_true",
        help="re-render samples that are already complete (default: resume)",
    )
    p.add_argument("--dry-run", action="store_true", help="list the samples and exit")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--list-scenes", action="store_true", help="list the presets and exit")
    return p


def parse_set(items: list[str]) -> dict[str, Any]:
    """``FIELD=VALUE`` overrides; VALUE is JSON (bare words are strings)."""
    out = {}
    for item in items:
        key, sep, raw = item.partition("=")
        if not sep or not key:
            fail(f"--set expects FIELD=VALUE, got {item!r}")
        try:
            out[key.strip()] = json.loads(raw)
        except json.JSONDecodeError:
            out[key.strip()] = raw
    return out


def base_spec(args: argparse.Namespace) -> SceneSpec:
    if args.spec:
        try:
            text = Path(args.spec).read_text(encoding="utf-8")
        except OSError as err:
            fail(f"--spec: cannot read {args.spec}: {err.strerror}")
        spec = SceneSpec.from_json(text)
    else:
        spec = SceneSpec()
    changes: dict[str, Any] = {}
    if args.scene != spec.content.preset or not args.spec:
        if args.scene not in preset_names():
            fail(f"--scene: unknown preset {args.scene!r} (known: {', '.join(preset_names())})")
        if args.scene != spec.content.preset:
            changes["content"] = {"preset": args.scene, "params": {}}
    if args.spp is not None:
        changes["render.spp"] = args.spp
    spec = spec.replace(**changes) if changes else spec
    overrides = parse_set(args.set)
    return spec.replace(**overrides) if overrides else spec


def make_specs(args: argparse.Namespace) -> list[SceneSpec]:
    base = base_spec(args)
    axes: dict[str, list] = {
        "seed": parse_range(args.seed, "--seed", default_step=1, integer=True),
        "sun.elevation_deg": parse_range(args.sun_elev, "--sun-elev"),
    }
    if args.sun_azim is not None:
        axes["sun.azimuth_deg"] = parse_range(args.sun_azim, "--sun-azim")
    return grid_specs(base, axes)


def run(args: argparse.Namespace) -> int:
    from render.backend import BackendError, mitsuba
    from sweeps.sample import produce_rendered

    specs = make_specs(args)
    if not 1 <= args.sun_samples <= 4096:
        fail(f"--sun-samples: {args.sun_samples} is outside [1, 4096]")
    if args.dry_run:
        for spec in specs:
            print(sample_id(spec))
        print(f"{len(specs)} samples", file=sys.stderr)
        return 0
    try:
        variant = mitsuba(args.variant).variant()
    except BackendError as err:
        fail(str(err))
    from tqdm import tqdm

    out = Path(args.out)
    with DatasetWriter(out, overwrite=args.overwrite) as writer:
        todo = writer.pending(specs)
        skipped = len(specs) - len(todo)
        print(
            f"{PROG}: {len(specs)} samples ({skipped} already complete) -> {out} "
            f"[{variant}, {specs[0].render.spp} spp]",
            file=sys.stderr,
        )
        t0 = time.perf_counter()
        bar = tqdm(
            todo, unit="sample", disable=args.quiet or not todo, file=sys.stderr, dynamic_ncols=True
        )
        for spec in bar:
            bar.set_postfix_str(sample_id(spec)[:40])
            writer.write(
                spec,
                lambda s, folder: produce_rendered(
                    s, folder, variant, not args.no_groundtruth, args.sun_samples
                ),
            )
        bar.close()
        if todo:
            dt = time.perf_counter() - t0
            print(
                f"{PROG}: rendered {len(todo)} samples in {dt:.1f} s "
                f"({dt / len(todo):.2f} s/sample)",
                file=sys.stderr,
            )
    return 0


def main(argv: list[str] | None = None) -> int:
    logging.basicConfig(level=logging.WARNING, format=f"{PROG}: %(message)s")
    args = build_parser().parse_args(argv)
    if args.list_scenes:
        for name in preset_names():
            print(f"{name:12s} {get_preset(name).description}")
        return 0
    try:
        return run(args)
    except (SpecError, GridError, DatasetBusyError) as err:
        fail(str(err))
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted; rerun the same command to resume", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
