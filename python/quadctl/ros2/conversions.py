"""quadctl's telemetry as ROS quantities: plain numbers in, plain numbers out (no rclpy here).

Conventions (REP 103): x forward, y left, z up; quaternions in ROS's (x, y, z, w) order where
quadctl's LCM messages carry (w, x, y, z); nav_msgs/Odometry's twist in the child (trunk) frame
where quadctl's linear velocities are in the world frame. Covariances are row-major 6 x 6 over
(x, y, z, rotation about x, y, z).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import List, Sequence, Tuple

Vec3 = Tuple[float, float, float]
QuatXYZW = Tuple[float, float, float, float]

# A variance for what the source does not estimate (the estimator's orientation and angular
# velocity): large, so a fuser (robot_localization) gives it no weight, where 0 would claim it exact.
UNKNOWN_VARIANCE = 1.0e6

# Where the pose of /odom comes from, and the frame it is given in (the name without the prefix).
SOURCE_FRAMES = {
    "ground_truth": "world",  # the simulator's truth: fixed to the world, no drift (REP 105's map-like frame)
    "estimator": "odom",      # quadctl's IMU + leg odometry, or the Go1's own odometry on go1-high: drifts
}


def xyzw(q_wxyz: Sequence[float]) -> QuatXYZW:
    """(w, x, y, z) as ROS's (x, y, z, w)."""
    return (float(q_wxyz[1]), float(q_wxyz[2]), float(q_wxyz[3]), float(q_wxyz[0]))


def rotation_matrix(q_wxyz: Sequence[float]) -> List[List[float]]:
    """The rotation matrix (body -> world) of a unit quaternion (w, x, y, z)."""
    w, x, y, z = (float(v) for v in q_wxyz)
    n = math.sqrt(w * w + x * x + y * y + z * z) or 1.0
    w, x, y, z = w / n, x / n, y / n, z / n
    return [[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]]


def to_body(q_wxyz: Sequence[float], v_world: Sequence[float]) -> Vec3:
    """A world-frame vector in the body frame: R^T v."""
    r = rotation_matrix(q_wxyz)
    return tuple(sum(r[i][k] * float(v_world[i]) for i in range(3)) for k in range(3))


def quaternion_from_rpy(roll: float, pitch: float, yaw: float) -> QuatXYZW:
    """The rotation Rz(yaw) Ry(pitch) Rx(roll) (Z-Y-X angles, URDF's rpy) as a quaternion (x, y, z, w)."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return (sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy)


def _variance(std: float) -> float:
    return float(std) ** 2 if math.isfinite(std) and std >= 0 else UNKNOWN_VARIANCE


def covariance(linear: Sequence[Sequence[float]], angular_variance: float) -> List[float]:
    """A 6 x 6 covariance (row-major, 36 numbers) from a 3 x 3 block for the linear part and one
    variance for each rotational axis."""
    c = [0.0] * 36
    for i in range(3):
        for j in range(3):
            c[6 * i + j] = float(linear[i][j])
        c[6 * (i + 3) + i + 3] = float(angular_variance)
    return c


def diagonal(stds: Sequence[float]) -> List[List[float]]:
    """A 3 x 3 diagonal covariance of three standard deviations (non-finite: UNKNOWN_VARIANCE)."""
    return [[_variance(stds[i]) if i == j else 0.0 for j in range(3)] for i in range(3)]


def rotate_covariance(q_wxyz: Sequence[float], cov_world: Sequence[Sequence[float]]) -> List[List[float]]:
    """A world-frame 3 x 3 covariance in the body frame: R^T C R."""
    r = rotation_matrix(q_wxyz)
    rc = [[sum(r[k][i] * cov_world[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
    return [[sum(rc[i][k] * r[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


@dataclass
class Odometry:
    """The trunk's pose and twist as nav_msgs/Odometry carries them."""
    source: str                # a SOURCE_FRAMES key
    position: Vec3             # trunk origin in the source's frame [m]
    orientation: QuatXYZW      # trunk -> frame
    linear: Vec3               # trunk frame [m/s]
    angular: Vec3              # trunk frame [rad/s]
    pose_covariance: List[float]
    twist_covariance: List[float]


def odometry_from_estimate(est) -> Odometry:
    """/odom from a body_estimate_t (quadctl's estimator, or go1-high's robot odometry): its pose,
    velocity and standard deviations; orientation and angular rate not estimated (UNKNOWN_VARIANCE)."""
    q = est.orientation
    return Odometry(
        "estimator", tuple(float(v) for v in est.position), xyzw(q), to_body(q, est.velocity),
        tuple(float(v) for v in est.angular_velocity),
        covariance(diagonal(est.position_std), UNKNOWN_VARIANCE),
        covariance(rotate_covariance(q, diagonal(est.velocity_std)), UNKNOWN_VARIANCE))


def odometry_from_truth(rs) -> Odometry:
    """/odom from a robot_state_t's ground truth (simulation): exact, zero covariance."""
    q = rs.base_orientation
    zero = [[0.0] * 3 for _ in range(3)]
    return Odometry(
        "ground_truth", tuple(float(v) for v in rs.base_position), xyzw(q), to_body(q, rs.base_linear_velocity),
        tuple(float(v) for v in rs.base_angular_velocity), covariance(zero, 0.0), covariance(zero, 0.0))


def odometry(rs, est) -> Odometry:
    """The pose the controller uses: the estimate when the controller publishes one (estimator,
    go1-low, go1-high), else the simulator's ground truth; None when neither is there."""
    if est is not None and est.valid:
        return odometry_from_estimate(est)
    if est is None and rs is not None and rs.has_ground_truth:
        return odometry_from_truth(rs)
    return None


def finite(values: Sequence[float]) -> bool:
    return all(math.isfinite(v) for v in values)
