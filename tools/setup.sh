#!/usr/bin/env bash
# Installs everything afrlift needs on a Debian machine and builds the DEM core.
# Makes and uses its own virtual environment, .venv/ (plain Debian's Python refuses pip
# installs and has no `python`). Idempotent: what is already present is not fetched again.
set -euo pipefail
cd "$(dirname "$0")/.."

SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
debs=(cmake g++ libeigen3-dev python3-venv)
[ -n "${AFRLIFT_WITH_CHROMIUM:-1}" ] && [ "${AFRLIFT_WITH_CHROMIUM:-1}" != 0 ] && debs+=(chromium)
missing=()
for p in "${debs[@]}"; do dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p"); done
# python3-venv is Debian's: a Python built elsewhere (pyenv, conda) has venv already.
if printf '%s\n' "${missing[@]}" | grep -qx python3-venv && python3 -c 'import venv, ensurepip' 2>/dev/null; then
  missing=("${missing[@]/python3-venv}")
fi
missing=($(printf '%s\n' "${missing[@]}" | grep -v '^$' || true))
if [ ${#missing[@]} -gt 0 ]; then
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

VENV="${AFRLIFT_VENV:-.venv}"
[ -x "$VENV/bin/python" ] || python3 -m venv "$VENV"
PY="$VENV/bin/python"
# torch is declared as a range so a user's CUDA or newer build is kept; only where none is
# importable does the set-up install the CPU build that lies on the machine's disk.
"$PY" -c 'import torch' 2>/dev/null || "$PY" -m pip install -q --disable-pip-version-check "torch==2.13.0"
"$PY" -m pip install -q --disable-pip-version-check -e ".[test,sb3,ray,submitit,tensorboard]"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j "$(nproc)" >/dev/null
