#include "backends/mujoco/sim_world.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace quadctl {

namespace {

void check(bool ok, const std::string& key, double v, const char* range) {
  if (ok) return;
  std::ostringstream os;
  os << key << ": value " << v << " is out of range " << range;
  throw std::invalid_argument(os.str());
}

}  // namespace

const char* terrain_type_name(TerrainType t) {
  switch (t) {
    case TerrainType::Flat: return "flat";
    case TerrainType::Step: return "step";
    case TerrainType::Ramp: return "ramp";
    case TerrainType::Rough: return "rough";
    case TerrainType::Slippery: return "slippery";
  }
  return "?";
}

TerrainType terrain_type_from_name(const std::string& name) {
  for (TerrainType t :
       {TerrainType::Flat, TerrainType::Step, TerrainType::Ramp, TerrainType::Rough, TerrainType::Slippery})
    if (name == terrain_type_name(t)) return t;
  throw std::invalid_argument("unknown terrain type '" + name +
                              "' (expected flat, step, ramp, rough or slippery)");
}

void validate(const SimWorldSettings& s) {
  const char* f[3] = {"sim.floor_friction[0]", "sim.floor_friction[1]", "sim.floor_friction[2]"};
  check(std::isfinite(s.floor_friction[0]) && s.floor_friction[0] > 0.0 && s.floor_friction[0] <= 5.0, f[0],
        s.floor_friction[0], "(0, 5]");
  for (int k = 1; k < 3; ++k)
    check(std::isfinite(s.floor_friction[k]) && s.floor_friction[k] >= 0.0 && s.floor_friction[k] <= 1.0,
          f[k], s.floor_friction[k], "[0, 1]");
  check(std::isfinite(s.payload_mass) && s.payload_mass >= 0.0 && s.payload_mass <= 10.0, "sim.payload_mass",
        s.payload_mass, "[0, 10] kg");
  for (int k = 0; k < 3; ++k)
    check(std::isfinite(s.payload_position[k]) && std::abs(s.payload_position[k]) <= 0.3,
          "sim.payload_position[" + std::to_string(k) + "]", s.payload_position[k], "[-0.3, 0.3] m");
  const TerrainSettings& t = s.terrain;
  check(std::isfinite(t.start) && t.start >= 0.3 && t.start <= 50.0, "terrain.start", t.start,
        "[0.3, 50] m (the robot stands up at x = 0, its feet within 0.25 m)");
  check(std::isfinite(t.length) && t.length >= 0.2 && t.length <= 20.0, "terrain.length", t.length,
        "[0.2, 20] m");
  check(std::isfinite(t.width) && t.width >= 0.5 && t.width <= 20.0, "terrain.width", t.width, "[0.5, 20] m");
  check(std::isfinite(t.step_height) && t.step_height > 0.0 && t.step_height <= 0.08, "terrain.step_height",
        t.step_height, "(0, 0.08] m");
  check(std::isfinite(t.ramp_angle) && t.ramp_angle > 0.0 && t.ramp_angle <= 20.0 * M_PI / 180.0,
        "terrain.ramp_angle", t.ramp_angle, "(0, 0.349] rad (20 deg)");
  check(std::isfinite(t.rough_amplitude) && t.rough_amplitude > 0.0 && t.rough_amplitude <= 0.05,
        "terrain.rough_amplitude", t.rough_amplitude, "(0, 0.05] m");
  check(std::isfinite(t.patch_friction) && t.patch_friction > 0.0 && t.patch_friction <= 2.0,
        "terrain.patch_friction", t.patch_friction, "(0, 2]");
}

std::string terrain_scene_path(const std::string& mjcf, TerrainType type) {
  if (type == TerrainType::Flat) return mjcf;
  const auto slash = mjcf.rfind('/');
  const std::string dir = slash == std::string::npos ? "." : mjcf.substr(0, slash);
  return dir + "/terrain_" + terrain_type_name(type) + ".xml";
}

}  // namespace quadctl
