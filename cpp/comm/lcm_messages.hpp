// The LCM messages and the controller's plain data (docs/design.md §4): the wire values of the
// enums (static_asserts in lcm_messages.cpp), the decoding of a received command with its bounds,
// the checks of control/command_checks.hpp on its fields, and the converters both ways. Used by
// LcmBridge; public for the tests, the fuzz target and the emulator.
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <cstdint>
#include <string>

#include "control/command_checks.hpp"
#include "control/controller_io.hpp"
#include "quadctl_lcm/body_estimate_t.hpp"
#include "quadctl_lcm/controller_state_t.hpp"
#include "quadctl_lcm/link_health_t.hpp"
#include "quadctl_lcm/mode_command_t.hpp"
#include "quadctl_lcm/parameter_command_t.hpp"
#include "quadctl_lcm/path_command_t.hpp"
#include "quadctl_lcm/push_command_t.hpp"
#include "quadctl_lcm/robot_state_t.hpp"
#include "quadctl_lcm/status_t.hpp"
#include "quadctl_lcm/timing_t.hpp"
#include "quadctl_lcm/velocity_command_t.hpp"
#include "robot/robot_io.hpp"

namespace quadctl {

// Decodes a received command into `m`: why it cannot be (truncated, trailing data, another type),
// or an empty string. A path's waypoint count is read from the raw bytes first and bounds the
// vectors the generated decoder would allocate (a forged count could ask for gigabytes).
std::string decode(const lcm::ReceiveBuffer* rbuf, quadctl_lcm::velocity_command_t& m);
std::string decode(const lcm::ReceiveBuffer* rbuf, quadctl_lcm::mode_command_t& m);
std::string decode(const lcm::ReceiveBuffer* rbuf, quadctl_lcm::path_command_t& m);
std::string decode(const lcm::ReceiveBuffer* rbuf, quadctl_lcm::parameter_command_t& m);
std::string decode(const lcm::ReceiveBuffer* rbuf, quadctl_lcm::push_command_t& m);

// Why a decoded command is invalid, or an empty string if it is valid: the checks of
// control/command_checks.hpp on the message's fields.
std::string check_command(const quadctl_lcm::velocity_command_t& m, const CommandLimits& lim);
std::string check_command(const quadctl_lcm::mode_command_t& m);
std::string check_command(const quadctl_lcm::path_command_t& m, const CommandLimits& lim);
std::string check_command(const quadctl_lcm::parameter_command_t& m, const CommandLimits& lim);
std::string check_command(const quadctl_lcm::push_command_t& m);

// Valid commands -> plain data.
PathSpec to_path_spec(const quadctl_lcm::path_command_t& m);
// NaN fields of `m` leave `params` unchanged.
void merge_parameters(const quadctl_lcm::parameter_command_t& m, ParameterUpdate& params);

// Plain data -> messages. utime = time [s] * 1e6.
void to_message(const Telemetry& t, quadctl_lcm::controller_state_t& m);
void to_message(const Telemetry& t, quadctl_lcm::timing_t& m);
void to_message(const Telemetry& t, quadctl_lcm::body_estimate_t& m);  // t.estimate
void to_message(const RobotState& s, quadctl_lcm::robot_state_t& m);
// Its inverse, for a log's robot states replayed through the controller (tools/replay_controller):
// every field the message carries; tau_peak (not on the wire) is |tau|.
RobotState robot_state_from_message(const quadctl_lcm::robot_state_t& m);
void to_message(double time, const char* backend, const LinkHealth& h, quadctl_lcm::link_health_t& m);
void to_message(const StatusEvent& e, quadctl_lcm::status_t& m);

// A message's utime [us] for a controller time [s].
int64_t utime_of(double t);

}  // namespace quadctl
