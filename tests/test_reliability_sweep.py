"""Sweeps under kills and damage (issue 13): dead workers, orphaned workers, SIGINT, repair.

Real processes and real signals, bounded by timeouts, on 88x36 px renders.
"""

from __future__ import annotations

import csv
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from sweeps.dataset import read_manifest
from sweeps.io import read_png
from sweeps.render_cli import main as render_main
from sweeps.sweep_cli import main as sweep_main
from tests.conftest import TINY_RUN_ARGS

ROOT = Path(__file__).resolve().parents[1]
TINY = TINY_RUN_ARGS
GRID = ["--scene", "calibration", "--detectors", "line-global", "--no-report"]


def sweep_cmd(out: Path, elevations: str, *extra: str) -> list[str]:
    return [
        sys.executable,
        "-m",
        "sweeps.sweep_cli",
        *GRID,
        "--sun-elev",
        elevations,
        *TINY,
        "--out",
        str(out),
        *extra,
    ]


def start(cmd: list[str], output: int = subprocess.PIPE) -> subprocess.Popen:
    return subprocess.Popen(
        cmd, cwd=ROOT, stdout=output, stderr=output, text=True, start_new_session=True
    )


def alive(pid: int) -> bool:
    """The process exists and is not a zombie."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return False
    return state != "Z"


def worker_pids(pid: int) -> list[int]:
    """Pool workers (multiprocessing spawn children) of process ``pid``."""
    out = []
    for task in Path(f"/proc/{pid}/task").glob("*"):
        try:
            children = (task / "children").read_text().split()
        except OSError:
            continue
        for child in map(int, children):
            try:
                cmdline = Path(f"/proc/{child}/cmdline").read_bytes()
            except OSError:
                continue
            if b"spawn_main" in cmdline and alive(child):
                out.append(child)
    return out


def wait_for_worker(proc: subprocess.Popen, timeout_s: float = 60) -> int:
    deadline = time.time() + timeout_s
    while time.time() < deadline and proc.poll() is None:
        pids = worker_pids(proc.pid)
        if pids:
            return pids[0]
        time.sleep(0.02)
    raise AssertionError("no pool worker appeared")


def finish(proc: subprocess.Popen, timeout_s: float) -> tuple[int, str]:
    """Wait for ``proc``; on timeout kill its whole group and fail (the old code hung)."""
    try:
        _, err = proc.communicate(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        raise AssertionError(f"the sweep did not finish within {timeout_s} s") from None
    return proc.returncode, err


def rows(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def test_dead_worker_fails_its_sample_and_the_sweep_finishes(tmp_path):
    """Item 2: kill -9 of a worker: that sample fails, the rest is done, lock released."""
    out = tmp_path / "sw"
    cmd = sweep_cmd(out, "10,20,30", "--workers", "1")
    proc = start(cmd)
    os.kill(wait_for_worker(proc), signal.SIGKILL)
    code, err = finish(proc, 180)
    assert code == 1, err
    assert "1 samples failed (rerun to retry)" in err and "worker process died" in err
    assert "Traceback" not in err
    assert len(rows(out / "results.csv")) == 2
    # The lock is free and the rerun retries exactly the failed sample.
    again = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=180)
    assert again.returncode == 0, again.stderr
    assert "2 done, 1 to render, 1 to detect" in again.stderr
    assert len(rows(out / "results.csv")) == 3


def test_workers_stop_when_the_coordinator_is_killed(tmp_path):
    """Item 14: kill -9 of the coordinator: its pool workers exit within seconds."""
    # 4096 spp: each sample renders for several seconds, longer than the wait below.
    # Output to /dev/null, as for a detached run (a pipe to this test ends the worker
    # by other means).
    cmd = sweep_cmd(tmp_path / "sw", "1..4", "--workers", "1", "--spp", "4096")
    proc = start(cmd, subprocess.DEVNULL)
    worker = wait_for_worker(proc)
    time.sleep(1.0)  # the worker is past start-up
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    deadline = time.time() + 5
    while alive(worker) and time.time() < deadline:
        time.sleep(0.05)
    gone = not alive(worker)
    if not gone:
        os.kill(worker, signal.SIGKILL)
    assert gone, "the worker went on after its coordinator was killed"


def test_sigint_stops_the_sweep_and_keeps_what_was_done(tmp_path):
    """Items 2/14: SIGINT ends the sweep (exit 130), writes results.csv, frees the lock."""
    out = tmp_path / "sw"
    cmd = sweep_cmd(out, "1..60:1", "--workers", "1")
    proc = start(cmd)
    worker = wait_for_worker(proc)
    deadline = time.time() + 120
    while not list((out / "results").glob("*.json")) and time.time() < deadline:
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGINT)
    code, err = finish(proc, 60)
    assert code == 130 and "interrupted" in err and "Traceback" not in err, err
    assert 1 <= len(rows(out / "results.csv")) < 60
    time.sleep(0.5)
    assert not alive(worker)
    # the lock is free: a dry-run of a write into the folder is accepted
    assert sweep_main([*GRID, "--sun-elev", "1", *TINY, "--out", str(out)]) == 0


def test_damaged_and_truthless_samples_are_redone(tmp_path, capsys):
    """Item 4: truth-less, truncated and incomplete samples are verified and redone."""
    out = tmp_path / "ds"
    base = ["--scene", "calibration", "--sun-elev", "10,20", "--out", str(out), *TINY]
    assert render_main([*base, "--no-groundtruth"]) == 0
    capsys.readouterr()
    assert render_main(base) == 0
    err = capsys.readouterr().err
    assert "redoing 2 damaged or incomplete samples" in err and "no ground truth" in err
    first, second = (out / e["path"] for e in read_manifest(out)[-2:])
    assert (first / "waterline.json").exists() and (second / "waterline.json").exists()
    image = first / "image.png"
    image.write_bytes(image.read_bytes()[:100])
    (second / "waterline.json").unlink()
    assert render_main(base) == 0
    err = capsys.readouterr().err
    assert "image.png truncated" in err and "waterline.json missing" in err
    assert read_png(image).shape == (36, 88, 3) and (second / "waterline.json").exists()
    assert render_main(base) == 0 and "2 already complete" in capsys.readouterr().err


def test_sweep_repairs_samples_and_overwrite_redoes(tmp_path, capsys):
    """Item 4: a sweep reuses a sample only if its files check out; --overwrite redoes all."""
    out = tmp_path / "sw"
    args = [*GRID, "--sun-elev", "10,20", *TINY, "--out", str(out)]
    assert sweep_main(args) == 0
    entries = read_manifest(out / "samples")
    image = out / "samples" / entries[0]["path"] / "image.png"
    image.write_bytes(image.read_bytes()[:50])
    capsys.readouterr()
    assert sweep_main(args) == 0
    err = capsys.readouterr().err
    assert "1 to render" in err and "image.png truncated" in err
    assert read_png(image).shape == (36, 88, 3)
    assert sweep_main([*args, "--overwrite"]) == 0
    err = capsys.readouterr().err
    assert "2 rendered, 2 detected, 0 reused" in err
    assert len(rows(out / "results.csv")) == 2
