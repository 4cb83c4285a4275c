# Lateral and longitudinal pushes while trotting at 0.2 m/s on flat ground (command mode, the
# velocity loop and recovery on, the defaults): a 0.1 s world-frame force on the trunk at a random time in one
# gait cycle (4.0-4.5 s, so at a random phase), 3 seeded trials a cell. Success: no fall.
#   .venv/bin/python -m quadctl sweep tools/sweeps/push_map.yaml        # 60 runs
name: push_map
duration: 9
args: [--standing, --gait, trot, --velocity, "0.2", "0", "0"]
parameters:
  force: [40, 80, 120, 160]
  direction_deg: [0, 45, 90, 135, 180]   # 0 = forward, 90 = to the left; the right side mirrors it
  at: {uniform: [4.0, 4.5]}
trials: 3
seed: 1
command:
  - --push
  - "{at}:{force*cos(radians(direction_deg))},{force*sin(radians(direction_deg))},0:0.1"
success: "not fell"
figures:
  - {type: map, x: direction_deg, y: force, value: success}
  - {type: map, x: direction_deg, y: force, value: max_roll}
