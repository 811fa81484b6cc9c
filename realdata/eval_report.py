"""Tables, overlays and ``report.html`` of a ``waterline-eval`` run.

``results.csv``: one row per image x detector (images without a truth line get
status ``no_truth``). ``summary.csv``: one row per detector. ``bad_inputs.csv``:
the pairs that could not be scored and why. ``overlays/<detector>-best|median|
worst.png``: truth in green, detection in red. The HTML page reuses the look and
helpers of ``waterline-sweep``'s report.
"""

from __future__ import annotations

import csv
import html
import io
from collections import Counter
from collections.abc import Callable
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from detector.overlay import GREEN, RED, draw_rows, encode_png, overlay, write_atomic
from realdata.layouts import BAD_KINDS

RESULT_COLS = [
    "image",
    "detector",
    "status",
    "found",
    "mae_px",
    "bias_px",
    "median_px",
    "p95_px",
    "within_2px",
    "coverage",
    "time_s",
    "width",
    "height",
    "n_truth_cols",
    "reason",
]
SUMMARY_COLS = [
    "detector",
    "n_images",
    "n_found",
    "n_failed",
    "n_errors",
    "failure_rate",
    "median_mae_px",
    "mean_mae_px",
    "within_5px",
    "within_10px",
    "mean_bias_px",
    "median_time_s",
    "n_no_truth",
    *(f"bad_{k}" for k in BAD_KINDS),
]
RANKS = ("best", "median", "worst")


def result_rows(records: list[dict[str, Any]], detectors: list[str]) -> list[dict[str, Any]]:
    """One row per image x detector, sorted by image then detector order."""
    rows = []
    for rec in records:
        for det in detectors:
            d = rec["detections"].get(det)
            base = {
                "image": rec["key"],
                "detector": det,
                "width": rec["width"],
                "height": rec["height"],
                "n_truth_cols": rec["n_truth_cols"],
            }
            if d is None:
                rows.append({**base, "status": "no_truth", "found": False})
            else:
                rows.append({**base, **{k: d.get(k) for k in RESULT_COLS if k in d}})
    return rows


def _share(values: list[float], limit_px: float, n: int) -> float | None:
    return sum(v <= limit_px for v in values) / n if n else None


def summary_rows(rows: list[dict[str, Any]], bad: list[dict[str, Any]], detectors: list[str]):
    """Per detector: counts, eq. (16) error median/mean, shares within 5 and 10 px.

    The shares are over all images with a truth line; a failure counts as a miss.
    """
    bad_counts = Counter(b["bad"] for b in bad)
    out = []
    for det in detectors:
        rs = [r for r in rows if r["detector"] == det]
        scored = [r for r in rs if r["status"] != "no_truth"]
        err = [r["mae_px"] for r in scored if r["found"] and r["mae_px"] is not None]
        n = len(scored)
        out.append(
            {
                "detector": det,
                "n_images": n,
                "n_found": len(err),
                "n_failed": n - len(err),
                "n_errors": sum(r["status"] == "error" for r in scored),
                "failure_rate": (n - len(err)) / n if n else None,
                "median_mae_px": float(np.median(err)) if err else None,
                "mean_mae_px": float(np.mean(err)) if err else None,
                "within_5px": _share(err, 5.0, n),
                "within_10px": _share(err, 10.0, n),
                "mean_bias_px": float(np.mean([r["bias_px"] for r in scored if r["found"]]))
                if err
                else None,
                "median_time_s": float(np.median([r["time_s"] for r in scored]))
                if scored
                else None,
                "n_no_truth": len(rs) - n,
                **{f"bad_{k}": bad_counts.get(k, 0) for k in BAD_KINDS},
            }
        )
    return out


def _csv(rows: list[dict[str, Any]], cols: list[str]) -> bytes:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=cols, extrasaction="ignore", lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: ("" if r.get(k) is None else _cell(r.get(k))) for k in cols})
    return buf.getvalue().encode()


def _cell(v: Any) -> Any:
    return f"{v:.4f}".rstrip("0").rstrip(".") if isinstance(v, float) else v


def write_tables(out_dir: Path, records, bad, detectors) -> tuple[list[dict], list[dict]]:
    """Write results.csv, summary.csv and bad_inputs.csv; return (rows, summary)."""
    rows = result_rows(records, detectors)
    summary = summary_rows(rows, bad, detectors)
    write_atomic(out_dir / "results.csv", _csv(rows, RESULT_COLS))
    write_atomic(out_dir / "summary.csv", _csv(summary, SUMMARY_COLS))
    write_atomic(out_dir / "bad_inputs.csv", _csv(bad, ["key", "bad", "message"]))
    return rows, summary


