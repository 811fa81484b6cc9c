"""detect-waterline: outputs, overlays, and one-line errors with exit status 2."""

import json
import subprocess
import sys

import cv2
import numpy as np
import pytest

from detector.cli import main
from detector.synthetic import make_scene


def write_rgb(path, rgb):
    assert cv2.imwrite(str(path), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
    return str(path)


@pytest.fixture(scope="module")
def scene():
    return make_scene(96, 200, slope=0.05, noise_sigma=4, seed=1)


@pytest.fixture
def frame(tmp_path, scene):
    return write_rgb(tmp_path / "frame.png", scene.image)


def run_cli(capsys, *argv):
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


def test_json_for_one_image(tmp_path, capsys, frame, scene):
    out_json = tmp_path / "out.json"
    rc, out, err = run_cli(capsys, frame, "--method", "line-global", "--json", str(out_json))
    assert rc == 0 and err == "" and "line-global ok" in out
    rec = json.loads(out_json.read_text())
    assert rec["image"] == frame and (rec["width"], rec["height"]) == (200, 96)
    assert rec["method"] == "line-global" and rec["status"] == "ok" and rec["reason"] == ""
    assert len(rec["y"]) == 200 and rec["elapsed_s"] > 0
    assert np.mean(np.abs(np.array(rec["y"]) - scene.waterline)) < 0.5
    assert {"a", "b"} <= set(rec["model"]) and rec["params"]["coarse_rows"] == 36
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []  # no temp left


def test_json_list_for_several_images_nulls_and_stdout(tmp_path, capsys, frame):
    flat = write_rgb(tmp_path / "flat.png", np.full((32, 32, 3), 90, np.uint8))
    rc, out, _ = run_cli(capsys, frame, flat, "--json", "-")
    assert rc == 0
    recs = json.loads(out)
    assert [r["image"] for r in recs] == [frame, flat]
    assert recs[0]["status"] == "ok"
    assert recs[1]["status"] == "no_waterline" and recs[1]["reason"]
    assert recs[1]["y"] == [None] * 32


def test_overlay_png(tmp_path, capsys, frame, scene):
    rc, _, _ = run_cli(capsys, frame, frame, "--method", "curve", "--overlay", str(tmp_path / "ov"))
    assert rc == 0
    names = sorted(p.name for p in (tmp_path / "ov").iterdir())
    assert names == ["frame-1.curve.png", "frame.curve.png"]
    ov = cv2.cvtColor(cv2.imread(str(tmp_path / "ov" / "frame.curve.png")), cv2.COLOR_BGR2RGB)
    assert ov.shape == scene.image.shape
    # the red line lands on the waterline: column 100, row of the truth
    r = int(scene.waterline[100])
    column = ov[r - 1 : r + 2, 100].astype(int)
    assert np.any((column[:, 0] > 150) & (column[:, 1] < 120))


def test_params_from_the_command_line(capsys, frame):
    rc, out, _ = run_cli(capsys, frame, "--param", "eps1=3.0", "--param", "eps2=3.5", "--json", "-")
    rec = json.loads(out)
    assert rc == 0 and rec["params"]["eps1"] == 3.0 and rec["status"] == "no_waterline"
    rc, out, _ = run_cli(capsys, frame, "--param", "L0=[0, 60]", "--json", "-")
    assert json.loads(out)["model"]["b0"] == 60


def test_missing_file_exits_2_and_writes_nothing(tmp_path, capsys, frame):
    out_json = tmp_path / "x.json"
    rc, _, err = run_cli(capsys, frame, str(tmp_path / "missing.png"), "--json", str(out_json))
    assert rc == 2 and err.count("\n") == 1 and err.startswith("detect-waterline: error: ")
    assert "no such file" in err and not out_json.exists()


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--method", "nope"], "unknown method 'nope'"),
        (["--param", "bogus=1"], "unknown parameter"),
        # "False" is not JSON, so it arrives as a (truthy) string and must be refused
        (["--method", "water-edge", "--param", "own_axis_cap=False"], "must be a bool"),
        (["--param", "novalue"], "KEY=VALUE"),
        (["--bogus-flag"], "unrecognized arguments"),
    ],
)
def test_usage_errors_exit_2(capsys, frame, argv, message):
    rc, _, err = run_cli(capsys, frame, *argv)
    assert rc == 2 and err.count("\n") == 1 and message in err
    assert err.startswith("detect-waterline: error: ")


