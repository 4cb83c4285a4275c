# quadctl run configuration for the Unitree Go1. Every gain and gait parameter lives here (robot
# geometry and inertia live in the model files). Values are the paper's (Pedro et al., Sensors
# 2024) unless a comment says otherwise. Every key is required; unknown keys are errors.
model:
  urdf: go1.urdf                 # controller model, relative to this file
  mjcf: scene.xml                # MuJoCo scene, relative to this file
  # Reflected rotor inertia N^2 I_rotor [kg m^2] (hip, thigh, calf) added to M(q); must equal the
  # MJCF joint armature (docs/model-choices.md). [0, 0, 0] turns it off.
  rotor_armature: [0.00403, 0.00403, 0.00906]

gait:
  type: trot                     # walk (static walk, lateral sequence) | trot
  occupancy: 0.8                 # beta_t, duty factor of each foot (Sec. 2.4, Fig. 4)
  curve_support_share: 0.6       # beta_u, support share of the Bezier parameter (Sec. 2.4)
  # Step height h [m]. Ours: the paper's Fig. 2 value. Its simulations used 0.175 m, which at
  # 2 Hz and 0.18 m steps needs 1.7x the joint velocity limit (python -m quadctl bezier).
  step_height: 0.06
  base_height: 0.30              # trunk height above the feet [m] (Sec. 4.1)
  max_step_length: 0.18          # cp_max of Algorithm 1 [m]
  min_frequency: 1.0             # Algorithm 1 [Hz]
  max_frequency: 2.0             # Algorithm 1 [Hz]
  # Ours: the step curve gets d beta_t / 1.4 instead of Eq. 21's d = v / f, so its support stroke
  # (1.4 d of Eq. 19 in beta_t / f) moves the foot at v. false = the paper (1.75 v on average).
  # Not for --fixed-step. On with impedance.stance_force_feed_forward (docs/paper-notes.md items 7, 28).
  support_stroke_matches_speed: true

body_controller:
  frame: front_shoulders         # front_shoulders (Eq. 33/38, Fig. 6) | body_centre (Eq. 39/40)
  k_x: 0.55                      # Eq. 45 [1/s]
  k_y: 0.55
  k_theta: 3.5
  min_speed_for_heading: 0.05    # ours: below this |u_a| [m/s] theta_d fades to the heading (Eq. 46)
  path_time_scaling: true        # ours (Eq. P1): the path's time slows where its own twist leaves the step envelope
  path_envelope_share: 0.9       # ours (Eq. P1): the share of the step envelope the path's own twist may take

impedance:
  mode: joint_pd                 # joint_pd (Eq. 50, the paper's) | task_torque (tau_ff + tau_fb as torque)
  stiffness: [1000, 1000, 1000]  # K_xd [N/m]: a diagonal (3 numbers) or a full 3x3 matrix
  damping: [44, 44, 44]          # B_xd [N s/m]
  feed_forward: true             # tau_ff of Eq. 48
  # Ours: joint_pd also sends the off-diagonal part of J^T K J and J^T B J (Eq. 50) as feed-forward
  # torque at the tick's state. false = the paper (diagonals only). docs/paper-notes.md item 21.
  joint_coupling_feed_forward: false
  # Ours: support legs add J^T f to tau_ff, f = their share of the robot's weight (URDF total mass)
  # pushed down along the IMU's gravity, faded in/out at touchdown/lift-off and gated by measured
  # foot contact (none when suspended), so the trunk's weight is no longer carried by the K_xd
  # spring's deflection alone. false = the paper (Eq. 48 is the leg's own fixed-base dynamics). On
  # by measurement, with gait.support_stroke_matches_speed (alone it fixes the drift but doubles
  # the speed): stepping in place drifts trot 6 mm/s instead of 6 cm/s, walk 2 instead of
  # 6.9 cm/s; lemniscate 3.7 / 3.5 cm instead of 4.6 / 11.6 cm (trot / walk). docs/paper-notes.md
  # item 28.
  stance_force_feed_forward: true
  stance_force_ramp: 0.05        # ours: the stance force's fade at touchdown/lift-off and contact [s]
  inverse_epsilon: 0.02          # ours: damped J^-1 below this smallest singular value [m/rad]
  inverse_lambda_max: 0.02       # ours: its largest damping [m/rad]

