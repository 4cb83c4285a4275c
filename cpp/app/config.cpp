#include "app/config.hpp"

#include "app/input_file.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "app/config_reader.hpp"
#include "app/config_schema.hpp"
#include "app/model_file.hpp"
#include "control/command_checks.hpp"
#include "control/quadruped_controller.hpp"

namespace quadctl {

bool parse_decimal(const std::string& text, double& out) {
  if (text.empty() || std::isspace(static_cast<unsigned char>(text.front())) ||
      text.find_first_of("xXpP") != std::string::npos)
    return false;
  std::istringstream in(text);
  in.imbue(std::locale::classic());
  double x = 0.0;
  in >> x;
  if (in.fail() || !in.eof() || !std::isfinite(x)) return false;
  out = x;
  return true;
}

namespace {

// `KEY=VALUE` overrides (KEY = section.name) applied to the parsed tree in place, so that the
// strict reader sees each value as it was typed (a quoted number stays a quoted string).
void apply_overrides(YAML::Node& root, const std::vector<std::string>& overrides) {
  for (const std::string& kv : overrides) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0)
      throw std::runtime_error("--set '" + kv + "': expected KEY=VALUE");
    const std::string key = kv.substr(0, eq), val = kv.substr(eq + 1);
    const auto dot = key.find('.');
    if (dot == std::string::npos) throw std::runtime_error("--set '" + kv + "': KEY is section.name");
    const std::string sec = key.substr(0, dot), name = key.substr(dot + 1);
    if (!root.IsMap() || !root[sec] || !root[sec].IsMap())
      throw std::runtime_error("--set " + key + ": unknown section '" + sec + "'");
    if (!root[sec][name]) throw std::runtime_error("--set " + key + ": unknown key");
    try {
      root[sec][name] = YAML::Load(val);
    } catch (const YAML::Exception& e) {
      throw std::runtime_error("--set " + key + ": value is not valid YAML: " + e.what());
    }
  }
}

// The section's validate() (its schema's ranges and its own checks across keys), named by the file.
template <class Settings>
void validate_in(const ConfigReader& r, const Settings& s) {
  try {
    validate(s);
  } catch (const std::invalid_argument& e) {
    r.fail_at(e.what());
  }
}

}  // namespace

QuadctlConfig load_config_from_string(const std::string& yaml, const std::string& base_dir,
                                      const std::string& source, const std::vector<std::string>& overrides) {
  ConfigReader r("config '" + source + "'", base_dir);
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    r.fail("(file)", std::string("not valid YAML: ") + e.what());
  }
  apply_overrides(root, overrides);
  QuadctlConfig c;
  c.source = source;
  std::set<std::string> sections = {"path"};
  for_each_section(c, [&](const auto& s, auto&) { sections.insert(s.name); });
  r.section(root, "", sections);
  // Every section but the path from its schema: every key there, of its type (ranges below).
  for_each_section(c, [&](const auto& s, auto& settings) { read_section(r, root, s, settings); });
  try {
    schema::check_keys(model_schema(), c);
  } catch (const std::invalid_argument& e) {
    r.fail_at(e.what());
  }
  ControllerSettings& k = c.controller;
  validate_in(r, k.estimator);  // whichever pose source runs: a config is complete and in range
  validate_in(r, c.sensors);
  validate_in(r, c.world);
  const TerrainType terrain = c.world.terrain.type;
  if (terrain != TerrainType::Flat) {  // its scene beside model.mjcf
    const std::string scene = terrain_scene_path(c.mjcf_path, terrain);
    if (!std::ifstream(scene).good())
      r.fail("terrain.type", std::string(terrain_type_name(terrain)) + ": its scene '" + scene +
                                 "' cannot be opened (terrain_<type>.xml beside model.mjcf)");
  }

  const PathConfig path = read_path(r, root, "path");
  k.path = path.spec;
  k.path_from_start = path.from_start;
  validate_in(r, k);  // every range of the controller's sections, named by its key
  // The path as the bridge would check a path command (the same limits, the same words).
  const std::string path_problem = check_path_spec(k.path, command_limits(k.safety.max_velocity));
  if (!path_problem.empty()) r.fail("path", path_problem);
  // The settings against the robot: the stance, the lying pose and the step envelope within the
  // reach and joint limits of the config's own URDF, loaded here once for the whole run.
  QuadrupedModel robot = load_quadruped_model(c.urdf_path);
  set_armature(robot, c.rotor_armature);
  try {
    check_settings_reachable(robot, k);
  } catch (const std::invalid_argument& e) {
    r.fail("(settings)", e.what());
  }
  try {  // safety.max_velocity within the step envelope the gait limits allow
    check_velocity_envelope(robot, k);
  } catch (const std::invalid_argument& e) {
    r.fail_at(e.what());
  }
  c.model = std::make_shared<const QuadrupedModel>(std::move(robot));
  return c;
}

QuadctlConfig load_config(const std::string& path, const std::vector<std::string>& overrides) {
  const std::string text = read_input_file(path, kMaxConfigFileBytes, "config");
  const auto slash = path.rfind('/');
  const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash);
  return load_config_from_string(text, dir, path, overrides);
}

}  // namespace quadctl