def test_grey_and_rgba_files_are_read_as_waterline_eval_reads_them(tmp_path, capsys, scene):
    # grey repeated into three channels, alpha dropped: the same rows as the RGB image
    grey = cv2.cvtColor(scene.image, cv2.COLOR_RGB2GRAY)
    grey_path = tmp_path / "grey.png"
    assert cv2.imwrite(str(grey_path), grey)
    grey_rgb = write_rgb(tmp_path / "grey_rgb.png", np.repeat(grey[..., None], 3, axis=2))
    rgba_path = tmp_path / "rgba.png"
    assert cv2.imwrite(str(rgba_path), cv2.cvtColor(scene.image, cv2.COLOR_RGB2BGRA))
    rgb_path = write_rgb(tmp_path / "rgb.png", scene.image)
    rows = {}
    for path in (grey_path, grey_rgb, rgba_path, rgb_path):
        rc, out, err = run_cli(capsys, str(path), "--method", "line-global", "--json", "-")
        assert rc == 0 and err == ""
        rows[path] = json.loads(out)["y"]
    assert rows[grey_path] == rows[grey_rgb] and rows[rgba_path] == rows[rgb_path]


def test_bad_files_exit_2(tmp_path, capsys, frame):
    junk = tmp_path / "junk.png"
    junk.write_text("not a png")
    deep = tmp_path / "deep.png"
    cv2.imwrite(str(deep), np.zeros((32, 32, 3), np.uint16))
    for path, message in [
        (junk, "not an image"),
        (deep, "expected 8-bit"),
    ]:
        rc, out, err = run_cli(capsys, frame, str(path))  # a good image first: nothing runs
        assert rc == 2 and message in err and err.count("\n") == 1 and out == ""


def test_list_methods_and_help(capsys):
    rc, out, _ = run_cli(capsys, "--list-methods")
    assert rc == 0 and [line.split()[0] for line in out.splitlines()][:2] == [
        "wei2018",
        "wei2018-gray",
    ]
    assert len(out.splitlines()) == 16  # 15 image methods + learned-synth
    with pytest.raises(SystemExit) as exc:
        main(["--help"])
    assert exc.value.code == 0 and "examples:" in capsys.readouterr().out
    rc, _, err = run_cli(capsys)
    assert rc == 2 and "no IMAGE" in err


def test_module_entry_point_exit_status(tmp_path):
    res = subprocess.run(
        [sys.executable, "-m", "detector.cli", str(tmp_path / "none.png")],
        capture_output=True,
        text=True,
        check=False,
    )
    assert res.returncode == 2 and res.stdout == ""
    assert res.stderr.startswith("detect-waterline: error: ") and "Traceback" not in res.stderr


def test_start_up_imports_no_scipy():
    """``detect-waterline`` starts without scipy (0.9 s of its 1.1-1.6 s start-up before).

    scipy is imported on the first detection that needs it; the time itself is
    measured by benchmarks/bench_startup.py, not here.
    """
    import subprocess
    import sys

    code = "import sys, detector.cli; print(any(m.startswith('scipy') for m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


@pytest.mark.parametrize(
    ("method", "absent"),
    [("line-robust", ("scipy", "numpy.ma")), ("water-edge", ("scipy",))],
)
def test_a_detection_by_the_line_and_the_best_curve_method_imports_no_scipy(method, absent):
    """Neither the line method nor ``water-edge`` needs scipy for a detection.

    Importing ``scipy.ndimage`` costs ~0.3 s, more than the whole start-up budget of a
    ``detect-waterline`` call (issue 12), and ``numpy.ma`` (imported by ``np.unique``'s
    first call) ~20 ms. ``water-edge``'s medians import ``numpy.ma`` anyway.
    """
    import subprocess
    import sys

    code = (
        "import sys, numpy as np, detector\n"
        "rng = np.random.default_rng(0)\n"
        "img = np.full((72, 176, 3), 120, np.uint8); img[40:] = (40, 70, 90)\n"
        "img = (img + rng.integers(0, 12, img.shape)).astype(np.uint8)\n"
        f"wl = detector.detect(img, {method!r})\n"
        f"print(wl.status, [p for p in {absent!r} if any(m == p or m.startswith(p + '.') "
        "for m in sys.modules)])"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split(maxsplit=1) == ["ok", "[]\n"]
