"""The bridge node: one ROS 2 node (`quadctl_bridge`) and one LCM connection to one controller.

Threads: the LCM thread handles the controller's messages (quadctl.connection.Connection), keeps
the ControllerView and publishes the state topics (telemetry.py); the ROS executor's threads run
/cmd_vel and /quadctl/path (inputs.py), the mode services (services.py), /quadctl/status
(diagnostics.py) and the parameter changes.
"""
from __future__ import annotations

import math
import threading
import time
from typing import Optional

import rclpy
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Twist
from nav_msgs.msg import Path
from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup, ReentrantCallbackGroup
from rclpy.node import Node
from rclpy.parameter import Parameter
from std_srvs.srv import Trigger

from quadctl import lcm_channels as ch
from quadctl.connection import Connection
from quadctl.ros2 import diagnostics, urdf
from quadctl.ros2.controller_view import ControllerView
from quadctl.ros2.frames import Frames
from quadctl.ros2.inputs import Inputs
from quadctl.ros2.parameters import DESCRIPTIONS, READ_ONLY, Options, check_parameter
from quadctl.ros2.services import REQUESTS, ModeServices
from quadctl.ros2.telemetry import Telemetry

RELEASE_AFTER = 3.0  # [s] without the chosen controller (no --instance): listen for a new one


