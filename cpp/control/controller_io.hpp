// What crosses the seam between the LCM threads and the control thread: the latest operator
// commands in, telemetry and status events out. Plain, fixed-size data (no heap), copied through
// lock-free hand-overs (comm/).
#pragma once

#include <Eigen/Dense>
#include <array>
#include <cstdint>

#include "core/gait.hpp"
#include "core/reference_paths.hpp"
#include "estimation/state_estimator.hpp"
#include "robot/robot_io.hpp"

namespace quadctl {

enum class ControlMode : uint8_t {
  Passive = 0,  // motors off (zero torque, no gains)
  StandUp = 1,  // smooth from the lying pose to the standing pose
  Stand = 2,    // standing, feet at their nominal positions
  Walk = 3,     // static walk
  Trot = 4,     // trot
  LieDown = 5,  // smooth back to the lying pose, then Passive
  Damping = 6,  // fault or e-stop: every motor in damping mode until Resume
};
const char* control_mode_name(ControlMode m);

enum class ModeRequest : uint8_t {
  None = 0,
  Stand = 1,
  Walk = 2,
  Trot = 3,
  LieDown = 4,
  EStop = 5,
  Resume = 6,
};
const char* mode_request_name(ModeRequest r);

enum class VelocitySource : uint8_t {
  Path = 0,       // the built-in path follower (body controller, Eq. 43-47)
  Command = 1,    // body velocity commands over LCM (with the watchdog)
  Constant = 2,   // a fixed body twist (open-loop runs: achieved vs commanded speed)
  FixedStep = 3,  // every leg the same step (d, theta, f): leg-tracking tests (paper Fig. 8)
};

// Reference path as data (sent over LCM or read from a config/path file).
enum class PathType : uint8_t { None = 0, Lemniscate = 1, Circle = 2, Line = 3, Waypoints = 4 };
constexpr int kMaxWaypoints = kMaxPathWaypoints;
struct PathSpec {
  PathType type = PathType::None;
  // Lemniscate: p0 = length [m], p1 = angular speed [rad/s], p2 = start phase [rad].
  // Circle: p0 = radius [m], p1 = speed [m/s] (negative: clockwise), p2 = start angle [rad].
  // Line: p0 = speed [m/s]. Waypoints: p0 = speed [m/s].
  double p0 = 0.0, p1 = 0.0, p2 = 0.0;
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  // placement (not used for waypoints)
  double rotation = 0.0;
  int num_waypoints = 0;
  std::array<Eigen::Vector2d, kMaxWaypoints> waypoints = zero_waypoints();

