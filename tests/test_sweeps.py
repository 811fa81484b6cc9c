"""waterline-sweep: grids, resume after a kill, executor equivalence, lock, report."""

from __future__ import annotations

import csv
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from sweeps.config import SweepConfig, config_from_mapping, load_toml
from sweeps.dataset import DatasetLock
from sweeps.grid import GridError
from sweeps.suites import SUITES
from sweeps.sweep_cli import main, report_main
from tests.conftest import TINY_RUN_ARGS

ROOT = Path(__file__).resolve().parents[1]
TINY = TINY_RUN_ARGS
GRID = [
    "--scene",
    "calibration,lake",
    "--sun-elev",
    "10,40",
    "--sun-azim",
    "30",
    "--detectors",
    "wei2018,line-global,otsu-column",
]
TIMING = {"detect_s", "render_s", "truth_s"}


def table(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as fh:
        return [{k: v for k, v in r.items() if k not in TIMING} for r in csv.DictReader(fh)]


def test_config_axes_and_product():
    cfg = config_from_mapping(
        {
            "scenes": ["lake"],
            "seeds": "0..1",
            "sun_elev": "5..15",
            "sun_azim": [0, 180],
            "water": "calm,wavy",
        }
    )
    specs = cfg.specs()
    assert len(specs) == 1 * 2 * 2 * 3 * 2
    assert {s.water.wave_amplitude_m for s in specs} == {0.0, 0.12}
    assert cfg.water_of(specs[-1]) == "wavy"
    with pytest.raises(GridError, match="grid.scene: unknown key"):
        config_from_mapping({"scene": ["lake"]})
    with pytest.raises(GridError, match="water: unknown state 'stormy'"):
        SweepConfig(water=("stormy",)).specs()


def test_toml_config(tmp_path):
    path = tmp_path / "grid.toml"
    path.write_text(
        'name = "mine"\n[grid]\nscenes = ["calibration"]\nsun_elev = "10..20"\n'
        '[spec]\n"camera.height_m" = 2.0\n'
    )
    cfg = load_toml(path)
    assert cfg.name == "mine" and cfg.sun_elev == (10.0, 15.0, 20.0)
    assert all(s.camera.height_m == 2.0 for s in cfg.specs())
    path.write_text("[grid\n")
    with pytest.raises(GridError, match="not valid TOML"):
        load_toml(path)


def test_suites_match_their_definitions():
    el = SUITES["elevation"].specs()
    assert len(el) == 36 and {s.sun.elevation_deg for s in el} == set(range(5, 61, 5))
    assert {s.sun.azimuth_deg for s in el} == {0.0, 90.0, 180.0}
    sunset = SUITES["sunset"].specs()
    assert min(s.sun.elevation_deg for s in sunset) == 0.5
    assert max(s.sun.elevation_deg for s in sunset) == 8.0
    assert {s.sky.turbidity for s in sunset} == {3.0, 6.0, 10.0}
    back = SUITES["backlight"].specs()
    assert all(abs(s.sun.azimuth_deg) <= 35 and 3 <= s.sun.elevation_deg <= 30 for s in back)
    assert all(s.water.wave_amplitude_m > 0 for s in back)
    tables = SUITES["paper-tables"].detectors
    assert tables[:3] == ("wei2018", "wei2018-gray", "wei2018-hsv")
    assert tables[3:] == tuple(f"{d}-strict" for d in tables[:3])


def test_sweep_writes_tables_and_report_and_resumes(tmp_path, capsys):
    out = tmp_path / "sw"
    assert main([*GRID, *TINY, "--out", str(out)]) == 0
    rows = table(out / "results.csv")
    assert len(rows) == 4 * 3
    assert rows == sorted(rows, key=lambda r: (r["sample_id"], r["detector"]))
    assert {r["detector"] for r in rows} == {"wei2018", "line-global", "otsu-column"}
    summary = table(out / "summary.csv")
    assert {r["group_by"] for r in summary} >= {"all", "sun_elevation_deg", "preset"}
    assert sum(int(r["count"]) for r in summary if r["group_by"] == "all") == 12
    html = (out / "report.html").read_text()
    assert "<img" in html and "wei2018" in html and "http" not in html.split("<body>")[1][:2000]
    capsys.readouterr()
    assert main([*GRID, *TINY, "--out", str(out)]) == 0
    assert "4 reused" in capsys.readouterr().err
    assert table(out / "results.csv") == rows
    # Adding a detector reuses the renders and only runs detection.
    assert (
        main([*GRID[:-1], "wei2018,line-global,otsu-column,curve", *TINY, "--out", str(out)]) == 0
    )
    err = capsys.readouterr().err
    assert "0 to render, 4 to detect" in err and len(table(out / "results.csv")) == 16
    (out / "report.html").unlink()
    assert report_main([str(out)]) == 0 and (out / "report.html").exists()


def test_executors_give_identical_tables(tmp_path):
    outs = {}
    for name, extra in (
        ("w1", ["--workers", "1"]),
        ("w2", ["--workers", "2"]),
        ("dask", ["--dask-local", "2"]),
    ):
        out = tmp_path / name
        assert main([*GRID, *TINY, "--out", str(out), *extra, "--no-report"]) == 0
        outs[name] = table(out / "results.csv")
    assert len(outs["w1"]) == 12
    assert outs["w1"] == outs["w2"] == outs["dask"]


def test_killed_sweep_resumes_without_duplicates(tmp_path):
    out = tmp_path / "sw"
    cmd = [
        sys.executable,
        "-m",
        "sweeps.sweep_cli",
        *GRID,
        "--sun-elev",
        "10,20,30,40",
        *TINY,
        "--out",
        str(out),
        "--no-report",
    ]
    proc = subprocess.Popen(
        cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True
    )
    deadline = time.time() + 120
    while time.time() < deadline:
        done = list((out / "results").glob("*.json")) if (out / "results").exists() else []
        if len(done) >= 2:
            break
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert not (out / "results.csv").exists() or len(table(out / "results.csv")) < 24
    assert subprocess.run(cmd, cwd=ROOT, capture_output=True, timeout=300).returncode == 0
    rows = table(out / "results.csv")
    keys = [(r["sample_id"], r["detector"]) for r in rows]
    assert len(keys) == 24 and len(set(keys)) == 24
    clean = tmp_path / "clean"
    assert (
        main([*GRID, "--sun-elev", "10,20,30,40", *TINY, "--out", str(clean), "--no-report"]) == 0
    )
    assert rows == table(clean / "results.csv")


def test_second_sweep_into_the_same_folder_is_refused(tmp_path, capsys):
    out = tmp_path / "sw"
    with DatasetLock(out):
        with pytest.raises(SystemExit) as exc:
            main([*GRID, *TINY, "--out", str(out)])
    assert exc.value.code == 2
    assert "being written by another process" in capsys.readouterr().err


@pytest.mark.parametrize(
    "args, match",
    [
        (["--suite", "moon"], "unknown suite 'moon'"),
        (["--detectors", "magic"], "detectors: unknown magic"),
        (["--sun-elev", "100"], "sun.elevation_deg: 100.0 is outside"),
        (["--workers", "0"], "--workers: 0 is outside [1,"),
        (["--water", "stormy"], "unknown state 'stormy'"),
        (["--config", "/nope.toml"], "cannot read /nope.toml"),
        (["--scheduler", "tcp://x:1", "--dask-local", "2"], "exclude each other"),
        (["--detector-param", "wei2018.eps1"], "expected METHOD.PARAM=VALUES"),
        (["--detector-param", "wei2018.nope=1"], "unknown parameter(s) for method 'wei2018'"),
        (["--detector-param", "wei2018.eps1=5"], "need 0 <= eps1 < eps2"),
        (["--detector-param", "magic.eps1=1"], "unknown method 'magic'"),
    ],
)
def test_bad_arguments_exit_2_with_one_line(tmp_path, capsys, args, match):
    with pytest.raises(SystemExit) as exc:
        main([*args, "--out", str(tmp_path / "x"), "--quiet"])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and match in err


def test_cloud_and_haze_axes_reach_the_specs_ids_and_rows(tmp_path):
    from sweeps.config import config_from_mapping, load_toml
    from sweeps.dataset import sample_id
    from sweeps.suites import get_suite

    cfg = config_from_mapping({"cloud_cover": "0,0.5,1", "visibility_km": [0, 2], "sun_elev": 30})
    specs = cfg.specs()
    assert cfg.count() == len(specs) == 6
    assert sorted({(s.sky.cloud_cover, s.sky.visibility_km) for s in specs}) == [
        (0.0, 0.0), (0.0, 2.0), (0.5, 0.0), (0.5, 2.0), (1.0, 0.0), (1.0, 2.0)
    ]  # fmt: skip
    ids = [sample_id(s) for s in specs]
    assert "_cc" not in ids[0] and "_vis" not in ids[0]  # clear-sky ids as before
    assert any("_cc0.5_vis2km_" in i for i in ids)
    toml = tmp_path / "g.toml"
    toml.write_text('[grid]\ncloud_cover = "0..1:0.5"\nsun_elev = 20\n')
    assert load_toml(toml).cloud_cover == (0.0, 0.5, 1.0)
    assert set(get_suite("overcast").cloud_cover) == {0.0, 0.5, 1.0}
    assert get_suite("haze").count() == 32
