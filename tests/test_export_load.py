"""export-dataset (MaSTr1325, LaRS) and sweeps.load_sample on a tiny rendered sample."""

import doctest
import json
import os
import shutil
from pathlib import Path

import cv2
import numpy as np
import pytest

import sweeps.load
from realdata.export import main as export_main
from realdata.frames import read_mastr_frame
from realdata.layouts import find_pairs
from sweeps import SampleError, load_sample
from sweeps.dataset import read_manifest
from sweeps.render_cli import main as render_main
from tests.conftest import TINY_RUN_ARGS

TINY = TINY_RUN_ARGS


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    """Two tiny park samples (the park has boats: LaRS thing segments)."""
    out = tmp_path_factory.mktemp("ds") / "park"
    assert render_main(["--scene", "park", "--sun-elev", "20,40", "--out", str(out), *TINY]) == 0
    return out


def truth_of(folder):
    data = json.loads((folder / "waterline.json").read_text())
    return np.array([np.nan if v is None else v for v in data["y"]], float)


def export(*args):
    return export_main([str(a) for a in args] + ["--quiet"])


def test_mastr_export_round_trips_the_truth_within_a_pixel(dataset, tmp_path):
    out = tmp_path / "mastr"
    assert export(dataset, "--format", "mastr", out) == 0
    names = json.loads((out / "export.json").read_text())["samples"]
    layout, found = find_pairs(out)  # the export is read back as waterline-eval reads it
    assert layout == "mastr"
    pairs = [(Path(p.image), Path(p.mask)) for p in found]
    assert [p.name for p, _ in pairs] == ["0000.png", "0001.png"]
    for image_path, mask_path in pairs:
        source = dataset / names[image_path.stem]
        assert np.unique(cv2.imread(str(mask_path), -1)).tolist() <= [0, 1, 2]
        frame = read_mastr_frame(image_path, mask_path)
        exact = truth_of(source)
        np.testing.assert_array_equal(np.isnan(frame.truth), np.isnan(exact))
        d = np.abs(frame.truth - exact)[np.isfinite(exact)]
        # Labels are sampled at pixel centres, so on a clean column the mask boundary is
        # the exact row rounded to the nearest pixel edge: |d| <= 0.5. An object thinner
        # than a pixel that the bisection sees but no pixel centre hits can move a column
        # by up to one more row; 1 px bounds both.
        assert d.max() <= 1.0 and np.mean(d <= 0.5 + 1e-9) >= 0.95
        np.testing.assert_array_equal(frame.image, load_sample(source).image)  # PNG: lossless


def test_lars_export_has_what_the_lars_evaluator_reads(dataset, tmp_path):
    out = tmp_path / "lars"
    assert export(dataset, "--format", "lars", out) == 0
    names = (out / "image_list.txt").read_text().split()
    assert names == ["0000", "0001"]
    ann = json.loads((out / "panoptic_annotations.json").read_text())
    by_name = {os.path.splitext(a["file_name"])[0]: a for a in ann["annotations"]}
    cats = {c["id"] for c in ann["categories"]}
    sources = json.loads((out / "export.json").read_text())["samples"]
    boats = 0
    for name in names:
        assert (out / "images" / f"{name}.png").exists()
        sem = cv2.imread(str(out / "semantic_masks" / f"{name}.png"), -1)
        mastr = load_sample(dataset / sources[name]).labels_mastr
        np.testing.assert_array_equal(sem, mastr)
        pan = cv2.imread(str(out / "panoptic_masks" / f"{name}.png"))[..., ::-1].astype(int)
        ids = pan[..., 0] + 256 * pan[..., 1] + 65536 * pan[..., 2]  # panopticapi rgb2id
        segments = {s["id"]: s for s in by_name[name]["segments_info"]}
        assert set(np.unique(ids)) == set(segments)
        for sid, s in segments.items():
            assert s["area"] == int((ids == sid).sum()) and s["category_id"] in cats
        # The evaluator takes static obstacles from the R channel and water from sem ids.
        assert ((pan[..., 0] == 1) == ((sem == 0) & (pan[..., 0] != 11))).all()
        assert ((pan[..., 0] == 3) == (sem == 1)).all() and ((pan[..., 0] == 5) == (sem == 2)).all()
        boats += sum(s["category_id"] == 11 for s in segments.values())
    assert boats >= 1  # the park's boats are things


