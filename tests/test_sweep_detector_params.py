"""Detector-parameter sweep axes, the paper-tables summary and the shadow coverage."""

from __future__ import annotations

import csv

import numpy as np
import pytest

from sweeps.config import load_toml
from sweeps.detector_params import parse_axis, split_label, variants
from sweeps.grid import GridError
from sweeps.paper_tables import summary_line, table_summary
from sweeps.shadow_coverage import band_mask, cast_shadow_share
from sweeps.sweep_cli import main
from tests.conftest import TINY_RUN_ARGS

TINY = TINY_RUN_ARGS


def test_axis_parsing_and_labels_round_trip():
    assert parse_axis("wei2018.eps1=0.1,0.25,0.5") == ("wei2018", "eps1", (0.1, 0.25, 0.5))
    assert parse_axis("wei2018.max_iter=100..300:100")[2] == (100, 200, 300)
    assert parse_axis("wei2018.verify=final,preprocess")[2] == ("final", "preprocess")
    assert parse_axis("wei2018.L0=[0, 150],[0, 140]")[2] == ([0, 150], [0, 140])
    from detector import available_methods

    labels = variants(
        (parse_axis("wei2018.eps1=0.1,0.25"), parse_axis("wei2018.eps2=2,4")),
        available_methods(),
    )
    assert labels[0] == "wei2018[eps1=0.1;eps2=2]" and len(labels) == 4
    assert split_label(labels[-1]) == ("wei2018", {"eps1": 0.25, "eps2": 4})
    assert split_label("curve") == ("curve", {})
    with pytest.raises(GridError, match="given twice"):
        variants((parse_axis("wei2018.eps1=0.1"),) * 2, available_methods())


def test_toml_detector_params(tmp_path):
    path = tmp_path / "g.toml"
    path.write_text(
        '[grid]\ndetectors = ["otsu-column"]\n[detector_params]\n"wei2018.eps1" = [0.1, 0.5]\n'
    )
    cfg = load_toml(path)
    from detector import available_methods

    assert cfg.detector_labels(available_methods()) == [
        "otsu-column",
        "wei2018[eps1=0.1]",
        "wei2018[eps1=0.5]",
    ]
    path.write_text('[detector_params]\n"wei2018.eps1" = true\n')
    with pytest.raises(GridError, match="detector_params.wei2018.eps1"):
        load_toml(path)


def test_sweep_runs_parameter_variants_and_plots_them(tmp_path):
    out = tmp_path / "sens"
    args = ["--scene", "calibration", "--sun-elev", "10,40", "--sun-azim", "30"]
    args += ["--detectors", "otsu-column", "--detector-param", "wei2018.eps1=0.1,0.5"]
    assert main([*args, *TINY, "--out", str(out)]) == 0
    with open(out / "results.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert {r["detector"] for r in rows} == {
        "otsu-column",
        "wei2018[eps1=0.1]",
        "wei2018[eps1=0.5]",
    }
    variant = [r for r in rows if r["method"] == "wei2018"]
    assert len(variant) == 4 and {r["detector_params"] for r in variant} == {"eps1=0.1", "eps1=0.5"}
    assert all(r["detector_params"] == "" for r in rows if r["method"] == "otsu-column")
    html = (out / "report.html").read_text()
    assert "Sensitivity: wei2018 against eps1" in html


def _comparison(errors):
    # errors: (gap, error base, error versus) per frame; None = a line missing
    return [
        {
            "mean_gap_px": g,
            "error_wei2018": a,
            "error_wei2018-gray": b,
        }
        for g, a, b in errors
    ]


def test_table_summary_pools_only_frames_with_both_lines():
    comp = _comparison([(10.0, 1.0, 9.0), (30.0, 5.0, 2.0), (None, 1.0, None)])
    s = table_summary(comp, "table3")
    assert s["frames"] == 3 and s["both"] == 2
    assert s["mean_gap_px"] == pytest.approx(20.0) and s["paper_gap_px"] == 54.28
    assert s["error_base_px"] == pytest.approx(3.0) and s["error_versus_px"] == pytest.approx(5.5)
    assert s["base_closer"] == 1 and s["ranking_holds"] is True
    assert "the paper's ranking holds" in summary_line(s)
    worse = table_summary(_comparison([(10.0, 9.0, 1.0)]), "table3")
    assert worse["ranking_holds"] is False and "does not hold" in summary_line(worse)
    none = table_summary(_comparison([(None, None, 3.0)]), "table3")
    assert none["both"] == 0 and none["ranking_holds"] is None
    assert "no frame of 1 with both lines" in summary_line(none)


def test_shadow_classes_match_groundtruth():
    from groundtruth.shadows import SHADOW_CLASSES
    from sweeps import shadow_coverage as sc

    assert (sc.LIT_WATER, sc.PENUMBRA_WATER, sc.UMBRA_WATER) == (
        SHADOW_CLASSES["lit_water"],
        SHADOW_CLASSES["penumbra_water"],
        SHADOW_CLASSES["umbra_water"],
    )


def test_cast_shadow_share_counts_the_band_below_the_truth():
    h, w = 40, 10
    shadow = np.full((h, w), 1, np.uint8)  # lit land
    shadow[20:] = 2  # lit water below row 20
    shadow[20:25, :4] = 7  # umbra on water, 5 rows in 4 of 10 columns
    shadow[35:, :] = 6  # penumbra far below: outside a 10-row band
    y = np.full(w, 20.0)
    assert band_mask(y, h, 10.0).sum() == 10 * w
    assert cast_shadow_share(shadow, y, 10.0) == pytest.approx(4 * 5 / (10 * w))
    y_nan = y.copy()
    y_nan[:4] = np.nan  # no truth in the shadowed columns: they drop out
    assert cast_shadow_share(shadow, y_nan, 10.0) == 0.0
    assert cast_shadow_share(shadow, np.full(w, np.nan), 10.0) is None
    with pytest.raises(ValueError, match="do not match"):
        cast_shadow_share(shadow, y[:5])


def test_paper_tables_suite_prints_gaps_against_the_paper(tmp_path, capsys):
    out = tmp_path / "pt"
    args = ["--suite", "paper-tables", "--scene", "calibration", "--seed", "0"]
    assert main([*args, "--sun-elev", "10", *TINY, "--out", str(out)]) == 0
    err = capsys.readouterr().err
    for line in (
        "Table 3 (wei2018 vs wei2018-gray)",
        "Table 4 (wei2018 vs wei2018-hsv)",
        "Table 3 (wei2018-strict vs wei2018-gray-strict)",
    ):
        assert line in err
    assert "54.28 px" in err and "193.46 px" in err
    html = (out / "report.html").read_text()
    assert "paper gap (px)" in html and "wei2018-strict vs wei2018-gray-strict" in html
