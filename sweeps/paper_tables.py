"""The paper's comparison tables, reproduced on the test bed's images.

Table 3 (intrinsic image vs plain gray image for the background threshold)
and Table 4 (shadow verification vs HSV shadow detection) give the detected
rows at seven sample points of the waterline for the two variants on the
same image, and the mean distance between the two lines. Here the same
comparison is made on every sample of a sweep where both detectors ran, and
each line is also scored against the exact truth.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from sweeps.tasks import truth_rows

#: The paper's published figures (Wei & He 2018, Tables 3-4 and Section
#: "Experimental results"): mean gaps between the two lines, and the errors of
#: the full method against hand-labelled truth on Figures 7(a) and 9(a).
PAPER = {
    "table3": {
        "versus": "wei2018-gray",
        "mean_gap_px": 54.28,
        "points": {
            "gray": [226.17, 229.99, 233.82, 237.65, 241.48, 245.31, 249.14],
            "ours": [187.60, 186.19, 184.78, 183.37, 181.96, 180.55, 179.14],
        },
    },
    "table4": {
        "versus": "wei2018-hsv",
        "mean_gap_px": 193.46,
        "points": {
            "hsv": [397.99, 393.08, 388.16, 383.24, 378.32, 373.41, 368.49],
            "ours": [225.64, 213.68, 201.73, 189.78, 177.83, 165.88, 153.93],
        },
    },
    "errors_px": {"figure 7(a)": 1.27, "figure 9(a)": 1.44},
}
N_POINTS = 7


def sample_columns(width: int, n: int = N_POINTS) -> np.ndarray:
    """n equally spaced columns strictly inside the image."""
    return np.round((np.arange(n) + 1) * width / (n + 1) - 0.5).astype(int)


def _rows(det: dict[str, Any]) -> np.ndarray:
    return np.array([np.nan if v is None else v for v in det["y"]], dtype=np.float64)


def _mean_abs(a: np.ndarray, b: np.ndarray) -> float | None:
    both = np.isfinite(a) & np.isfinite(b)
    return float(np.mean(np.abs(a[both] - b[both]))) if both.any() else None


def compare(
    records: list[dict[str, Any]], samples_dir, versus: str, base: str = "wei2018"
) -> list[dict[str, Any]]:
    """Per sample: the two lines at seven points, their mean gap, each one's error."""
    out = []
    for rec in sorted(records, key=lambda r: r["sample_id"]):
        dets = rec["detections"]
        if base not in dets or versus not in dets:
            continue
        a, b = _rows(dets[base]), _rows(dets[versus])
        gt = truth_rows(samples_dir / rec["sample_id"])
        cols = sample_columns(len(a))
        out.append(
            {
                "sample_id": rec["sample_id"],
                "elevation": rec["params"]["sun_elevation_deg"],
                "points_" + base: [
                    None if not np.isfinite(v) else round(float(v), 2) for v in a[cols]
                ],
                "points_" + versus: [
                    None if not np.isfinite(v) else round(float(v), 2) for v in b[cols]
                ],
                "points_truth": [
                    None if not np.isfinite(v) else round(float(v), 2) for v in gt[cols]
                ],
                "mean_gap_px": _mean_abs(a, b),
                "error_" + base: _mean_abs(a, gt),
                "error_" + versus: _mean_abs(b, gt),
            }
        )
    return out


def paper_tables(records: list[dict[str, Any]], samples_dir) -> dict[str, Any]:
    """Both tables (empty lists where the detectors were not run)."""
    return {
        key: compare(records, samples_dir, spec["versus"])
        for key, spec in PAPER.items()
        if key.startswith("table")
    }
