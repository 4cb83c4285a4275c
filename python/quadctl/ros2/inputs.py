"""ROS in, LCM out: /cmd_vel (geometry_msgs/Twist) -> velocity commands, /quadctl/path
(nav_msgs/Path) -> a waypoint path command, each through the checks `send` runs
(quadctl.commands: the controller's own limits), and the gait started from stand on the first
non-zero twist or a path (parameter `auto_gait`).

Nothing here feeds the controller's watchdog on its own: each cmd_vel is one velocity command, so
when cmd_vel stops the controller stops the gait after safety.command_timeout, as it does for any
other sender.
"""
from __future__ import annotations

import math
import time
from typing import Callable, Optional

from quadctl import commands
from quadctl import lcm_channels as ch
from quadctl.ros2.controller_view import ControllerView
from quadctl.ros2.diagnostics import BridgeCounts
from quadctl.ros2.frames import Frames

GAIT_RETRY = 1.0  # [s] between two gait requests while cmd_vel asks to move and the robot stands


class Inputs:
    """The callbacks of /cmd_vel and /quadctl/path."""

    def __init__(self, view: ControllerView, counts: BridgeCounts, send: Callable[[str, object], None],
                 limits, warn: Callable[[str], None], params: Callable[[], dict],
                 pose_source: Callable[[], str], frames: Frames):
        self.view = view
        self.counts = counts
        self.send = send                # (LCM channel, message) -> published with the target
        self.limits = limits            # safety.max_velocity of the run configuration
        self.warn = warn
        self.params = params            # the live ROS parameters: auto_gait, gait, path_speed
        self.pose_source = pose_source
        self.frames = frames
        self._gait_requested = -math.inf

    def refuse(self, kind: str, why: str) -> None:
        self.counts.refuse(kind, why)
        self.warn(f"{kind} refused: {why}")

    def _controller_heard(self, kind: str) -> bool:
        if not self.view.heard_within(1.0):
            self.refuse(kind, "no controller heard (see /quadctl/status)")
            return False
        return True

    # ---- /cmd_vel ---------------------------------------------------------------------------------

    def on_cmd_vel(self, msg) -> None:
        """A geometry_msgs/Twist in the body frame: (linear.x, linear.y, angular.z) is sent."""
        six = (msg.linear.x, msg.linear.y, msg.linear.z, msg.angular.x, msg.angular.y, msg.angular.z)
        if not all(math.isfinite(v) for v in six):
            self.refuse("cmd_vel", f"non-finite twist {tuple(six)}")
            return
        v = (msg.linear.x, msg.linear.y, msg.angular.z)
        try:
            commands.check_velocity(v, self.limits)
        except commands.UsageError as e:
            self.refuse("cmd_vel", str(e))
            return
        if not self._controller_heard("cmd_vel"):
            return
        self.send(ch.CMD_VEL, commands.velocity_message(*v))
        self.counts.accept("cmd_vel")
        if any(v) and self.view.mode == "stand":
            self.start_gait("cmd_vel")

    def start_gait(self, why: str) -> Optional[str]:
        """From stand, request the gait (parameter `gait`, or the configured one) unless
        `auto_gait` is off or a request went out within GAIT_RETRY; the gait's name, or None."""
        p = self.params()
        if not p["auto_gait"] or time.monotonic() - self._gait_requested < GAIT_RETRY:
            return None
        name = p["gait"] or ("trot" if self.view.gait == "trot" else "walk")
        self._gait_requested = time.monotonic()
        self.send(ch.CMD_MODE, commands.checked_mode_message(name))
        self.counts.accept(f"gait_started_by_{why}")
        return name

    # ---- /quadctl/path ----------------------------------------------------------------------------

    def on_path(self, msg) -> None:
        """A nav_msgs/Path in the frame of the controller's pose -> a waypoint path at parameter
        `path_speed`, checked as `send path` checks it (2..64 points, the speed limit)."""
        source = self.pose_source() or "estimator"
        if not self.frames.accepts_path_frame(msg.header.frame_id, source):
            self.refuse("path", f"frame '{msg.header.frame_id}': paths are taken in the frame of the controller's "
                                f"pose, '{self.frames.pose_frame(source)}' ({source}; the bridge does no tf lookups)")
            return
        points = [[p.pose.position.x, p.pose.position.y] for p in msg.poses]
        if not all(math.isfinite(c) for pt in points for c in pt):
            self.refuse("path", "a pose is not finite")
            return
        spec = {"type": "waypoints", "from_start": True, "speed": self.params()["path_speed"], "points": points}
        try:
            fields = commands.path_from_spec(spec, self.limits)
        except commands.UsageError as e:
            self.refuse("path", f"{len(points)} poses: {e}")
            return
        if not self._controller_heard("path"):
            return
        self.send(ch.CMD_PATH, commands.path_message(*fields))
        self.counts.accept("path")
        if self.view.mode == "stand":
            self.start_gait("path")
