// The run configuration (YAML): every gain and gait parameter, and the paths of the model files.
// Strict: every key is required, unknown keys, wrong types and out-of-range values are errors that
// name the key (e.g. "impedance.stiffness") and the file.
#pragma once

#include <array>
#include <string>

#include "core/body_controller.hpp"
#include "core/body_kinematics.hpp"
#include "core/gait.hpp"
#include "core/impedance.hpp"

namespace quadctl {

struct GaitConfig {
  GaitType type = GaitType::Trot;
  double occupancy = 0.8;            // beta_t
  double curve_support_share = 0.6;  // beta_u
  double step_height = 0.06;
  double base_height = 0.30;
  StepLimits step_limits;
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
};

// Reads and validates a config file; relative model paths are resolved against its folder and
// must exist. Throws std::runtime_error with "config '<file>': <key>: <problem>".
QuadctlConfig load_config(const std::string& path);
// The same from YAML text; relative paths resolve against base_dir.
QuadctlConfig load_config_from_string(const std::string& yaml, const std::string& base_dir,
                                      const std::string& source_name = "<string>");

}  // namespace quadctl
