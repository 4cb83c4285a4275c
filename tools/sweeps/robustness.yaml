# The README's robustness table (issue 14): the trot at 0.2 m/s in command mode over terrain and
# through a lateral push, the paper's law against ours, 20 seeded trials a cell.
#   .venv/bin/python -m quadctl sweep tools/sweeps/robustness.yaml         # 240 runs
# law paper: the paper's chain open loop (velocity_loop.enabled false); ours: the defaults.
# case: flat ground; a 5 cm step (a box 1 m long: up, then down); a 10 deg ramp (then a plateau);
# rough ground (a seeded 2 cm heightfield); a slippery patch (sliding friction 0.2); flat ground
# and a 60 N x 0.1 s sideways push (to a random side at a random gait phase). The feature's near
# edge is drawn in [0.8, 1.3] m, so the feet meet it at a random phase.
# Success: no fall, and the trunk ends 0.3 m past the feature's far edge (start + 1.3 m).
name: robustness
duration: 18
args: [--standing, --gait, trot, --velocity, "0.2", "0", "0"]
parameters:
  law: [paper, ours]
  case: [flat, step, ramp, rough, slippery, push]
  start: {uniform: [0.8, 1.3]}
  rough_seed: {integers: [1, 1000]}
  at: {uniform: [4.0, 4.5]}
  side: {choice: [-1, 1]}
trials: 20
seed: 14
command:
  - --set
  - "velocity_loop.enabled={'true' if law == 'ours' else 'false'}"
  - --terrain
  - "{'flat' if case == 'push' else case}"
  - --set
  - "terrain.start={start}"
  - --set
  - "terrain.rough_seed={rough_seed}"
  - --push
  - "{at}:0,{60 * side if case == 'push' else 0},0:0.1"
success: "not fell and displacement > start + 1.3"
figures:
  - {type: table, x: law, y: case, value: success}
  - {type: table, x: law, y: case, value: max_roll}
  - {type: map, x: case, y: law, value: success}
