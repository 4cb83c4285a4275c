// The checks an operator command must pass before the controller sees it: the LCM bridge applies
// them to every decoded command message (comm/lcm_messages.cpp), the Python tools (through the
// bindings) before they send one, so both refuse the same commands with the same words. Pure: plain
// values in, the reason out; no LCM, no I/O.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <string>
#include <vector>

#include "control/controller_io.hpp"

namespace quadctl {

// The limits `quadctl sim` commands with: |v_x|, |v_y|, |omega_z| from the configuration's
// safety.max_velocity, the peak path speed hypot(max v_x, max v_y); the rest CommandLimits'
// defaults. Throws std::invalid_argument unless max_velocity is finite and >= 0.
CommandLimits command_limits(const Eigen::Vector3d& max_velocity);

// A path command as it arrives (the fields of path_command_t), before it is trusted: the type and
// the waypoint count as sent, so that unknown ones can be reported.
struct PathCommand {
  int type = 0;  // a PathType value
  double p0 = 0.0, p1 = 0.0, p2 = 0.0;
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();
  double rotation = 0.0;
  int num_waypoints = 0;
  std::vector<double> waypoints_x, waypoints_y;  // num_waypoints each
};

// The range a run-time parameter (a field of ParameterUpdate / parameter_command_t) must be in.
struct ParameterRange {
  const char* name;  // the field's name, e.g. "occupancy"
  double lo, hi;
  bool lo_open, hi_open;  // (lo, ...  or  ..., hi)
  const char* unit;       // "" for none
};
constexpr int kNumParameters = 7;
// step_height, occupancy, stiffness, damping, k_x, k_y, k_theta, in this order.
std::array<ParameterRange, kNumParameters> parameter_ranges(const CommandLimits& lim);
// The range as an interval, e.g. "(0, 20]".
std::string interval_text(const ParameterRange& r);

// Why a command is invalid, or an empty string if it is valid. The texts start with the command's
// kind ("velocity command: ", "mode command: ", ...).
std::string check_velocity_command(double vx, double vy, double wz, const CommandLimits& lim);
std::string check_mode_request(int mode);  // a ModeRequest value other than None
// A push on the trunk (simulation only, docs/terrain-and-pushes.md): each force component [N]
// finite and within kMaxPushForce, the duration [s] in (0, kMaxPushDuration].
constexpr double kMaxPushForce = 2000.0, kMaxPushDuration = 10.0;
std::string check_push_command(double fx, double fy, double fz, double duration);
std::string check_path_command(const PathCommand& c, const CommandLimits& lim);
// A path from any other source (the config's path: section, a --path file) through the same check
// as a path command, so every source refuses the same paths with the same words.
std::string check_path_spec(const PathSpec& spec, const CommandLimits& lim);
// NaN = unchanged; at least one field must be set.
std::string check_parameter_update(const ParameterUpdate& p, const CommandLimits& lim);

}  // namespace quadctl
