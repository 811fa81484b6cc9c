"""Variant selection and LLVM discovery (the system LLVM 15 must never be used)."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from render import backend
from render.backend import BackendError, find_libllvm, llvm_version, requested_variant


@pytest.mark.parametrize(
    "path, version",
    [
        ("/usr/lib/x86_64-linux-gnu/libLLVM-19.so", 19),
        ("/usr/lib/x86_64-linux-gnu/libLLVM-15.so.1", 15),
        ("/usr/lib/llvm-17/lib/libLLVM.so", 17),
        ("/usr/lib64/libLLVM.so.18.1", 18),
        ("/usr/lib/libfoo.so", None),
    ],
)
def test_llvm_version_from_path(path, version):
    assert llvm_version(path) == version


def test_find_libllvm_prefers_newest_usable(tmp_path, monkeypatch):
    for name in ("libLLVM-14.so", "libLLVM-15.so", "libLLVM-17.so", "libLLVM-19.so.1"):
        (tmp_path / name).write_bytes(b"")
    monkeypatch.setattr(backend, "LLVM_GLOBS", (str(tmp_path / "libLLVM-*.so*"),))
    assert find_libllvm() == str(tmp_path / "libLLVM-19.so.1")
    (tmp_path / "libLLVM-17.so").unlink()
    (tmp_path / "libLLVM-19.so.1").unlink()
    assert find_libllvm() is None  # 14 and 15 are not usable


def test_requested_variant(monkeypatch):
    monkeypatch.delenv(backend.ENV_VARIANT, raising=False)
    assert requested_variant() == "auto"
    monkeypatch.setenv(backend.ENV_VARIANT, "scalar_rgb")
    assert requested_variant() == "scalar_rgb"
    assert requested_variant("llvm_ad_rgb") == "llvm_ad_rgb"
    with pytest.raises(BackendError, match="unknown variant 'llvm_rgb'"):
        requested_variant("llvm_rgb")


def _run_isolated(code: str) -> subprocess.CompletedProcess:
    env = {
        k: v for k, v in os.environ.items() if k not in ("DRJIT_LIBLLVM_PATH", backend.ENV_VARIANT)
    }
    return subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
        cwd=os.path.dirname(os.path.dirname(__file__)),
    )


def test_falls_back_to_scalar_with_one_log_line_when_no_llvm():
    res = _run_isolated(
        "import logging; logging.basicConfig()\n"
        "import render.backend as b; b.LLVM_GLOBS = (); b._gpu_present = lambda: False\n"
        "print(b.mitsuba().variant())"
    )
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip() == "scalar_rgb"
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "no usable libLLVM >= 16" in lines[0]


def test_explicit_llvm_without_llvm_is_one_clear_error():
    res = _run_isolated(
        "import render.backend as b; b.LLVM_GLOBS = ()\n"
        "try:\n    b.mitsuba('llvm_ad_rgb')\nexcept b.BackendError as e:\n    print(e)"
    )
    assert res.returncode == 0, res.stderr
    assert "llvm_ad_rgb needs a shared libLLVM >= 16" in res.stdout


@pytest.mark.skipif(find_libllvm() is None, reason="no libLLVM >= 16 installed here")
def test_auto_picks_llvm_when_available_and_no_gpu():
    res = _run_isolated(
        "import render.backend as b; b._gpu_present = lambda: False\nprint(b.mitsuba().variant())"
    )
    assert res.stdout.strip() == "llvm_ad_rgb", res.stderr