def test_export_refuses_a_non_empty_out_and_replaces_it_only_when_asked(dataset, tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    with pytest.raises(SystemExit) as exc:
        export(dataset, "--format", "mastr", out)
    err = capsys.readouterr().err
    assert exc.value.code == 2 and "not empty; pass --overwrite" in err
    assert len(err.strip().splitlines()) == 1 and (out / "keep.txt").exists()
    assert export(dataset, "--format", "mastr", out, "--overwrite") == 0
    assert not (out / "keep.txt").exists() and (out / "0000m.png").exists()
    assert sorted(os.listdir(tmp_path)) == ["out"]  # no temp or old folder left behind


def test_a_damaged_source_fails_in_one_line_and_leaves_out_untouched(dataset, tmp_path, capsys):
    src = tmp_path / "src"
    shutil.copytree(dataset, src)
    first = src / read_manifest(src)[1]["id"]
    (first / "labels_mastr.png").unlink()
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    with pytest.raises(SystemExit) as exc:
        export(src, "--format", "lars", out, "--overwrite")
    err = capsys.readouterr().err
    assert exc.value.code == 2 and "labels_mastr.png is missing" in err
    assert os.listdir(out) == ["keep.txt"] and sorted(os.listdir(tmp_path)) == ["out", "src"]
    with pytest.raises(SystemExit):
        export(tmp_path / "nope", "--format", "mastr", tmp_path / "o2")
    with pytest.raises(SystemExit):
        export(src, "--format", "mastr", src / "inside")
    assert "overlap" in capsys.readouterr().err


def test_load_sample_returns_the_sample_and_its_truth(dataset):
    entry = read_manifest(dataset)[0]
    s = load_sample(dataset / entry["id"])
    assert s.image.shape == (36, 88, 3) and s.image.dtype == np.uint8
    assert s.truth_rows.shape == (88,) and len(s.kind) == 88
    np.testing.assert_array_equal(s.truth_rows, truth_of(dataset / entry["id"]))
    assert s.labels.shape == s.labels_mastr.shape == s.shadow.shape == (36, 88)
    assert set(np.unique(s.shadow)) <= set(s.shadow_classes.values())
    assert s.camera["K"].shape == (3, 3) and s.camera["world_to_camera"].shape == (4, 4)
    assert s.spec.content_hash() == entry["spec_hash"] and s.spec.content.preset == "park"
    with pytest.raises(ValueError):
        s.image[0, 0, 0] = 1  # read-only
    with pytest.raises(AttributeError):
        s.image = None  # frozen


def test_load_sample_names_the_missing_or_damaged_file(dataset, tmp_path):
    folder = tmp_path / "s"
    shutil.copytree(dataset / read_manifest(dataset)[0]["id"], folder)
    with pytest.raises(SampleError, match="no such folder"):
        load_sample(tmp_path / "nope")
    (folder / "waterline.json").write_text("{not json")
    with pytest.raises(SampleError, match="waterline.json is damaged"):
        load_sample(folder)
    (folder / "image.png").unlink()
    with pytest.raises(SampleError, match="image.png is missing"):
        load_sample(folder)


def test_load_sample_docstring_example_runs(monkeypatch):
    monkeypatch.setenv("SHORELINE_VARIANT", "scalar_rgb")
    finder = doctest.DocTestFinder()
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    for test in finder.find(sweeps.load.load_sample, "load_sample", globs={}):
        runner.run(test)
    result = runner.summarize(verbose=False)
    assert result.attempted >= 6 and result.failed == 0
