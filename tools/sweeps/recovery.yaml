# Issue 14 item 3: the trot at 0.2 m/s (command mode) over a 5 cm step, up a 10 deg ramp, and
# through a 60 N x 0.1 s sideways push, with the paper's law (velocity_loop and recovery off) and
# ours (the defaults), 20 seeded trials per cell (docs/terrain-and-pushes.md, "Recovery").
# Per trial: the feature's near edge uniform in [0.8, 1.3] m (the feet meet it at a random gait
# phase), the push's time uniform over one gait cycle and its side (left or right) drawn.
# Success: no fall and, on terrain, the trunk past the feature's far end (start + length, 1 m).
#   .venv/bin/python -m quadctl sweep tools/sweeps/recovery.yaml        # 120 runs
name: recovery
duration: 20
args: [--standing, --gait, trot, --velocity, "0.2", "0", "0", --set, terrain.step_height=0.05,
       --set, terrain.length=1.0]
parameters:
  case: [step5, ramp10, push60]
  law: [paper, ours]
  start: {uniform: [0.8, 1.3]}
  at: {uniform: [8.0, 9.0]}
  side: {choice: [-1, 1]}
trials: 20
seed: 14
command:
  - --terrain
  - "{'step' if case == 'step5' else ('ramp' if case == 'ramp10' else 'flat')}"
  - --set
  - "terrain.start={start}"
  - --set
  - "velocity_loop.enabled={'false' if law == 'paper' else 'true'}"
  - --set
  - "recovery.enabled={'false' if law == 'paper' else 'true'}"
  - "{'--push' if case == 'push60' else '--set'}"
  - "{at if case == 'push60' else 'sim.payload_mass=0'}{':0,' if case == 'push60' else ''}{60 * side if case == 'push60' else ''}{',0:0.1' if case == 'push60' else ''}"
success: "not fell and (case == 'push60' or walk_end_x > start + 1.0)"
figures:
  - {type: map, x: law, y: case, value: success}
  - {type: map, x: law, y: case, value: max_roll}
