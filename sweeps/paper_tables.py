"""The paper's comparison tables, reproduced on the test bed's images.

Table 3 (intrinsic image vs plain gray image for the background threshold)
and Table 4 (shadow verification vs HSV shadow detection) give the detected
rows at seven sample points of the waterline for the two variants on the
same image, and the mean distance between the two lines. Here the same
comparison is made on every sample of a sweep where both detectors ran, and
each line is also scored against the exact truth. :func:`table_summary` pools
the frames where *both* lines exist (the only ones the paper's gap can be
measured on): the mean gap beside the paper's, each line's error against the
truth on those same frames, and whether the paper's ranking (its method closer
to the truth than the ablation) holds. Each comparison is made for both
readings of eq. (6): ``wei2018`` against ``wei2018-gray`` / ``wei2018-hsv`` (the
paper's flow) and the ``-strict`` methods against each other.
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


#: The two readings of eq. (6): the base method's suffix.
READINGS = {"paper": "", "strict": "-strict"}


def paper_tables(
    records: list[dict[str, Any]], samples_dir, reading: str = "paper"
) -> dict[str, Any]:
    """Both tables for one reading (empty lists where the detectors were not run)."""
    suffix = READINGS[reading]
    return {
        key: compare(records, samples_dir, spec["versus"] + suffix, base="wei2018" + suffix)
        for key, spec in PAPER.items()
        if key.startswith("table")
    }


def table_summary(
    comparison: list[dict[str, Any]], table: str, reading: str = "paper"
) -> dict[str, Any]:
    """Pool one table's per-frame comparison over the frames where both lines exist.

    Parameters
    ----------
    comparison : list of dict
        Output of :func:`compare` for ``table`` (``"table3"`` or ``"table4"``).
    table : str
    reading : {"paper", "strict"}

    Returns
    -------
    dict
        ``frames`` (compared), ``both`` (both lines found), ``mean_gap_px`` and
        ``median_gap_px`` over those, ``paper_gap_px``, ``error_base_px`` and
        ``error_versus_px`` (mean eq. 16 on the same frames), ``base_closer`` (frames
        where the base line is closer to the truth), and ``ranking_holds`` (mean
        error of the base below the ablation's; None without a pair).
    """
    suffix = READINGS[reading]
    base, versus = "wei2018" + suffix, PAPER[table]["versus"] + suffix
    both = [
        c
        for c in comparison
        if c["mean_gap_px"] is not None
        and c[f"error_{base}"] is not None
        and c[f"error_{versus}"] is not None
    ]
    gaps = [c["mean_gap_px"] for c in both]
    e_base = [c[f"error_{base}"] for c in both]
    e_vs = [c[f"error_{versus}"] for c in both]

    def mean(v: list[float]) -> float | None:
        return float(np.mean(v)) if v else None

    return {
        "table": table,
        "reading": reading,
        "base": base,
        "versus": versus,
        "frames": len(comparison),
        "both": len(both),
        "mean_gap_px": mean(gaps),
        "median_gap_px": float(np.median(gaps)) if gaps else None,
        "paper_gap_px": PAPER[table]["mean_gap_px"],
        "error_base_px": mean(e_base),
        "error_versus_px": mean(e_vs),
        "base_closer": int(sum(a < b for a, b in zip(e_base, e_vs, strict=True))),
        "ranking_holds": None if not both else bool(mean(e_base) < mean(e_vs)),
    }


def summary_line(summary: dict[str, Any]) -> str:
    """One plain sentence of :func:`table_summary` (for the CLI and the report)."""
    s = summary
    num = "Table 3" if s["table"] == "table3" else "Table 4"
    if not s["both"]:
        return (
            f"{num} ({s['base']} vs {s['versus']}): no frame of {s['frames']} with both lines; "
            f"paper gap {s['paper_gap_px']} px"
        )
    verdict = "holds" if s["ranking_holds"] else "does not hold"
    return (
        f"{num} ({s['base']} vs {s['versus']}): {s['both']} of {s['frames']} frames with both "
        f"lines; mean gap {s['mean_gap_px']:.2f} px (paper {s['paper_gap_px']} px); error vs "
        f"truth {s['error_base_px']:.2f} px vs {s['error_versus_px']:.2f} px, {s['base']} "
        f"closer on {s['base_closer']}; the paper's ranking {verdict}"
    )
