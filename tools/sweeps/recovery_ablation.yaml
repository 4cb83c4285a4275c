# What each recovery feature adds (docs/terrain-and-pushes.md, "Recovery"): the cases of
# tools/sweeps/robustness.yaml (step, ramp, push) with the defaults but recovery off (the velocity loop alone) or one
# feature off (Eq. R3 swing clearance 0, Eq. R1 attitude hold off, Eq. R2 step placement off),
# 10 seeded trials per cell.
#   .venv/bin/python -m quadctl sweep tools/sweeps/recovery_ablation.yaml        # 120 runs
name: recovery_ablation
duration: 20
args: [--standing, --gait, trot, --velocity, "0.2", "0", "0", --set, terrain.step_height=0.05,
       --set, terrain.length=1.0]
parameters:
  case: [step5, ramp10, push60]
  without: [recovery, swing_clearance, attitude_hold, step_placement]
  start: {uniform: [0.8, 1.3]}
  at: {uniform: [8.0, 9.0]}
  side: {choice: [-1, 1]}
trials: 10
seed: 14
command:
  - --terrain
  - "{'step' if case == 'step5' else ('ramp' if case == 'ramp10' else 'flat')}"
  - --set
  - "terrain.start={start}"
  - --set
  - "{'recovery.swing_clearance=0' if without == 'swing_clearance' else ('recovery.enabled=false' if without == 'recovery' else 'recovery.' + without + '=false')}"
  - "{'--push' if case == 'push60' else '--set'}"
  - "{at if case == 'push60' else 'sim.payload_mass=0'}{':0,' if case == 'push60' else ''}{60 * side if case == 'push60' else ''}{',0:0.1' if case == 'push60' else ''}"
success: "not fell and (case == 'push60' or walk_end_x > start + 1.0)"
figures:
  - {type: map, x: without, y: case, value: success}
