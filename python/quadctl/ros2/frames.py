"""The bridge's frame names (REP 105), each with the --frame-prefix in front (two robots in one
ROS graph: `go1a/`, `go1b/`).

  world          the simulator's ground truth (fixed, no drift): /odom's frame when the
                 controller walks on ground truth
  odom           quadctl's estimator or the Go1's own odometry (continuous, drifts): /odom's
                 frame when the controller walks on an estimate
  <trunk>        the URDF's root link (models/go1/go1.urdf: `trunk`), /odom's child frame
  <imu link>     the URDF's IMU link (`imu_link`), /imu's frame
"""
from __future__ import annotations

from dataclasses import dataclass

from quadctl.ros2.conversions import SOURCE_FRAMES


@dataclass(frozen=True)
class Frames:
    prefix: str
    root_link: str
    imu_link: str

    def link(self, name: str) -> str:
        """A URDF link's frame."""
        return self.prefix + name

    @property
    def base(self) -> str:
        return self.link(self.root_link)

    @property
    def imu(self) -> str:
        return self.link(self.imu_link)

    def pose_frame(self, source: str) -> str:
        """The frame of a pose from `source` (conversions.SOURCE_FRAMES)."""
        return self.prefix + SOURCE_FRAMES[source]

    def accepts_path_frame(self, frame_id: str, source: str) -> bool:
        """Whether a nav_msgs/Path given in `frame_id` is in the frame of the controller's pose
        (the bridge does no tf lookups); an empty frame_id means that frame."""
        return frame_id in ("", self.pose_frame(source))


def check_prefix(prefix: str) -> str:
    """The prefix if it is a valid start of a frame name (letters, digits, _ and /, not starting
    with a digit or /), else ValueError."""
    import re
    if prefix and not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_/]*", prefix):
        raise ValueError(f"--frame-prefix {prefix!r}: letters, digits, '_' and '/', not starting with a digit or '/'")
    return prefix
