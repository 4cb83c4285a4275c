"""A plain rclpy node that drives a quadctl controller through `python -m quadctl ros2` (run by
tests/python/test_ros2_bridge.py inside a private network namespace, the bridge started with
--stamp controller so that every stamp is controller time).

--scenario drive: it calls the stand service, asks for resume while standing (ignored, with the controller's reason),
sends a NaN twist (refused and counted), drives cmd_vel 0.2 m/s for 5 s of controller time, stops
and watches the watchdog stop the gait, then walks again and kills the bridge mid-walk, watching
the controller over LCM (quadctl.connection) stop the gait on its own.
--scenario paths: a second bridge in the namespace /wrong bridges an instance that is not there
(its status and refusals); then paths to the right one: more than 64 poses, a wrong frame, a NaN
pose (refused), a parameter beyond its range (refused), and a 2-point path that the robot walks
to its end from stand (the gait started by the path), its reference trail on
quadctl/reference_path. Prints what it saw as JSON.
"""
import argparse
import json
import math
import os
import signal
import threading
import time

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger

from quadctl import lcm_channels as ch
from quadctl.connection import Connection


def rotate(q, v):
    """The vector v rotated by the unit quaternion q (x, y, z, w)."""
    x, y, z, w = q
    tx, ty, tz = 2 * (y * v[2] - z * v[1]), 2 * (z * v[0] - x * v[2]), 2 * (x * v[1] - y * v[0])
    return (v[0] + w * tx + y * tz - z * ty, v[1] + w * ty + z * tx - x * tz, v[2] + w * tz + x * ty - y * tx)


def stamp(h):
    return h.stamp.sec + h.stamp.nanosec * 1e-9


class Driver:
    def __init__(self, ns=""):
        self.node = rclpy.create_node("quadctl_test_driver")
        self.ns = ns
        self.odom = []       # (t, x, y, yaw, vx, frame, pose covariance diagonal)
        self.joints = []     # (t, names)
        self.status = {}     # status name -> {key: value}, and "message" / "level"
        n = self.node
        n.create_subscription(Odometry, "odom", self.on_odom, 50)
        n.create_subscription(JointState, "joint_states",
                              lambda m: self.joints.append((stamp(m.header), list(m.name))), 50)
        n.create_subscription(DiagnosticArray, f"{ns}quadctl/status", self.on_status, 10)
        self.cmd = n.create_publisher(Twist, f"{ns}cmd_vel", 10)
        self.clients = {s: n.create_client(Trigger, f"{ns}quadctl/{s}") for s in ("stand", "resume")}
        self.tf = {}          # child frame -> (parent, translation, rotation xyzw): the newest /tf
        self.tf_static = {}
        self.feet = None      # the newest quadctl/foot_markers positions (trunk frame)
        try:
            from rclpy.qos import DurabilityPolicy, QoSProfile
            from tf2_msgs.msg import TFMessage
            latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
            n.create_subscription(TFMessage, "/tf", lambda m: self.on_tf(m, self.tf), 100)
            n.create_subscription(TFMessage, "/tf_static", lambda m: self.on_tf(m, self.tf_static), latched)
        except ImportError:
            pass
        from std_msgs.msg import UInt8MultiArray
        from visualization_msgs.msg import MarkerArray
        n.create_subscription(MarkerArray, f"{ns}quadctl/foot_markers", self.on_feet, 10)
        self.contacts = []    # (label, data) of quadctl/foot_contacts
        n.create_subscription(UInt8MultiArray, f"{ns}quadctl/foot_contacts",
                              lambda m: self.contacts.append((m.layout.dim[0].label, list(m.data))), 50)

    def on_tf(self, m, into):
        for t in m.transforms:
            tr, r = t.transform.translation, t.transform.rotation
            into[t.child_frame_id] = (t.header.frame_id, (tr.x, tr.y, tr.z), (r.x, r.y, r.z, r.w))

    def on_feet(self, m):
        self.feet = [(mk.pose.position.x, mk.pose.position.y, mk.pose.position.z) for mk in m.markers]

    def foot_by_tf(self, leg):
        """The foot's position in the trunk frame, composed along /tf and /tf_static."""
        frame, p = f"{leg}_foot", (0.0, 0.0, 0.0)
        while frame in self.tf or frame in self.tf_static:
            parent, t, q = self.tf.get(frame) or self.tf_static[frame]
            if parent in ("world", "odom"):
                break
            p = tuple(a + b for a, b in zip(rotate(q, p), t))
            frame = parent
        return frame, p

    def on_odom(self, m):
        p, q = m.pose.pose.position, m.pose.pose.orientation
        yaw = math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))
        cov = [m.pose.covariance[7 * i] for i in range(6)]
        self.odom.append((stamp(m.header), p.x, p.y, yaw, m.twist.twist.linear.x, m.header.frame_id, cov))

    def on_status(self, m):
        for s in m.status:
            d = {kv.key: kv.value for kv in s.values}
            d["message"] = s.message
            d["level"] = s.level[0] if isinstance(s.level, bytes) else s.level
            self.status[s.name] = d

    def spin(self, seconds):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            rclpy.spin_once(self.node, timeout_sec=0.01)

    def until(self, cond, timeout, what):
        end = time.monotonic() + timeout
        while not cond():
            if time.monotonic() > end:
                raise SystemExit(f"timeout ({timeout} s) waiting for {what}; status {json.dumps(self.status)}")
            rclpy.spin_once(self.node, timeout_sec=0.02)

    def call(self, service, timeout=60.0):
        c = self.clients[service]
        self.until(lambda: c.service_is_ready(), 60, f"service {service}")
        f = c.call_async(Trigger.Request())
        self.until(f.done, timeout, f"the answer of {service}")
        return [f.result().success, f.result().message]

    def controller(self, key):
        return self.status.get("quadctl: controller", {}).get(key)

    def bridge(self, key):
        return int(self.status.get("quadctl: bridge", {}).get(key, 0))

    def drive(self, vx, seconds, rate=20.0):
        """Publish cmd_vel (vx, 0, 0) for `seconds` of controller time (the odom stamps)."""
        t = Twist()
        t.linear.x = vx
        self.until(lambda: self.odom, 30, "odom")
        t0 = self.odom[-1][0]
        while self.odom[-1][0] - t0 < seconds:
            self.cmd.publish(t)
            self.spin(1.0 / rate)
        return t0


