// The schema of the whole config file (common/settings_schema.hpp): the model section's (here),
// the controller's (control/controller_schema.cpp), the estimator's, the sensors', the simulated
// world's, and the path's, whose keys depend on its type. The loader (app/config.cpp), the
// bindings and `quadctl config --describe` walk it with for_each_section.
#pragma once

#include <vector>

#include "app/config.hpp"
#include "common/settings_schema.hpp"

namespace quadctl {

// config "model": the model files and the rotor armature.
const schema::Section<QuadctlConfig>& model_schema();

// config "path": `type` picks one of these; each lists every key of its type (from_start too),
// and the waypoints' points, which their reader reads by hand (a list of 2 to kMaxWaypoints [x, y]).
struct ListedKey {
  const char* name;
  const char* type;
  Range range;
  const char* unit;
  const char* help;
};
struct PathVariant {
  PathType type;
  const char* name;  // "lemniscate", ...
  schema::Section<PathConfig> section;
  std::vector<ListedKey> by_hand;
};
constexpr Range kWaypointRange = closed(-1e4, 1e4);
const std::vector<PathVariant>& path_schema();
const char* path_type_names();  // "lemniscate | circle | line | waypoints"

// Each section of `config` but the path, in file order, with the struct it fills:
// f(section, root) for each, where root is config itself, its controller settings, its
// estimator's, its sensors' or its world's. `Config`: QuadctlConfig or const QuadctlConfig.
template <class Config, class F>
void for_each_section(Config& config, F&& f) {
  f(model_schema(), config);
  for (const auto& s : controller_schema()) f(s, config.controller);
  f(estimator_schema(), config.controller.estimator);
  f(sensor_schema(), config.sensors);
  for (const auto& s : sim_world_schema()) f(s, config.world);
}

}  // namespace quadctl
