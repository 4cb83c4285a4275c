// The simulated world around the robot (sim only; docs/terrain-and-pushes.md): the terrain in
// front of it, the foot-ground friction and an unmodelled payload on the trunk. Plain settings,
// read from the config's `sim` and `terrain` sections; MujocoBackend applies them to the loaded
// scene at construction (the controller never sees them: that is the point of a robustness test).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "common/settings_schema.hpp"

namespace quadctl {

enum class TerrainType : uint8_t {
  Flat = 0,      // the scene as it is (model.mjcf)
  Step = 1,      // a box across the path: up by step_height at `start`, down again after `length`
  Ramp = 2,      // an incline of ramp_angle from `start` over `length` (run), then a plateau
  Rough = 3,     // a seeded random heightfield from `start` over `length`, 0 to rough_amplitude high
  Slippery = 4,  // a patch of friction patch_friction from `start` over `length`, flush with the floor
};
const char* terrain_type_name(TerrainType t);
TerrainType terrain_type_from_name(const std::string& name);  // throws std::invalid_argument

struct TerrainSettings {
  TerrainType type = TerrainType::Flat;
  double start = 1.0;             // [m] the feature's near edge, on the world x axis (the robot starts at 0)
  double length = 1.0;            // [m] along x
  double width = 2.0;             // [m] across (y), centred on y = 0
  double step_height = 0.05;      // [m] (0, 0.08]
  double ramp_angle = 0.1745;     // [rad] (0, 20 deg]
  double rough_amplitude = 0.02;  // [m] highest bump (0, 0.05]
  uint64_t rough_seed = 1;        // the heightfield's seed
  double patch_friction = 0.2;    // sliding friction coefficient of the patch (0, 2]
};

struct SimWorldSettings {
  // Foot-ground friction (sliding, torsional, rolling). MuJoCo uses the parameters of the geom of
  // higher priority; the Go1's feet have priority 1 (go1.xml), so the backend writes this into
  // the four foot geoms: it is what acts between a foot and the floor or the terrain (the floor's
  // own friction only reaches the trunk and the legs). go1.xml's value is 0.8 0.02 0.01.
  std::array<double, 3> floor_friction{0.8, 0.02, 0.01};
  double payload_mass = 0.0;                        // [kg] a point mass fixed to the trunk (0: none)
  std::array<double, 3> payload_position{0, 0, 0};  // [m] where, in the trunk frame
  TerrainSettings terrain;
};

// The config's sim and terrain sections, one row per key (common/settings_schema.hpp).
const std::vector<schema::Section<SimWorldSettings>>& sim_world_schema();
// Every range of sim_world_schema() (and the friction's per component); throws
// std::invalid_argument naming the key (sim.floor_friction[0], terrain.step_height, ...).
void validate(const SimWorldSettings& s);

// The scene of a terrain: `mjcf` itself for flat, else terrain_<type>.xml beside it (e.g.
// models/go1/terrain_step.xml, which includes scene.xml).
std::string terrain_scene_path(const std::string& mjcf, TerrainType type);

}  // namespace quadctl