def pick_ranked(records: list[dict[str, Any]], det: str) -> dict[str, dict[str, Any]]:
    """Best, median and worst record of ``det`` by eq. (16) error among found detections."""
    found = [r for r in records if r["detections"].get(det, {}).get("found")]
    found.sort(key=lambda r: (r["detections"][det]["mae_px"], r["key"]))
    if not found:
        return {}
    return dict(zip(RANKS, (found[0], found[(len(found) - 1) // 2], found[-1])))


def draw_pair(image: np.ndarray, y_truth: np.ndarray, y_det: np.ndarray, label: str) -> np.ndarray:
    """(H, W, 3) picture: truth green, detection red, lines thicker on large images."""
    thick = max(1, image.shape[1] // 500)
    out = draw_rows(image, y_truth, GREEN, thick)
    out = draw_rows(out, y_det, RED, thick)
    return overlay(out, np.full(image.shape[1], np.nan), label)


def write_overlays(
    out_dir: Path, records, detectors, truth_of: Callable
) -> dict[str, dict[str, bytes]]:
    """``overlays/<det>-<rank>.png`` for each detector; returns the PNG bytes by det and rank.

    ``truth_of(record) -> (image (H, W, 3), y_truth (W,))`` reloads a pair.
    """
    folder = out_dir / "overlays"
    folder.mkdir(parents=True, exist_ok=True)
    pictures: dict[str, dict[str, bytes]] = {}
    cache: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    for det in detectors:
        pictures[det] = {}
        for rank, rec in pick_ranked(records, det).items():
            if rec["key"] not in cache:
                cache[rec["key"]] = truth_of(rec)
            image, y_truth = cache[rec["key"]]
            d = rec["detections"][det]
            y = np.array([np.nan if v is None else v for v in d["y"]], dtype=np.float64)
            label = f"{det} {rank}: {d['mae_px']:.1f} px  {rec['key']}"
            png = encode_png(draw_pair(image, y_truth, y, label))
            write_atomic(folder / f"{det}-{rank}.png", png)
            pictures[det][rank] = png
    return pictures


def error_cdf(rows: list[dict[str, Any]], detectors: list[str]) -> bytes | None:
    """Share of images with eq. (16) error <= x, per detector (failures never reach 1)."""
    from sweeps.plots import _png, plt

    fig, ax = plt.subplots(figsize=(7.5, 4.0))
    drawn = False
    for det in detectors:
        rs = [r for r in rows if r["detector"] == det and r["status"] != "no_truth"]
        err = np.sort([r["mae_px"] for r in rs if r["found"] and r["mae_px"] is not None])
        if err.size:
            ax.step(
                np.concatenate([[0], err]),
                np.arange(err.size + 1) / len(rs),
                where="post",
                label=det,
            )
            drawn = True
    if not drawn:
        plt.close(fig)
        return None
    ax.set_xscale("symlog", linthresh=1.0)
    ax.set_xlabel("eq. (16) error of the image (px)")
    ax.set_ylabel("share of images")
    ax.set_ylim(0, 1.02)
    for px in (5, 10):
        ax.axvline(px, color="grey", lw=0.6, ls=":")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    return _png(fig)


def _thumb(png: bytes, width_px: int = 370) -> bytes:
    img = cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_COLOR)
    h, w = img.shape[:2]
    small = cv2.resize(
        img, (width_px, max(1, round(h * width_px / w))), interpolation=cv2.INTER_AREA
    )
    return cv2.imencode(".png", small)[1].tobytes()


def build_report(
    out_dir: Path,
    meta: dict[str, Any],
    rows,
    summary,
    bad,
    pictures,
    extra_sections: list[str] | None = None,
) -> Path:
    """Write ``report.html`` (self-contained) and return its path.

    ``meta`` holds ``root``, ``layout``, ``coding``, ``n_pairs``, ``wall_s``;
    ``extra_sections`` are HTML fragments appended before the notes (e.g. comparisons).
    """
    from sweeps.html import CSS
    from sweeps.html import img_tag as _img
    from sweeps.html import table as _table

    title = f"Waterline eval: {html.escape(str(meta['root']))}"
    parts = [
        f"<!doctype html><html><head><meta charset=utf-8><title>{title}</title>"
        f"<style>{CSS}</style></head><body><h1>{title}</h1>",
        f"<p>{meta['n_pairs']} image/mask pairs, layout <b>{html.escape(meta['layout'])}</b> "
        f"({html.escape(meta['coding'])}); {len(bad)} bad inputs; "
        f"last run {meta['wall_s']:.1f} s.</p>",
        "<h2>Per detector</h2>",
        _table(
            [
                "detector",
                "images",
                "found",
                "failed",
                "errors",
                "median err (px)",
                "mean err (px)",
                "within 5 px",
                "within 10 px",
                "mean bias (px)",
                "ms/frame",
            ],
            [
                [
                    s["detector"],
                    s["n_images"],
                    s["n_found"],
                    s["n_failed"],
                    s["n_errors"],
                    s["median_mae_px"],
                    s["mean_mae_px"],
                    s["within_5px"],
                    s["within_10px"],
                    s["mean_bias_px"],
                    None if s["median_time_s"] is None else 1e3 * s["median_time_s"],
                ]
                for s in summary
            ],
        ),
    ]
    cdf = error_cdf(rows, [s["detector"] for s in summary])
    if cdf:
        parts.append(f"<h2>Error distribution</h2>{_img(cdf, 'error CDF')}")
    if any(pictures.values()):
        parts.append(
            "<h2>Best, median and worst image</h2><p class=note>Green: truth from the "
            "mask; red: detection.</p>"
        )
        for det, by_rank in pictures.items():
            parts.append(
                f"<h3>{html.escape(det)}</h3>"
                + "".join(_img(_thumb(png), f"{det} {rank}") for rank, png in by_rank.items())
            )
    if bad:
        parts.append(
            "<h2>Bad inputs</h2>"
            + _table(
                ["pair", "kind", "problem"], [[b["key"], b["bad"], b["message"]] for b in bad[:200]]
            )
        )
    parts.extend(extra_sections or [])
    parts.append(
        "<p class=note>Truth per column: the top of the lowest run of water scanning up from the "
        "bottom row (annotation specks ignored); no truth where a column has no water or its water "
        "reaches the top. Error = paper eq. (16), the mean absolute row difference over the "
        "columns where truth and detection both exist; failures count in the failure rate and as "
        "misses in the within-5/10-px shares, not in the error statistics.</p></body></html>"
    )
    path = out_dir / "report.html"
    write_atomic(path, "".join(parts).encode())
    return path
