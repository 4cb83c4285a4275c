// The end-of-run summary of a controller run: one struct, written as text (stdout) and as JSON
// (--summary FILE, through nlohmann-json). Every field is measured by the loop, the bridge or the
// backend; nothing here computes a figure of its own beyond ratios.
#pragma once

#include <nlohmann/json.hpp>

#include <array>
#include <optional>
#include <string>

#include "app/control_loop.hpp"
#include "backends/mujoco/sim_world.hpp"
#include "comm/lcm_bridge.hpp"

namespace quadctl {

struct RunSummary {
  std::string command;  // "sim", "go1-low", "go1-high"
  std::string backend;  // the backend's name()
  bool realtime = false;
  int64_t instance = 0;
  double dt = 0.001;  // control period [s]
  const ControlLoopStats* stats = nullptr;
  LcmBridgeStats lcm;
  ControlMode final_mode = ControlMode::Passive;
  // What the path error's pose came from: pose_source_name, or "odometry" (the robot's own, go1-high).
  std::string pose;
  const QuadrupedModel* model = nullptr;  // joint names and torque limits
  std::string log;                        // --log, "" without
  std::optional<SimWorldSettings> world;  // the simulated world (sim only)
  long mujoco_warnings = 0;
  std::string last_mujoco_warning;
  std::string extra_text;  // lines the command adds to the text (go1-high: HighState's refreshes)
};

void print_summary(const RunSummary& s);
nlohmann::ordered_json summary_json(const RunSummary& s);

// --summary FILE: a temporary file renamed into place, so a run that dies leaves neither a
// truncated summary nor destroys an earlier one; a path that exists and is not a regular file (a
// device, a pipe) is written in place. False when it could not be written (errno says why).
bool write_summary_file(const std::string& path, const RunSummary& s);
// Any JSON document written the same way (emulate-go1's summary).
bool write_json_file(const std::string& path, const nlohmann::ordered_json& j);
// Whether write_summary_file could write `path` (checked at start-up, before the run).
bool summary_writable(const std::string& path);

}  // namespace quadctl
