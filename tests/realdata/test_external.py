"""Bring your own detector: external commands and ``shoreline.detectors`` entry points."""

from __future__ import annotations

import csv
import pickle
import sys
import textwrap

import cv2
import numpy as np
import pytest

from realdata import eval_cli
from realdata.external import CommandDetector, CommandError, parse_detector_cmds, read_output

SCRIPT = textwrap.dedent(
    """
    import json, sys, time
    import cv2, numpy as np
    mode, image, out = sys.argv[1], sys.argv[2], sys.argv[3]
    img = cv2.imread(image)
    h, w = img.shape[:2]
    # water = the dark rows (the fixtures draw water darker than sky and bank)
    water = (img.sum(axis=2) < 200).astype(np.uint8) * 255
    if mode == "mask":
        cv2.imwrite(out + ".png", water)
    elif mode == "json":
        json.dump({"method": "ext", "status": "ok", "y": [24.0] * (w - 1) + [None]},
                  open(out, "w"))
    elif mode == "crash":
        raise SystemExit("model weights missing")
    elif mode == "hang":
        time.sleep(30)
    elif mode == "garbage":
        open(out, "w").write("<html>oops</html>")
    elif mode == "short":
        json.dump({"y": [1.0, 2.0]}, open(out + ".json", "w"))
    elif mode == "silent":
        pass
    """
)


def _cmd(tmp_path, mode: str) -> str:
    script = tmp_path / "mydet.py"
    script.write_text(SCRIPT)
    return f"{sys.executable} {script} {mode} {{image}} {{out}}"


def _rows(path):
    with open(path, newline="") as fh:
        return {(r["image"], r["detector"]): r for r in csv.DictReader(fh)}


def test_mask_and_json_commands_are_scored_like_built_ins(tmp_path, fx, capsys):
    root = fx.mastr_folder(tmp_path / "m", n=2)
    out = tmp_path / "out"
    argv = [str(root), "--out", str(out), "--detectors", "otsu-column", "--quiet"]
    argv += ["--detector-cmd", f"net={_cmd(tmp_path, 'mask')}"]
    argv += ["--detector-cmd", f"liner={_cmd(tmp_path, 'json')}"]
    assert eval_cli.main(argv) == 0
    rows = _rows(out / "results.csv")
    # the mask goes through the truth rule: the same line as the annotation's
    assert float(rows[("0000", "net")]["mae_px"]) == 0.0
    assert float(rows[("0001", "net")]["mae_px"]) == 0.0
    # the JSON rows (24, last column null): 2 px below the truth of image 0000
    r = rows[("0000", "liner")]
    assert float(r["mae_px"]) == pytest.approx(2.0) and float(r["bias_px"]) == pytest.approx(2.0)
    assert float(r["coverage"]) == pytest.approx((fx.W - 1) / fx.W, abs=1e-4)  # CSV: 4 decimals
    assert rows[("0000", "otsu-column")]["status"] in ("ok", "no_waterline")
    # a changed script is other code: its results are redone, the others reused
    (tmp_path / "mydet.py").write_text(SCRIPT + "\n# v2\n")
    capsys.readouterr()
    assert eval_cli.main(argv) == 0
    assert "2 images run, 0 reused" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("mode", "reason"),
    [
        ("crash", "exited with status 1: model weights missing"),
        ("hang", "ran past its 1 s timeout"),
        ("garbage", "neither a PNG mask nor JSON"),
        ("short", "rows of shape (2,)"),
        ("silent", "wrote no output file"),
    ],
)
def test_failing_command_fails_its_sample_and_the_run_goes_on(tmp_path, fx, mode, reason):
    root = fx.mastr_folder(tmp_path / "m", n=2)
    out = tmp_path / "out"
    argv = [str(root), "--out", str(out), "--detectors", "otsu-column", "--quiet", "--no-report"]
    argv += ["--detector-cmd", f"bad={_cmd(tmp_path, mode)}", "--detector-timeout", "1"]
    assert eval_cli.main(argv) == 0
    rows = _rows(out / "results.csv")
    for key in ("0000", "0001"):
        bad = rows[(key, "bad")]
        assert bad["status"] == "error" and bad["found"] == "False"
        assert reason in bad["reason"] and "\n" not in bad["reason"]
        assert rows[(key, "otsu-column")]["status"] != "error"
    with open(out / "summary.csv", newline="") as fh:
        summary = {r["detector"]: r for r in csv.DictReader(fh)}
    assert summary["bad"]["n_errors"] == "2" and summary["bad"]["n_failed"] == "2"


def test_command_mask_of_wrong_size_and_template_parsing(tmp_path):
    det = CommandDetector("x", "true {image} {out}")
    png = cv2.imencode(".png", np.zeros((5, 6), np.uint8))[1].tobytes()
    with pytest.raises(CommandError, match="output mask is 6x5; the image is 8x4"):
        read_output(png, 8, 4)
    assert det.argv("/a b/c.png", "/t/r") == ["true", "/a b/c.png", "/t/r"]
    with pytest.raises(ValueError, match="already a detector"):
        parse_detector_cmds(["wei2018=a {image} {out}"], 60, ["wei2018"])
    with pytest.raises(ValueError, match="expects NAME="):
        parse_detector_cmds(["no-equals-sign"], 60, [])