class Bridge:
    """The node and the LCM side; run() until shutdown."""

    def __init__(self, options: Options, model: urdf.RobotModel, limits):
        self.options = options
        self.limits = limits
        self.node = Node("quadctl_bridge")
        self.log = self.node.get_logger()
        self._declare(options)
        self.view = ControllerView()
        self.counts = diagnostics.BridgeCounts()
        self.frames = Frames(options.frame_prefix, model.root_link, model.imu_link)
        self.conn = Connection(options.lcm_url, instance=options.instance or None)
        self._send_lock = threading.Lock()
        self._stop = threading.Event()
        self._status_due = False
        self._warned: dict = {}
        self._next_decode = -math.inf
        self._trouble, self._trouble_warned = "", -math.inf
        self._started = time.monotonic()
        self.telemetry = Telemetry(self.node, model, self.frames, options.publish_rate, self._stamp,
                                   self._latest, self.view.estimator_runs)
        self.inputs = Inputs(self.view, self.counts, self.send, limits, self._refusal, self.params,
                             lambda: self.telemetry.counts.last_source, self.frames)
        self.services = ModeServices(self.view, self.counts, self.send, self._refusal)
        cmd = MutuallyExclusiveCallbackGroup()
        self.node.create_subscription(Twist, "cmd_vel", self._guard(self.inputs.on_cmd_vel), 10, callback_group=cmd)
        self.node.create_subscription(Path, "quadctl/path", self._guard(self.inputs.on_path), 10, callback_group=cmd)
        srv = ReentrantCallbackGroup()
        for name in REQUESTS:
            self.node.create_service(Trigger, f"quadctl/{name}", self.services.callback(name), callback_group=srv)
        self.status = self.node.create_publisher(DiagnosticArray, "quadctl/status", 10)
        self._status_group = MutuallyExclusiveCallbackGroup()
        self._status_timer = self.node.create_timer(1.0 / options.status_rate, self._publish_status,
                                                    callback_group=self._status_group)
        self._fast_timer = self.node.create_timer(0.1, self._status_if_due, callback_group=self._status_group)
        self.node.add_on_set_parameters_callback(self._on_set_parameters)
        self._subscribe_lcm()
        self._lcm_thread = threading.Thread(target=self._lcm_loop, name="quadctl-lcm", daemon=True)

    # ---- parameters -------------------------------------------------------------------------------

    def _declare(self, o: Options) -> None:
        for name, value in vars(o).items():
            ro = name in READ_ONLY
            self.node.declare_parameter(name, value, ParameterDescriptor(
                read_only=ro, dynamic_typing=True, description=DESCRIPTIONS[name]))
        # read back: --ros-args -p NAME:=VALUE overrides the command line (but for the read-only ones)
        for name in vars(o):
            value = self.node.get_parameter(name).value
            why = check_parameter(name, value, self.limits)
            if name in READ_ONLY:
                if why or value != getattr(o, name):
                    raise ValueError(f"parameter {name}: give it as --{name.replace('_', '-')} (read at start only)")
                continue
            if why:
                self.log.warning(f"parameter {why}; keeping {getattr(o, name)!r}")
                self.node.set_parameters([Parameter(name, value=getattr(o, name))])
                continue
            setattr(o, name, value)

    def params(self) -> dict:
        """The live values of the parameters the inputs read."""
        o = self.options
        return {"auto_gait": o.auto_gait, "gait": o.gait, "path_speed": o.path_speed}

    def _on_set_parameters(self, params) -> SetParametersResult:
        for p in params:
            if p.name in READ_ONLY:
                return SetParametersResult(successful=False, reason=f"{p.name} is set at start only")
            why = check_parameter(p.name, p.value, self.limits)
            if why:
                self._refusal(f"parameter refused: {why}")
                return SetParametersResult(successful=False, reason=why)
        for p in params:
            if hasattr(self.options, p.name):
                setattr(self.options, p.name, p.value)
            if p.name == "publish_rate":
                self.telemetry.rate = float(p.value)
                self._next_decode = -math.inf
            if p.name == "status_rate":
                self._status_timer.cancel()
                self._status_timer = self.node.create_timer(1.0 / float(p.value), self._publish_status,
                                                            callback_group=self._status_group)
        return SetParametersResult(successful=True)

    # ---- LCM side -----------------------------------------------------------------------------------

    def _subscribe_lcm(self) -> None:
        c = self.conn
        # 1 kHz: decoded only when due (decode_interval), the newest one (decoding every tick in
        # Python costs more than the rest of the bridge at 50 Hz)
        c.keep_latest(ch.CONTROLLER_STATE, on_message=self._guard(self._on_controller_message))
        c.keep_latest(ch.ROBOT_STATE)
        c.keep_latest(ch.ESTIMATE, on_message=lambda _c: self.view.note_estimate())
        c.on_decoded(ch.STATUS, self._guard(self._on_status))
        c.on_decoded(ch.LINK, self._guard(self._on_link))

    def _on_controller_message(self, _channel: str) -> None:
        """Decode the newest controller_state_t only when the telemetry may be due (0.8 of the time
        left, in wall time) and at least every 20 ms (the view's freshness): decoding every tick in
        Python costs more than the rest of the bridge at 50 Hz."""
        now = time.monotonic()
        if now < self._next_decode:
            return
        m = self.conn.latest(ch.CONTROLLER_STATE)
        if m is not None:
            due_in = self._on_controller_state(m)
            # at 500 Hz and more every message is looked at: the controller's come in bursts
            gate = 0.8 * due_in if self.telemetry.rate < 500 else 0.0
            self._next_decode = now + min(gate, 0.02)

    def _ours(self, m) -> bool:
        return self.conn.instance is not None and m.instance == self.conn.instance

    def _on_controller_state(self, m) -> float:
        """The view and the telemetry; the controller seconds until the telemetry is due (0: not
        ours)."""
        if not self._ours(m):
            return 0.0
        self.view.on_controller_state(m)
        return self.telemetry.on_controller_state(m)

    def _on_status(self, m) -> None:
        if self._ours(m):
            ev = self.view.on_status(m)
            if ev.severity != "info":
                self.log.warning(f"controller {ev.severity} {ev.code}: {ev.text}")
            self._status_due = True

    def _on_link(self, m) -> None:
        if self._ours(m):
            self.view.link = m

    def _latest(self, channel: str):
        m = self.conn.latest(channel)
        if channel == ch.ESTIMATE and m is not None:
            self.view.on_estimate(m)
        return m

    def _choose_instance(self) -> None:
        """Without --instance: bridge the only controller heard; let go of one gone quiet."""
        if self.options.instance:
            return
        heard = self.conn.heard(1.0)
        if self.conn.instance is not None:
            if not self.view.heard_within(RELEASE_AFTER) and self.conn.instance not in heard:
                self.log.warning(f"instance {self.conn.instance} not heard for {RELEASE_AFTER:g} s: "
                                 "listening for a controller")
                self.conn.instance = None
            return
        if len(heard) == 1:
            self.conn.instance = next(iter(heard))
            self._trouble = ""
            self.log.info(f"bridging controller instance {self.conn.instance} on {self.options.lcm_url}")
        elif len(heard) > 1:
            self._instance_trouble(f"{len(heard)} controllers publish on {self.options.lcm_url} "
                                   f"(instances {', '.join(map(str, heard))}): start the bridge with --instance ID")

    def _lcm_loop(self) -> None:
        next_check = 0.0
        while not self._stop.is_set():
            try:
                self.conn.handle_pending(timeout=0.02)
            except Exception as e:  # noqa: BLE001 - one bad message must not end the bridge
                self.log.error(f"LCM: {e}", throttle_duration_sec=5.0)
            if time.monotonic() >= next_check:
                next_check = time.monotonic() + 0.25
                self._choose_instance()
                self._check_wanted_instance()

    def _check_wanted_instance(self) -> None:
        want = self.options.instance
        if self.view.heard_within(2.0):
            self._trouble = ""
            return
        heard = self.conn.heard(1.0)
        if not heard and time.monotonic() - self._started > 5.0:
            self._instance_trouble(f"no controller publishes on {self.options.lcm_url} (waiting for one)")
        elif want:
            if heard and want not in heard:
                self._instance_trouble(f"instance {want} not heard on {self.options.lcm_url} (heard: "
                                       f"{', '.join(map(str, heard))})")

    def _instance_trouble(self, text: str) -> None:
        """A warning and a count when it starts (or changes), the warning again every 10 s while
        it lasts."""
        now = time.monotonic()
        if text != self._trouble:
            self._trouble, self._trouble_warned = text, now
            self._refusal(text, kind="instance")
        elif now - self._trouble_warned >= 10.0:
            self._trouble_warned = now
            self.log.warning(text)

    def send(self, channel: str, msg) -> None:
        """Publish a command to the bridged controller (its instance as the target)."""
        with self._send_lock:
            self.conn.publish(channel, msg)

    # ---- helpers ------------------------------------------------------------------------------------

    def _stamp(self, t: float) -> Time:
        if self.options.stamp_source == "controller":
            sec = math.floor(t)
            return Time(sec=int(sec), nanosec=min(int(round((t - sec) * 1e9)), 999_999_999))
        return self.node.get_clock().now().to_msg()

    def _refusal(self, text: str, kind: Optional[str] = None) -> None:
        """A ROS warning (at most one a second of each kind: the text up to its first ':') and
        /quadctl/status soon."""
        if kind is not None:
            self.counts.refuse(kind, text)
        key = text.split(":", 1)[0]
        now = time.monotonic()
        if now - self._warned.get(key, -math.inf) >= 1.0:
            self._warned[key] = now
            self.log.warning(text)
        self._status_due = True

    def _guard(self, fn):
        """fn, with any exception logged as an error instead of ending the thread."""
        def call(*args):
            try:
                return fn(*args)
            except Exception as e:  # noqa: BLE001
                self.counts.refuse("internal", f"{type(e).__name__}: {e}")
                self.log.error(f"{getattr(fn, '__name__', fn)}: {type(e).__name__}: {e}",
                               throttle_duration_sec=5.0)
        return call

    def _publish_status(self) -> None:
        self._status_due = False
        heard = self.conn.heard(1.0)
        self.status.publish(diagnostics.build(
            self.view, self.counts, self.options.lcm_url, self.options.instance or None, heard,
            self.telemetry.counts.last_source, self.node.get_clock().now().to_msg(), self.telemetry.counts.published))

    def _status_if_due(self) -> None:
        if self._status_due:
            self._publish_status()

    # ---- run ----------------------------------------------------------------------------------------

    def run(self) -> None:
        """Spin until SIGINT/SIGTERM (rclpy's handlers shut the context down)."""
        from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor
        self._lcm_thread.start()
        executor = MultiThreadedExecutor(num_threads=4)
        executor.add_node(self.node)
        self.log.info(f"quadctl ROS 2 bridge on {self.options.lcm_url}: "
                      f"{'instance ' + str(self.options.instance) if self.options.instance else 'any instance'}, "
                      f"telemetry at {self.options.publish_rate:g} Hz")
        try:
            executor.spin()
        except (KeyboardInterrupt, ExternalShutdownException):
            pass
        finally:
            self._stop.set()
            self._lcm_thread.join(timeout=2.0)
            executor.shutdown(timeout_sec=1.0)
            self.node.destroy_node()
            rclpy.try_shutdown()
