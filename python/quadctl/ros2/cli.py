"""python -m quadctl ros2: the command line of the ROS 2 bridge (docs/ros2.md).

Every option is also a ROS parameter of the bridge node (`--publish-rate` is `publish_rate`);
arguments after `--ros-args` go to ROS (remappings, `-p name:=value`, a namespace). A bad value is
a one-line error and exit 2, before anything starts.
"""
from __future__ import annotations

import argparse
import math
import sys
from typing import List, Optional

from quadctl import lcm_channels as ch

EPILOG = """\
topics: in  cmd_vel (geometry_msgs/Twist), quadctl/path (nav_msgs/Path)
        out odom, joint_states, imu, quadctl/status, quadctl/reference_path, quadctl/foot_contacts,
            quadctl/foot_markers, robot_description (and tf, tf_static when tf2_msgs is installed)
services: quadctl/{stand,walk,trot,lie_down,estop,resume} (std_srvs/Trigger)
ROS 2 comes from tools/setup.sh --ros2; on a machine without a network run it inside a private
network namespace with ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST (docs/ros2.md)."""


def _positive_rate(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not (math.isfinite(v) and 0 < v <= 1000):
        raise argparse.ArgumentTypeError(f"{text}: a rate in (0, 1000] Hz")
    return v


def _instance(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an instance id (the number quadctl prints)") from None
    if v <= 0:
        raise argparse.ArgumentTypeError(f"{text}: instance ids are positive")
    return v


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m quadctl ros2",
        description="A ROS 2 node bridging a running quadctl controller (sim, go1-low, go1-high): cmd_vel, "
                    "mode services and paths in; odometry, joint states, IMU, contacts and status out.",
        epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--instance", type=_instance, default=0, metavar="ID",
                   help="the controller's instance id (default: the only controller on the URL)")
    p.add_argument("--lcm-url", default=ch.DEFAULT_URL, metavar="URL", help=f"LCM URL (default {ch.DEFAULT_URL})")
    p.add_argument("--frame-prefix", default="", metavar="P", help="put in front of every frame name (e.g. go1/)")
    p.add_argument("--config", default="", metavar="FILE",
                   help="the controller's run configuration: safety.max_velocity and the URDF "
                        "(default models/go1/quadctl.yaml)")
    p.add_argument("--publish-rate", type=_positive_rate, default=50.0, metavar="HZ",
                   help="odom, joint_states, imu, contacts, tf per second of controller time (default 50; "
                        "1000: every tick)")
    p.add_argument("--status-rate", type=_positive_rate, default=2.0, metavar="HZ",
                   help="quadctl/status per second (default 2)")
    p.add_argument("--no-auto-gait", action="store_true",
                   help="a non-zero cmd_vel while standing does not start the gait")
    p.add_argument("--gait", choices=("walk", "trot"), default="",
                   help="the gait cmd_vel starts (default: the controller's configured gait)")
    p.add_argument("--path-speed", type=float, default=0.2, metavar="M_S", help="speed along quadctl/path (0.2)")
    p.add_argument("--stamp", choices=("ros", "controller"), default="ros",
                   help="header stamps: the ROS clock (default) or the controller's time")
    return p


def run(argv: Optional[List[str]] = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    ros_args: List[str] = []
    if "--ros-args" in argv:
        i = argv.index("--ros-args")
        argv, ros_args = argv[:i], argv[i:]
    args = parser().parse_args(argv)

    from quadctl import commands
    from quadctl.ros2 import environment, frames, urdf
    try:
        frames.check_prefix(args.frame_prefix)
        limits = commands.load_max_velocity(args.config or None)
        top = commands.command_limits(limits).max_path_speed  # the bridge's own path speed limit
        if not (math.isfinite(args.path_speed) and 0 < args.path_speed <= top):
            raise ValueError(f"--path-speed {args.path_speed}: in (0, {top:g}] m/s (safety.max_velocity)")
        from quadctl import robot_config
        model = urdf.load(str(robot_config.load(args.config or None).urdf_path))
    except (ValueError, urdf.UrdfError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    ok, why = environment.available()
    if not ok:
        print(f"error: {why}", file=sys.stderr)
        return 2
    environment.reexec_with_library_path()  # returns once the ROS libraries are on the path

    import rclpy

    from quadctl.ros2.node import Bridge
    from quadctl.ros2.parameters import Options
    opts = Options(instance=args.instance, lcm_url=args.lcm_url, frame_prefix=args.frame_prefix,
                   config=args.config, publish_rate=args.publish_rate, status_rate=args.status_rate,
                   auto_gait=not args.no_auto_gait, gait=args.gait, path_speed=args.path_speed,
                   stamp_source=args.stamp)
    try:
        rclpy.init(args=["quadctl_bridge", *ros_args])
    except Exception as e:  # noqa: BLE001 - rclpy's own errors (a bad --ros-args) as one line
        print(f"error: ROS 2: {e}", file=sys.stderr)
        return 2
    try:
        bridge = Bridge(opts, model, limits)
    except (ValueError, RuntimeError) as e:
        print(f"error: {e}", file=sys.stderr)
        rclpy.try_shutdown()
        return 2
    bridge.run()
    return 0
