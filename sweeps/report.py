"""The self-contained HTML report of a sweep folder (images embedded, opens offline)."""

from __future__ import annotations

import html
import json
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from groundtruth.overlay import GT_COLOUR, draw_waterline
from sweeps import plots
from sweeps.html import CSS, fmt_cell, img_tag, table
from sweeps.io import atomic_write_text, encode_png, read_png
from sweeps.paper_figures import (
    FIGURES,
    figure_rows,
    shadow_share,
    shadowed_claim,
    thumbnail,
)
from sweeps.paper_tables import PAPER, READINGS, paper_tables, table_summary
from sweeps.results import load_sample_result, read_results_csv
from sweeps.tasks import truth_rows

# Kept under their old names for the report's own code.
_img, _fmt, _table = img_tag, fmt_cell, table


def detector_summary(rows: list[dict[str, Any]]) -> list[list[Any]]:
    out = []
    for det in plots.detectors_of(rows):
        rs = [r for r in rows if r["detector"] == det]
        scored = [r for r in rs if r["has_truth"]]
        ok = [r for r in scored if not r["failed"]]
        err = [r["mae_px"] for r in ok]
        out.append(
            [
                det,
                len(rs),
                len(scored) - len(ok),
                (len(scored) - len(ok)) / len(scored) if scored else None,
                float(np.mean(err)) if err else None,
                float(np.median(err)) if err else None,
                float(np.mean([r["p95_px"] for r in ok])) if ok else None,
                float(np.mean([r["within_2px"] for r in ok])) if ok else None,
                float(np.mean([r["coverage"] for r in ok])) if ok else None,
                1e3 * float(np.median([r["detect_s"] for r in rs])),
            ]
        )
    return out


def findings(rows: list[dict[str, Any]]) -> list[str]:
    """Plain statements of where each detector breaks, computed from the rows."""
    out = []
    summary = {r[0]: r for r in detector_summary(rows)}
    ranked = sorted((s for s in summary.values() if s[4] is not None), key=lambda s: s[5])
    if ranked:
        out.append(
            f"Lowest median error: <b>{ranked[0][0]}</b> ({ranked[0][5]:.2f} px); highest: "
            f"{ranked[-1][0]} ({ranked[-1][5]:.2f} px)."
        )
    always = [d for d, s in sorted(summary.items()) if s[1] and s[2] == s[1]]
    if always:
        out.append(f"No waterline on any sample: {', '.join(always)}.")
    for det, s in sorted(summary.items()):
        fails = [r for r in rows if r["detector"] == det and r["has_truth"] and r["failed"]]
        if fails and det not in always:
            els = sorted({r["sun_elevation_deg"] for r in fails})
            out.append(
                f"{det} returned no waterline on {len(fails)} of {s[1]} samples "
                f"(sun elevations {', '.join(f'{e:g}' for e in els[:8])}"
                f"{'...' if len(els) > 8 else ''})."
            )
    base = summary.get("wei2018")
    found = sorted(
        (s for d, s in summary.items() if s[5] is not None and (s[3] or 0) < 0.5),
        key=lambda s: s[5],
    )
    if found:
        out.append(
            "Returned a line on most samples: "
            + ", ".join(f"{s[0]} (failure rate {s[3]:.0%}, median {s[5]:.2f} px)" for s in found)
            + "."
        )
    if base and base[4] is None:
        out.append(
            "wei2018 (the paper's method) found no verified waterline on any scored "
            "sample of this sweep."
        )
    if base and base[4] is not None:
        better = [
            d
            for d, s in summary.items()
            if d != "wei2018"
            and s[5] is not None
            and s[5] < base[5]
            and (s[3] or 0) <= (base[3] or 0)
        ]
        out.append(
            "Methods with lower median error than wei2018 and no higher failure rate: "
            + (", ".join(better) if better else "none")
            + "."
        )
    return out


