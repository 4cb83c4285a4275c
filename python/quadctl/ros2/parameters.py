"""The bridge's settings: each a command-line option of `python -m quadctl ros2` and a ROS
parameter of the node of the same name (`--publish-rate` is `publish_rate`), with its check.
No rclpy here.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from quadctl import lcm_channels as ch

MAX_RATE = 1000.0   # [Hz] the controller's tick rate: publish_rate at most this (every tick)


@dataclass
class Options:
    """The bridge's settings (the command line's, each also a ROS parameter of the same name)."""
    instance: int = 0            # 0: the only controller on the URL
    lcm_url: str = ch.DEFAULT_URL
    frame_prefix: str = ""
    config: str = ""             # run configuration for safety.max_velocity and the URDF ('' = default)
    publish_rate: float = 50.0   # [Hz] of controller time: /odom, /joint_states, /imu, contacts, /tf
    status_rate: float = 2.0     # [Hz] /quadctl/status (also at once after a refusal or event)
    auto_gait: bool = True       # a non-zero cmd_vel (or a path) while standing starts the gait
    gait: str = ""               # "walk", "trot"; "": the controller's configured gait
    path_speed: float = 0.2      # [m/s] along a /quadctl/path
    stamp_source: str = "ros"    # "ros": the ROS clock at publication; "controller": controller time


READ_ONLY = ("instance", "lcm_url", "frame_prefix", "config")
DESCRIPTIONS = {
    "instance": "the controller's instance id (0: the only one on the URL); set at start",
    "lcm_url": "the LCM URL of the controller; set at start",
    "frame_prefix": "put in front of every frame name; set at start",
    "config": "run configuration for safety.max_velocity and the URDF ('' = models/go1/quadctl.yaml); set at start",
    "publish_rate": "Hz of controller time: odom, joint_states, imu, foot contacts, tf (at most 1000: every tick)",
    "status_rate": "Hz: quadctl/status (also soon after a refusal or a controller event)",
    "auto_gait": "a non-zero cmd_vel or a path while the robot stands starts the gait",
    "gait": "the gait auto_gait starts: walk, trot, or '' for the controller's configured gait",
    "path_speed": "m/s along a quadctl/path",
    "stamp_source": "header stamps: 'ros' (the ROS clock at publication) or 'controller' (controller time)",
}


def _number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def check_parameter(name: str, value, limits) -> str:
    """'' when `value` is valid for parameter `name`, else why not."""
    if name in ("publish_rate", "status_rate"):
        if not (_number(value) and 0 < value <= MAX_RATE):
            return f"{name} {value!r}: a rate in (0, {MAX_RATE:g}] Hz"
    elif name == "path_speed":
        from quadctl import commands
        top = commands.command_limits(limits).max_path_speed  # the bridge's own path speed limit
        if not (_number(value) and 0 < value <= top):
            return f"path_speed {value!r}: in (0, {top:g}] m/s (safety.max_velocity)"
    elif name == "auto_gait":
        if not isinstance(value, bool):
            return f"auto_gait {value!r}: true or false"
    elif name == "gait":
        if value not in ("", "walk", "trot"):
            return f"gait {value!r}: 'walk', 'trot' or '' (the configured gait)"
    elif name == "stamp_source":
        if value not in ("ros", "controller"):
            return f"stamp_source {value!r}: 'ros' or 'controller'"
    elif name == "instance":
        if not (isinstance(value, int) and not isinstance(value, bool) and value >= 0):
            return f"instance {value!r}: a controller's instance id (0: the only one)"
    elif name in ("lcm_url", "frame_prefix", "config"):
        if not isinstance(value, str):
            return f"{name} {value!r}: a string"
    return ""
