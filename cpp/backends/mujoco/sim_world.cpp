#include "backends/mujoco/sim_world.hpp"

#include <cmath>
#include <stdexcept>

namespace quadctl {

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

const std::vector<schema::Section<SimWorldSettings>>& sim_world_schema() {
  using W = SimWorldSettings;
  using T = TerrainSettings;
  using schema::number;
  using schema::plain;
  static const std::vector<schema::Section<W>> sections{
      {"sim",
       {
           number<&W::floor_friction>("floor_friction", closed(0.0, 5.0), "1",
                                      "the feet's sliding (0, 5], torsional and rolling [0, 1] friction"),
           number<&W::payload_mass>("payload_mass", closed(0.0, 10.0), "kg",
                                    "a point mass on the trunk, in MuJoCo only (0: none)"),
           number<&W::payload_position>("payload_position", closed(-0.3, 0.3), "m",
                                        "where, in the trunk frame"),
       }},
      {"terrain",
       {
           schema::choice<terrain_type_name, terrain_type_from_name, &W::terrain, &T::type>(
               "type", "flat | step | ramp | rough | slippery",
               "the scene as it is, or a feature ahead along +x (terrain_<type>.xml beside model.mjcf)"),
           number<&W::terrain, &T::start>("start", closed(0.3, 50.0), "m",
                                          "the feature's near edge on the x axis (the robot starts at 0)"),
           number<&W::terrain, &T::length>("length", closed(0.2, 20.0), "m",
                                           "along x: step top, ramp run, rough ground, patch"),
           number<&W::terrain, &T::width>("width", closed(0.5, 20.0), "m", "across, centred on y = 0"),
           number<&W::terrain, &T::step_height>("step_height", open_closed(0.0, 0.08), "m",
                                                "the step's height"),
           number<&W::terrain, &T::ramp_angle>("ramp_angle", open_closed(0.0, 20.0 * M_PI / 180.0), "rad",
                                               "the ramp's incline (at most 20 deg)"),
           number<&W::terrain, &T::rough_amplitude>("rough_amplitude", open_closed(0.0, 0.05), "m",
                                                    "the rough ground's highest bump"),
           plain<&W::terrain, &T::rough_seed>("rough_seed", "the heightfield's seed"),
           number<&W::terrain, &T::patch_friction>("patch_friction", open_closed(0.0, 2.0), "1",
                                                   "the slippery patch's sliding friction"),
       }},
  };
  return sections;
}

void validate(const SimWorldSettings& s) {
  for (const auto& section : sim_world_schema()) schema::check_keys(section, s);
  check_range(s.floor_friction[0], open_closed(0.0, 5.0), "sim.floor_friction[0]");  // sliding
  for (int k = 1; k < 3; ++k)
    check_range(s.floor_friction[k], closed(0.0, 1.0), "sim.floor_friction[" + std::to_string(k) + "]");
}

std::string terrain_scene_path(const std::string& mjcf, TerrainType type) {
  if (type == TerrainType::Flat) return mjcf;
  const auto slash = mjcf.rfind('/');
  const std::string dir = slash == std::string::npos ? "." : mjcf.substr(0, slash);
  return dir + "/terrain_" + terrain_type_name(type) + ".xml";
}

}  // namespace quadctl
