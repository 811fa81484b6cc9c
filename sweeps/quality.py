"""Render quality is not the error: detections at the default spp vs a high-spp reference.

The same grid is swept twice into ``OUT/default`` and ``OUT/reference``
(sharing ``OUT/samples``), once at the spec's spp and once at
``reference_spp``. For every sample and detector, the detected rows of the two
renders are compared column by column. The summary gives the mean absolute
difference over all pairs and over the "working" pairs, whose reference line
is within ``WORKING_PX`` of the truth: there render noise could pass for
detector error (target < 0.2 px). A detector that jumps between two wrong
boundaries shows up in the first figure, not the second.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from scenes.spec import SceneSpec
from sweeps.config import SweepConfig
from sweeps.io import atomic_write_json, atomic_write_text
from sweeps.results import load_sample_result, to_csv
from sweeps.sweep import run_sweep

QUALITY_COLS = [
    "preset",
    "seed",
    "sun_elevation_deg",
    "sun_azimuth_deg",
    "detector",
    "spp",
    "reference_spp",
    "mean_abs_diff_px",
    "columns",
    "status_changed",
    "reference_error_px",
]
#: A detection "works" when its reference-quality line is within this of the truth
#: (eq. 16); render noise is judged on those, where it could pass for detector error.
WORKING_PX = 5.0


def _key(record: dict[str, Any]) -> tuple:
    p = record["params"]
    return (
        p["preset"],
        p["seed"],
        p["sun_elevation_deg"],
        p["sun_azimuth_deg"],
        p["turbidity"],
        p["water"],
    )


def _rows(det):
    return np.array([np.nan if v is None else v for v in det["y"]], dtype=float)


def run_quality(config: SweepConfig, out_dir: Path, reference_spp: int, **kwargs) -> dict:
    """Sweep at both qualities, compare the detections; writes quality.csv/json."""
    out_dir = Path(out_dir)
    samples = out_dir / "samples"
    base = run_sweep(config, out_dir / "default", samples_dir=samples, **kwargs)
    ref_cfg = replace(
        config, spec={**config.spec, "render.spp": reference_spp}, name=f"{config.name}-reference"
    )
    ref = run_sweep(ref_cfg, out_dir / "reference", samples_dir=samples, **kwargs)
    refs = {}
    for sid in {r["sample_id"] for r in ref.rows}:
        rec = load_sample_result(out_dir / "reference", sid)
        refs[_key(rec)] = rec
    rows = []
    for sid in sorted({r["sample_id"] for r in base.rows}):
        rec = load_sample_result(out_dir / "default", sid)
        other = refs.get(_key(rec))
        if other is None:
            continue
        for det, d in sorted(rec["detections"].items()):
            a, b = _rows(d), _rows(other["detections"][det])
            both = np.isfinite(a) & np.isfinite(b)
            p = rec["params"]
            rows.append(
                {
                    "preset": p["preset"],
                    "seed": p["seed"],
                    "sun_elevation_deg": p["sun_elevation_deg"],
                    "sun_azimuth_deg": p["sun_azimuth_deg"],
                    "detector": det,
                    "spp": p["spp"],
                    "reference_spp": reference_spp,
                    "mean_abs_diff_px": float(np.mean(np.abs(a[both] - b[both])))
                    if both.any()
                    else None,
                    "columns": int(both.sum()),
                    "status_changed": d["status"] != other["detections"][det]["status"],
                    "reference_error_px": (other["detections"][det].get("score") or {}).get(
                        "mae_px"
                    ),
                }
            )

    def mean_diff(members: list[dict[str, Any]]) -> float | None:
        vals = [r["mean_abs_diff_px"] for r in members if r["mean_abs_diff_px"] is not None]
        return float(np.mean(vals)) if vals else None

    working = [
        r
        for r in rows
        if r["reference_error_px"] is not None and r["reference_error_px"] <= WORKING_PX
    ]
    summary = {
        "spp": config.spec.get("render.spp", SceneSpec().render.spp),
        "reference_spp": reference_spp,
        "pairs": len(rows),
        "pairs_compared": sum(r["mean_abs_diff_px"] is not None for r in rows),
        "mean_abs_diff_px": mean_diff(rows),
        "working_px": WORKING_PX,
        "pairs_working": len(working),
        "mean_abs_diff_px_working": mean_diff(working),
        "per_detector": {
            det: mean_diff([r for r in rows if r["detector"] == det])
            for det in sorted({r["detector"] for r in rows})
        },
        "status_changes": sum(r["status_changed"] for r in rows),
    }
    atomic_write_text(out_dir / "quality.csv", to_csv(rows, QUALITY_COLS))
    atomic_write_json(out_dir / "quality.json", summary)
    return summary
