// The whole control stack as one deterministic step (Pedro et al. 2024, Fig. 7):
//   step(robot state, latest command, time) -> 12 motor commands + telemetry + status events.
// Mode machine: Passive -> StandUp -> Stand -> Walk/Trot -> LieDown -> Passive; Damping on
// e-stop or fault. The chain: body control (Eq. 43-47) -> body kinematics (Eq. 38/40-42) ->
// Algorithm 1 / Eq. 21 -> step curves (Eq. 19-20) -> impedance (Eq. 48-50) -> motor commands.
// Safety checks run before (state) and after (commands) every step. No allocation, no I/O.
#pragma once

#include <array>
#include <limits>
#include <variant>

#include "control/controller_io.hpp"
#include "control/robot_io.hpp"
#include "core/body_controller.hpp"
#include "core/body_kinematics.hpp"
#include "core/gait.hpp"
#include "core/impedance.hpp"
#include "core/leg_model.hpp"
#include "core/reference_paths.hpp"
#include "core/step_curve.hpp"

namespace quadctl {

// Where the planar pose for the body controller comes from. Only ground truth exists so far; an
// estimator plugs in here (config controller.pose_source).
enum class PoseSource : uint8_t { GroundTruth = 0 };

// Every value comes from the run configuration (controller_settings() in app/config.hpp fills
// each field from models/go1/quadctl.yaml); the numbers are not repeated here: a field left unset
// (NaN) fails validate(). The core structs (StepLimits, BodyControllerGains, ImpedanceSettings)
// default to the paper's printed values for the bindings and unit tests; the config sets them too.
struct ControllerSettings {
  static constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();
  // gait and step curve (config "gait")
  GaitType gait = GaitType::Trot;
  double occupancy = kUnset;         // beta_t
  double curve_support_share = kUnset;  // beta_u
  double step_height = kUnset;
  double base_height = kUnset;
  StepLimits step_limits;
  // Ours (config gait.support_stroke_matches_speed, false = the paper): the step curve takes
  // d beta_t / 1.4 instead of Eq. 21's d, so the support stroke (1.4 d of Eq. 19 in beta_t / f)
  // moves the foot at the commanded leg speed v = d f. Not applied to VelocitySource::FixedStep.
  bool support_stroke_matches_speed = false;
  // body control (config "body_controller")
  BodyFrame body_frame = BodyFrame::FrontShoulders;
  BodyControllerGains body_gains;
  // legs (config "impedance")
  ImpedanceSettings impedance;
  // Ours (config impedance.stance_force_feed_forward, false = the paper): support legs add J^T f to
  // tau_ff, f their share of the robot's weight (model total mass) pushed down along the IMU's
  // gravity (stance_foot_forces). The share fades in/out over stance_force_ramp [s] after
  // touchdown / before lift-off of the planned support (stance_weight), with the measured foot
  // contact (a foot without contact, e.g. a suspended robot, gets none), and over stand-up /
  // lie-down; gait start/stop blend between the standing and the gait's weights.
  bool stance_force_feed_forward = false;
  double stance_force_ramp = kUnset;  // [s] (config impedance.stance_force_ramp)
  // mode machine (config "controller")
  double stand_up_duration = kUnset;    // [s] lying -> standing feet
  double lie_down_duration = kUnset;    // [s]
  double gait_blend_duration = kUnset;  // [s] step curves fade in/out around P3 (ours)
  double gait_switch_duration = kUnset; // [s] relative phases move walk <-> trot (ours)
  LegVector lying_joint_angles = LegVector::Constant(kUnset);  // per leg (hip, thigh, calf)
  bool auto_stand = false;              // Passive -> StandUp at the first tick, then wait in Stand
  bool auto_walk = false;               // Passive -> StandUp -> gait without commands (sim runs)
  double auto_walk_delay = kUnset;      // [s] standing before the gait starts
  VelocitySource velocity_source = VelocitySource::Path;
  PoseSource pose_source = PoseSource::GroundTruth;
  PathSpec path;                        // used when velocity_source == Path
  Eigen::Vector3d constant_velocity = Eigen::Vector3d::Zero();  // VelocitySource::Constant
  double fixed_step_length = 0.0;       // VelocitySource::FixedStep: d [m], theta [rad], f [Hz]
  double fixed_step_direction = 0.0;
  double fixed_step_frequency = 1.0;
  bool path_from_start = true;          // place the path at the robot's pose when walking starts
  // safety (config "safety")
  double max_tilt = kUnset;             // [rad] roll or pitch beyond this = fall -> Damping
  double joint_limit_margin = kUnset;   // [rad] a measured joint angle this far past a limit -> Damping
  double command_timeout = kUnset;      // [s] no velocity command -> stop walking, stand
  Eigen::Vector3d max_velocity = Eigen::Vector3d::Constant(kUnset);  // |v_x|, |v_y|, |omega_z| commands
};
void validate(const ControllerSettings& s);  // throws std::invalid_argument

// A concrete reference path by value (fixed size, no heap).
using AnyPath = std::variant<std::monostate, LemniscatePath, CirclePath, LinePath, WaypointPath>;
// The path a PathSpec describes, placed by `placement` (composed with the spec's own origin and
// rotation). Throws std::invalid_argument for an invalid spec. Does not allocate except for the
// exception on failure.
AnyPath make_path(const PathSpec& spec, const PathPlacement& placement = {});
const ReferencePath* path_of(const AnyPath& p);  // nullptr for none


constexpr int kMaxEventsPerStep = 8;  // the last slot is kept for a fault
struct ControllerOutput {
  MotorCommands commands;
  Telemetry telemetry;
  std::array<StatusEvent, kMaxEventsPerStep> events{};
  int num_events = 0;
};

class QuadrupedController {
 public:
  // The model must outlive the controller. Throws std::invalid_argument for bad settings.
  QuadrupedController(const QuadrupedModel& model, const ControllerSettings& settings);

