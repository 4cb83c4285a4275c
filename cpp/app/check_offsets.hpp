// go1-low --check-offsets: the joint offset check of a robot that keeps still.
#pragma once

#include <array>
#include <atomic>

#include "app/config.hpp"
#include "robot/robot_io.hpp"

namespace quadctl {

struct OffsetCheckOptions {
  bool suspended = false;                  // the robot hangs (else it lies)
  bool has_reference_pose = false;         // else the lying pose of the config
  std::array<double, 3> reference_pose{};  // hip, thigh, calf [rad]
};

// 2 s of zero-torque commands at the backend's control period while the robot keeps still; each
// joint's mean measured angle against the reference pose and against the same joint of its mirror
// leg (FR-FL, RR-RL: the hips mirrored). A joint whose zero is off shows in both. Prints the table;
// returns 0 when every joint agrees within 0.05 rad, else 1 (also when the start-up fails or too
// few states came). `stop` ends it early (a signal).
int check_offsets(const OffsetCheckOptions& o, const QuadctlConfig& config, RobotBackend& backend,
                  const std::atomic<bool>& stop);

}  // namespace quadctl
