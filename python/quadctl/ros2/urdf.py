"""What the bridge takes from the controller's URDF (models/go1/go1.urdf): the 12 joint names in
quadctl's order, the trunk and IMU links, and each joint's placement for the transforms.

quadctl's order is legs FR, FL, RR, RL and joints hip, thigh, calf (index 3 * leg + joint); the
URDF names them `<leg>_<joint>_joint`. Looked up by name, never by the file's order.
"""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from typing import Dict, List, Sequence, Tuple

from quadctl.ros2.conversions import quaternion_from_rpy

LEGS = ("FR", "FL", "RR", "RL")
LEG_JOINTS = ("hip", "thigh", "calf")


class UrdfError(ValueError):
    """The URDF lacks what the bridge needs (named in the message)."""


@dataclass(frozen=True)
class Joint:
    """One URDF joint: its placement in the parent link (xyz [m], rpy [rad]) and axis."""
    name: str
    type: str
    parent: str
    child: str
    xyz: Tuple[float, float, float]
    rpy: Tuple[float, float, float]
    axis: Tuple[float, float, float]


@dataclass(frozen=True)
class RobotModel:
    """The URDF as the bridge uses it."""
    text: str
    joints: Dict[str, Joint]
    joint_names: Tuple[str, ...]   # the 12 actuated joints in quadctl's order
    root_link: str                 # the trunk
    imu_link: str                  # the IMU's link (the trunk when the URDF has none)

    def fixed_joints(self) -> List[Joint]:
        return [j for j in self.joints.values() if j.type == "fixed"]


def _floats(text: str, default: Sequence[float]) -> Tuple[float, float, float]:
    if text is None:
        return tuple(default)
    vals = tuple(float(v) for v in text.split())
    if len(vals) != 3 or not all(math.isfinite(v) for v in vals):
        raise UrdfError(f"expected three finite numbers, got {text!r}")
    return vals


def parse(text: str) -> RobotModel:
    """RobotModel of a URDF's text; UrdfError when a quadctl joint or the root link is missing."""
    try:
        root = ET.fromstring(text)
    except ET.ParseError as e:
        raise UrdfError(f"not an XML file: {e}") from None
    joints: Dict[str, Joint] = {}
    for j in root.findall("joint"):
        origin = j.find("origin")
        axis = j.find("axis")
        parent, child = j.find("parent"), j.find("child")
        if parent is None or child is None:
            raise UrdfError(f"joint {j.get('name')}: no parent or child")
        joints[j.get("name")] = Joint(
            j.get("name"), j.get("type"), parent.get("link"), child.get("link"),
            _floats(origin.get("xyz") if origin is not None else None, (0, 0, 0)),
            _floats(origin.get("rpy") if origin is not None else None, (0, 0, 0)),
            _floats(axis.get("xyz") if axis is not None else None, (1, 0, 0)))
    names = tuple(f"{leg}_{part}_joint" for leg in LEGS for part in LEG_JOINTS)
    missing = [n for n in names if n not in joints or joints[n].type not in ("revolute", "continuous")]
    if missing:
        raise UrdfError(f"no revolute joints {', '.join(missing)} (quadctl's joint order is legs "
                        f"{'/'.join(LEGS)} x {'/'.join(LEG_JOINTS)})")
    links = [link.get("name") for link in root.findall("link")]
    children = {j.child for j in joints.values()}
    roots = [name for name in links if name not in children]
    if len(roots) != 1:
        raise UrdfError(f"expected one root link, found {roots}")
    imu = next((j.child for j in joints.values() if j.type == "fixed" and j.parent == roots[0]
                and "imu" in j.child.lower()), roots[0])
    return RobotModel(text, joints, names, roots[0], imu)


def load(path: str) -> RobotModel:
    """parse() of the file at `path`."""
    try:
        with open(path, encoding="utf-8") as f:
            return parse(f.read())
    except OSError as e:
        raise UrdfError(f"{path}: {e.strerror}") from None


# ---- the joints' transforms (for /tf) ------------------------------------------------------------

Quaternion = Tuple[float, float, float, float]  # x, y, z, w (ROS's order)


def quaternion_multiply(a: Quaternion, b: Quaternion) -> Quaternion:
    """a * b, both (x, y, z, w)."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz)


def joint_transform(joint: Joint, q: float = 0.0) -> Tuple[Tuple[float, float, float], Quaternion]:
    """The child link's pose in the parent link at joint angle q [rad]: (translation, rotation)."""
    rot = quaternion_from_rpy(*joint.rpy)
    if joint.type in ("revolute", "continuous") and q != 0.0:
        n = math.sqrt(sum(a * a for a in joint.axis))
        s = math.sin(q / 2) / n
        rot = quaternion_multiply(rot, (joint.axis[0] * s, joint.axis[1] * s, joint.axis[2] * s, math.cos(q / 2)))
    return joint.xyz, rot
