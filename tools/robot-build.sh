#!/usr/bin/env bash
# The robot build (docs/real-robot.md, "On the robot's computer"): the executable with go1-low,
# go1-high, config and doctor only (-DQUADCTL_SIMULATION=OFF: no MuJoCo, no emulator, no Python
# module) in build-robot/, its C++ tests (those that need no MuJoCo), its .deb (cpack), and the
# tests of the install and the package from a temporary prefix (tests/python/test_robot_computer.py,
# which drives the robot build's go1-low against the full build's emulator). CI runs it after the
# main tests (.ci/run); it needs tools/setup.sh --test done (build/ and .venv/).
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
cd "$repo"
jobs=${QUADCTL_JOBS:-$(nproc)}
SECONDS=0
cmake -S . -B build-robot -DCMAKE_BUILD_TYPE=Release -DQUADCTL_SIMULATION=OFF >/dev/null
cmake --build build-robot -j"$jobs"
echo "[robot] build: $SECONDS s"
SECONDS=0
ctest --test-dir build-robot --output-on-failure -j"$jobs"
echo "[robot] ctest: $SECONDS s"
SECONDS=0
rm -f build-robot/quadctl-robot_*.deb
(cd build-robot && cpack -G DEB >/dev/null)
ls build-robot/quadctl-robot_*.deb
echo "[robot] package: $SECONDS s"
SECONDS=0
.venv/bin/python -m pytest -q tests/python/test_robot_computer.py "$@"
echo "[robot] install and package tests: $SECONDS s"
