"""Mitsuba variant selection and LLVM discovery.

Mitsuba must never be imported directly by the project: call :func:`mitsuba`
which (1) points Dr.Jit at a usable shared libLLVM (>= 16) *before* the first
import — the system's LLVM 15 aborts the process on render kernels — and
(2) selects the variant: ``cuda_ad_rgb`` where a GPU works, else
``llvm_ad_rgb``, else ``scalar_rgb`` with one clear log line. The choice can
be forced with ``--variant`` or the ``SHORELINE_VARIANT`` environment variable.
"""

from __future__ import annotations

import ctypes.util
import glob
import logging
import os
import re
import sys
from types import ModuleType

log = logging.getLogger("shoreline.render")

ENV_VARIANT = "SHORELINE_VARIANT"
VARIANTS = ("cuda_ad_rgb", "llvm_ad_rgb", "scalar_rgb")
MIN_LLVM = 16
LLVM_GLOBS = (
    "/usr/lib/x86_64-linux-gnu/libLLVM-*.so*",
    "/usr/lib/aarch64-linux-gnu/libLLVM-*.so*",
    "/usr/lib/*/libLLVM.so.*",
    "/usr/lib/llvm-*/lib/libLLVM*.so*",
    "/usr/lib64/libLLVM*.so*",
    "/usr/local/lib/libLLVM*.so*",
    "/opt/homebrew/opt/llvm/lib/libLLVM.dylib",
)


class BackendError(RuntimeError):
    """The requested Mitsuba variant cannot be used on this machine."""


def llvm_version(path: str) -> int | None:
    """Major LLVM version from a library path (``libLLVM-19.so``, ``llvm-17/lib``)."""
    name = os.path.basename(path)
    for pattern in (r"libLLVM[-.](\d+)", r"libLLVM\.so\.(\d+)", r"llvm-(\d+)"):
        m = re.search(pattern, name) or re.search(pattern, path)
        if m:
            return int(m.group(1))
    return None


def find_libllvm(min_version: int = MIN_LLVM) -> str | None:
    """Path of the newest shared libLLVM with major version >= ``min_version``."""
    best: tuple[int, str] | None = None
    for pattern in LLVM_GLOBS:
        for path in glob.glob(pattern):
            ver = llvm_version(path)
            if ver is not None and ver >= min_version and os.path.isfile(path):
                if best is None or (ver, -len(path)) > (best[0], -len(best[1])):
                    best = (ver, path)
    return None if best is None else best[1]


def configure_llvm() -> str | None:
    """Set ``DRJIT_LIBLLVM_PATH`` to a usable libLLVM unless the user set it.

    Returns the path Dr.Jit will use, or None when no usable one exists (then
    the LLVM variant must not be tried: Dr.Jit would pick up LLVM 15 itself).
    """
    current = os.environ.get("DRJIT_LIBLLVM_PATH")
    if current:
        return current if os.path.exists(current) else None
    path = find_libllvm()
    if path is not None:
        if "mitsuba" in sys.modules or "drjit" in sys.modules:
            log.warning(
                "drjit was imported before LLVM discovery; DRJIT_LIBLLVM_PATH may be ignored"
            )
        os.environ["DRJIT_LIBLLVM_PATH"] = path
    return path


def _gpu_present() -> bool:
    return os.path.exists("/dev/nvidiactl") and ctypes.util.find_library("cuda") is not None


_STATE: dict[str, object] = {"variant": None, "llvm": None}


def requested_variant(variant: str | None = None) -> str:
    """The variant asked for: argument, else ``$SHORELINE_VARIANT``, else ``auto``."""
    req = variant or os.environ.get(ENV_VARIANT) or "auto"
    if req != "auto" and req not in VARIANTS:
        raise BackendError(f"unknown variant {req!r} (choose auto, {', '.join(VARIANTS)})")
    return req


def mitsuba(variant: str | None = None) -> ModuleType:
    """Import Mitsuba with a working variant set, and return the module.

    Parameters
    ----------
    variant : str, optional
        ``auto`` (default), ``cuda_ad_rgb``, ``llvm_ad_rgb`` or ``scalar_rgb``;
        falls back to ``$SHORELINE_VARIANT``.

    Raises
    ------
    BackendError
        If an explicitly requested variant cannot run here.
    """
    req = requested_variant(variant)
    if _STATE["variant"] is not None and req in ("auto", _STATE["variant"]):
        import mitsuba as mi

        if mi.variant() != _STATE["variant"]:
            mi.set_variant(_STATE["variant"])
        return mi
    llvm = configure_llvm()
    _STATE["llvm"] = llvm
    import mitsuba as mi

    def try_set(name: str) -> str | None:
        try:
            mi.set_variant(name)
            return None
        except (ImportError, RuntimeError, AttributeError) as err:
            return str(err).splitlines()[0] if str(err) else type(err).__name__

    if req == "auto":
        order = [v for v in VARIANTS if (v != "cuda_ad_rgb" or _gpu_present())]
        if llvm is None:
            order.remove("llvm_ad_rgb")
            log.warning(
                "no usable libLLVM >= %d found; using scalar_rgb (2.5-3x slower). Install "
                "Debian's libllvm19 or set DRJIT_LIBLLVM_PATH",
                MIN_LLVM,
            )
        for name in order:
            if try_set(name) is None:
                _STATE["variant"] = name
                return mi
        raise BackendError("no Mitsuba variant could be set")  # pragma: no cover
    if req == "llvm_ad_rgb" and llvm is None:
        raise BackendError(
            "llvm_ad_rgb needs a shared libLLVM >= 16 (the system's LLVM 15 crashes Dr.Jit): "
            "apt-get install libllvm19, or set DRJIT_LIBLLVM_PATH"
        )
    err = try_set(req)
    if err is not None:
        raise BackendError(f"variant {req} is not usable here: {err}")
    _STATE["variant"] = req
    return mi


def active_variant() -> str | None:
    """The variant selected in this process so far (None before :func:`mitsuba`)."""
    return _STATE["variant"]  # type: ignore[return-value]


def is_vectorised(variant: str) -> bool:
    """True for JIT (array) variants, False for scalar ones."""
    return not variant.startswith("scalar")