def _dist(tmp_path, body: str, entry: str, name: str = "mydet"):
    """A minimal installed distribution (dist-info + module) on sys.path."""
    (tmp_path / f"{name}_mod.py").write_text(textwrap.dedent(body))
    info = tmp_path / f"{name}-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(f"[shoreline.detectors]\n{entry}\n")


CALLABLE = """
import numpy as np

def detect(image):
    h, w = image.shape[:2]
    return {"y": np.full(w, 25.0), "status": "ok"}
"""
REGISTERING = """
from dataclasses import dataclass
import numpy as np
from detector.base import found, register

@dataclass(frozen=True)
class P:
    row: float = 21.0

@register("ep-registered", P, "registers itself")
def body(image, params):
    return found(np.full(image.shape[1], params.row), {}, {})
"""


def test_entry_point_callable_is_found_lazily_and_scored(
    tmp_path, fx, monkeypatch, restore_registry, capsys
):
    from detector import available_methods, detect

    (tmp_path / "site").mkdir()
    _dist(tmp_path / "site", CALLABLE, "ep-line = mydet_mod:detect")
    monkeypatch.syspath_prepend(str(tmp_path / "site"))
    image, _ = fx.scene()
    wl = detect(image, method="ep-line")  # loaded on first lookup
    assert wl.ok and np.all(wl.y == 25.0) and wl.method == "ep-line"
    assert "ep-line" in available_methods()
    root = fx.mastr_folder(tmp_path / "m", n=1)
    out = tmp_path / "out"
    argv = [str(root), "--out", str(out), "--detectors", "ep-line", "--quiet", "--no-report"]
    assert eval_cli.main(argv) == 0
    assert float(_rows(out / "results.csv")[("0000", "ep-line")]["mae_px"]) == 3.0


def test_entry_point_module_registering_itself(tmp_path, fx, monkeypatch, restore_registry):
    from detector import detect, get_detector

    (tmp_path / "site").mkdir()
    _dist(tmp_path / "site", REGISTERING, "ep-registered = regdet_mod", name="regdet")
    monkeypatch.syspath_prepend(str(tmp_path / "site"))
    image, _ = fx.scene()
    assert np.all(detect(image, method="ep-registered", row=19.5).y == 19.5)
    assert get_detector("ep-registered").summary == "registers itself"


def test_broken_entry_point_warns_and_built_ins_still_work(
    tmp_path, fx, monkeypatch, restore_registry
):
    from detector import available_methods

    (tmp_path / "site").mkdir()
    _dist(tmp_path / "site", "raise ImportError('no torch here')\n", "ep-broken = brk_mod:detect",
          name="brk")  # fmt: skip
    monkeypatch.syspath_prepend(str(tmp_path / "site"))
    with pytest.warns(UserWarning, match="ep-broken.*no torch here"):
        names = available_methods()
    assert "wei2018" in names and "ep-broken" not in names
    with pytest.raises(ValueError, match="unknown method 'ep-broken'"):
        from detector import get_detector

        with pytest.warns(UserWarning):
            get_detector("ep-broken")


def test_sweep_carries_commands_to_workers(tmp_path, fx):
    from sweeps.tasks import SampleTask, detect_and_score

    cmd = parse_detector_cmds([f"net={_cmd(tmp_path, 'mask')}"], 5, [])[0]
    task = SampleTask("{}", str(tmp_path), ("net",), False, commands=(cmd,))
    assert pickle.loads(pickle.dumps(task)).commands == (cmd,)  # travels to a worker process
    image, _ = fx.scene()
    path = tmp_path / "image.png"
    fx.write_rgb(path, image)
    truth = np.full(fx.W, float(fx.SHORE))
    res = detect_and_score(image, truth, "net", task.commands, str(path))
    assert res["status"] == "ok" and res["score"]["mae_px"] == 0.0
    crash = parse_detector_cmds([f"c={_cmd(tmp_path, 'crash')}"], 5, [])[0]
    res = detect_and_score(image, truth, "c", (crash,), str(path))
    assert res["status"] == "error" and "model weights missing" in res["reason"]


def test_sweep_cli_takes_detector_cmd(tmp_path, capsys):
    from sweeps import sweep_cli

    argv = ["--scene", "lake", "--sun-elev", "30", "--detectors", "wei2018", "--dry-run"]
    assert sweep_cli.main([*argv, "--detector-cmd", "net=mynet {image} {out}"]) == 0
    assert "1 samples x 2 detectors" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        sweep_cli.main([*argv, "--detector-cmd", "net=mynet {image}"])
    assert exc.value.code == 2
    assert capsys.readouterr().err.count("\n") == 1
