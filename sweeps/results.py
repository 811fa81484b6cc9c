"""Sweep results: one JSON per sample, rebuilt into sorted ``results.csv`` and ``summary.csv``.

Each finished sample's detections are stored atomically in
``results/<sample_id>.json``; the CSV tables are regenerated from those files
(rows sorted by sample id, then detector), so a killed and resumed sweep can
never duplicate or tear a row, and the executor cannot change the tables.
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np

from sweeps.detector_params import describe, split_label
from sweeps.io import atomic_write_json, atomic_write_text

RESULTS_DIR = "results"
PARAM_COLS = [
    "sample_id",
    "preset",
    "seed",
    "sun_elevation_deg",
    "sun_azimuth_deg",
    "turbidity",
    "cloud_cover",
    "visibility_km",
    "water",
    "spp",
    "variant",
    "spec_hash",
    "figure",
]
METRIC_COLS = [
    "status",
    "reason",
    "failed",
    "has_truth",
    "mae_px",
    "median_px",
    "p95_px",
    "max_px",
    "within_2px",
    "coverage",
    "n_scored",
    "n_truth",
]
TIMING_COLS = ["detect_s", "render_s", "truth_s"]
#: ``detector`` is the label (``wei2018[eps1=0.1]`` for a parameter variant), ``method``
#: the registered name and ``detector_params`` the overrides (``eps1=0.1``; empty if none).
DETECTOR_COLS = ["detector", "method", "detector_params"]
RESULT_COLS = PARAM_COLS[:1] + DETECTOR_COLS + PARAM_COLS[1:] + METRIC_COLS + TIMING_COLS
GROUP_AXES = [
    "preset",
    "sun_elevation_deg",
    "sun_azimuth_deg",
    "turbidity",
    "cloud_cover",
    "visibility_km",
    "water",
    "figure",
]
SUMMARY_COLS = [
    "group_by",
    "group",
    "detector",
    "count",
    "n_scored",
    "n_skipped",
    "n_failed",
    "failure_rate",
    "mae_px_mean",
    "mae_px_median",
    "p95_px_mean",
    "within_2px_mean",
    "coverage_mean",
    "detect_ms_median",
]


def result_path(sweep_dir: Path, sample_id: str) -> Path:
    return Path(sweep_dir) / RESULTS_DIR / f"{sample_id}.json"


def save_sample_result(sweep_dir: Path, record: dict[str, Any]) -> None:
    atomic_write_json(result_path(sweep_dir, record["sample_id"]), record)


def load_sample_result(sweep_dir: Path, sample_id: str) -> dict[str, Any] | None:
    path = result_path(sweep_dir, sample_id)
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError):
        return None


def rows_of(record: dict[str, Any]) -> list[dict[str, Any]]:
    """One flat row per detector of a sample record."""
    rows = []
    for name, det in sorted(record["detections"].items()):
        score = det.get("score")
        row = {k: record["params"].get(k) for k in PARAM_COLS[1:]}
        method, overrides = split_label(name)
        row.update(
            {
                "sample_id": record["sample_id"],
                "detector": name,
                "method": method,
                "detector_params": describe(overrides),
                "status": det["status"],
                "reason": det.get("reason", ""),
                "has_truth": score is not None,
                "failed": bool(score["failed"]) if score else det["status"] != "ok",
                "detect_s": det["detect_s"],
                "render_s": record.get("stage_s", {}).get("render"),
                "truth_s": record.get("stage_s", {}).get("truth"),
            }
        )
        for key in METRIC_COLS[4:]:
            row[key] = score[key] if score else None
        rows.append(row)
    return rows


def _fmt(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "nan" if math.isnan(value) else repr(round(value, 6))
    return str(value)


def to_csv(rows: list[dict[str, Any]], columns: list[str]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    for row in rows:
        w.writerow([_fmt(row.get(c)) for c in columns])
    return buf.getvalue()


def collect_rows(sweep_dir: Path, sample_ids: list[str]) -> list[dict[str, Any]]:
    """Rows of the given samples that have results, sorted (sample id, detector)."""
    rows = []
    for sid in sorted(set(sample_ids)):
        record = load_sample_result(sweep_dir, sid)
        if record is not None:
            rows += rows_of(record)
    rows.sort(key=lambda r: (r["sample_id"], r["detector"]))
    return rows


def _finite(values) -> np.ndarray:
    arr = np.array([np.nan if v is None else float(v) for v in values], dtype=np.float64)
    return arr[np.isfinite(arr)]


def _stat(values, fn) -> float | None:
    arr = _finite(values)
    return float(fn(arr)) if len(arr) else None


def summarize(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Grouped means with counts: overall and by each grid axis, per detector."""
    out = []
    groupings = [("all", lambda r: "all")] + [
        (ax, lambda r, ax=ax: _fmt(r.get(ax)))
        for ax in GROUP_AXES
        if any(r.get(ax) is not None for r in rows)
    ]
    for axis, key in groupings:
        groups: dict[tuple, list] = defaultdict(list)
        for r in rows:
            groups[(key(r), r["detector"])].append(r)
        for (value, det), members in sorted(groups.items(), key=lambda kv: _sort_key(kv[0])):
            scored = [m for m in members if m["has_truth"]]
            ok = [m for m in scored if not m["failed"]]
            out.append(
                {
                    "group_by": axis,
                    "group": value,
                    "detector": det,
                    "count": len(members),
                    "n_scored": len(scored),
                    "n_skipped": len(members) - len(scored),
                    "n_failed": len(scored) - len(ok),
                    "failure_rate": (len(scored) - len(ok)) / len(scored) if scored else None,
                    "mae_px_mean": _stat([m["mae_px"] for m in ok], np.mean),
                    "mae_px_median": _stat([m["mae_px"] for m in ok], np.median),
                    "p95_px_mean": _stat([m["p95_px"] for m in ok], np.mean),
                    "within_2px_mean": _stat([m["within_2px"] for m in ok], np.mean),
                    "coverage_mean": _stat([m["coverage"] for m in ok], np.mean),
                    "detect_ms_median": _stat([1e3 * m["detect_s"] for m in members], np.median),
                }
            )
    return out


def _sort_key(key: tuple) -> tuple:
    value, det = key
    try:
        return (0, float(value), det)
    except ValueError:
        return (1, value, det)


def write_tables(sweep_dir: Path, sample_ids: list[str]) -> list[dict[str, Any]]:
    """(Re)write results.csv and summary.csv atomically; return the rows."""
    rows = collect_rows(sweep_dir, sample_ids)
    atomic_write_text(Path(sweep_dir) / "results.csv", to_csv(rows, RESULT_COLS))
    atomic_write_text(Path(sweep_dir) / "summary.csv", to_csv(summarize(rows), SUMMARY_COLS))
    return rows


def read_results_csv(path: Path) -> list[dict[str, Any]]:
    """Rows of a results.csv with numbers parsed back (for the report)."""
    out = []
    with open(path, newline="", encoding="utf-8") as fh:
        for row in csv.DictReader(fh):
            parsed: dict[str, Any] = {}
            for k, v in row.items():
                if k in (
                    "sample_id",
                    "detector",
                    "method",
                    "detector_params",
                    "preset",
                    "water",
                    "variant",
                    "spec_hash",
                    "figure",
                    "status",
                    "reason",
                ):
                    parsed[k] = v
                elif k in ("failed", "has_truth"):
                    parsed[k] = v == "true"
                else:
                    parsed[k] = float(v) if v not in ("", None) else None
            out.append(parsed)
    return out
