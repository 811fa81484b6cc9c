"""Matplotlib figures of a sweep's results (PNG bytes, Agg backend)."""

from __future__ import annotations

import io
import json
from collections import defaultdict
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

AXIS_LABELS = {
    "sun_elevation_deg": "sun elevation (deg)",
    "sun_azimuth_deg": "sun azimuth from heading (deg; 0 = backlight)",
    "turbidity": "turbidity",
    "preset": "scene",
}


def _png(fig) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90, bbox_inches="tight")
    plt.close(fig)
    return buf.getvalue()


def _by(rows, axis, detector):
    groups: dict[float, list] = defaultdict(list)
    for r in rows:
        if r["detector"] == detector and r["has_truth"]:
            groups[r[axis]].append(r)
    return dict(sorted(groups.items()))


def detectors_of(rows: list[dict[str, Any]]) -> list[str]:
    return sorted({r["detector"] for r in rows})


def line_style(detector: str, index: int) -> dict[str, Any]:
    """Colour from a 20-colour cycle; dashed for ``-strict`` readings and parameter variants."""
    dashed = detector.endswith("-strict") or "[" in detector
    return {"color": plt.get_cmap("tab20")(index % 20), "ls": "--" if dashed else "-"}


def error_vs(rows: list[dict[str, Any]], axis: str) -> bytes | None:
    """Median per-sample error (eq. 16) vs an axis, band up to the 95th percentile."""
    values = sorted({r[axis] for r in rows})
    if len(values) < 2:
        return None
    fig, ax = plt.subplots(figsize=(7.5, 4.0))
    for k, det in enumerate(detectors_of(rows)):
        xs, med, p95 = [], [], []
        for x, members in _by(rows, axis, det).items():
            err = [m["mae_px"] for m in members if not m["failed"] and m["mae_px"] is not None]
            if err:
                xs.append(x)
                med.append(np.median(err))
                p95.append(np.percentile(err, 95))
        if xs:
            (line,) = ax.plot(xs, med, marker="o", ms=3, label=det, **line_style(det, k))
            ax.fill_between(xs, med, p95, color=line.get_color(), alpha=0.12)
    ax.set_yscale("log")
    ax.yaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
    ax.yaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.set_xlabel(AXIS_LABELS.get(axis, axis))
    ax.set_ylabel("mean abs. row error, eq. (16) (px)")
    ax.set_title("median over samples; band up to the 95th percentile (failures excluded)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    return _png(fig)


def failure_rate_vs(rows: list[dict[str, Any]], axis: str) -> bytes | None:
    values = sorted({r[axis] for r in rows})
    if len(values) < 2:
        return None
    fig, ax = plt.subplots(figsize=(7.5, 3.2))
    for k, det in enumerate(detectors_of(rows)):
        pts = [(x, np.mean([m["failed"] for m in ms])) for x, ms in _by(rows, axis, det).items()]
        if pts:
            ax.plot(*zip(*pts), marker="o", ms=3, label=det, **line_style(det, k))
    ax.set_ylim(-0.03, 1.03)
    ax.set_xlabel(AXIS_LABELS.get(axis, axis))
    ax.set_ylabel("failure rate (no waterline)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    return _png(fig)


def heatmaps(rows: list[dict[str, Any]]) -> bytes | None:
    """Median error per (elevation, azimuth) cell, one panel per detector; x = failures."""
    els = sorted({r["sun_elevation_deg"] for r in rows})
    azs = sorted({r["sun_azimuth_deg"] for r in rows})
    if len(els) < 2 or len(azs) < 2:
        return None
    dets = detectors_of(rows)
    ncol = min(4, len(dets))
    nrow = int(np.ceil(len(dets) / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(3.2 * ncol, 2.8 * nrow), squeeze=False)
    norm = matplotlib.colors.LogNorm(vmin=0.1, vmax=100.0)
    for ax, det in zip(axes.ravel(), dets):
        grid = np.full((len(els), len(azs)), np.nan)
        fail = np.zeros_like(grid)
        for r in rows:
            if r["detector"] != det or not r["has_truth"]:
                continue
            i, j = els.index(r["sun_elevation_deg"]), azs.index(r["sun_azimuth_deg"])
            if r["failed"]:
                fail[i, j] += 1
            elif r["mae_px"] is not None:
                grid[i, j] = (
                    np.nanmedian([grid[i, j], r["mae_px"]])
                    if np.isfinite(grid[i, j])
                    else r["mae_px"]
                )
        im = ax.imshow(grid, origin="lower", aspect="auto", cmap="viridis", norm=norm)
        for i, j in zip(*np.nonzero(fail)):
            ax.text(j, i, "x", ha="center", va="center", color="red", fontsize=9)
        ax.set_xticks(range(len(azs)), [f"{a:g}" for a in azs], fontsize=6)
        ax.set_yticks(range(len(els)), [f"{e:g}" for e in els], fontsize=6)
        ax.set_title(det, fontsize=8)
        ax.set_xlabel("azimuth", fontsize=7)
        ax.set_ylabel("elevation", fontsize=7)
    for ax in axes.ravel()[len(dets) :]:
        ax.axis("off")
    fig.colorbar(im, ax=axes.ravel().tolist(), shrink=0.8, label="median error (px)")
    return _png(fig)


def parameter_axes(rows: list[dict[str, Any]]) -> dict[tuple[str, str], list]:
    """``(method, param) -> [(value, row), ...]`` over the parameter-variant rows."""
    out: dict[tuple[str, str], list] = defaultdict(list)
    for r in rows:
        for part in filter(None, (r.get("detector_params") or "").split(";")):
            name, _, text = part.partition("=")
            try:
                value = float(json.loads(text))
            except (ValueError, TypeError):
                continue  # non-numeric values (e.g. verify="final") are not plotted
            out[(r["method"], name)].append((value, r))
    return dict(out)


def sensitivity(rows: list[dict[str, Any]], method: str, param: str) -> bytes | None:
    """Detection rate and mean error (eq. 16) of one method against one of its parameters.

    Rows are the sweep's variants ``method[param=value;...]``; other axes of the same
    method are pooled. Left: share of scored samples with a line; right: mean and
    median over those samples of the per-sample error.
    """
    pairs = [(v, r) for v, r in parameter_axes(rows).get((method, param), []) if r["has_truth"]]
    values = sorted({v for v, _ in pairs})
    if len(values) < 2:
        return None
    rate, mean, med, n_ok = [], [], [], []
    for x in values:
        members = [r for v, r in pairs if v == x]
        err = [r["mae_px"] for r in members if not r["failed"] and r["mae_px"] is not None]
        rate.append(1.0 - float(np.mean([r["failed"] for r in members])))
        mean.append(float(np.mean(err)) if err else np.nan)
        med.append(float(np.median(err)) if err else np.nan)
        n_ok.append(f"{len(err)}/{len(members)}")
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9.0, 3.2))
    a1.plot(values, rate, marker="o")
    for x, y, t in zip(values, rate, n_ok, strict=True):
        a1.annotate(t, (x, y), textcoords="offset points", xytext=(0, 5), fontsize=7, ha="center")
    a1.set_ylim(-0.03, 1.1)
    a1.set_ylabel("detection rate (line returned)")
    a2.plot(values, mean, marker="o", label="mean")
    a2.plot(values, med, marker="s", ls="--", label="median")
    a2.set_ylabel("error of detected lines, eq. (16) (px)")
    a2.legend(fontsize=7)
    for ax in (a1, a2):
        ax.set_xlabel(f"{method}: {param}")
        ax.grid(True, alpha=0.3)
    fig.suptitle(f"{method}: sensitivity to {param}", fontsize=9)
    return _png(fig)