  // Eigen's default constructor leaves a vector uninitialised, and so does `waypoints{}`: a default
  // PathSpec (in every CommandState the bridge hands the controller) carried heap garbage in its
  // unused waypoints (found by tests/fuzz/fuzz_lcm_commands).
  static std::array<Eigen::Vector2d, kMaxWaypoints> zero_waypoints() {
    std::array<Eigen::Vector2d, kMaxWaypoints> w;
    w.fill(Eigen::Vector2d::Zero());
    return w;
  }
};

// Run-time parameter changes accepted over LCM (NaN = leave unchanged).
struct ParameterUpdate {
  double step_height = NAN;
  double occupancy = NAN;
  double stiffness = NAN;                      // K_xd diagonal, all three axes [N/m]
  double damping = NAN;                        // B_xd diagonal [N s/m]
  double k_x = NAN, k_y = NAN, k_theta = NAN;  // body controller gains of Eq. 45 [1/s]
};

// What a command may ask for; anything outside is rejected. Ours (the paper has no such limits):
// set them from the run configuration where it has the matching values.
struct CommandLimits {
  double max_vx = 1.0;                                  // |v_x| [m/s]
  double max_vy = 0.5;                                  // |v_y| [m/s]
  double max_wz = 2.0;                                  // |omega_z| [rad/s]
  double max_path_speed = 1.0;                          // peak speed along a commanded path [m/s]
  double max_path_extent = 100.0;                       // |origin|, |waypoints|, radius, half length [m]
  double min_step_height = 0.0, max_step_height = 0.3;  // [m], closed range
  double min_occupancy = 0.0, max_occupancy = 1.0;      // beta_t, open range
  double max_stiffness = 1e4;                           // K_xd in (0, max] [N/m]
  double max_damping = 1e3;                             // B_xd in [0, max] [N s/m]
  double max_body_gain = 20.0;                          // k_x, k_y, k_theta of Eq. 45 in (0, max] [1/s]
};

// The latest accepted operator commands. Each kind carries a sequence number that increases
// when a new message of that kind is accepted, so the controller acts on each once.
struct CommandState {
  // Counts e-stop requests; never overwritten by a later mode command (the controller checks it
  // before `mode`).
  uint64_t estop_seq = 0;
  uint64_t velocity_seq = 0;
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // body twist [v_x, v_y, omega_z]
  uint64_t mode_seq = 0;
  ModeRequest mode = ModeRequest::None;
  uint64_t path_seq = 0;
  PathSpec path;
  uint64_t params_seq = 0;
  ParameterUpdate params;
};

struct LegTelemetry {
  double phase = 0.0;  // s in [0, 1), 0 = mid-swing
  bool support = false;
  bool contact = false;
  double step_length = 0.0, step_direction = 0.0;
  Eigen::Vector3d foot_des = Eigen::Vector3d::Zero(), foot_vel_des = Eigen::Vector3d::Zero();
  Eigen::Vector3d foot = Eigen::Vector3d::Zero(), foot_vel = Eigen::Vector3d::Zero();
  Eigen::Vector3d error = Eigen::Vector3d::Zero();  // foot_des - foot
  LegVector tau_ff = LegVector::Zero(), tau_fb = LegVector::Zero();
  LegVector q_des = LegVector::Zero(), qd_des = LegVector::Zero();
  LegVector kp = LegVector::Zero(), kd = LegVector::Zero();
};

// The estimator's tick (body_estimate_t): the estimate, what the estimator was given besides the
// robot state (so a log replays through it bit for bit), and its error against the ground truth.
struct EstimateTelemetry {
  bool valid = false;
  EstimateStatus status = EstimateStatus::Ok;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // trunk origin, world [m]
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // world frame [m/s]
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();               // [rad]
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  // trunk frame [rad/s]
  Eigen::Vector3d position_std = Eigen::Vector3d::Zero();      // sqrt(diag(covariance)) [m]
  Eigen::Vector3d velocity_std = Eigen::Vector3d::Zero();      // [m/s]
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();         // [rad/s]
  std::array<double, kNumLegs> contact_probability{};
  std::array<double, kNumLegs> force_threshold{};  // NaN until calibrated
  // inputs besides the robot state
  bool updated = false;  // false: the estimator did not run this tick (a bad robot state)
  double dt = 0.0;       // [s] given to the update
  std::array<double, kNumLegs> planned_weight{};
  bool standing = false, motors_off = false;
  // against the ground truth (simulation)
  bool has_ground_truth = false;
  Eigen::Vector3d position_error = Eigen::Vector3d::Zero();  // estimate - truth, world [m]
  Eigen::Vector3d velocity_error = Eigen::Vector3d::Zero();  // [m/s]
  double yaw_error = 0.0;                                    // wrapped [rad]
};

// The estimate of a tick, the contacts and dt its update was given (`updated` false: not run) and
// the robot state it had (its ground truth for the errors) -> EstimateTelemetry. Never allocates.
void fill_estimate_telemetry(const BodyEstimate& e, const LegContacts& contacts, bool updated, double dt,
                             const RobotState& s, EstimateTelemetry& out);

struct Telemetry {
  double time = 0.0;
  uint64_t tick = 0;
  ControlMode mode = ControlMode::Passive;
  GaitType gait = GaitType::Trot;
  VelocitySource velocity_source = VelocitySource::Path;
  // body (planar): pose of the robot frame, path reference, control
  double x = 0.0, y = 0.0, yaw = 0.0;
  Eigen::Vector2d ref_position = Eigen::Vector2d::Zero(), ref_velocity = Eigen::Vector2d::Zero();
  Eigen::Vector3d twist_cmd = Eigen::Vector3d::Zero();  // [v_rx, v_ry, omega_r] (Eq. 44)
  // The twist the gait plans: twist_cmd scaled into the step envelope (control/velocity_cap.hpp)
  Eigen::Vector3d twist_planned = Eigen::Vector3d::Zero();
  // Ours (velocity_loop, command mode): whether the loop ran this tick, the twist it measured
  // (filtered, robot frame's point, heading frame) and its correction (twist_planned minus the
  // capped command). Not in controller_state_t: the log stays as it was (twist_planned shows it).
  bool velocity_loop = false;
  Eigen::Vector3d twist_measured = Eigen::Vector3d::Zero();
  Eigen::Vector3d twist_correction = Eigen::Vector3d::Zero();
  Eigen::Vector3d auxiliary = Eigen::Vector3d::Zero();        // [u_ax, u_ay, u_aw] (Eq. 45)
  double heading_ref = 0.0;                                   // theta_d (Eq. 46)
  std::array<double, kNumLegs> leg_speed{}, leg_direction{};  // Eq. 41, 42
  double step_frequency = 0.0;
  std::array<LegTelemetry, kNumLegs> legs{};
  // joints: measured and the motor torque the command produces at this state
  std::array<double, kNumJoints> q{}, dq{}, tau{}, tau_cmd{};
  // The command demands more than the effort limit at this state (tau_ff or the motor law
  // clamped): the torque the legs get is less than the impedance law asks for.
  std::array<bool, kNumJoints> saturated{};
  // ground truth (simulation)
  Eigen::Vector3d base_position = Eigen::Vector3d::Zero(), base_velocity = Eigen::Vector3d::Zero();
  double roll = 0.0, pitch = 0.0;
  // the estimator's tick: only when the controller walks on it (controller.pose_source = estimator)
  bool has_estimate = false;
  EstimateTelemetry estimate;
  // timing of the loop (filled by the app)
  double compute_time = 0.0;  // [s] of the controller step
  double period_error = 0.0;  // [s] actual period - nominal
  uint64_t overruns = 0;
};

enum class Severity : uint8_t { Info = 0, Warning = 1, Fault = 2 };
constexpr int kStatusTextSize = 160;
struct StatusEvent {
  double time = 0.0;
  Severity severity = Severity::Info;
  ControlMode mode = ControlMode::Passive;  // mode after the event
  char code[32] = {0};                      // e.g. "fall", "watchdog", "bad_command"
  char text[kStatusTextSize] = {0};
};

// What one controller step produces: the 12 motor commands, the telemetry and the status events.
constexpr int kMaxEventsPerStep = 8;  // the last slot is kept for a fault
struct ControllerOutput {
  MotorCommands commands;
  Telemetry telemetry;
  std::array<StatusEvent, kMaxEventsPerStep> events{};
  int num_events = 0;
};

// Appends a status event (printf-style text, cut to kStatusTextSize). When the slots are full
// the event is dropped, except a fault, which may take the last slot. Never allocates.
void add_event(ControllerOutput& out, double time, Severity severity, ControlMode mode, const char* code,
               const char* format, ...) __attribute__((format(printf, 6, 7)));

}  // namespace quadctl
