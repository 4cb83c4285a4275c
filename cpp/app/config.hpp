// The run configuration (YAML): every gain and gait parameter, and the paths of the model files.
// Strict: every key is required, unknown keys, wrong types and out-of-range values are errors that
// name the key (e.g. "impedance.stiffness") and the file.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "backends/go1/go1_sensor_model.hpp"
#include "backends/mujoco/sim_world.hpp"
#include "control/controller_io.hpp"
#include "control/controller_settings.hpp"

namespace quadctl {

struct QuadctlConfig {
  std::string source;  // the file it was read from
  std::string urdf_path;
  std::string mjcf_path;
  std::array<double, 3> rotor_armature{};  // hip, thigh, calf [kg m^2] (the MJCF must agree)
  ControllerSettings controller;           // every other section, validated (control/controller_settings.hpp)
  SensorSettings sensors;                  // the simulated sensors (backends/go1/go1_sensor_model.hpp)
  SimWorldSettings world;                  // the sections sim and terrain (backends/mujoco/sim_world.hpp)
  // The URDF's legs with the rotor armature, loaded once by the loader (the run uses this one).
  std::shared_ptr<const QuadrupedModel> model;
};

// The controller's settings of a config (auto_walk / auto_stand off; the executable sets them).
inline ControllerSettings controller_settings(const QuadctlConfig& config) { return config.controller; }

// A path description (the config's "path" section, or a path file with the same keys at its top
// level): type lemniscate {length, angular_speed, start_phase}, circle {radius, speed,
// start_angle}, line {speed}, waypoints {speed, points: [[x, y], ...]}, each with from_start.
// Throws std::runtime_error naming the key.
struct PathConfig {
  PathSpec spec;
  bool from_start = true;
};
PathConfig load_path_file(const std::string& path);

// A number given on a command line, read as the config file's numbers are (yaml-cpp: a stream in
// the "C" locale): decimal or exponent notation, finite, nothing after it. Hex ("0x1"), "inf",
// "nan" and trailing text are refused (false), so `--velocity 0 0 0x1` fails as the config does.
bool parse_decimal(const std::string& text, double& out);
PathConfig load_path_from_string(const std::string& yaml, const std::string& source_name = "path");

// Reads and validates a config file; relative model paths are resolved against its folder and
// must exist. Throws std::runtime_error with "config '<file>': <key>: <problem>". Every section
// is read from its schema (app/config_schema.hpp) and checked by its validate() (the schema's
// ranges, then the checks across keys); the settings are also checked against the URDF's legs (stance,
// lying pose and step envelope within reach: check_settings_reachable), without building a
// controller. `overrides`:
// "section.key=VALUE" strings (VALUE is YAML), applied before validation, as by `quadctl --set`.
QuadctlConfig load_config(const std::string& path, const std::vector<std::string>& overrides = {});
// The same from YAML text; relative paths resolve against base_dir.
QuadctlConfig load_config_from_string(const std::string& yaml, const std::string& base_dir,
                                      const std::string& source_name = "<string>",
                                      const std::vector<std::string>& overrides = {});

}  // namespace quadctl
