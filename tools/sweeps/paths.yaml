# Path following in both gaits (issue 29; docs/terrain-and-pushes.md, "Following paths"): the
# RMS distance of the robot frame from the reference after the first 5 s of walking, on ground
# truth, for the paper's lemniscate and circles of radius 0.5 and 1.0 m at 0.2 m/s, with each
# piece of ours on or off, on MuJoCo's exact state and on the estimator with the go1 sensor model.
#   .venv/bin/python -m quadctl sweep tools/sweeps/paths.yaml            # 48 runs, ~3 min
# law paper: the path follower as before issue 29 (Eq. 43-47 on the path's own clock, the twist
# open loop); loop: velocity_loop.path_follower (the inner rate loop) alone; scaling:
# body_controller.path_time_scaling (Eq. P1) alone; ours: the defaults (both).
# Run from the repository (the path files are relative to it). Goal: RMS <= 3 cm.
name: paths
duration: 40
args: []
parameters:
  law: [paper, loop, scaling, ours]
  gait: [trot, walk]
  path: [lemniscate, circle_r0.5, circle_r1.0]
  sensors: [ideal, go1]
trials: 1
seed: 29
command:
  - --gait
  - "{gait}"
  - --path
  - "tools/sweeps/paths/{path}.yaml"
  - --set
  - "velocity_loop.path_follower={'true' if law == 'loop' or law == 'ours' else 'false'}"
  - --set
  - "body_controller.path_time_scaling={'true' if law == 'scaling' or law == 'ours' else 'false'}"
  - --set
  - "sensors.model={sensors}"
  - --set
  - "controller.pose_source={'ground_truth' if sensors == 'ideal' else 'estimator'}"
success: "not fell and rms_path_error_ground_truth <= 0.03"
figures:
  - {type: table, x: law, y: path, value: rms_path_error_ground_truth}
  - {type: table, x: law, y: gait, value: success}
  - {type: map, x: law, y: path, value: rms_path_error_ground_truth}
