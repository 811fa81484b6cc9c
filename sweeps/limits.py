"""The limits of ``render-scenes``, ``waterline-sweep`` and ``detect-waterline``, in one place.

Both sweep CLIs check their arguments and every spec they are about to
render with the functions below, before any work starts (``--dry-run``
included), so a value refused by one command is refused by the other with
the same words. The image and spec-document limits are defined in the layers
that enforce them (``detector.limits``, ``scenes.validation``: those cannot
import this package) and are re-exported here so that this module lists every
limit.

=====================  ==========================================  ================
what                   limit                                       why
=====================  ==========================================  ================
``--spp``              1..4096 (the spec's ``render.spp`` too)      ~200 s/sample at 704x288
``--reference-spp``    1..4096                                      same
``--sun-samples``      1..4096 shadow rays per pixel                373 s at 100000
``--workers``          1..max(2, CPU cores); ``--dask-local`` too   ~0.7 GB per worker
rendered pixels        width x rendered rows <= 2048 x 2048          > 8 GB at 8192^2
grid                   <= 10000 samples unless ``--yes``            counted before it is built
spec / TOML file       <= 1 MiB, JSON nesting <= 32                 ``/dev/zero`` is endless
image (detect)         <= 2048 x 2048 px, <= 256 MiB file           ~410 B/px peak
=====================  ==========================================  ================
"""

from __future__ import annotations

import math
import os
import textwrap
from collections.abc import Sequence
from pathlib import Path

from scenes.camera import render_rows
from scenes.spec import SceneSpec
from scenes.validation import MAX_NESTING, MAX_SPEC_CHARS  # noqa: F401 (listed here)


def __getattr__(name: str) -> int:
    """``MAX_IMAGE_BYTES`` / ``MAX_IMAGE_PIXELS`` of :mod:`detector.limits`, loaded lazily
    (importing ``detector`` registers every detector, ~1 s that render-scenes does not need).
    """
    if name in ("MAX_IMAGE_BYTES", "MAX_IMAGE_PIXELS"):
        from detector import limits

        return getattr(limits, name)
    raise AttributeError(name)


MAX_SPP = 4096
MAX_SUN_SAMPLES = 4096
MAX_RENDER_PIXELS = 2048 * 2048
MAX_GRID_SAMPLES = 10_000
MAX_TEXT_BYTES = 1 << 20
#: sweep.json of a finished sweep is a few kB; anything this big is not one.
MAX_SWEEP_JSON_BYTES = 16 << 20


class LimitError(ValueError):
    """A value or an input is outside the documented limits; the message names it."""


def max_workers() -> int:
    """Most local worker processes: the CPU cores this process may use, at least 2."""
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        cores = os.cpu_count() or 1
    return max(2, cores)


def check_count(option: str, value: int | None, hi: int, lo: int = 1) -> None:
    """Refuse an integer option outside ``[lo, hi]`` (None = not given, accepted)."""
    if value is not None and not lo <= value <= hi:
        raise LimitError(f"{option}: {value} is outside [{lo}, {hi}]")


def check_run_options(
    *,
    spp: int | None = None,
    sun_samples: int | None = None,
    reference_spp: int | None = None,
    workers: int | None = None,
    dask_local: int | None = None,
    recycle_every: int | None = None,
) -> None:
    """Check the numeric options both CLIs share (see the module table)."""
    check_count("--spp", spp, MAX_SPP)
    check_count("--sun-samples", sun_samples, MAX_SUN_SAMPLES)
    check_count("--reference-spp", reference_spp, MAX_SPP)
    check_count("--workers", workers, max_workers())
    check_count("--dask-local", dask_local, max_workers())
    check_count("--recycle-every", recycle_every, 1_000_000)


def check_spec(spec: SceneSpec) -> None:
    """Refuse a spec whose render exceeds the spp or pixel limit."""
    check_count("render.spp", spec.render.spp, MAX_SPP)
    cam = spec.camera
    pixels = cam.width_px * render_rows(cam)
    if pixels > MAX_RENDER_PIXELS:
        raise LimitError(
            f"camera: {cam.width_px}x{render_rows(cam)} rendered pixels = {pixels} is more "
            f"than the limit of {MAX_RENDER_PIXELS} (2048x2048)"
        )


def check_specs(specs: Sequence[SceneSpec]) -> None:
    """:func:`check_spec` on each distinct spec."""
    seen: set[str] = set()
    for spec in specs:
        key = spec.content_hash()
        if key not in seen:
            seen.add(key)
            check_spec(spec)


def grid_count(axis_lengths: Sequence[int]) -> int:
    """Samples of a Cartesian grid, counted without building it."""
    return math.prod(axis_lengths)


def check_grid_size(count: int, yes: bool) -> None:
    """Refuse more than :data:`MAX_GRID_SAMPLES` samples unless the user said ``--yes``."""
    if count > MAX_GRID_SAMPLES and not yes:
        raise LimitError(
            f"the grid has {count} samples, more than the limit of {MAX_GRID_SAMPLES}; "
            "narrow it or add --yes"
        )


def read_text_file(path: str | os.PathLike, option: str, max_bytes: int = MAX_TEXT_BYTES) -> str:
    """UTF-8 text of a small input file (spec, TOML), at most ``max_bytes``.

    Reads at most ``max_bytes + 1`` bytes, so a device such as ``/dev/zero``
    or a huge file is refused without filling memory.
    """
    try:
        with open(Path(path), "rb") as fh:
            data = fh.read(max_bytes + 1)
    except OSError as err:
        raise LimitError(f"{option}: cannot read {path}: {err.strerror or err}") from None
    if len(data) > max_bytes:
        raise LimitError(f"{option}: {path} is larger than the limit of {max_bytes >> 10} KiB")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:
        raise LimitError(
            f"{option}: {path} is not UTF-8 text (byte {err.start}: {data[err.start]:#04x})"
        ) from None


def limits_help() -> str:
    """The limits as one wrapped paragraph for ``--help`` (the same in both sweep CLIs)."""
    text = (
        f"limits (render-scenes and waterline-sweep alike): {MAX_SPP} spp at most (--spp, "
        f"--reference-spp, a spec's render.spp), --sun-samples 1..{MAX_SUN_SAMPLES}, "
        f"--workers 1..{max_workers()} (the CPU cores, at least 2), at most "
        f"{MAX_RENDER_PIXELS} rendered pixels (2048x2048), at most {MAX_GRID_SAMPLES} "
        f"samples per grid unless --yes, spec and TOML files up to "
        f"{MAX_TEXT_BYTES >> 10} KiB nested at most {MAX_NESTING} deep."
    )
    return textwrap.fill(text, width=88, break_on_hyphens=False)
