"""The controller's telemetry as ROS topics: /odom, /joint_states, /imu, the foot contacts, the
reference path and, when tf2_msgs is installed, /tf and /tf_static.

Driven by the LCM thread: each controller_state_t is looked at, and the state topics are published
when `publish_rate` has passed in controller time since the last (so a loaded bridge drops ticks,
never rates), with the newest robot_state_t and body_estimate_t of the same controller.
"""
from __future__ import annotations

import importlib.util
import math
from dataclasses import dataclass, field
from typing import Callable, List, Tuple

from geometry_msgs.msg import PoseStamped, TransformStamped
from nav_msgs.msg import Odometry, Path
from rclpy.qos import DurabilityPolicy, QoSProfile
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import ColorRGBA, MultiArrayDimension, String, UInt8MultiArray
from visualization_msgs.msg import Marker, MarkerArray

from quadctl.ros2 import conversions, urdf
from quadctl.ros2.frames import Frames

TF_AVAILABLE = importlib.util.find_spec("tf2_msgs") is not None
LEG_NAMES = urdf.LEGS
TRAIL_PERIOD = 0.1      # [s] of controller time between two points of the reference path's trail
TRAIL_POINTS = 3000     # at most (5 min at 10 Hz)
TRAIL_PUBLISH = 0.5     # [s] between two /quadctl/reference_path messages
MARKER_PERIOD = 0.05    # [s] at least between two quadctl/foot_markers (for the eye: 20 Hz at most)


def _qos(depth: int = 10, latched: bool = False) -> QoSProfile:
    q = QoSProfile(depth=depth)
    if latched:
        q.durability = DurabilityPolicy.TRANSIENT_LOCAL
    return q


@dataclass
class TelemetryCounts:
    """What the telemetry side did (reported in /quadctl/status)."""
    controller_states: int = 0
    published: int = 0             # state-topic publications (one per topic group)
    no_pose: int = 0               # ticks due without a pose to publish on /odom (estimate invalid)
    last_source: str = ""
    trail: List[Tuple[float, float]] = field(default_factory=list)


