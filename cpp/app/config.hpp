// The run configuration (YAML): every gain and gait parameter, and the paths of the model files.
// Strict: every key is required, unknown keys, wrong types and out-of-range values are errors that
// name the key (e.g. "impedance.stiffness") and the file.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "control/controller_io.hpp"
#include "control/quadruped_controller.hpp"
#include "core/body_controller.hpp"
#include "core/body_kinematics.hpp"
#include "core/gait.hpp"
#include "core/impedance.hpp"

namespace quadctl {

// Filled by the loader from the YAML file, where every key is required (the values live there only).
struct GaitConfig {
  GaitType type = GaitType::Trot;
  double occupancy = 0.0;            // beta_t
  double curve_support_share = 0.0;  // beta_u
  double step_height = 0.0;
  double base_height = 0.0;
  StepLimits step_limits;
  bool support_stroke_matches_speed = false;  // ours
};

struct ModeMachineConfig {
  double stand_up_duration = 0.0;
  double lie_down_duration = 0.0;
  double gait_blend_duration = 0.0;
  double gait_switch_duration = 0.0;
  double auto_walk_delay = 0.0;
  LegVector lying_joint_angles = LegVector::Zero();
  VelocitySource velocity_source = VelocitySource::Path;
  PoseSource pose_source = PoseSource::GroundTruth;
};

struct SafetyConfig {
  double max_tilt = 0.0;
  double joint_limit_margin = 0.0;
  double command_timeout = 0.0;
  int max_stale_ticks = 0;
  Eigen::Vector3d max_velocity = Eigen::Vector3d::Zero();
};

// Ours: the stance-force feed-forward (config "impedance": stance_force_feed_forward,
// stance_force_ramp); ControllerSettings documents it.
struct StanceForceConfig {
  bool feed_forward = false;
  double ramp = 0.0;  // [s]
};

struct QuadctlConfig {
  std::string source;  // the file it was read from
  std::string urdf_path;
  std::string mjcf_path;
  std::array<double, 3> rotor_armature{};
  GaitConfig gait;
  BodyFrame body_frame = BodyFrame::FrontShoulders;
  BodyControllerGains body_controller;
  ImpedanceSettings impedance;
  StanceForceConfig stance_force;
  ModeMachineConfig controller;
  SafetyConfig safety;
  PathSpec path;
  bool path_from_start = true;
};

// The controller's settings from a config (auto_walk off; the executable sets it).
ControllerSettings controller_settings(const QuadctlConfig& config);

// A path description (the config's "path" section, or a path file with the same keys at its top
// level): type lemniscate {length, angular_speed, start_phase}, circle {radius, speed,
// start_angle}, line {speed}, waypoints {speed, points: [[x, y], ...]}, each with from_start.
// Throws std::runtime_error naming the key.
struct PathConfig {
  PathSpec spec;
  bool from_start = true;
};
PathConfig load_path_file(const std::string& path);
PathConfig load_path_from_string(const std::string& yaml, const std::string& source_name = "path");

// Reads and validates a config file; relative model paths are resolved against its folder and
// must exist. Throws std::runtime_error with "config '<file>': <key>: <problem>". `overrides`:
// "section.key=VALUE" strings (VALUE is YAML), applied before validation, as by `quadctl --set`.
QuadctlConfig load_config(const std::string& path, const std::vector<std::string>& overrides = {});
// The same from YAML text; relative paths resolve against base_dir.
QuadctlConfig load_config_from_string(const std::string& yaml, const std::string& base_dir,
                                      const std::string& source_name = "<string>",
                                      const std::vector<std::string>& overrides = {});

}  // namespace quadctl
