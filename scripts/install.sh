#!/usr/bin/env bash
# Install everything the project needs into ./.venv (idempotent).
#  1. Debian's libllvm19 where the machine allows (root + apt-get), because
#     Mitsuba's llvm_ad_rgb variant needs libLLVM >= 16 and the system's
#     LLVM 15 crashes it. Without it the project still runs on scalar_rgb.
#  2. A virtual environment with the project (editable) and its test tools.
set -euo pipefail
cd "$(dirname "$0")/.."
PYTHON=${PYTHON:-python3}

have_llvm() {
  for f in /usr/lib/*/libLLVM-*.so* /usr/lib/*/libLLVM.so.* /usr/lib/llvm-*/lib/libLLVM*.so*; do
    [ -e "$f" ] || continue
    case "$f" in
      *LLVM-1[6-9]*|*LLVM-[2-9][0-9]*|*LLVM.so.1[6-9]*|*LLVM.so.[2-9][0-9]*) return 0 ;;
      */llvm-1[6-9]/*|*/llvm-[2-9][0-9]/*) return 0 ;;
    esac
  done
  return 1
}

if ! have_llvm; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    echo "install: libLLVM >= 16 not found; installing Debian's libllvm19"
    export DEBIAN_FRONTEND=noninteractive
    apt-get install -y -q libllvm19 >/dev/null 2>&1 \
      || { apt-get update -q >/dev/null 2>&1 && apt-get install -y -q libllvm19 >/dev/null; } \
      || echo "install: could not install libllvm19; Mitsuba will use scalar_rgb (slower)"
  else
    echo "install: no libLLVM >= 16 and not root/apt: Mitsuba will use scalar_rgb (slower)."
    echo "install: to enable llvm_ad_rgb: apt-get install libllvm19 (or set DRJIT_LIBLLVM_PATH)"
  fi
fi

if [ ! -x .venv/bin/python ]; then
  "$PYTHON" -m venv .venv
fi
.venv/bin/python -m pip install -q --disable-pip-version-check --upgrade pip
.venv/bin/python -m pip install -q --disable-pip-version-check -e '.[test,dask]'
# The editable install leaves the project's own modules without bytecode, and where
# Python may not write it (PYTHONDONTWRITEBYTECODE=1) every command would compile them
# again at each start (~80 ms of detect-waterline's 0.3 s budget): compile them once.
.venv/bin/python -m compileall -q -j 0 detector scenes render groundtruth sweeps realdata >/dev/null
echo "install: ok ($(.venv/bin/python -c 'import mitsuba, drjit; print("mitsuba", mitsuba.__version__, "drjit", drjit.__version__)'))"
