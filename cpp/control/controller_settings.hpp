// The controller's settings: one struct per section of the run configuration
// (models/go1/quadctl.yaml), made of the core structs, filled directly by the config loader
// (app/config.cpp) from their schema (controller_schema(): each key's name, member, range, unit
// and description, written once). validate() checks every range from it, naming the config key
// ("gait.occupancy: value 1.2 is out of range (0, 1)"), and the checks across keys. The numbers live in the
// config file only: a field left unset (NaN) fails validate(). The core structs (StepLimits,
// BodyControllerGains, ImpedanceSettings) default to the paper's printed values for the bindings
// and unit tests; the config sets them too.
#pragma once

#include <Eigen/Dense>
#include <limits>
#include <vector>

#include "common/settings_schema.hpp"
#include "control/controller_io.hpp"
#include "control/recovery.hpp"
#include "control/velocity_loop.hpp"
#include "core/body_controller.hpp"
#include "core/body_kinematics.hpp"
#include "core/gait.hpp"
#include "core/impedance.hpp"
#include "core/leg_model.hpp"
#include "estimation/leg_inertial_odometry.hpp"
#include "estimation/state_estimator.hpp"

namespace quadctl {

constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();

// config "gait": the gait and the step curve
struct GaitSettings {
  GaitType type = GaitType::Trot;
  double occupancy = kUnset;            // beta_t
  double curve_support_share = kUnset;  // beta_u
  double step_height = kUnset;          // h of Eq. 19 [m]
  double base_height = kUnset;          // [m]
  StepLimits step_limits;               // Algorithm 1 (max_step_length, min/max_frequency)
  // Ours (false = the paper): the step curve takes d beta_t / 1.4 instead of Eq. 21's d, so the
  // support stroke (1.4 d of Eq. 19 in beta_t / f) moves the foot at the commanded leg speed
  // v = d f. Not applied to VelocitySource::FixedStep.
  bool support_stroke_matches_speed = false;
};

// Ours (config impedance.stance_force_feed_forward / stance_force_ramp; false = the paper):
// support legs add J^T f to tau_ff, f their share of the robot's weight (model total mass) pushed
// down along the IMU's gravity (stance_foot_forces). The share fades in/out over `ramp` [s] after
// touchdown / before lift-off of the planned support (stance_weight), with the measured foot
// contact (a foot without contact, e.g. a suspended robot, gets none), and over stand-up /
// lie-down; gait start/stop blend between the standing and the gait's weights.
struct StanceForceSettings {
  bool feed_forward = false;
  double ramp = kUnset;  // [s]
};

// config "controller": the mode machine (ours: the paper does not say how its robot stands up)
struct ModeSettings {
  double stand_up_duration = kUnset;                           // [s] lying -> standing feet
  double lie_down_duration = kUnset;                           // [s]
  double gait_blend_duration = kUnset;                         // [s] step curves fade in/out around P3
  double gait_switch_duration = kUnset;                        // [s] relative phases move walk <-> trot
  double auto_walk_delay = kUnset;                             // [s] standing before an auto-started gait
  LegVector lying_joint_angles = LegVector::Constant(kUnset);  // per leg (hip, thigh, calf) [rad]
  VelocitySource velocity_source = VelocitySource::Path;
  PoseSource pose_source = PoseSource::GroundTruth;
};

// config "safety"
struct SafetySettings {
  double max_tilt = kUnset;            // [rad] roll or pitch beyond this = fall -> Damping
  double joint_limit_margin = kUnset;  // [rad] a measured angle this far past a limit -> Damping
  double command_timeout = kUnset;     // [s] no velocity command -> stop walking, stand
  int max_stale_ticks = -1;            // ticks without a fresh robot state before Damping
  Eigen::Vector3d max_velocity = Eigen::Vector3d::Constant(kUnset);  // |v_x|, |v_y|, |omega_z|
};

struct ControllerSettings {
  static constexpr double kUnset = quadctl::kUnset;
  GaitSettings gait;                                 // config "gait"
  BodyFrame body_frame = BodyFrame::FrontShoulders;  // config "body_controller"
  BodyControllerGains body_gains;
  // ours (Eq. P1): the path's time slows so that the path's own twist keeps within
  // path_envelope_share of the step envelope (false = the paper: the path's time is the walk's)
  bool path_time_scaling = false;
  double path_envelope_share = kUnset;
  ImpedanceSettings impedance;  // config "impedance"
  StanceForceSettings stance_force;
  ModeSettings modes;                  // config "controller"
  SafetySettings safety;               // config "safety"
  VelocityLoopSettings velocity_loop;  // config "velocity_loop" (ours; command mode only)
  RecoverySettings recovery;           // config "recovery" (ours; command mode, trot only)
  EstimatorSettings estimator;         // config "estimator" (checked when modes.pose_source is Estimator)
  PathSpec path;                       // config "path" (VelocitySource::Path)
  bool path_from_start = true;         // place the path at the robot's pose when walking starts
  // What a run adds (quadctl sim's options; not config keys):
  bool auto_stand = false;  // Passive -> StandUp at the first tick, then wait in Stand
  bool auto_walk = false;   // Passive -> StandUp -> gait without commands
  Eigen::Vector3d constant_velocity = Eigen::Vector3d::Zero();  // VelocitySource::Constant
  double fixed_step_length = 0.0;  // VelocitySource::FixedStep: d [m], theta [rad], f [Hz]
  double fixed_step_direction = 0.0;
  double fixed_step_frequency = 1.0;
};

// The config sections of these settings, one schema each, in file order: gait, body_controller,
// impedance, controller, safety, velocity_loop, recovery (control/controller_schema.cpp).
const std::vector<schema::Section<ControllerSettings>>& controller_schema();

// Every range of controller_schema() and the checks across keys (and the estimator's when it is
// the pose source). Throws std::invalid_argument whose message starts with the config key
// ("safety.max_tilt: value 2 is out of range (0, 1.5708)").
void validate(const ControllerSettings& s);

}  // namespace quadctl
