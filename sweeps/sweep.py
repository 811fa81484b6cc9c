"""Run a sweep: render what is missing, detect, score, tabulate, report.

Layout of a sweep folder::

    SWEEP/
      sweep.json         the config, the detectors, counts and stage timings
      samples/           a dataset folder (render-scenes format), shared by reruns
      results/<id>.json  detections + scores of one sample (atomic)
      results.csv        one row per sample x detector (sorted)
      summary.csv        grouped means with counts
      report.html        self-contained report

Samples already rendered with the same spec (content hash) are reused;
samples whose results already cover the requested detectors are skipped, so
a killed sweep resumes where it stopped. Two sweeps writing into the same
folder are refused (a lock).
"""

from __future__ import annotations

import hashlib
import sys
import time
from collections import defaultdict
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from scenes.spec import SceneSpec
from sweeps.config import SweepConfig
from sweeps.dataset import DatasetLock, DatasetWriter, sample_id
from sweeps.executors import run_dask, run_local
from sweeps.io import atomic_write_json
from sweeps.results import load_sample_result, save_sample_result, write_tables
from sweeps.tasks import SampleResult, SampleTask, worker_threads


@dataclass
class ExecutorOptions:
    workers: int = 1
    recycle_every: int = 20
    scheduler: str | None = None
    dask_local: int | None = None

    def describe(self) -> str:
        if self.scheduler:
            return f"dask cluster at {self.scheduler}"
        if self.dask_local:
            return f"dask LocalCluster, {self.dask_local} workers"
        return f"local pool, {self.workers} worker(s), recycled every {self.recycle_every}"


@dataclass
class SweepOutcome:
    """What a sweep did, for the CLI and benchmarks."""

    n_samples: int
    n_rendered: int
    n_detected: int
    n_skipped: int
    errors: list[str] = field(default_factory=list)
    wall_s: float = 0.0
    stage_s: dict[str, float] = field(default_factory=dict)
    rows: list[dict[str, Any]] = field(default_factory=list)


def sample_params(spec: SceneSpec, config: SweepConfig, entry: dict[str, Any]) -> dict[str, Any]:
    return {
        "preset": spec.content.preset,
        "seed": spec.seed,
        "sun_elevation_deg": spec.sun.elevation_deg,
        "sun_azimuth_deg": spec.sun.azimuth_deg,
        "turbidity": spec.sky.turbidity,
        "water": config.water_of(spec),
        "spp": spec.render.spp,
        "variant": entry.get("variant"),
        "spec_hash": spec.content_hash(),
        "figure": config.figure_of(spec),
    }


def detector_fingerprint() -> str:
    """Hash of the detector package's source: results of other code are not reused."""
    import detector

    digest = hashlib.sha256()
    for path in sorted(Path(detector.__file__).parent.glob("*.py")):
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def _covered(
    record: dict[str, Any] | None, spec: SceneSpec, detectors: list[str], fingerprint: str
) -> bool:
    return (
        record is not None
        and record["params"].get("spec_hash") == spec.content_hash()
        and record.get("detector_fingerprint") == fingerprint
        and all(d in record["detections"] for d in detectors)
    )


def run_sweep(
    config: SweepConfig,
    out_dir: Path,
    *,
    samples_dir: Path | None = None,
    executor: ExecutorOptions | None = None,
    variant: str | None = None,
    sun_samples: int = 64,
    progress: bool = True,
    available: list[str] | None = None,
    log=print,
) -> SweepOutcome:
    """Run ``config`` into ``out_dir`` (see the module docstring)."""
    from detector import available_methods

    executor = executor or ExecutorOptions()
    out_dir = Path(out_dir)
    samples_dir = Path(samples_dir) if samples_dir else out_dir / "samples"
    if samples_dir.resolve() == out_dir.resolve():
        raise ValueError("--samples must not be the sweep folder itself (use a sub-folder)")
    specs = config.specs()
    detectors = config.detector_names(available or available_methods())
    by_id = {sample_id(s): s for s in specs}
    fingerprint = detector_fingerprint()
    t_start = time.perf_counter()
    with DatasetLock(out_dir), DatasetWriter(samples_dir) as writer:
        tasks, skipped = [], 0
        for sid, spec in by_id.items():
            record = load_sample_result(out_dir, sid)
            need_render = not writer.is_done(spec)
            if not need_render and _covered(record, spec, detectors, fingerprint):
                skipped += 1
                continue
            tasks.append(
                SampleTask(
                    spec.to_json(indent=None),
                    str(samples_dir),
                    tuple(detectors),
                    need_render,
                    variant,
                    sun_samples,
                    worker_threads(executor.dask_local or executor.workers),
                )
            )
        n_render = sum(t.need_render for t in tasks)
        log(
            f"{config.name}: {len(by_id)} samples x {len(detectors)} detectors; {skipped} done, "
            f"{n_render} to render, {len(tasks)} to detect [{executor.describe()}]"
        )
        outcome = SweepOutcome(len(by_id), 0, 0, skipped)
        stage: dict[str, float] = defaultdict(float)
        bar = _progress(len(tasks), progress)

        def on_result(res: SampleResult) -> None:
            bar.update(1)
            if res.error is not None:
                outcome.errors.append(f"{res.sample_id}: {res.error.strip().splitlines()[-1]}")
                log(f"error in {res.sample_id}:\n{res.error}", file=sys.stderr)
                return
            spec = by_id[res.sample_id]
            if res.entry is not None:
                writer.record(res.entry)
                outcome.n_rendered += 1
                stage["render"] += sum(res.entry["timings_s"].values())
                stage["truth"] += sum(res.entry.get("timings_truth_s", {}).values())
            entry = res.entry or writer.entry(res.sample_id)
            stage["detect"] += sum(d["detect_s"] for d in res.detections.values())
            save_sample_result(
                out_dir,
                {
                    "sample_id": res.sample_id,
                    "params": sample_params(spec, config, entry),
                    "stage_s": {
                        "render": sum(entry["timings_s"].values()),
                        "truth": sum(entry.get("timings_truth_s", {}).values()),
                    },
                    "detector_fingerprint": fingerprint,
                    "detections": res.detections,
                },
            )
            outcome.n_detected += 1

        try:
            if executor.scheduler or executor.dask_local:
                run_dask(tasks, on_result, executor.scheduler, executor.dask_local)
            else:
                run_local(tasks, executor.workers, executor.recycle_every, on_result)
        finally:
            bar.close()
        outcome.rows = write_tables(out_dir, list(by_id))
        outcome.wall_s = time.perf_counter() - t_start
        outcome.stage_s = dict(stage)
        atomic_write_json(
            out_dir / "sweep.json",
            {
                "config": {
                    k: list(v) if isinstance(v, tuple) else v for k, v in asdict(config).items()
                },
                "detectors": detectors,
                "samples_dir": str(samples_dir),
                "executor": executor.describe(),
                "n_samples": len(by_id),
                "n_rendered": outcome.n_rendered,
                "n_detected": outcome.n_detected,
                "n_errors": len(outcome.errors),
                "wall_s": round(outcome.wall_s, 2),
                "stage_s": {k: round(v, 2) for k, v in stage.items()},
                "finished_unix": round(time.time(), 1),
            },
        )
    return outcome


class _NoBar:
    def update(self, n: int) -> None: ...
    def close(self) -> None: ...


def _progress(total: int, enabled: bool):
    if not enabled or total == 0:
        return _NoBar()
    from tqdm import tqdm

    return tqdm(
        total=total, unit="sample", file=sys.stderr, dynamic_ncols=True, desc="sweep", smoothing=0.1
    )
