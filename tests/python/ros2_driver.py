"""A plain rclpy node that drives a quadctl controller through `python -m quadctl ros2` (run by
tests/python/test_ros2_bridge.py inside a private network namespace, the bridge started with
--stamp controller so that every stamp is controller time).

It calls the stand service, asks for resume while standing (ignored, with the controller's reason),
sends a NaN twist (refused and counted), drives cmd_vel 0.2 m/s for 5 s of controller time, stops
and watches the watchdog stop the gait, then walks again and kills the bridge mid-walk, watching
the controller over LCM (quadctl.connection) stop the gait on its own. Prints what it saw as JSON.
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


def stamp(h):
    return h.stamp.sec + h.stamp.nanosec * 1e-9


class Driver:
    def __init__(self):
        self.node = rclpy.create_node("quadctl_test_driver")
        self.odom = []       # (t, x, y, yaw, vx, frame, pose covariance diagonal)
        self.joints = []     # (t, names)
        self.status = {}     # status name -> {key: value}, and "message" / "level"
        n = self.node
        n.create_subscription(Odometry, "odom", self.on_odom, 50)
        n.create_subscription(JointState, "joint_states",
                              lambda m: self.joints.append((stamp(m.header), list(m.name))), 50)
        n.create_subscription(DiagnosticArray, "quadctl/status", self.on_status, 10)
        self.cmd = n.create_publisher(Twist, "cmd_vel", 10)
        self.clients = {s: n.create_client(Trigger, f"quadctl/{s}") for s in ("stand", "resume")}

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


def main():
    a = argparse.ArgumentParser()
    a.add_argument("--bridge-pid", type=int, required=True)
    a.add_argument("--watchdog", type=float, required=True)
    a.add_argument("--rate", type=float, required=True)
    args = a.parse_args()
    rclpy.init()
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
    t0 = d.drive(0.2, 5.0)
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
    print(json.dumps(out))


if __name__ == "__main__":
    main()
