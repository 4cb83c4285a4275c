# Issue 29's harder cases (docs/terrain-and-pushes.md, "Higher steps and stronger pushes"): the
# trot at 0.2 m/s in command mode over a 7 cm step and through a 100 N x 0.1 s push sideways,
# forward and diagonally (to a random side, at a random time in [8, 9] s), 20 seeded trials a
# case, with the defaults. Goal: each case survived in >= 95 % of the trials (met with Eq. R1a and
# R4, 2026-12-24: 20/20 each; docs/terrain-and-pushes.md "Higher steps and stronger pushes").
#   .venv/bin/python -m quadctl sweep tools/sweeps/hard_cases.yaml        # 80 runs, ~2 min
# Success: no fall, and the trunk's last walking position past the feature's far edge (start +
# 1 m; the same rule on flat ground for the pushes), as in tools/sweeps/robustness.yaml.
name: hard_cases
duration: 20
args: [--standing, --gait, trot, --velocity, "0.2", "0", "0"]
parameters:
  law: [ours]                    # the defaults (a column for the tables)
  case: [step7, push_sideways, push_forward, push_diagonal]
  start: {uniform: [0.8, 1.3]}
  at: {uniform: [8.0, 9.0]}
  side: {choice: [-1, 1]}
trials: 20
seed: 29
command:
  - --terrain
  - "{'step' if case == 'step7' else 'flat'}"
  - --set
  - "terrain.step_height=0.07"
  - --set
  - "terrain.start={start}"
  - --push
  - "{at}:{0 if case == 'step7' else (100 if case == 'push_forward' else (70.71 if case == 'push_diagonal' else 0))},{0 if case == 'step7' or case == 'push_forward' else (100 * side if case == 'push_sideways' else 70.71 * side)},0:0.1"
success: "not fell and walk_end_x > start + 1.0"
figures:
  - {type: table, x: law, y: case, value: success}
  - {type: table, x: law, y: case, value: max_roll}
