"""Every preset's samples carry all ground-truth files; overlays are drawn where truth is."""

from __future__ import annotations

import json

import numpy as np
import pytest

from groundtruth.overlay import draw_waterline
from groundtruth.shadows import SHADOW_CLASSES
from scenes.presets import preset_names
from scenes.semantics import SEMANTIC_IDS
from sweeps.dataset import read_manifest
from sweeps.io import read_exr, read_png
from sweeps.render_cli import main


def test_waterline_is_drawn_at_its_row():
    img = np.zeros((20, 30, 3), np.uint8)
    out = draw_waterline(img, np.full(30, 10.5), (255, 255, 255))
    rows = out[:, 5:25, 0].astype(float).mean(axis=1)
    assert rows.argmax() == 10 and rows[10] > 2 * max(rows[9], rows[11])
    out = draw_waterline(img, np.full(30, 10.0), (255, 255, 255))
    rows = out[:, 5:25, 0].astype(float).mean(axis=1)
    assert abs(rows[9] - rows[10]) < 0.2 * rows[10]  # a boundary row: split evenly
    gap = np.full(30, 5.5)
    gap[10:20] = np.nan
    out = draw_waterline(img, gap, (255, 255, 255))
    assert out[:, 13:17].max() == 0 and out[5, 3].max() > 0


@pytest.mark.parametrize("preset", preset_names())
def test_every_preset_sample_carries_ground_truth(tmp_path, capsys, preset):
    out = tmp_path / preset
    code = main(
        [
            "--scene",
            preset,
            "--sun-elev",
            "25",
            "--sun-azim",
            "30",
            "--out",
            str(out),
            "--set",
            "camera.width_px=88",
            "--set",
            "camera.height_px=36",
            "--spp",
            "2",
            "--quiet",
            "--sun-samples",
            "4",
        ]
    )
    assert code == 0, capsys.readouterr().err
    (entry,) = read_manifest(out)
    folder = out / entry["path"]
    wl = json.loads((folder / "waterline.json").read_text())
    y = np.array([np.nan if v is None else v for v in wl["y"]])
    assert np.isfinite(y).mean() > 0.5, f"{preset}: waterline missing in most columns"
    labels = read_png(folder / "labels.png")
    assert SEMANTIC_IDS["water"] in labels
    mastr = read_png(folder / "labels_mastr.png")
    assert set(np.unique(mastr)) <= {0, 1, 2}
    assert np.array_equal(mastr == 1, labels == SEMANTIC_IDS["water"])
    shadow = read_png(folder / "shadow.png")
    assert set(np.unique(shadow)) <= set(SHADOW_CLASSES.values())
    vis = read_exr(folder / "sun_visibility.exr")[..., 0]
    sky = shadow == SHADOW_CLASSES["sky"]
    assert np.isnan(vis[sky]).all() and np.isfinite(vis[~sky]).all()
    assert ((vis[~sky] >= 0) & (vis[~sky] <= 1)).all()
    assert np.array_equal(sky, labels == SEMANTIC_IDS["sky"])
    legend = json.loads((folder / "labels.json").read_text())
    assert legend["labels.png"]["water"] == 1 and legend["shadow.png"]["umbra_water"] == 7