controller:
  stand_up_duration: 2.0         # ours: lying -> standing feet [s] (minimum-jerk in foot space)
  lie_down_duration: 2.0         # ours [s]
  gait_blend_duration: 0.5       # ours: step curves fade in/out around P3 at gait start/stop [s]
  gait_switch_duration: 1.0      # ours: relative phases move between walk and trot [s]
  lying_joint_angles: [0.0, 1.14, -2.70]  # ours: foot targets of lie-down (hip, thigh, calf) [rad]
  velocity_source: path          # path (built-in path follower) | command (LCM body velocity)
  # ground_truth (simulation only) | estimator (IMU + leg kinematics, the section below; what a
  # robot runs, and go1-low's default). docs/estimation.md
  pose_source: ground_truth
  auto_walk_delay: 1.0           # ours: with --start walk, standing time before the gait starts [s]

safety:
  max_tilt: 0.7                  # ours: roll or pitch beyond this [rad] is a fall -> damping
  joint_limit_margin: 0.1        # ours: a measured joint angle this far [rad] past its URDF limit -> damping
  command_timeout: 0.5           # no velocity command for this long [s] -> stop walking, stand
  max_stale_ticks: 20            # ours: ticks (1 ms) without a fresh robot state (lost packets) -> damping
  # ours: |v_x| [m/s], |v_y| [m/s], |omega_z| [rad/s] accepted. Each must be within the step envelope
  # of the gait limits (max_step_length x max_frequency = 0.36 m/s for the fastest leg): 0.36 m/s,
  # 0.36 m/s, 0.907 rad/s alone with the front_shoulders frame (a larger value is refused). A twist
  # within these but beyond the envelope combined (say forward and turning) is scaled down as a
  # whole, direction kept, and reported (velocity_capped). docs/design.md, "The step envelope".
  max_velocity: [0.36, 0.3, 0.9]

velocity_loop:                   # ours: the commanded twist held closed-loop (docs/design.md, "The velocity loop")
  # In command mode (controller.velocity_source command, --velocity) and, with path_follower, under
  # the path follower (inside Eq. 45's pose loop); never for --fixed-step. A PI per axis [v_x, v_y, omega_z] on the twist measured from the pose source's
  # estimate at the robot frame's point, added to the twist the gait plans (within the step
  # envelope), and a heading hold at zero yaw-rate command. false = the paper (open loop).
  enabled: true
  # Also in the static walk (false: the trot only). Measured: the walk within 4.3 % of the command
  # and 1.6 deg per 10 s of heading drift, where open loop it was off by up to 20 % and 18 deg.
  static_walk: true
  path_follower: true            # also under the path follower, inside Eq. 45's pose loop (false: command mode only)
  filter_time_constant: 0.5      # tau_f [s]: low-pass of the measured twist (the gaits' step-frequency sway)
  kp: [0.0, 0.0, 0.0]            # k_p per axis [1]; 0.2 (with tau_f 0.25 s) made the walk sway and fall backwards
  ki: [1.0, 1.0, 1.0]            # k_i per axis [1/s]
  integrator_limit: [0.15, 0.15, 0.5]  # |I| per axis [m/s, m/s, rad/s]
  heading_gain: 0.3              # k_psi [1/s]: yaw rate commanded per rad of heading error at zero omega_z
  position_gain: 0.3             # Eq. V3b k_pos [1/s]: velocity per m of position error at zero v_x, v_y; 0 = off
  position_hold_speed: 0.03      # Eq. V3b [m/s]: the place is taken once the filtered speed is at most this
  settle_time: 1.5               # [s] after a gait start or switch before integrating (the robot accelerates)
  response_time: 0.3             # tau_r [s]: the gait's lag from a planned to an achieved twist (reference model)