def drive_scenario(args):
    d = Driver()
    out = {}
    # the controller over LCM as well, for after the bridge is gone
    conn = Connection(ch.DEFAULT_URL)
    events = []
    conn.on_decoded(ch.STATUS, lambda m: events.append((m.utime * 1e-6, m.code)))
    conn.keep_latest(ch.CONTROLLER_STATE)
    stop = threading.Event()

    def handle_lcm():
        while not stop.is_set():
            conn.handle_pending(0.05)
    threading.Thread(target=handle_lcm, daemon=True).start()

    d.until(lambda: d.controller("mode") not in (None, "unknown"), 60, "the controller in quadctl/status")
    out["stand"] = d.call("stand")
    out["resume_while_standing"] = d.call("resume")
    d.until(lambda: d.cmd.get_subscription_count() > 0, 30, "the bridge on cmd_vel")
    nan = Twist()
    nan.linear.x = float("nan")
    d.cmd.publish(nan)
    d.until(lambda: d.bridge("refused cmd_vel") >= 1, 30, "the NaN twist refused in quadctl/status")
    out["refused_cmd_vel"] = d.bridge("refused cmd_vel")
    out["last_refusal"] = d.status["quadctl: bridge"]["last_refusal"]
    out["mode_after_nan"] = d.controller("mode")

    # 5 s at 0.2 m/s, then nothing: the watchdog stops the gait
    d.odom.clear()
    d.joints.clear()
    d.contacts.clear()
    t0 = d.drive(0.2, 5.0)
    out["contact_labels"] = sorted({c[0] for c in d.contacts})
    out["contact_patterns"] = len({tuple(c[1]) for c in d.contacts})  # the gait lifts the feet in turn
    start = next(o for o in d.odom if o[0] >= t0)
    walking = [j for j in d.joints if j[0] >= t0]
    t_last = d.odom[-1][0]
    out["mode_while_driving"] = d.controller("mode")
    d.until(lambda: d.controller("mode") == "stand", 30, "stand after cmd_vel ended")
    d.spin(1.0)
    end = d.odom[-1]
    dx, dy = end[1] - start[1], end[2] - start[2]
    out["forward"] = dx * math.cos(start[3]) + dy * math.sin(start[3])
    out["frame"] = end[5]
    out["pose_covariance"] = end[6]
    out["speed_after"] = max(abs(o[4]) for o in d.odom if o[0] >= d.odom[-1][0] - 0.5)
    dog = [t for t, code in events if code == "watchdog" and t >= t_last - 0.05]
    out["watchdog_after"] = dog[0] - t_last if dog else None
    out["joint_names"] = walking[-1][1] if walking else []
    span = walking[-1][0] - walking[0][0] if len(walking) > 1 else 0.0
    out["joint_rate"] = (len(walking) - 1) / span if span > 0 else 0.0
    out["joint_stamps_increasing"] = all(b[0] > a[0] for a, b in zip(walking, walking[1:]))
    # /tf and /tf_static: the odometry's frame -> trunk -> the legs' links; the feet where the
    # controller measures them (quadctl/foot_markers, from its own leg model)
    out["tf_parents"] = {child: v[0] for child, v in {**d.tf_static, **d.tf}.items()}
    out["foot_errors"] = []
    if d.tf and d.feet:
        d.spin(0.2)
        for i, leg in enumerate(("FR", "FL", "RR", "RL")):
            root, p = d.foot_by_tf(leg)
            out["foot_errors"].append([root, math.dist(p, d.feet[i])])

    # walk again and kill the bridge mid-walk: the controller's watchdog stops the gait
    d.drive(0.2, 2.0)
    out["mode_before_kill"] = d.controller("mode")
    t_kill = conn.latest(ch.CONTROLLER_STATE).utime * 1e-6
    os.kill(args.bridge_pid, signal.SIGKILL)
    end = time.monotonic() + 30
    while time.monotonic() < end:
        cs = conn.latest(ch.CONTROLLER_STATE)
        if cs.mode == cs.MODE_STAND and cs.utime * 1e-6 > t_kill:
            break
        time.sleep(0.05)
    cs = conn.latest(ch.CONTROLLER_STATE)
    out["mode_after_kill"] = int(cs.mode) == cs.MODE_STAND
    dog = [t for t, code in events if code == "watchdog" and t >= t_kill]
    out["watchdog_after_kill"] = dog[0] - t_kill if dog else None
    stop.set()
    return out