class Telemetry:
    """The publishers of the state topics and what decides when they publish."""

    def __init__(self, node, model: urdf.RobotModel, frames: Frames, rate: float,
                 stamp: Callable[[float], object], latest: Callable[[str], object],
                 estimator_runs: Callable[[], bool]):
        self.node = node
        self.model = model
        self.frames = frames
        self.rate = rate
        self.stamp = stamp          # controller time [s] -> builtin_interfaces/Time
        self.latest = latest        # LCM channel -> newest decoded message (or None)
        self.estimator_runs = estimator_runs  # whether the controller publishes body_estimate_t
        self.counts = TelemetryCounts()
        self._last = -math.inf
        self._trail_t = -math.inf
        self._trail_pub = -math.inf
        self._trail_mode = ""
        self._markers_t = -math.inf
        self.odom = node.create_publisher(Odometry, "odom", _qos())
        self.joints = node.create_publisher(JointState, "joint_states", _qos())
        self.imu = node.create_publisher(Imu, "imu", _qos())
        self.contacts = node.create_publisher(UInt8MultiArray, "quadctl/foot_contacts", _qos())
        self.markers = node.create_publisher(MarkerArray, "quadctl/foot_markers", _qos())
        self.path = node.create_publisher(Path, "quadctl/reference_path", _qos(1))
        self.description = node.create_publisher(String, "robot_description", _qos(1, latched=True))
        self.description.publish(String(data=model.text))
        self.tf = self.tf_static = None
        if TF_AVAILABLE:
            from tf2_msgs.msg import TFMessage
            self._tf_type = TFMessage
            self.tf = node.create_publisher(TFMessage, "/tf", _qos(100))
            self.tf_static = node.create_publisher(TFMessage, "/tf_static", _qos(1, latched=True))
            self._publish_static()

    # ---- driven by the LCM thread ----------------------------------------------------------------

    def on_controller_state(self, cs) -> float:
        """Publish the state topics if they are due at this controller_state_t; returns the
        controller seconds until they are due next."""
        from quadctl import lcm_channels as ch
        self.counts.controller_states += 1
        t = cs.utime * 1e-6
        self._update_trail(cs, t)
        if t < self._last:          # the controller restarted (its clock went back)
            self._last = -math.inf
        period = 1.0 / self.rate
        if t - self._last < period - 1e-7:
            return period - (t - self._last)
        # on the grid of the period, so that a late publication does not slow the rate down; a
        # gap of more than a period (the bridge starved, the controller paused) starts it again
        self._last = self._last + period if t - self._last < 2 * period else t
        stamp = self.stamp(t)
        rs = self.latest(ch.ROBOT_STATE)
        est = self.latest(ch.ESTIMATE) if self.estimator_runs() else None
        self.counts.published += 1
        self._publish_odom(rs, est, stamp)
        if rs is not None:
            self._publish_joints(rs, stamp)
            self._publish_imu(rs, stamp)
        self._publish_contacts(cs, stamp, t)
        return period

    # ---- the topics ------------------------------------------------------------------------------

    def _publish_odom(self, rs, est, stamp) -> None:
        o = conversions.odometry(rs, est)
        if o is None:
            self.counts.no_pose += 1
            return
        self.counts.last_source = o.source
        m = Odometry()
        m.header.stamp = stamp
        m.header.frame_id = self.frames.pose_frame(o.source)
        m.child_frame_id = self.frames.base
        p, q = m.pose.pose.position, m.pose.pose.orientation
        p.x, p.y, p.z = o.position
        q.x, q.y, q.z, q.w = o.orientation
        m.pose.covariance = o.pose_covariance
        t = m.twist.twist
        t.linear.x, t.linear.y, t.linear.z = o.linear
        t.angular.x, t.angular.y, t.angular.z = o.angular
        m.twist.covariance = o.twist_covariance
        self.odom.publish(m)
        if self.tf is not None:
            tr = TransformStamped()
            tr.header = m.header
            tr.child_frame_id = self.frames.base
            tr.transform.translation.x, tr.transform.translation.y, tr.transform.translation.z = o.position
            r = tr.transform.rotation
            r.x, r.y, r.z, r.w = o.orientation
            qs = rs.q if rs is not None else ()
            joints = [self._joint_tf(name, q_i, stamp) for name, q_i in zip(self.model.joint_names, qs)]
            self.tf.publish(self._tf_type(transforms=[tr, *joints]))

    def _publish_joints(self, rs, stamp) -> None:
        m = JointState()
        m.header.stamp = stamp
        m.name = list(self.model.joint_names)
        m.position = [float(v) for v in rs.q]
        m.velocity = [float(v) for v in rs.dq]
        m.effort = [float(v) for v in rs.tau]
        self.joints.publish(m)

    def _publish_imu(self, rs, stamp) -> None:
        m = Imu()
        m.header.stamp = stamp
        m.header.frame_id = self.frames.imu
        q = m.orientation
        q.x, q.y, q.z, q.w = conversions.xyzw(rs.imu_quaternion)
        m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z = (float(v) for v in rs.imu_gyro)
        a = m.linear_acceleration
        a.x, a.y, a.z = (float(v) for v in rs.imu_accelerometer)
        # covariances left at zero: "unknown" (sensor_msgs/Imu)
        self.imu.publish(m)

    def _publish_contacts(self, cs, stamp, t: float) -> None:
        contact = [bool(c) for c in cs.contact]  # LCM's Python decodes a boolean array as a map
        m = UInt8MultiArray()
        m.layout.dim = [MultiArrayDimension(label=",".join(LEG_NAMES), size=4, stride=4)]
        m.data = [1 if c else 0 for c in contact]
        self.contacts.publish(m)
        if t - self._markers_t < MARKER_PERIOD:
            return
        self._markers_t = t
        arr = MarkerArray()
        for i, leg in enumerate(LEG_NAMES):
            mk = Marker()
            mk.header.stamp = stamp
            mk.header.frame_id = self.frames.base
            mk.ns, mk.id, mk.type, mk.action = "quadctl_feet", i, Marker.SPHERE, Marker.ADD
            mk.pose.position.x, mk.pose.position.y, mk.pose.position.z = (float(v) for v in cs.foot[i])
            mk.pose.orientation.w = 1.0
            mk.scale.x = mk.scale.y = mk.scale.z = 0.04
            mk.color = ColorRGBA(r=0.1, g=0.8, b=0.1, a=1.0) if contact[i] else ColorRGBA(r=0.6, g=0.6, b=0.6, a=0.6)
            mk.text = leg
            arr.markers.append(mk)
        self.markers.publish(arr)

    def _update_trail(self, cs, t: float) -> None:
        """The trail of the path reference p_d while the path follower runs: the reference path
        (the controller does not publish the curve itself)."""
        from quadctl.msgs.quadctl_lcm import controller_state_t as cst
        following = cs.velocity_source == cst.SOURCE_PATH and cs.mode in (cst.MODE_WALK, cst.MODE_TROT)
        key = f"{cs.mode}/{cs.velocity_source}"
        if key != self._trail_mode:
            if following:
                self.counts.trail = []
            self._trail_mode = key
        if following and t - self._trail_t >= TRAIL_PERIOD:
            self._trail_t = t
            self.counts.trail.append((float(cs.ref_position[0]), float(cs.ref_position[1])))
            del self.counts.trail[:-TRAIL_POINTS]
        if t - self._trail_pub >= TRAIL_PUBLISH and (following or self.counts.trail):
            self._trail_pub = t
            m = Path()
            m.header.stamp = self.stamp(t)
            m.header.frame_id = self.frames.pose_frame(self.counts.last_source or "estimator")
            for x, y in self.counts.trail:
                ps = PoseStamped()
                ps.header = m.header
                ps.pose.position.x, ps.pose.position.y = x, y
                ps.pose.orientation.w = 1.0
                m.poses.append(ps)
            self.path.publish(m)

    # ---- tf ---------------------------------------------------------------------------------------

    def _joint_tf(self, name: str, q: float, stamp) -> TransformStamped:
        j = self.model.joints[name]
        xyz, rot = urdf.joint_transform(j, float(q))
        tr = TransformStamped()
        tr.header.stamp = stamp
        tr.header.frame_id = self.frames.link(j.parent)
        tr.child_frame_id = self.frames.link(j.child)
        tr.transform.translation.x, tr.transform.translation.y, tr.transform.translation.z = xyz
        r = tr.transform.rotation
        r.x, r.y, r.z, r.w = rot
        return tr

    def _publish_static(self) -> None:
        now = self.node.get_clock().now().to_msg()
        self.tf_static.publish(self._tf_type(
            transforms=[self._joint_tf(j.name, 0.0, now) for j in self.model.fixed_joints()]))
