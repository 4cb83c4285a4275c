"""LCM channel names and the default URL (the same as cpp/comm/channels.hpp).

Message types are generated at build time into ``quadctl.msgs.quadctl_lcm``.
"""
# Commands (tools -> controller).
CMD_VEL = "QUADCTL_CMD_VEL"        # velocity_command_t
CMD_MODE = "QUADCTL_CMD_MODE"      # mode_command_t
CMD_PATH = "QUADCTL_CMD_PATH"      # path_command_t
CMD_PARAMS = "QUADCTL_CMD_PARAMS"  # parameter_command_t
CMD_PUSH = "QUADCTL_CMD_PUSH"      # push_command_t (simulation only)
# Telemetry (controller -> tools).
ROBOT_STATE = "QUADCTL_ROBOT_STATE"            # robot_state_t
CONTROLLER_STATE = "QUADCTL_CONTROLLER_STATE"  # controller_state_t
ESTIMATE = "QUADCTL_ESTIMATE"                  # body_estimate_t (controller.pose_source=estimator only)
TIMING = "QUADCTL_TIMING"                      # timing_t
STATUS = "QUADCTL_STATUS"                      # status_t
LINK = "QUADCTL_LINK"                          # link_health_t (robot backends only, ~10 Hz)

COMMAND_CHANNELS = (CMD_VEL, CMD_MODE, CMD_PATH, CMD_PARAMS, CMD_PUSH)
TELEMETRY_CHANNELS = (ROBOT_STATE, CONTROLLER_STATE, ESTIMATE, TIMING, STATUS)
# Every channel a controller publishes on; each message carries its `instance` id.
PUBLISHED_CHANNELS = TELEMETRY_CHANNELS + (LINK,)

# Host-only multicast (ttl=0). On this machine udpm:// runs only inside a private network
# namespace (quadctl.netns); in-process use memq://.
DEFAULT_URL = "udpm://239.255.76.67:7667?ttl=0"


def default_url():
    """The URL the controller uses by default (host-only multicast)."""
    return DEFAULT_URL
