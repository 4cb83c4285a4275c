#!/usr/bin/env bash
# Front door #2: set everything up (idempotent) and run every test: the C++ tests through ctest,
# then the pytest suites. Exit status is non-zero if anything fails.
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
cd "$repo"
bash tools/setup.sh --test
echo "[test] C++ tests (ctest)"
ctest --test-dir build --output-on-failure
echo "[test] Python tests (pytest)"
.venv/bin/python -m pytest -q tests/python "$@"