def path_message(points, frame="world"):
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import Path
    m = Path()
    m.header.frame_id = frame
    for x, y in points:
        p = PoseStamped()
        p.header.frame_id = frame
        p.pose.position.x, p.pose.position.y = float(x), float(y)
        p.pose.orientation.w = 1.0
        m.poses.append(p)
    return m


def paths_scenario(args):
    from nav_msgs.msg import Path
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters
    out = {}
    wrong = Driver("/wrong/")
    wrong.until(lambda: "quadctl: controller" in wrong.status, 60, "the status of the bridge in /wrong")
    wrong.until(lambda: "not heard" in wrong.status["quadctl: controller"]["message"], 30, "'not heard'")
    out["wrong_status"] = [wrong.status["quadctl: controller"]["level"], wrong.status["quadctl: controller"]["message"]]
    out["wrong_stand"] = wrong.call("stand")
    wrong.node.destroy_node()

    d = Driver()
    n = d.node
    trail = []
    n.create_subscription(Path, "quadctl/reference_path", lambda m: trail.append(len(m.poses)), 10)
    pub = n.create_publisher(Path, "quadctl/path", 10)
    d.until(lambda: d.controller("mode") not in (None, "unknown"), 60, "the controller in quadctl/status")
    out["stand"] = d.call("stand")
    d.until(lambda: pub.get_subscription_count() > 0 and d.odom, 30, "the bridge on quadctl/path")
    x0, y0 = d.odom[-1][1], d.odom[-1][2]
    refusals = []
    for m in (path_message([(x0 + 0.01 * i, y0) for i in range(70)]),
              path_message([(x0, y0), (x0 + 0.3, y0)], frame="map"),
              path_message([(x0, y0), (float("nan"), y0)])):
        before = d.bridge("refused path")
        pub.publish(m)
        d.until(lambda b=before: d.bridge("refused path") > b, 30, "a path refused")
        refusals.append(d.status["quadctl: bridge"]["last_refusal"])
    out["path_refusals"] = refusals
    # a parameter beyond its range, through the node's parameter service
    ps = n.create_client(SetParameters, "quadctl_bridge/set_parameters")
    d.until(ps.service_is_ready, 30, "the parameter service")
    req = SetParameters.Request(parameters=[Parameter(name="path_speed", value=ParameterValue(
        type=ParameterType.PARAMETER_DOUBLE, double_value=5.0))])
    f = ps.call_async(req)
    d.until(f.done, 30, "set_parameters")
    out["parameter"] = [f.result().results[0].successful, f.result().results[0].reason]
    # auto_gait off: a non-zero cmd_vel while standing leaves the robot standing
    f = ps.call_async(SetParameters.Request(parameters=[Parameter(name="auto_gait", value=ParameterValue(
        type=ParameterType.PARAMETER_BOOL, bool_value=False))]))
    d.until(f.done, 30, "set_parameters")
    out["auto_gait_off"] = f.result().results[0].successful
    before = d.bridge("accepted cmd_vel")
    d.drive(0.2, 1.5)
    out["cmd_vel_without_auto_gait"] = [d.bridge("accepted cmd_vel") - before, d.controller("mode")]
    f = ps.call_async(SetParameters.Request(parameters=[Parameter(name="auto_gait", value=ParameterValue(
        type=ParameterType.PARAMETER_BOOL, bool_value=True))]))
    d.until(f.done, 30, "set_parameters")
    d.spin(1.5)  # the watchdog's time: the velocity commands above expire
    # a path the robot walks to its end: 0.3 m ahead
    pub.publish(path_message([(x0, y0), (x0 + 0.3, y0)]))
    d.until(lambda: d.controller("mode") in ("walk", "trot"), 30, "the gait started by the path")
    out["source_on_path"] = d.controller("velocity_source")
    d.until(lambda: d.controller("mode") == "stand", 60, "stand at the end of the path")
    d.spin(0.5)
    out["walked"] = math.hypot(d.odom[-1][1] - x0, d.odom[-1][2] - y0)
    out["trail_points"] = max(trail) if trail else 0
    out["accepted_paths"] = d.bridge("accepted path")
    return out


def main():
    a = argparse.ArgumentParser()
    a.add_argument("--scenario", choices=("drive", "paths"), default="drive")
    a.add_argument("--bridge-pid", type=int, default=0)
    a.add_argument("--watchdog", type=float, default=1.0)
    a.add_argument("--rate", type=float, default=50.0)
    args = a.parse_args()
    rclpy.init()
    out = drive_scenario(args) if args.scenario == "drive" else paths_scenario(args)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
