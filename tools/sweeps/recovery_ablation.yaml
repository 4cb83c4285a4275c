# What each recovery feature adds (docs/terrain-and-pushes.md, "Recovery"): the cases of
# tools/sweeps/robustness.yaml (5 cm step, 10 deg ramp, 60 N push) and of tools/sweeps/hard_cases.yaml
# (7 cm step, 100 N x 0.1 s pushes sideways, forward, diagonally) with the defaults (without:
# nothing), recovery off (the velocity loop alone) or one feature off (Eq. R3 swing clearance 0,
# Eq. R1 attitude hold, Eq. R1a, Eq. R2 step placement, Eq. R4 terrain following), 10 seeded
# trials per cell.
#   .venv/bin/python -m quadctl sweep tools/sweeps/recovery_ablation.yaml        # 490 runs, ~8 min
name: recovery_ablation
duration: 20
args: [--standing, --gait, trot, --velocity, "0.2", "0", "0", --set, terrain.length=1.0]
parameters:
  case: [step5, ramp10, push60, step7, push100_sideways, push100_forward, push100_diagonal]
  without: [nothing, recovery, swing_clearance, attitude_hold, attitude_swing_height_only, step_placement,
            terrain_following]
  start: {uniform: [0.8, 1.3]}
  at: {uniform: [8.0, 9.0]}
  side: {choice: [-1, 1]}
trials: 10
seed: 14
command:
  - --terrain
  - "{'step' if case == 'step5' or case == 'step7' else ('ramp' if case == 'ramp10' else 'flat')}"
  - --set
  - "terrain.start={start}"
  - --set
  - "terrain.step_height={0.07 if case == 'step7' else 0.05}"
  - --set
  - "{'recovery.swing_clearance=0' if without == 'swing_clearance' else ('recovery.enabled=false' if without == 'recovery' else ('sim.payload_mass=0' if without == 'nothing' else 'recovery.' + without + '=false'))}"
  - --push
  - "{at}:{100 if case == 'push100_forward' else (70.71 if case == 'push100_diagonal' else 0)},{60 * side if case == 'push60' else (100 * side if case == 'push100_sideways' else (70.71 * side if case == 'push100_diagonal' else 0))},0:0.1"
success: "not fell and walk_end_x > start + 1.0"
figures:
  - {type: map, x: without, y: case, value: success}
  - {type: table, x: without, y: case, value: success}
