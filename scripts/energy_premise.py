"""Where wei2018's error comes from, per sample: line model, energy or optimiser.

For every sample folder (image.png + waterline.json + shadow.png) at or above
--min-share cast shadow in the water band under the truth (sweeps.shadow_coverage),
prints one CSV line: wei2018's own result, the best straight line's eq. (16) error
(the ceiling of any line method), eq. (9) at that line and at eq. (9)'s global
minimum over lines, the global minimum's error, and the error of the gradient flow
started at the truth's line (sweeps.energy_premise). Then a summary.

    .venv/bin/python scripts/energy_premise.py out/paper-figures/samples --min-share 0.2
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from detector import detect  # noqa: E402
from groundtruth.metrics import score_waterline  # noqa: E402
from sweeps.cli_errors import OneLineParser, fail  # noqa: E402
from sweeps.energy_premise import premise_check  # noqa: E402
from sweeps.io import read_png  # noqa: E402
from sweeps.shadow_coverage import DEFAULT_BAND_PX, sample_coverage  # noqa: E402
from sweeps.tasks import truth_rows  # noqa: E402

COLUMNS = (
    "sample_id,coverage,wei2018_status,wei2018_px,ceiling_px,e_truth,e_global,"
    "energy_prefers_truth,global_px,c_u,c_d,oracle_px,oracle_moved_px"
)


def _fmt(v: float) -> str:
    return "" if not np.isfinite(v) else f"{v:.2f}"


def main(argv: list[str] | None = None) -> int:
    ap = OneLineParser(
        description=__doc__.split("\n\n")[0],
        epilog=__doc__.split("\n\n", 1)[1],
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument("folders", nargs="+", help="dataset or sweep sample folders")
    ap.add_argument("--band-px", type=float, default=DEFAULT_BAND_PX, help="band depth, rows")
    ap.add_argument("--min-share", type=float, default=0.2, help="shadowed-frame threshold")
    args = ap.parse_args(argv)
    if not args.band_px > 0:
        fail("--band-px must be > 0", ap.prog)
    samples = []
    for root in args.folders:
        if not Path(root).is_dir():
            fail(f"{root} is not a folder", ap.prog)
        for png in sorted(Path(root).rglob("shadow.png")):
            d = png.parent
            if (d / "waterline.json").exists() and (d / "image.png").exists():
                share = sample_coverage(d, args.band_px)
                if share is not None and share >= args.min_share:
                    samples.append((d, share))
    print(COLUMNS)
    found, ceilings, prefers, oracle_stays = [], [], 0, 0
    for d, share in samples:
        image, y = read_png(d / "image.png"), truth_rows(d)
        wl = detect(image, method="wei2018")
        px = score_waterline(wl.y, y).mae_px if wl.status == "ok" else float("nan")
        if wl.status == "ok":
            found.append(px)
        c = premise_check(image, y)
        ceilings.append(c.ceiling_px)
        prefers += c.energy_prefers_truth
        oracle_stays += bool(c.oracle_moved_px <= 1.0)
        vals = (px, c.ceiling_px, c.e_truth, c.e_global)
        rest = (c.global_px, c.c_u, c.c_d, c.oracle_px, c.oracle_moved_px)
        print(
            f"{d.name},{share:.4f},{wl.status},{','.join(map(_fmt, vals))},"
            f"{c.energy_prefers_truth},{','.join(map(_fmt, rest))}"
        )
    n = len(samples)
    if n:
        med = f"{np.median(found):.2f} px" if found else "-"
        ceil = np.asarray(ceilings)
        print(
            f"\n{n} samples with coverage >= {args.min_share:g}: wei2018 lines on "
            f"{len(found)} ({len(found) / n:.0%}), median error {med}; best straight line "
            f"median {np.median(ceil):.2f} px, <= 3 px on {int((ceil <= 3).sum())}; eq. (9) "
            f"lowest at the truth's line on {prefers}; flow from the truth's line stays "
            f"within 1 px on {oracle_stays}"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