recovery:                        # ours: on a step, a slope, after a push (docs/terrain-and-pushes.md, "Recovery")
  # Command mode and the trot only (never the path follower: the demo is the paper's law). Each
  # feature changes what the gait plans (the swing height, the foot references). false = the paper.
  enabled: true
  attitude_hold: true            # Eq. R1: the feet's references turned against the IMU's roll and pitch
  attitude_gain: 1.0             # k_a [1]: the fraction of the tilt turned
  attitude_limit: 0.2            # [rad] per axis
  attitude_swing_height_only: true  # Eq. R1a: a swing foot's height turned, its landing point not (pushes)
  step_placement: true           # Eq. R2: the landing point moved by k_r (v_measured - v_planned) (Raibert)
  placement_gain: 0.1            # k_r [s]
  placement_limit: 0.05          # [m] per axis
  placement_decided_at: 0.8      # Eq. R2a, stepping in place: the swing's progress from which the landing point stays
  swing_clearance: 0.04          # Eq. R3 [m]: added to gait.step_height (0.06 -> 0.10); 0 = off
  terrain_following: true        # Eq. R4: each foot's stance height follows the ground under it (R4a: early touchdown)
  terrain_time_constant: 0.05    # Eq. R4 tau_g [s]: the low-pass of a foot's ground height in contact
  terrain_search_depth: 0.03     # Eq. R4b d_s [m]: a stance foot without contact reaches this far below itself
  terrain_limit: 0.06            # Eq. R4 [m]: |g_i - mean(g)| clamped (a 7 cm step needs 5.3 cm)

estimator:                       # ours: LegInertialOdometry (docs/estimation.md), all figures 1-sigma
  accelerometer_noise: 0.5       # [m/s^2 per sqrt(Hz)] velocity process noise (IMU noise, tilt error, offset)
  foot_slip_noise: 0.002         # [m per sqrt(s)] a stance foot's process noise
  swing_noise_scale: 10000       # noise factor 1 + scale (1 - contact probability) of a foot
  kinematics_noise: 0.005        # [m] leg forward kinematics
  foot_velocity_noise: 0.05      # [m/s] a stance foot's velocity (joint velocity noise through J)
  foot_height_noise: 0.005       # [m] stance feet on flat ground at z = 0
  foot_radius: 0.02              # [m] foot centre above the ground (go1.urdf)
  gyro_bias_window: 10.0         # [s] of stillness (standing or lying) the gyro bias averages over
  still_rate: 0.05               # [rad/s] corrected gyro rate below which a standing trunk is still
  max_velocity_std: 0.5          # [m/s] velocity uncertainty beyond which the estimate is not valid
  max_speed: 3.0                 # [m/s] estimated speed beyond which the estimate is not valid
  force_threshold_fraction: 0.35 # foot force threshold between a leg's unloaded and standing levels
  # Ours (issue 29): while walking, the gyro's z bias and the yaw corrected by the stance feet
  # (two feet down do not turn: the heading of the line between them shows the yaw error).
  # false = the yaw integrated with the still-time bias alone. On by measurement (go1 sensors,
  # 60 s trot at 0.2 m/s: yaw error 0.57 -> 0.06 deg; the walk and the lemniscates no worse).
  # docs/estimation.md item 6.
  yaw_from_legs: true
  gyro_noise: 2.4e-4             # [rad/s per sqrt(Hz)] the gyro's white noise
  gyro_bias_walk: 2.0e-5         # [rad/s^2 per sqrt(Hz)] the gyro bias's random walk
  stance_heading_noise: 1.0e-4   # [rad] one stance interval's heading error of two feet (slip)
  stance_turn_noise: 0.02        # [1] its part per radian the trunk turns meanwhile (feet scrub)
  # Ours (issue 29): a stance foot's centre state moves as its ball rolls (omega_calf x r), as
  # item 1 does for the velocity; false = held still. Off by measurement: the trot's 60 s drift
  # 1.09 -> 0.33 %, but the walk's 0.45 -> 1.35 % (it then reads ahead). docs/estimation.md item 7.
  rolling_foot_position: false
  # Ours (issue 29): a leg's kinematics and velocity noise x 1 + this x (1 - the plan's support
  # weight): touchdown and lift-off, where the foot skids, trusted less (Cheetah-Software's trust
  # window). 0 = off. On by measurement: the trot's 60 s drift 1.09 -> 0.88 %. docs/estimation.md item 8.
  contact_edge_trust: 100

path:
  type: circle
  from_start: false
  radius: 1.0
  speed: -0.3
  start_angle: 0.0
