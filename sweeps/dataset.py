"""Dataset folders: one folder per sample plus ``manifest.jsonl``, atomic and resumable.

Protocol (DESIGN.md, "A sample on disk"):

1. A sample is produced in ``DIR/.tmp/<id>.<pid>/`` (never under its final name).
2. The folder is renamed to ``DIR/<id>/`` (replacing a leftover of a killed run).
3. One complete JSON line with ``"status": "complete"`` is appended to
   ``DIR/manifest.jsonl`` and fsynced. Only then does the sample exist.

A run killed at any moment leaves either no trace of a sample, or a folder
without a manifest line (redone on resume). A torn last manifest line is
dropped on the next open. One writer at a time: ``DIR/.lock`` is held with
``flock`` for the whole run (a symbolic link or other non-regular file there
is refused, never followed).

A sample counted complete is checked again before it is reused
(:func:`sample_damage`): every file its manifest line lists must be there,
PNGs must end with their IEND chunk, JSON must parse, and a step that needs
ground truth needs the truth files. A damaged or incomplete sample is redone
and reported (:attr:`DatasetWriter.redone`).
"""

from __future__ import annotations

import errno
import fcntl
import json
import os
import shutil
import stat
import time
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

from scenes.spec import SceneSpec

MANIFEST = "manifest.jsonl"
LOCK = ".lock"
TMP = ".tmp"


class DatasetError(RuntimeError):
    """A dataset folder cannot be used; the message says why."""


class DatasetBusyError(DatasetError):
    """Another process is writing into the same dataset folder."""


def _open_regular(path: Path, flags: int, what: str) -> int:
    """``os.open`` that refuses symbolic links and non-regular files (FIFOs, devices)."""
    try:
        fd = os.open(path, flags | os.O_NOFOLLOW | os.O_NONBLOCK | os.O_CLOEXEC, 0o666)
    except OSError as err:
        if err.errno == errno.ELOOP:
            raise DatasetError(
                f"{path} is a symbolic link; refusing to follow it ({what}); remove it"
            ) from None
        raise
    if not stat.S_ISREG(os.fstat(fd).st_mode):
        os.close(fd)
        raise DatasetError(f"{path} is not a regular file ({what}); remove it")
    return fd


def sample_id(spec: SceneSpec) -> str:
    """Readable, unique folder name: preset, seed, sun angles, spec hash.

    Examples
    --------
    >>> sample_id(SceneSpec()).startswith("lake_s0000_el30.0_az40.0_")
    True
    """
    s = spec.sun
    weather = ""  # clouds and haze, named only when present (older ids are unchanged)
    if spec.sky.cloud_cover > 0.0:
        weather += f"_cc{spec.sky.cloud_cover:g}"
    if spec.sky.visibility_km > 0.0:
        weather += f"_vis{spec.sky.visibility_km:g}km"
    return (
        f"{spec.content.preset}_s{spec.seed:04d}_el{s.elevation_deg:.1f}"
        f"_az{s.azimuth_deg:.1f}{weather}_{spec.content_hash()[:8]}"
    )


class DatasetLock:
    """Exclusive ``flock`` on ``DIR/.lock``; refuses (not waits) if held elsewhere."""

    def __init__(self, root: str | os.PathLike) -> None:
        self.root = Path(root)
        self._fh = None

    def __enter__(self) -> DatasetLock:
        self.root.mkdir(parents=True, exist_ok=True)
        fd = _open_regular(self.root / LOCK, os.O_RDWR | os.O_CREAT, "the lock file")
        fh = os.fdopen(fd, "r+")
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
        if not isinstance(entry, dict) or not isinstance(entry.get("id"), str):
            continue  # a damaged line: its sample, if any, is redone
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
    fd = _open_regular(root / MANIFEST, os.O_WRONLY | os.O_APPEND | os.O_CREAT, "the manifest")
    try:
        os.write(fd, line)
        os.fsync(fd)
    finally:
        os.close(fd)


def _file_damage(path: Path) -> str | None:
    """Why a sample file cannot be reused, or None if it looks whole."""
    try:
        st = path.lstat()
    except OSError:
        return "missing"
    if not stat.S_ISREG(st.st_mode):
        return "not a regular file"
    if st.st_size == 0:
        return "empty"
    try:
        if path.suffix == ".png":
            with open(path, "rb") as fh:
                fh.seek(-12, os.SEEK_END)
                if fh.read(8)[4:] != b"IEND":
                    return "truncated"
        elif path.suffix == ".json":
            json.loads(path.read_text(encoding="utf-8"))
        elif path.suffix == ".exr":
            with open(path, "rb") as fh:
                if fh.read(4) != b"\x76\x2f\x31\x01":
                    return "not OpenEXR"
    except (OSError, ValueError):
        return "unreadable or damaged"
    return None


def sample_damage(root: str | os.PathLike, entry: dict[str, Any], need_truth: bool) -> str | None:
    """Why a complete sample must be redone (``"image.png truncated"``), or None.

    Parameters
    ----------
    root : path
        Dataset folder.
    entry : dict
        The sample's manifest entry (``path``, ``files``, ``truth_files``).
    need_truth : bool
        The step that reuses the sample needs its ground-truth files.
    """
    folder = Path(root) / str(entry.get("path", entry.get("id", "")))
    if not folder.is_dir() or folder.is_symlink():
        return "folder missing"
    names = list(dict(entry.get("files") or {}).values())
    if not names:
        return "no file list in the manifest"
    if need_truth:
        truth = dict(entry.get("truth_files") or {})
        if not truth:
            return "no ground truth (rendered with --no-groundtruth)"
        names += list(truth.values())
    for name in names:
        why = _file_damage(folder / str(name))
        if why:
            return f"{name} {why}"
    return None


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

    def __init__(
        self, root: str | os.PathLike, overwrite: bool = False, need_truth: bool = False
    ) -> None:
        self.root = Path(root)
        self.overwrite = overwrite
        self.need_truth = need_truth
        self._lock = DatasetLock(self.root)
        self._done: dict[str, dict[str, Any]] = {}
        self._checked: dict[str, str | None] = {}
        #: sample id -> why a sample counted complete is being redone
        self.redone: dict[str, str] = {}

    def __enter__(self) -> DatasetWriter:
        self._lock.__enter__()
        try:
            _repair_manifest(self.root)
            shutil.rmtree(self.root / TMP, ignore_errors=True)
            self._done = completed_samples(self.root)
        except BaseException:
            self._lock.__exit__()
            raise
        return self

    def __exit__(self, *exc: Any) -> None:
        shutil.rmtree(self.root / TMP, ignore_errors=True)
        self._lock.__exit__(*exc)

    def is_done(self, spec: SceneSpec) -> bool:
        """Complete with this spec, and its files check out (else it is noted in ``redone``)."""
        sid = sample_id(spec)
        entry = self._done.get(sid)
        if self.overwrite or entry is None or entry.get("spec_hash") != spec.content_hash():
            return False
        if sid not in self._checked:
            self._checked[sid] = sample_damage(self.root, entry, self.need_truth)
            if self._checked[sid]:
                self.redone[sid] = self._checked[sid]
        return self._checked[sid] is None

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
        self._checked[entry["id"]] = None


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
