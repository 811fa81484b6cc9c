"""Dataset folders: one folder per sample plus ``manifest.jsonl``, atomic and resumable.

Protocol (DESIGN.md, "A sample on disk"):

1. A sample is produced in ``DIR/.tmp/<id>.<pid>/`` (never under its final name).
2. The folder is renamed to ``DIR/<id>/`` (replacing a leftover of a killed run).
3. One complete JSON line with ``"status": "complete"`` is appended to
   ``DIR/manifest.jsonl`` and fsynced. Only then does the sample exist.

A run killed at any moment leaves either no trace of a sample, or a folder
without a manifest line (redone on resume). A torn last manifest line is
dropped on the next open. One writer at a time: ``DIR/.lock`` is held with
``flock`` for the whole run.
"""

from __future__ import annotations

import fcntl
import json
import os
import shutil
import time
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

from scenes.spec import SceneSpec

MANIFEST = "manifest.jsonl"
LOCK = ".lock"
TMP = ".tmp"


class DatasetBusyError(RuntimeError):
    """Another process is writing into the same dataset folder."""


def sample_id(spec: SceneSpec) -> str:
    """Readable, unique folder name: preset, seed, sun angles, spec hash.

    Examples
    --------
    >>> sample_id(SceneSpec()).startswith("lake_s0000_el30.0_az40.0_")
    True
    """
    s = spec.sun
    return (
        f"{spec.content.preset}_s{spec.seed:04d}_el{s.elevation_deg:.1f}"
        f"_az{s.azimuth_deg:.1f}_{spec.content_hash()[:8]}"
    )


class DatasetLock:
    """Exclusive ``flock`` on ``DIR/.lock``; refuses (not waits) if held elsewhere."""

    def __init__(self, root: str | os.PathLike) -> None:
        self.root = Path(root)
        self._fh = None

    def __enter__(self) -> DatasetLock:
        self.root.mkdir(parents=True, exist_ok=True)
        fh = open(self.root / LOCK, "a+")
        try:
            fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            fh.seek(0)
            holder = fh.read().strip() or "unknown"
            fh.close()
            raise DatasetBusyError(
                f"{self.root} is being written by another process (pid {holder}); "
                "wait for it to finish or use another output folder"
            ) from None
        fh.seek(0)
        fh.truncate()
        fh.write(str(os.getpid()))
        fh.flush()
        self._fh = fh
        return self

    def __exit__(self, *exc: Any) -> None:
        if self._fh is not None:
            fcntl.flock(self._fh.fileno(), fcntl.LOCK_UN)
            self._fh.close()
            self._fh = None


def read_manifest(root: str | os.PathLike) -> list[dict[str, Any]]:
    """All well-formed manifest entries, in file order (a torn last line is skipped)."""
    path = Path(root) / MANIFEST
    if not path.exists():
        return []
    entries = []
    with open(path, encoding="utf-8") as fh:
        for line in fh:
            if not line.endswith("\n"):
                break
            try:
                entries.append(json.loads(line))
            except json.JSONDecodeError:
                continue
    return entries


def completed_samples(root: str | os.PathLike) -> dict[str, dict[str, Any]]:
    """id -> manifest entry for samples that are complete and still on disk."""
    root = Path(root)
    done = {}
    for entry in read_manifest(root):
        if entry.get("status") == "complete" and (root / entry["id"]).is_dir():
            done[entry["id"]] = entry
        elif entry.get("id") in done and entry.get("status") != "complete":
            done.pop(entry["id"])
    return done


def _repair_manifest(root: Path) -> None:
    """Cut a torn (newline-less) last line left by a killed writer."""
    path = root / MANIFEST
    if not path.exists():
        return
    data = path.read_bytes()
    if data and not data.endswith(b"\n"):
        cut = data.rfind(b"\n") + 1
        with open(path, "r+b") as fh:
            fh.truncate(cut)
            fh.flush()
            os.fsync(fh.fileno())


