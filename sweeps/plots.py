"""Matplotlib figures of a sweep's results (PNG bytes, Agg backend)."""

from __future__ import annotations

import io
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


def error_vs(rows: list[dict[str, Any]], axis: str) -> bytes | None:
    """Median per-sample error (eq. 16) vs an axis, band up to the 95th percentile."""
    values = sorted({r[axis] for r in rows})
    if len(values) < 2:
        return None
    fig, ax = plt.subplots(figsize=(7.5, 4.0))
    for det in detectors_of(rows):
        xs, med, p95 = [], [], []
        for x, members in _by(rows, axis, det).items():
            err = [m["mae_px"] for m in members if not m["failed"] and m["mae_px"] is not None]
            if err:
                xs.append(x)
                med.append(np.median(err))
                p95.append(np.percentile(err, 95))
        if xs:
            (line,) = ax.plot(xs, med, marker="o", ms=3, label=det)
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
    for det in detectors_of(rows):
        pts = [(x, np.mean([m["failed"] for m in ms])) for x, ms in _by(rows, axis, det).items()]
        if pts:
            ax.plot(*zip(*pts), marker="o", ms=3, label=det)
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
