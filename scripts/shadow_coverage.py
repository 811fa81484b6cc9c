"""Cast-shadow share of the water band below the true waterline, per sample.

Reads every sample folder under the given dataset or sweep folders (any folder with
shadow.png and waterline.json), prints one CSV line per sample
(sample_id,coverage) and, with --results, joins a sweep's results.csv to report each
detector's detection rate and median error on the samples at or above --min-share.

    .venv/bin/python scripts/shadow_coverage.py out/demo/samples
    .venv/bin/python scripts/shadow_coverage.py out/paper-figures/samples \
        --results out/paper-figures/results.csv --min-share 0.2
"""

from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from sweeps.cli_errors import OneLineParser, fail  # noqa: E402
from sweeps.shadow_coverage import DEFAULT_BAND_PX, sample_coverage  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    ap = OneLineParser(
        description=__doc__.split("\n\n")[0],
        epilog=__doc__.split("\n\n", 1)[1],
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument("folders", nargs="+", help="dataset or sweep folders")
    ap.add_argument("--band-px", type=float, default=DEFAULT_BAND_PX, help="band depth, rows")
    ap.add_argument("--results", help="results.csv of a sweep over these samples")
    ap.add_argument("--min-share", type=float, default=0.2, help="shadowed-frame threshold")
    args = ap.parse_args(argv)
    if not args.band_px > 0:
        fail("--band-px must be > 0", ap.prog)
    if args.results and not Path(args.results).is_file():
        fail(f"--results: {args.results} is not a file", ap.prog)
    cover: dict[str, float | None] = {}
    for root in args.folders:
        if not Path(root).is_dir():
            fail(f"{root} is not a folder", ap.prog)
        for png in sorted(Path(root).rglob("shadow.png")):
            if (png.parent / "waterline.json").exists():
                cover[png.parent.name] = sample_coverage(png.parent, args.band_px)
    print("sample_id,coverage")
    for sid, c in cover.items():
        print(f"{sid},{'' if c is None else f'{c:.4f}'}")
    if args.results:
        with open(args.results, newline="", encoding="utf-8") as fh:
            rows = [r for r in csv.DictReader(fh) if r["has_truth"] == "true"]
        shaded = {s for s, c in cover.items() if c is not None and c >= args.min_share}
        print(f"\n{len(shaded)} of {len(cover)} samples with coverage >= {args.min_share:g}")
        print("detector,frames,detected,detection_rate,median_error_px")
        for det in sorted({r["detector"] for r in rows}):
            mine = [r for r in rows if r["detector"] == det and r["sample_id"] in shaded]
            ok = [float(r["mae_px"]) for r in mine if r["failed"] == "false" and r["mae_px"]]
            rate = len(ok) / len(mine) if mine else float("nan")
            med = float(np.median(ok)) if ok else float("nan")
            print(f"{det},{len(mine)},{len(ok)},{rate:.3f},{med:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
