"""The unit of sweep work: one sample (render + truth if missing) x all detectors.

:func:`run_sample_task` runs in worker processes (local pool or Dask). It
builds the sample lock-free (temp folder + rename) and returns its manifest
entry; the coordinating process, which holds the locks, records it. It then
runs every detector on ``image.png`` and scores each against
``waterline.json``.
"""

from __future__ import annotations

import json
import os
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from scenes.spec import SceneSpec
from sweeps.dataset import build_sample, sample_id
from sweeps.io import read_png

_CONFIGURED: dict[str, Any] = {}


@dataclass(frozen=True)
class SampleTask:
    """Everything a worker needs; plain data, picklable."""

    spec_json: str
    samples_dir: str
    detectors: tuple[str, ...]
    need_render: bool
    variant: str | None = None
    sun_samples: int = 64
    threads: int = 0
    #: external command detectors (realdata.external.CommandDetector), by value
    commands: tuple = ()


@dataclass
class SampleResult:
    """What a worker sends back for one sample."""

    sample_id: str
    entry: dict[str, Any] | None
    detections: dict[str, dict[str, Any]] = field(default_factory=dict)
    error: str | None = None


def _configure(task: SampleTask) -> None:
    """Once per worker process: Mitsuba variant and Dr.Jit thread count."""
    key = (task.variant, task.threads)
    if _CONFIGURED.get("key") == key:
        return
    from render.backend import mitsuba

    mitsuba(task.variant)
    if task.threads > 0:
        import drjit as dr

        dr.set_thread_count(task.threads)
    _CONFIGURED["key"] = key


def truth_rows(folder: Path) -> np.ndarray:
    """(W,) ground-truth rows of a sample folder (NaN where none)."""
    data = json.loads((folder / "waterline.json").read_text(encoding="utf-8"))
    return np.array([np.nan if v is None else float(v) for v in data["y"]], dtype=np.float64)


def _clean(value: Any) -> Any:
    """JSON-safe copy: NaN/inf floats become None."""
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, float) and not np.isfinite(value):
        return None
    return value


def detect_and_score(
    image: np.ndarray,
    y_truth: np.ndarray,
    method: str,
    commands: tuple = (),
    image_path: str | None = None,
) -> dict[str, Any]:
    """Run one detector (registered, or an external command) and score it; never raises.

    ``method`` is a registered name, a variant label ``name[param=value;...]``
    (:mod:`sweeps.detector_params`) or the name of an external command detector.
    """
    from detector import detect
    from groundtruth.metrics import score_waterline
    from sweeps.detector_params import split_label

    t0 = time.perf_counter()
    command = next((c for c in commands if c.name == method), None)
    try:
        if command is None:
            name, overrides = split_label(method)
            wl = detect(image, method=name, **overrides)
        else:
            wl = command(image, image_path)
    except Exception as err:  # a detector bug or a failing command must not kill the sweep
        return {
            "status": "error",
            "reason": f"{type(err).__name__}: {err}",
            "detect_s": time.perf_counter() - t0,
            "y": [None] * len(y_truth),
            "model": {},
        }
    elapsed = time.perf_counter() - t0
    score = score_waterline(wl.y, y_truth)
    return {
        "status": wl.status,
        "reason": wl.reason,
        "detect_s": elapsed,
        "model": _clean({k: v for k, v in wl.model.items() if isinstance(v, (int, float, str))}),
        "y": [None if not np.isfinite(v) else round(float(v), 4) for v in wl.y],
        "score": None if score is None else _clean(score.as_dict()),
    }


def run_sample_task(task: SampleTask) -> SampleResult:
    """Render (if needed) and detect one sample; errors are returned, not raised."""
    spec = SceneSpec.from_json(task.spec_json)
    sid = sample_id(spec)
    try:
        _configure(task)
        entry = None
        if task.need_render:
            from sweeps.sample import produce_rendered

            entry = build_sample(
                task.samples_dir,
                spec,
                lambda s, f: produce_rendered(s, f, task.variant, True, task.sun_samples),
            )
        folder = Path(task.samples_dir) / sid
        image = read_png(folder / "image.png")
        y_truth = truth_rows(folder)
        detections = {
            m: detect_and_score(image, y_truth, m, task.commands, str(folder / "image.png"))
            for m in task.detectors
        }
        return SampleResult(sid, entry, detections)
    except Exception:
        return SampleResult(sid, None, error=traceback.format_exc(limit=6))


#: Measured with mitsuba 3.9.1 / drjit 1.5.0: after ``dr.set_thread_count(1)``,
#: ``mi.Bitmap.write`` of an EXR never returns. Two threads work.
MIN_THREADS = 2


def worker_threads(workers: int) -> int:
    """Dr.Jit threads per worker so that workers x threads ~= cores (at least 2)."""
    return max(MIN_THREADS, (os.cpu_count() or 1) // max(1, workers))