  // One 1 kHz step. Deterministic: the same inputs give the same outputs. Never allocates.
  // Safety: if a core computation throws on bad input, the step catches it and goes to Damping.
  void step(const RobotState& state, const CommandState& command, double time, ControllerOutput& out) noexcept;

  ControlMode mode() const { return mode_; }
  GaitType gait() const { return gait_; }
  const ControllerSettings& settings() const { return settings_; }
  // Nominal (standing) foot positions in the trunk frame, legs FR, FL, RR, RL.
  const std::array<Vector3, kNumLegs>& nominal_feet() const { return nominal_feet_; }
  const BodyGeometry& body_geometry() const { return geometry_; }

 private:
  void enter(ControlMode mode, double time, ControllerOutput& out, Severity sev, const char* code,
             const char* text);
  void handle_commands(const CommandState& c, double time, ControllerOutput& out);
  bool state_is_sane(const RobotState& s, ControllerOutput& out, double time);
  void planar_pose(const RobotState& s, PlanarPose& pose) const;
  void start_gait(GaitType g, double time, ControllerOutput& out, const char* text);
  void step_unchecked(const RobotState& state, const CommandState& command, double time, ControllerOutput& out);
  bool step_envelope_reachable(double step_height);
  void apply_pending_parameters(double time, ControllerOutput& out);
  void gait_references(const RobotState& s, double time, ControllerOutput& out);
  void legs_to_commands(const RobotState& s, ControllerOutput& out, double time);
  void place_path(const RobotState& s, double time);
  void passive_commands(MotorCommands& c) const;

  const QuadrupedModel& model_;
  ControllerSettings settings_;
  std::array<Vector3, kNumLegs> nominal_feet_;
  std::array<Vector3, kNumLegs> lying_feet_;
  BodyGeometry geometry_;
  Vector3 frame_point_ = Vector3::Zero();  // robot frame of the planar model, in the trunk frame

  ControlMode mode_ = ControlMode::Passive;
  GaitType gait_;
  double mode_start_ = 0.0;
  double last_time_ = 0.0;
  bool have_time_ = false;
  uint64_t tick_ = 0;

  // command bookkeeping
  uint64_t seen_estop_seq_ = 0;
  ParameterUpdate seen_params_;  // the merged parameter state last seen (fields NaN = never sent)
  std::array<double, kNumJoints> last_saturation_event_;  // time of the last torque_limit event
  uint64_t seen_velocity_seq_ = 0, seen_mode_seq_ = 0, seen_path_seq_ = 0, seen_params_seq_ = 0;
  double last_velocity_time_ = -1e300;
  Eigen::Vector3d command_velocity_ = Eigen::Vector3d::Zero();

  // transitions: feet move from `from_feet_` to their targets
  std::array<Vector3, kNumLegs> from_feet_;
  // gait state
  double clock_phase_ = 0.0;
  std::array<double, kNumLegs> offsets_{}, offsets_from_{}, offsets_to_{};
  double switch_start_ = -1.0;
  double blend_ = 0.0;         // 0: feet at P3, 1: full step curves
  double blend_target_ = 0.0;  // where blend_ is going
  bool stopping_ = false;      // gait fading out towards Stand
  bool lie_after_stop_ = false;
  bool path_needs_placing_ = false;
  bool watchdog_tripped_ = false;
  bool auto_walk_started_ = false;
  bool auto_started_ = false;
  std::array<Vector3, kNumLegs> measured_feet_;
  ParameterUpdate pending_params_;  // step height / occupancy wait for the robot to stand
  bool params_pending_ = false;
  double walk_start_ = 0.0;    // path time origin
  std::array<StepCurve, kNumLegs> curves_;
  AnyPath path_;  // the built-in path follower's path (PathSpec made concrete; no heap)
  PathSpec path_spec_;

  // per-leg references this tick (trunk frame)
  std::array<Vector3, kNumLegs> x_d_, xd_d_, xdd_d_;
  // Ours: stance-force feed-forward. Planned support weight of each leg this tick, the fade of the
  // whole weight (stand-up / lie-down) and the measured contact of each foot, ramped in [0, 1].
  std::array<double, kNumLegs> stance_weight_{};
  double stance_scale_ = 0.0;
  std::array<double, kNumLegs> contact_ramp_{};
  std::array<Vector3, kNumLegs> stance_force_;
  std::array<LegWorkspace, kNumLegs> ws_;
};


}  // namespace quadctl
