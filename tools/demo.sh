#!/usr/bin/env bash
# Front door #1: set everything up (idempotent) and run the main demo: the Go1 in MuJoCo stands
# up and trots one loop of the paper's Bernoulli lemniscate (2 m, 15 deg/s) with the paper's
# gains, headless and as fast as possible; then the figures. Everything goes to out/demo/:
#   run.lcm (LCM log of every telemetry message), summary.json, the paper's figures from the log
#   (path, body, feet, foot errors, torques, gait diagram, timing, modes), report.html, and the
#   Bezier step checker's figures in out/demo/bezier/, run.mcap (the log for Foxglove) and run.mp4
#   (the run replayed in 3D).
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
cd "$repo"
bash tools/setup.sh
mkdir -p out/demo
echo "[demo] quadctl sim: stand up, trot one lemniscate loop"
build/quadctl sim --no-lcm --duration 30 --gait trot --log out/demo/run.lcm --summary out/demo/summary.json
echo
echo "[demo] figures and the run report from the log"
.venv/bin/python -m quadctl plot out/demo/run.lcm --out out/demo
.venv/bin/python -m quadctl report out/demo/run.lcm --summary out/demo/summary.json --out out/demo/report.html
echo
echo "[demo] the log as MCAP for Foxglove (docs/foxglove.md)"
.venv/bin/python -m quadctl export out/demo/run.lcm --mcap out/demo/run.mcap
echo
echo "[demo] the run in 3D (MuJoCo offscreen, headless; docs/replay.md): out/demo/run.mp4"
.venv/bin/python -m quadctl replay out/demo/run.lcm --video out/demo/run.mp4
echo
echo "[demo] the step curves of this configuration (Bezier step checker)"
.venv/bin/python -m quadctl bezier --body-velocity 0.2 0.0 0.2 --out out/demo/bezier
