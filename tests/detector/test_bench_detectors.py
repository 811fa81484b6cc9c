"""``benchmarks/bench_detectors.py`` on a fresh clone: a detector that cannot run is left out."""

import subprocess
import sys
from pathlib import Path

from detector.base import unavailable_reason

BENCH = Path(__file__).resolve().parents[2] / "benchmarks" / "bench_detectors.py"


def _bench(*args: str) -> subprocess.CompletedProcess:
    cmd = [sys.executable, str(BENCH), "--frames", "2", "--sizes", "128x64", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120)


def test_a_method_without_its_model_is_left_out_with_the_reason():
    run = _bench("--methods", "otsu-column,learned-synth")
    assert run.returncode == 0, run.stderr
    assert "| otsu-column |" in run.stdout
    if unavailable_reason("learned-synth"):  # a fresh clone: no trained model
        assert "# learned-synth left out: no learned-synth model" in run.stdout
        assert "| learned-synth |" not in run.stdout


def test_unknown_method_is_one_clear_error():
    run = _bench("--methods", "no-such-method")
    assert run.returncode == 2
    assert "unknown method(s) no-such-method" in run.stderr
    assert "Traceback" not in run.stderr
