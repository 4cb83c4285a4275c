#!/usr/bin/env bash
# Front door #2: set everything up (idempotent) and run every test: the C++ tests through ctest,
# then the pytest suites. Exit status is non-zero if anything fails.
#   QUADCTL_JOBS             ctest's parallel tests (default: the number of cores)
#   QUADCTL_PYTEST_WORKERS   pytest-xdist workers (default: twice the cores: most of the suite's
#                            time is live processes pacing themselves in real time, not computing;
#                            1 runs the suite in this process, serially)
# Further arguments go to pytest (e.g. -k NAME, or -x). Skipped tests are listed with their reason
# (-rs): the ROS 2 bridge's tests skip without the optional wheels (tools/setup.sh --ros2).
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
cd "$repo"
SECONDS=0
bash tools/setup.sh --test
echo "[test] set-up and build: $SECONDS s"
cores=$(nproc)
jobs=${QUADCTL_JOBS:-$cores}
workers=${QUADCTL_PYTEST_WORKERS:-$((2 * cores))}
echo "[test] C++ tests (ctest, $jobs at a time)"
SECONDS=0
ctest --test-dir build --output-on-failure -j"$jobs"
echo "[test] ctest: $SECONDS s"
echo "[test] Python tests (pytest, $workers workers)"
xdist=()
[ "$workers" -gt 1 ] && xdist=(-n "$workers")
SECONDS=0
rc=0
.venv/bin/python -m pytest -q -rs "${xdist[@]}" tests/python "$@" || rc=$?
echo "[test] pytest: $SECONDS s"
exit "$rc"
