# The body controller's gains (Eq. 45) on the paper's lemniscate (2 m, 15 deg/s), trot: RMS path
# error after the first 5 s of walking, k_x = k_y against k_theta. Two minutes on two cores:
#   .venv/bin/python -m quadctl sweep tools/sweeps/body_gains.yaml
name: body_gains
duration: 20
args: [--gait, trot]
parameters:
  k_xy: [0.3, 0.55, 0.8, 1.1]
  k_theta: [2.0, 3.5, 5.0]
command:
  - --set
  - "body_controller.k_x={k_xy}"
  - --set
  - "body_controller.k_y={k_xy}"
  - --set
  - "body_controller.k_theta={k_theta}"
success: "falls == 0 and rms_path_error < 0.05"
figures:
  - {type: map, x: k_theta, y: k_xy, value: rms_path_error}
  - {type: map, x: k_theta, y: k_xy, value: success}
  - {type: line, x: k_xy, y: rms_path_error, group: k_theta}
