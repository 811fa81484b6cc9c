"""waterline-eval: layouts, scores, bad input, resumability, command-line errors."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from realdata import eval_cli
from realdata.layouts import LARS, MASTR, MaskCoding, decode_mask, find_pairs


def _csv(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def _eval(argv, capsys=None):
    rc = eval_cli.main([*argv, "--quiet"])
    err = capsys.readouterr().err if capsys else ""
    return rc, err


def _cli_error(argv, capsys) -> str:
    with pytest.raises(SystemExit) as exc:
        eval_cli.main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("waterline-eval: error: ")
    return err[0]


def test_mastr_layout_truth_and_scores(tmp_path, fx, offset_detector, capsys):
    root = fx.mastr_folder(tmp_path / "mastr", n=3)
    layout, pairs = find_pairs(root)
    assert layout == "mastr" and [p.key for p in pairs] == ["0000", "0001", "0002"]
    out = tmp_path / "out"
    rc, _ = _eval([str(root), "--out", str(out), "--detectors", offset_detector], capsys)
    assert rc == 0
    rows = _csv(out / "results.csv")
    assert [r["image"] for r in rows] == ["0000", "0001", "0002"]
    # the detector draws y = SHORE + 2; image k has its truth at SHORE + k
    for k, r in enumerate(rows):
        assert float(r["mae_px"]) == pytest.approx(abs(2 - k))
        assert float(r["bias_px"]) == pytest.approx(2 - k)
        assert r["found"] == "True" and float(r["coverage"]) == 1.0
    (s,) = _csv(out / "summary.csv")
    assert s["n_images"] == "3" and s["n_failed"] == "0"
    assert float(s["median_mae_px"]) == pytest.approx(1.0)
    assert float(s["mean_mae_px"]) == pytest.approx(1.0)
    assert float(s["within_5px"]) == 1.0
    for rank in ("best", "median", "worst"):
        assert (out / "overlays" / f"{offset_detector}-{rank}.png").stat().st_size > 0
    html = (out / "report.html").read_text()
    assert "data:image/png;base64," in html and offset_detector in html


def test_lars_layout_ignore_id_removes_columns(tmp_path, fx, offset_detector, capsys):
    root = fx.lars_folder(tmp_path / "lars", n=2)
    assert find_pairs(root)[0] == "lars"
    out = tmp_path / "out"
    assert _eval([str(root), "--out", str(out), "--detectors", offset_detector], capsys)[0] == 0
    rows = _csv(out / "results.csv")
    assert len(rows) == 2
    # columns 0..4 end under an ignore pixel: no truth there
    assert {r["n_truth_cols"] for r in rows} == {str(fx.W - 5)}
    assert float(rows[0]["mae_px"]) == pytest.approx(2.0)


def test_generic_value_folders_and_colour_suffix_layouts(tmp_path, fx, offset_detector, capsys):
    image, ids = fx.scene()
    fx.write_rgb(tmp_path / "g1" / "images" / "a.png", image)
    fx.write_grey(tmp_path / "g1" / "masks" / "a.png", np.where(ids == 1, 7, 3).astype(np.uint8))
    out = tmp_path / "o1"
    argv = [str(tmp_path / "g1"), "--out", str(out), "--detectors", offset_detector]
    assert _eval([*argv, "--water-value", "7"], capsys)[0] == 0
    assert float(_csv(out / "results.csv")[0]["mae_px"]) == pytest.approx(2.0)
    # colour annotation with an anti-aliased (half-blended) row just above the water
    colour = np.zeros_like(image)
    colour[ids == 1] = (100, 100, 255)
    colour[fx.SHORE - 1] = (50, 50, 128)
    fx.write_rgb(tmp_path / "g2" / "b.png", image)
    fx.write_rgb(tmp_path / "g2" / "b-annotation.png", colour)
    base = [str(tmp_path / "g2"), "--mask-suffix=-annotation", "--water-colour", "100,100,255"]
    base += ["--detectors", offset_detector]
    assert _eval([*base, "--out", str(tmp_path / "o2")], capsys)[0] == 0
    assert float(_csv(tmp_path / "o2" / "results.csv")[0]["mae_px"]) == pytest.approx(2.0)
    # a tolerance wide enough takes the blended row as water: the truth moves up one row
    assert (
        _eval([*base, "--out", str(tmp_path / "o3"), "--colour-tolerance", "200"], capsys)[0] == 0
    )
    assert float(_csv(tmp_path / "o3" / "results.csv")[0]["mae_px"]) == pytest.approx(3.0)


def test_decode_mask_codings():
    ids = np.array([[0, 1], [2, 4]], np.uint8)
    m = decode_mask(ids, MASTR)
    assert m.water.tolist() == [[False, True], [False, False]]
    assert m.ignore.tolist() == [[False, False], [False, True]] and m.sky[1, 0]
    lars = decode_mask(np.array([[255, 1]], np.uint8), LARS)
    assert lars.ignore.tolist() == [[True, False]]
    rgb = np.array([[[100, 100, 255], [90, 100, 250], [0, 0, 0]]], np.uint8)
    tol = MaskCoding("generic", water_colour=(100, 100, 255), colour_tolerance=12)
    assert decode_mask(rgb, tol).water.tolist() == [[True, True, False]]


def test_every_bad_input_is_one_line_and_counted(tmp_path, fx, offset_detector, capsys):
    root = fx.mastr_folder(tmp_path / "bad", n=1)  # 0000: the one good pair
    image, ids = fx.scene()
    fx.write_rgb(root / "0001.jpg", image)
    fx.write_grey(root / "0001m.png", ids[:-4])  # size mismatch
    fx.write_rgb(root / "0002.jpg", image)
    fx.write_grey(root / "0002m.png", np.where(ids == 0, 7, ids).astype(np.uint8))  # id 7
    fx.write_rgb(root / "0003.jpg", image)  # no mask
    fx.write_grey(root / "0004m.png", ids)  # no image
    (root / "0005.jpg").write_bytes(b"not a jpeg at all")  # unreadable image
    fx.write_grey(root / "0005m.png", ids)
    fx.write_rgb(root / "0006.jpg", image)
    (root / "0006m.png").write_bytes(b"\x89PNG\r\n\x1a\ntruncated")  # unreadable mask
    out = tmp_path / "out"
    rc, err = _eval([str(root), "--out", str(out), "--detectors", offset_detector], capsys)
    assert rc == 0
    skipped = [line for line in err.splitlines() if "skipped" in line]
    assert len(skipped) == 6, err
    for kind, key in [("size_mismatch", "0001m"), ("unknown_values", "0002m"),
                      ("no_mask", "0003"), ("no_image", "0004m"), ("unreadable", "0005"),
                      ("unreadable", "0006m")]:  # fmt: skip
        assert any(f"({kind})" in line and key in line for line in skipped), (kind, err)
    assert "values 7 are not mastr ids" in err
    (s,) = _csv(out / "summary.csv")
    assert (s["bad_size_mismatch"], s["bad_unknown_values"], s["bad_no_mask"]) == ("1", "1", "1")
    assert (s["bad_no_image"], s["bad_unreadable"], s["n_images"]) == ("1", "2", "1")
    assert [r["image"] for r in _csv(out / "results.csv")] == ["0000"]
    assert len(_csv(out / "bad_inputs.csv")) == 6


def test_image_without_truth_is_skipped_not_zeroed(tmp_path, fx, offset_detector, capsys):
    image, ids = fx.scene()
    root = fx.mastr_folder(tmp_path / "d", n=1)
    fx.write_rgb(root / "0009.jpg", image)
    fx.write_grey(root / "0009m.png", np.zeros_like(ids))  # no water at all
    out = tmp_path / "out"
    assert _eval([str(root), "--out", str(out), "--detectors", offset_detector], capsys)[0] == 0
    rows = {r["image"]: r for r in _csv(out / "results.csv")}
    assert rows["0009"]["status"] == "no_truth" and rows["0009"]["mae_px"] == ""
    (s,) = _csv(out / "summary.csv")
    assert (s["n_images"], s["n_no_truth"]) == ("1", "1")


def test_rerun_resumes_and_redoes_changed_inputs(tmp_path, fx, offset_detector, capsys):
    root = fx.mastr_folder(tmp_path / "r", n=3)
    out = tmp_path / "out"
    argv = [str(root), "--out", str(out), "--detectors", offset_detector, "--no-report"]
    assert _eval(argv, capsys)[0] == 0
    first = (out / "results.csv").read_bytes()
    records = sorted((out / "results").iterdir())
    assert len(records) == 3 and not [p for p in records if p.suffix != ".json"]
    _, err = _eval(argv, capsys)
    assert "0 images run, 3 reused" in err
    assert (out / "results.csv").read_bytes() == first
    # a changed mask redoes that image only
    _, ids = fx.scene(fx.SHORE + 5)
    fx.write_grey(root / "0001m.png", ids)
    _, err = _eval(argv, capsys)
    assert "1 images run, 2 reused" in err
    row = [r for r in _csv(out / "results.csv") if r["image"] == "0001"][0]
    assert float(row["mae_px"]) == pytest.approx(3.0)
    # a record from other detector code is not reused
    rec = json.loads(records[0].read_text())
    rec["detections"][offset_detector]["fingerprint"] = "old-code"
    records[0].write_text(json.dumps(rec))
    _, err = _eval(argv, capsys)
    assert "1 images run, 2 reused" in err


def test_workers_give_the_same_tables(tmp_path, fx, offset_detector, capsys):
    root = fx.mastr_folder(tmp_path / "w", n=3)
    argv = [str(root), "--detectors", "otsu-column", "--no-report"]
    assert _eval([*argv, "--out", str(tmp_path / "a")], capsys)[0] == 0
    assert _eval([*argv, "--out", str(tmp_path / "b"), "--workers", "2"], capsys)[0] == 0

    def strip(rows):
        return [{k: v for k, v in r.items() if k != "time_s"} for r in rows]

    a, b = (strip(_csv(tmp_path / d / "results.csv")) for d in "ab")
    assert a == b and len(a) == 3


@pytest.mark.parametrize(
    ("extra", "needle"),
    [
        (["--layout", "lars"], "no image/mask pairs in the lars layout"),
        (["--detectors", "nope"], "--detectors: unknown nope"),
        (["--workers", "0"], "--workers must be >= 1"),
        (["--water-value", "1"], "go with the generic layout"),
        (["--detector-cmd", "x=echo {image}"], "needs both {image} and {out}"),
        (["--detector-timeout", "0", "--detector-cmd", "x=a {image} {out}"], "must be > 0"),
    ],
)
def test_argument_errors_are_one_line_exit_2(tmp_path, fx, capsys, extra, needle):
    root = fx.mastr_folder(tmp_path / "m", n=1)
    line = _cli_error([str(root), "--out", str(tmp_path / "o"), *extra], capsys)
    assert needle in line


def test_folder_errors_are_one_line_exit_2(tmp_path, fx, capsys):
    assert "is not a folder" in _cli_error([str(tmp_path / "missing")], capsys)
    (tmp_path / "empty").mkdir()
    assert "no image/mask pairs found" in _cli_error([str(tmp_path / "empty")], capsys)
    image, ids = fx.scene()
    fx.write_rgb(tmp_path / "g" / "a.png", image)
    fx.write_grey(tmp_path / "g" / "a_mask.png", ids)
    assert "needs exactly one of --water-value" in _cli_error([str(tmp_path / "g")], capsys)
    bad = [str(tmp_path / "g"), "--water-colour", "1,2"]
    assert "R,G,B with values 0..255" in _cli_error(bad, capsys)
    fx.mastr_folder(tmp_path / "g", n=1)  # now both the MaSTr and the _mask pairing fit
    assert "fits several layouts" in _cli_error([str(tmp_path / "g")], capsys)
