// LCM channel names and the default URL (the same in python/quadctl/lcm_channels.py).
#pragma once

namespace quadctl::channels {

// Commands (tools -> controller).
inline constexpr char kCmdVel[] = "QUADCTL_CMD_VEL";        // velocity_command_t
inline constexpr char kCmdMode[] = "QUADCTL_CMD_MODE";      // mode_command_t
inline constexpr char kCmdPath[] = "QUADCTL_CMD_PATH";      // path_command_t
inline constexpr char kCmdParams[] = "QUADCTL_CMD_PARAMS";  // parameter_command_t
inline constexpr char kCmdPush[] = "QUADCTL_CMD_PUSH";      // push_command_t (simulation only)
// Telemetry (controller -> tools).
inline constexpr char kRobotState[] = "QUADCTL_ROBOT_STATE";            // robot_state_t
inline constexpr char kControllerState[] = "QUADCTL_CONTROLLER_STATE";  // controller_state_t
inline constexpr char kEstimate[] = "QUADCTL_ESTIMATE";                 // body_estimate_t (estimator only)
inline constexpr char kTiming[] = "QUADCTL_TIMING";                     // timing_t
inline constexpr char kStatus[] = "QUADCTL_STATUS";                     // status_t
inline constexpr char kLink[] = "QUADCTL_LINK";                         // link_health_t (robots only)

// Every command channel, in this order (LcmBridge's channel index; the fuzz target's first byte).
inline constexpr const char* kCommands[] = {kCmdVel, kCmdMode, kCmdPath, kCmdParams, kCmdPush};
// Every telemetry channel (what listen_for_instances listens to).
inline constexpr const char* kTelemetry[] = {kControllerState, kRobotState, kEstimate,
                                             kTiming,          kStatus,     kLink};

// Host-only multicast (ttl=0: never leaves the machine). On this machine udpm:// is used only
// inside a private network namespace (python/quadctl/netns.py); in-process tests use memq://.
inline constexpr char kDefaultUrl[] = "udpm://239.255.76.67:7667?ttl=0";

}  // namespace quadctl::channels
