"""The paper-figures suite: explicit scenarios, the figure column, the report section."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from groundtruth.shadows import SHADOW_CLASSES
from sweeps.config import Scenario, SweepConfig, config_from_mapping
from sweeps.dataset import sample_id
from sweeps.grid import GridError
from sweeps.io import write_png
from sweeps.paper_figures import FIGURES, figure_rows, shadow_share
from sweeps.report import build_report
from sweeps.suites import SUITES
from sweeps.sweep import run_sweep
from sweeps.sweep_cli import main

SUITE = SUITES["paper-figures"]


def test_one_family_per_figure_with_banks_at_the_papers_range():
    pairs = SUITE.scenario_specs()
    assert 24 <= len(pairs) <= 32
    by_figure: dict[str, list] = {}
    for sc, spec in pairs:
        by_figure.setdefault(sc.figure, []).append(spec)
        assert 15.0 <= spec.content.params["bank_distance_m"] <= 60.0, sc.label
    assert sorted(by_figure, key=int) == [str(k) for k in range(7, 15)] == sorted(FIGURES, key=int)
    assert all(len(v) >= 3 for v in by_figure.values())
    assert len({sample_id(s) for _, s in pairs}) == len(pairs)
    assert {s.content.preset for s in by_figure["7"]} == {"lake"}
    assert all(s.sun.elevation_deg <= 5 and abs(s.sun.azimuth_deg) <= 30 for s in by_figure["7"])
    assert all(s.content.params["boat"] for s in by_figure["9"])
    assert {s.content.preset for s in by_figure["13"] + by_figure["14"]} == {"river"}
    spec = by_figure["11"][1]
    assert SUITE.figure_of(spec) == "11" and SUITES["elevation"].figure_of(spec) is None


def test_scenario_suite_takes_detectors_and_spec_overrides_only(capsys):
    cfg = config_from_mapping({"detectors": "wei2018"}, {"camera.height_m": 2.0}, SUITE)
    assert cfg.detectors == ("wei2018",)
    assert all(s.camera.height_m == 2.0 for s in cfg.specs())
    assert cfg.figure_of(cfg.specs()[0]) == "7"
    with pytest.raises(GridError, match="--seed .*list of scenarios"):
        config_from_mapping({"seeds": "0..1"}, None, SUITE)
    with pytest.raises(SystemExit) as exc:
        main(["--suite", "paper-figures", "--sun-elev", "10", "--dry-run"])
    err = capsys.readouterr().err.strip()
    assert exc.value.code == 2 and len(err.splitlines()) == 1 and "--sun-elev" in err


def fake_sample(folder: Path, truth_row: float, shadow_rows: int) -> None:
    """A 40x16 sample: truth at ``truth_row``, ``shadow_rows`` of umbra on water under it."""
    folder.mkdir(parents=True)
    shadow = np.full((40, 16), SHADOW_CLASSES["lit"], np.uint8)
    first = int(np.ceil(truth_row - 0.5))
    shadow[first:] = SHADOW_CLASSES["lit_water"]
    shadow[first : first + shadow_rows] = SHADOW_CLASSES["umbra_water"]
    write_png(folder / "shadow.png", shadow)
    (folder / "waterline.json").write_text(json.dumps({"y": [truth_row] * 16}))


def test_shadow_share_counts_the_water_band_under_the_truth(tmp_path):
    fake_sample(tmp_path / "a", 10.0, 12)
    assert shadow_share(tmp_path / "a", band_px=24) == pytest.approx(12 / 24)
    fake_sample(tmp_path / "b", 10.0, 0)
    assert shadow_share(tmp_path / "b", band_px=24) == 0.0


def test_figure_rows_give_rate_and_median_per_detector():
    def row(sid, det, failed, err):
        return {"sample_id": sid, "detector": det, "figure": "7", "has_truth": True,
                "failed": failed, "mae_px": err}  # fmt: skip

    rows = [row("a", "d1", False, 1.0), row("b", "d1", False, 3.0), row("c", "d1", True, None)]
    rows += [row(s, "d2", True, None) for s in "abc"]
    table = figure_rows(rows, {"a": 0.5, "b": 0.1, "c": None})
    assert table[0] == ["Fig. 7", 0.3, "d1", 3, 2, 2 / 3, 2.0, "1.27 px"]
    assert table[1][2:7] == ["d2", 3, 0, 0.0, None]


def test_tiny_scenario_sweep_reports_each_figure(tmp_path):
    tiny = {"camera.width_px": 88, "camera.height_px": 36, "render.spp": 2}
    scenarios = tuple(
        Scenario(fig, {**sc.changes, **tiny}, sc.label)
        for fig, sc in (("7", SUITE.scenarios[0]), ("13", SUITE.scenarios[-5]))
    )
    cfg = SweepConfig(name="tiny-figures", scenarios=scenarios, detectors=("line-global",))
    out = tmp_path / "sweep"
    outcome = run_sweep(cfg, out, variant="scalar_rgb", sun_samples=4, progress=False,
                        log=lambda *a, **k: None)  # fmt: skip
    assert outcome.n_samples == 2 and not outcome.errors
    with open(out / "results.csv", newline="") as fh:
        figures = sorted(r["figure"] for r in csv.DictReader(fh))
    assert figures == ["13", "7"]
    report = build_report(out).read_text(encoding="utf-8")
    assert "<h2>The paper's figures as scenes</h2>" in report
    for fig in ("7", "13"):
        assert f"<h3>Fig. {fig}</h3>" in report
    assert FIGURES["7"]["caption"].split(":")[0] in report
