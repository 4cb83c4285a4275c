#!/usr/bin/env bash
# Front door #1: set everything up (idempotent) and run the demo. For now the demo is the Bezier
# step checker: the paper's Fig. 2 step, and a body velocity taken through the whole chain
# (body kinematics -> Algorithm 1 -> four step curves); figures go to out/demo/.
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
cd "$repo"
bash tools/setup.sh
echo "[demo] one step as in the paper's Fig. 2 (d = 100 mm, h = 60 mm, 1 Hz)"
.venv/bin/python -m quadctl bezier --length 0.10 --height 0.06 --frequency 1.0 --out out/demo/step
echo
echo "[demo] body twist v_rx = 0.2 m/s, v_ry = 0.05 m/s, omega_r = 0.3 rad/s through the chain"
.venv/bin/python -m quadctl bezier --body-velocity 0.2 0.05 0.3 --out out/demo/body
echo
echo "[demo] figures in out/demo/step and out/demo/body"