def worst_cases(rows, sweep_dir: Path, samples_dir: Path, per_detector: int = 4) -> bytes | None:
    """Contact sheet: per detector, its worst samples with truth and detection drawn."""
    lines = []
    for det in plots.detectors_of(rows):
        rs = [r for r in rows if r["detector"] == det and r["has_truth"]]
        rs.sort(key=lambda r: (not r["failed"], -(r["mae_px"] or 0.0)))
        tiles = []
        for r in rs[:per_detector]:
            folder = samples_dir / r["sample_id"]
            record = load_sample_result(sweep_dir, r["sample_id"])
            if record is None or not (folder / "image.png").exists():
                continue
            img = read_png(folder / "image.png")
            y_det = np.array(
                [np.nan if v is None else v for v in record["detections"][det]["y"]], dtype=float
            )
            img = draw_waterline(img, truth_rows(folder), GT_COLOUR)
            img = draw_waterline(img, y_det, (255, 40, 40))
            img = cv2.resize(
                img, (img.shape[1] // 2, img.shape[0] // 2), interpolation=cv2.INTER_AREA
            )
            label = "FAILED" if r["failed"] else f"{r['mae_px']:.1f} px"
            cv2.putText(
                img,
                f"{det}: {label} el {r['sun_elevation_deg']:g} az "
                f"{r['sun_azimuth_deg']:g} {r['preset']}",
                (3, 11),
                cv2.FONT_HERSHEY_SIMPLEX,
                0.33,
                (255, 255, 0),
                1,
                cv2.LINE_AA,
            )
            tiles.append(img)
        if tiles:
            h, w = tiles[0].shape[:2]
            tiles += [np.zeros((h, w, 3), np.uint8)] * (per_detector - len(tiles))
            lines.append(np.hstack(tiles))
    return encode_png(np.vstack(lines)) if lines else None


def paper_section(sweep_dir: Path, samples_dir: Path, rows) -> str:
    records = [load_sample_result(sweep_dir, sid) for sid in sorted({r["sample_id"] for r in rows})]
    records = [r for r in records if r]
    by_reading = {rd: paper_tables(records, samples_dir, rd) for rd in READINGS}
    if not any(any(t.values()) for t in by_reading.values()):
        return ""
    parts = [
        "<h2>The paper's comparisons (Tables 3 and 4)</h2>",
        f"<p class=note>Paper: full method errors {PAPER['errors_px']['figure 7(a)']} px and "
        f"{PAPER['errors_px']['figure 9(a)']} px on two hand-labelled images; mean gaps "
        f"{PAPER['table3']['mean_gap_px']} px (gray image) and "
        f"{PAPER['table4']['mean_gap_px']} px (HSV shadows), the paper's method being the "
        "closer one. Here: every sample, exact truth; gaps and errors pooled over the frames "
        "where both lines exist; both readings of eq. (6) (the paper's flow and "
        "<code>-strict</code>).</p>",
    ]
    summary = []
    for reading, tables in by_reading.items():
        for key in ("table3", "table4"):
            if tables[key]:
                s = table_summary(tables[key], key, reading)
                verdict = {True: "holds", False: "does not hold", None: "–"}[s["ranking_holds"]]
                summary.append(
                    [
                        "Table 3" if key == "table3" else "Table 4",
                        f"{s['base']} vs {s['versus']}",
                        f"{s['both']} / {s['frames']}",
                        s["mean_gap_px"],
                        s["paper_gap_px"],
                        s["error_base_px"],
                        s["error_versus_px"],
                        f"{s['base_closer']} / {s['both']}",
                        verdict,
                    ]
                )
    parts.append(
        _table(
            [
                "table",
                "lines compared",
                "frames with both",
                "mean gap (px)",
                "paper gap (px)",
                "error, paper's method (px)",
                "error, ablation (px)",
                "paper's method closer",
                "paper's ranking",
            ],
            summary,
        )
    )
    tables = by_reading["paper"]
    for key, title in (
        ("table3", "Table 3: intrinsic vs gray image"),
        ("table4", "Table 4: shadow verification vs HSV"),
    ):
        comp = [c for c in tables[key] if c["mean_gap_px"] is not None]
        if not comp:
            continue
        versus = PAPER[key]["versus"]
        parts.append(f"<h3>{title} (the paper's reading), frames with both lines</h3>")
        body = []
        shown = sorted(comp, key=lambda c: (c["sample_id"].split("_")[0], c["elevation"]))
        if len(shown) > 6:
            shown = [shown[k] for k in np.linspace(0, len(shown) - 1, 6).round().astype(int)]
            parts.append(f"<p class=note>Six of the {len(comp)} images, evenly spread.</p>")
        for c in shown:
            for name in ("wei2018", versus, "truth"):
                body.append(
                    [
                        c["sample_id"] if name == "wei2018" else "",
                        name,
                        *c[f"points_{name}"],
                        c.get(f"error_{name}") if name != "truth" else None,
                        c["mean_gap_px"] if name == "wei2018" else None,
                    ]
                )
        parts.append(
            _table(
                [
                    "sample",
                    "line",
                    *[f"pt {k + 1}" for k in range(7)],
                    "error vs truth",
                    "mean gap",
                ],
                body,
            )
        )
    return "".join(parts)


def figures_section(samples_dir: Path, rows: list[dict[str, Any]]) -> str:
    """Per paper figure: its caption, one frame with the truth, and each detector's result."""
    figures = sorted({r["figure"] for r in rows if r.get("figure")}, key=int)
    if not figures:
        return ""
    frames = sorted({r["sample_id"] for r in rows if r.get("figure")})
    shares = {s: shadow_share(samples_dir / s) for s in frames if (samples_dir / s).exists()}
    parts = [
        "<h2>The paper's figures as scenes</h2><p class=note>Each figure of the paper's "
        "experiments as a family of scenarios; the caption is our paraphrase. Paper claim: "
        "every figure's waterline is detected; eq. (16) errors 1.27 px (Fig. 7) and "
        "1.44 px (Fig. 9) against hand-drawn lines. Shadow share: median share of cast "
        "shadow in the water band under the truth (from shadow.png).</p>"
    ]
    claim = shadowed_claim(rows, shares)
    if claim:
        parts.append(f"<p>{html.escape(claim)}</p>")
    table = figure_rows(rows, shares)
    for fig in figures:
        info = FIGURES.get(fig, {"caption": "", "claim": ""})
        first = min(r["sample_id"] for r in rows if r.get("figure") == fig)
        parts.append(
            f"<h3>Fig. {html.escape(fig)}</h3><p>{html.escape(info['caption'])} "
            f"<i>Paper: {html.escape(info['claim'])}.</i></p>"
        )
        if (samples_dir / first / "image.png").exists():
            parts.append(_img(encode_png(thumbnail(samples_dir / first)), f"figure {fig}"))
            parts.append(f"<p class=note>{html.escape(first)} (green: truth)</p>")
        start = next(i for i, r in enumerate(table) if r[0] == f"Fig. {fig}")
        end = next((i for i, r in enumerate(table) if i > start and r[0]), len(table))
        parts.append(
            _table(
                [
                    "figure",
                    "shadow share",
                    "detector",
                    "frames",
                    "lines",
                    "detection rate",
                    "median err (px)",
                    "paper",
                ],
                table[start:end],
            )
        )
    return "".join(parts)


def build_report(sweep_dir: str | Path) -> Path:
    """Write ``report.html`` of a sweep folder and return its path."""
    sweep_dir = Path(sweep_dir)
    meta = json.loads((sweep_dir / "sweep.json").read_text(encoding="utf-8"))
    samples_dir = sweep_dir / meta["samples_dir"]  # relative to the sweep folder
    rows = read_results_csv(sweep_dir / "results.csv")
    cfg = meta["config"]
    parts = [
        f"<!doctype html><html><head><meta charset=utf-8><title>Waterline sweep: "
        f"{html.escape(cfg['name'])}</title><style>{CSS}</style></head><body>",
        f"<h1>Waterline sweep: {html.escape(cfg['name'])}</h1>",
        f"<p class=note>{html.escape(cfg.get('description') or '')}</p>",
        f"<p>{meta['n_samples']} samples x {len(meta['detectors'])} detectors; scenes "
        f"{', '.join(cfg['scenes'])}; executor: {html.escape(meta['executor'])}; last run "
        f"{meta['wall_s']:.0f} s (render {meta['stage_s'].get('render', 0):.0f} s, truth "
        f"{meta['stage_s'].get('truth', 0):.0f} s, detect "
        f"{meta['stage_s'].get('detect', 0):.1f} s for the work it did).</p>",
    ]
    if not rows:
        parts.append("<p class=bad>No results yet.</p>")
    else:
        parts.append(
            "<h2>Findings</h2><ul>" + "".join(f"<li>{f}</li>" for f in findings(rows)) + "</ul>"
        )
        parts.append(
            "<h2>Per detector</h2>"
            + _table(
                [
                    "detector",
                    "samples",
                    "failed",
                    "failure rate",
                    "mean err (px)",
                    "median err (px)",
                    "p95 (px)",
                    "within 2 px",
                    "coverage",
                    "ms/frame",
                ],
                detector_summary(rows),
            )
        )
        for title, png in (
            ("Error vs sun elevation", plots.error_vs(rows, "sun_elevation_deg")),
            ("Error vs sun azimuth", plots.error_vs(rows, "sun_azimuth_deg")),
            ("Failure rate vs sun elevation", plots.failure_rate_vs(rows, "sun_elevation_deg")),
            ("Median error, elevation x azimuth (x = failure)", plots.heatmaps(rows)),
            ("Error vs turbidity", plots.error_vs(rows, "turbidity")),
        ):
            if png:
                parts.append(f"<h2>{title}</h2>{_img(png, title)}")
        for (method, param), _ in sorted(plots.parameter_axes(rows).items()):
            png = plots.sensitivity(rows, method, param)
            if png:
                title = f"Sensitivity: {method} against {param}"
                parts.append(
                    f"<h2>{html.escape(title)}</h2><p class=note>Variants "
                    f"<code>{html.escape(method)}[{html.escape(param)}=...]</code> of this "
                    "sweep (other parameters of the same method pooled); the numbers are "
                    "detections / scored samples.</p>" + _img(png, title)
                )
        parts.append(paper_section(sweep_dir, samples_dir, rows))
        parts.append(figures_section(samples_dir, rows))
        sheet = worst_cases(rows, sweep_dir, samples_dir)
        if sheet:
            parts.append(
                "<h2>Worst cases</h2><p class=note>Green: ground truth; red: detection."
                "</p>" + _img(sheet, "worst cases")
            )
    parts.append(
        "<p class=note>Error = paper eq. (16): mean absolute row difference over "
        "columns where both truth and detection exist; failures (no waterline) are "
        "counted in the failure rate, not in the errors.</p></body></html>"
    )
    out = sweep_dir / "report.html"
    atomic_write_text(out, "".join(parts))
    return out
