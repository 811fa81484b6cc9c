"""Detectors run as external commands: ``--detector-cmd NAME='CMD {image} {out}'``.

The template is split like a shell line (``shlex``) and each word is formatted
with ``{image}`` (the path of the image file the detector must read) and
``{out}`` (a path in a fresh temporary folder, without extension). No shell
runs, so paths with spaces are safe. The command writes its result to
``{out}`` itself or to ``{out}`` plus any extension (``{out}.png``,
``{out}.json``); the content decides how it is read:

- a PNG (any image OpenCV decodes) is a water mask of the image's size, water
  where the value is not 0 (grey or colour), turned into a waterline by the
  truth rule of :func:`groundtruth.mask_truth.waterline_from_mask`, so mask
  and line detectors are scored alike;
- anything else must be ``detect-waterline --json`` output: an object (or a
  one-element list of one) with ``y``, W numbers or ``null``.

A command that exits non-zero, outlives ``timeout_s`` (its whole process group
is killed), writes nothing, or writes something else fails its sample with a
one-line reason (:class:`CommandError`); the run goes on.
"""

from __future__ import annotations

import hashlib
import json
import os
import shlex
import signal
import subprocess
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from detector.base import STATUS_NONE, Waterline
from detector.plugins import rows_from_result
from groundtruth.mask_truth import waterline_from_mask

DEFAULT_TIMEOUT_S = 60.0
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


class CommandError(Exception):
    """One sample's external command failed; the message is one line."""


@dataclass(frozen=True)
class CommandDetector:
    """An external command template, picklable so it travels to worker processes."""

    name: str
    template: str
    timeout_s: float = DEFAULT_TIMEOUT_S

    def argv(self, image_path: str, out_path: str) -> list[str]:
        """The command's argument vector for one image."""
        return [w.format(image=image_path, out=out_path) for w in shlex.split(self.template)]

    def fingerprint(self) -> str:
        """Hash of the template and of every word that names an existing file (the script)."""
        digest = hashlib.sha256(self.template.encode())
        for word in shlex.split(self.template):
            path = Path(word)
            if "{" not in word and path.is_file():
                digest.update(path.read_bytes())
        return digest.hexdigest()[:16]

    def __call__(self, image: np.ndarray, image_path: str) -> Waterline:
        """Run the command on ``image_path`` (whose pixels are ``image``, (H, W, 3) uint8)."""
        if image.ndim != 3:
            raise ValueError(f"image must be (H, W, 3), got shape {image.shape}")
        h, w = image.shape[:2]
        t0 = time.perf_counter()
        with tempfile.TemporaryDirectory(prefix="shoreline-cmd-") as tmp:
            out_path = os.path.join(tmp, "result")
            _run(self.argv(str(image_path), out_path), self.timeout_s)
            written = sorted(p for p in Path(tmp).iterdir() if p.name.startswith("result"))
            if not written:
                raise CommandError("the command wrote no output file")
            outcome = read_output(written[0].read_bytes(), w, h)
        return Waterline(
            y=outcome.y,
            status=outcome.status,
            reason=outcome.reason,
            model=outcome.model,
            method=self.name,
            params={"command": self.template},
            elapsed_s=time.perf_counter() - t0,
        )


def _run(argv: list[str], timeout_s: float) -> None:
    try:
        proc = subprocess.Popen(
            argv,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            start_new_session=True,  # its own process group: a timeout kills all of it
        )
    except OSError as err:
        raise CommandError(f"cannot start {argv[0]!r}: {err.strerror or err}") from None
    try:
        _, err = proc.communicate(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        raise CommandError(f"the command ran past its {timeout_s:g} s timeout") from None
    if proc.returncode != 0:
        lines = err.decode(errors="replace").strip().splitlines()
        last = f": {lines[-1][:160]}" if lines else ""
        raise CommandError(f"the command exited with status {proc.returncode}{last}")


def read_output(data: bytes, width: int, height: int):
    """Parse a command's output file (mask PNG or detect-waterline JSON) to an Outcome."""
    if data.startswith(PNG_MAGIC) or _looks_like_image(data):
        mask = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_UNCHANGED)
        if mask is None:
            raise CommandError("the output image cannot be decoded")
        if mask.shape[:2] != (height, width):
            raise CommandError(
                f"the output mask is {mask.shape[1]}x{mask.shape[0]}; the image is {width}x{height}"
            )
        water = mask.any(axis=2) if mask.ndim == 3 else mask > 0
        y = waterline_from_mask(water)
        result = {"y": y, "model": {"from": "mask"}}
        if not np.isfinite(y).any():
            result["status"], result["reason"] = STATUS_NONE, "the mask has no waterline"
        return rows_from_result(result, width, height)
    try:
        payload = json.loads(data.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError):
        raise CommandError("the output is neither a PNG mask nor JSON") from None
    if isinstance(payload, list) and len(payload) == 1:
        payload = payload[0]
    if not isinstance(payload, dict) or not isinstance(payload.get("y"), list):
        raise CommandError("the output JSON has no 'y' list")
    if any(
        v is not None and (isinstance(v, bool) or not isinstance(v, (int, float)))
        for v in payload["y"]
    ):
        raise CommandError("the output JSON 'y' holds values that are not numbers or null")
    try:
        return rows_from_result(payload, width, height)
    except ValueError as err:
        raise CommandError(str(err)) from None


def _looks_like_image(data: bytes) -> bool:
    return data[:2] in (b"\xff\xd8", b"BM") or data[:4] in (b"II*\x00", b"MM\x00*")


def parse_detector_cmds(
    items: list[str], timeout_s: float, taken: list[str]
) -> list[CommandDetector]:
    """``["NAME=CMD {image} {out}", ...]`` to detectors; ``ValueError`` names a bad item.

    ``taken`` are names already in use (the registered detectors).
    """
    if not timeout_s > 0:
        raise ValueError(f"--detector-timeout must be > 0 s, got {timeout_s:g}")
    out: list[CommandDetector] = []
    for item in items:
        name, sep, template = item.partition("=")
        name = name.strip()
        if not sep or not name or not template.strip():
            raise ValueError(f"--detector-cmd expects NAME='CMD {{image}} {{out}}', got {item!r}")
        if name in taken or any(d.name == name for d in out):
            raise ValueError(f"--detector-cmd name {name!r} is already a detector")
        try:
            words = shlex.split(template)
            CommandDetector(name, template).argv("x", "y")
        except (ValueError, KeyError, IndexError) as err:
            raise ValueError(f"--detector-cmd {name}: bad template {template!r} ({err})") from None
        if not any("{image}" in w for w in words) or not any("{out}" in w for w in words):
            raise ValueError(
                f"--detector-cmd {name}: the template needs both {{image}} and {{out}}"
            )
        out.append(CommandDetector(name, template, float(timeout_s)))
    return out
