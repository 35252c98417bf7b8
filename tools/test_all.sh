#!/usr/bin/env bash
# Runs every test: the C++ physics checks (ctest) and the Python suite (pytest), set-up included.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
ctest --test-dir build --output-on-failure -j "$(nproc)"
"${AFRLIFT_VENV:-.venv}/bin/python" -m pytest -q "$@"