def append_manifest(root: Path, entry: dict[str, Any]) -> None:
    line = (json.dumps(entry, sort_keys=True, allow_nan=False) + "\n").encode("utf-8")
    fd = os.open(root / MANIFEST, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
    try:
        os.write(fd, line)
        os.fsync(fd)
    finally:
        os.close(fd)


#: produce(spec, folder) writes the sample's files into ``folder`` and returns
#: extra manifest fields (relative file names, timings, ...).
Producer = Callable[[SceneSpec, Path], dict[str, Any]]


class DatasetWriter:
    """Writes samples into ``root`` under the protocol above; use as a context manager.

    Parameters
    ----------
    root : path
        Dataset folder (created).
    overwrite : bool
        Redo samples that are already complete instead of skipping them.
    """

    def __init__(self, root: str | os.PathLike, overwrite: bool = False) -> None:
        self.root = Path(root)
        self.overwrite = overwrite
        self._lock = DatasetLock(self.root)
        self._done: dict[str, dict[str, Any]] = {}

    def __enter__(self) -> DatasetWriter:
        self._lock.__enter__()
        _repair_manifest(self.root)
        shutil.rmtree(self.root / TMP, ignore_errors=True)
        self._done = completed_samples(self.root)
        return self

    def __exit__(self, *exc: Any) -> None:
        shutil.rmtree(self.root / TMP, ignore_errors=True)
        self._lock.__exit__(*exc)

    def is_done(self, spec: SceneSpec) -> bool:
        entry = self._done.get(sample_id(spec))
        return (
            not self.overwrite
            and entry is not None
            and entry.get("spec_hash") == spec.content_hash()
        )

    def pending(self, specs: Iterable[SceneSpec]) -> list[SceneSpec]:
        """The specs not yet complete (all of them with ``overwrite``), duplicates removed."""
        seen, out = set(), []
        for spec in specs:
            sid = sample_id(spec)
            if sid not in seen and not self.is_done(spec):
                out.append(spec)
            seen.add(sid)
        return out

    def write(self, spec: SceneSpec, produce: Producer) -> dict[str, Any]:
        """Produce one sample in a temp folder, move it into place, record it."""
        entry = build_sample(self.root, spec, produce)
        self.record(entry)
        return entry

    def entry(self, sid: str) -> dict[str, Any]:
        """The manifest entry of a complete sample."""
        return self._done[sid]

    def record(self, entry: dict[str, Any]) -> None:
        """Append the manifest line of a sample already moved into place."""
        append_manifest(self.root, entry)
        self._done[entry["id"]] = entry


def build_sample(root: str | os.PathLike, spec: SceneSpec, produce: Producer) -> dict[str, Any]:
    """Steps 1-2 of the protocol (temp folder, rename); returns the manifest entry.

    Lock-free, so that worker processes can build samples while the process
    holding the dataset lock records them (step 3, :meth:`DatasetWriter.record`).
    """
    root = Path(root)
    sid = sample_id(spec)
    tag = f"{os.getpid()}.{time.monotonic_ns()}"
    tmp = root / TMP / f"{sid}.{tag}"
    tmp.mkdir(parents=True)
    t0 = time.time()
    try:
        extra = produce(spec, tmp)
        final = root / sid
        if final.exists():
            trash = root / TMP / f"{sid}.old.{tag}"
            os.replace(final, trash)
            shutil.rmtree(trash, ignore_errors=True)
        os.replace(tmp, final)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return {
        "id": sid,
        "status": "complete",
        "spec_hash": spec.content_hash(),
        "preset": spec.content.preset,
        "seed": spec.seed,
        "sun_elevation_deg": spec.sun.elevation_deg,
        "sun_azimuth_deg": spec.sun.azimuth_deg,
        "path": sid,
        "finished_unix": round(time.time(), 3),
        "wall_s": round(time.time() - t0, 3),
        **extra,
    }
