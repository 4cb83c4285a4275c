# The robustness table of docs/terrain-and-pushes.md (issue 14): the trot at 0.2 m/s in command
# mode over terrain and through a lateral push, the paper's law against ours, 20 seeded trials a
# cell.
#   .venv/bin/python -m quadctl sweep tools/sweeps/robustness.yaml         # 240 runs
# law paper: the paper's chain open loop (velocity_loop and recovery off); ours: the defaults.
# case: flat ground; a 5 cm step (a box 1 m long: up, then down); a 10 deg ramp (then a plateau);
# rough ground (a seeded 2 cm heightfield); a slippery patch (sliding friction 0.2); flat ground
# and a 60 N x 0.1 s sideways push (to a random side, at a random time in [8, 9] s: a random gait
# phase, the loops settled). The feature's near edge is drawn in [0.8, 1.3] m, so the feet meet
# it at a random phase. Success: no fall, and the trunk's last walking position is past the
# feature's far edge (start + 1 m; the same rule on flat ground and for the push).
name: robustness
duration: 20
args: [--standing, --gait, trot, --velocity, "0.2", "0", "0"]
parameters:
  law: [paper, ours]
  case: [flat, step, ramp, rough, slippery, push]
  start: {uniform: [0.8, 1.3]}
  rough_seed: {integers: [1, 1000]}
  at: {uniform: [8.0, 9.0]}
  side: {choice: [-1, 1]}
trials: 20
seed: 14
command:
  - --set
  - "velocity_loop.enabled={'true' if law == 'ours' else 'false'}"
  - --set
  - "recovery.enabled={'true' if law == 'ours' else 'false'}"
  - --terrain
  - "{'flat' if case == 'push' else case}"
  - --set
  - "terrain.start={start}"
  - --set
  - "terrain.rough_seed={rough_seed}"
  - --push
  - "{at}:0,{60 * side if case == 'push' else 0},0:0.1"
success: "not fell and walk_end_x > start + 1.0"
figures:
  - {type: table, x: law, y: case, value: success}
  - {type: table, x: law, y: case, value: max_roll}
  - {type: map, x: case, y: law, value: success}
