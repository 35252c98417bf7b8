#!/usr/bin/env bash
# Runs every test: the C++ physics checks (ctest) and the Python suite (pytest).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
ctest --test-dir build --output-on-failure -j "$(nproc)"
python3 -m pytest -q "$@"
