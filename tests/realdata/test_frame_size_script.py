"""scripts/frame_size.py: the truth resampled to another width, and the command's table."""

from __future__ import annotations

import numpy as np
import pytest

from tests.conftest import load_script


def test_resized_truth_samples_the_new_column_centres():
    fs = load_script("frame_size")
    truth = 0.5 * (np.arange(100) + 0.5) + 10.0  # a straight line in x = j + 0.5
    half = fs.resized_truth(truth, 50, row_scale=0.5)
    x = (np.arange(50) + 0.5) * 2.0  # the new centres in source pixels
    np.testing.assert_allclose(half[1:-1], 0.5 * (0.5 * x[1:-1] + 10.0))
    holed = truth.copy()
    holed[40:60] = np.nan
    out = fs.resized_truth(holed, 50, row_scale=0.5)
    assert np.isnan(out[20:30]).all() and np.isfinite(out[:19]).all()
    assert np.isnan(fs.resized_truth(np.full(10, np.nan), 5, 1.0)).all()


def test_the_command_prints_one_row_per_width(tmp_path, fx, capsys):
    fs = load_script("frame_size")
    folder = fx.mastr_folder(tmp_path / "set", n=2)
    assert fs.main([str(folder), "--widths", "28,56,112", "--detector", "line-robust"]) == 0
    rows = [
        r for r in capsys.readouterr().out.splitlines() if r.startswith("| ") and r[2].isdigit()
    ]
    assert [r.split("|")[1].strip() for r in rows] == ["28", "56", "112"]
    assert all(r.split("|")[2].strip() == "2" for r in rows)


@pytest.mark.parametrize(
    "args, message",
    [
        (["--widths", "a,b"], "--widths must be integers"),
        (["--widths", "8"], "widths must be >= 16"),
        (["--detector", "nope"], "unknown detector"),
    ],
)
def test_bad_arguments_exit_2_with_one_line(tmp_path, fx, capsys, args, message):
    fs = load_script("frame_size")
    folder = fx.mastr_folder(tmp_path / "set", n=1)
    with pytest.raises(SystemExit) as exc:
        fs.main([str(folder), *args])
    assert exc.value.code == 2 and message in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        fs.main([str(tmp_path / "missing")])
    assert exc.value.code == 2
