"""quadctl.Robot: drive a running quadctl controller from a script or a notebook (over LCM).

    import quadctl
    with quadctl.Robot() as robot:          # finds the controller on the default URL
        robot.stand()
        robot.move(0.2, 0.0, 0.0, 5.0)      # trots 5 s at 0.2 m/s, then stands
        print(robot.state.base_position)

The LCM handling runs on a background thread; every command blocks until the controller's
telemetry or status shows its outcome, or raises (CommandIgnored with the controller's text,
CommandTimeout). Values outside the command limits raise CommandRefused before anything is sent
(the LCM bridge's own checks, quadctl._core). docs/python-api.md.
"""
from __future__ import annotations

import collections
import math
import threading
import time
from typing import Callable, Iterator, List, Optional, Sequence, Union

from quadctl import commands, discovery, lcm_names
from quadctl import lcm_channels as ch
from quadctl.client_state import Estimate, LinkHealth, RobotState, StatusEvent
from quadctl.connection import Connection

__all__ = ["Robot", "RobotError", "CommandIgnored", "CommandRefused", "CommandTimeout",
           "RobotState", "StatusEvent"]

FEED_RATE = 20.0  # [Hz] velocity commands while a gait runs (the watchdog: 0.5 s by default)
IGNORE_GRACE = 0.3  # [s] a request for the mode the robot is in: how long to listen for "ignored"
# Status codes that tell a request was not acted on.
_IGNORED_CODES = ("ignored", "bad_command", "bad_parameter")


class RobotError(RuntimeError):
    """No controller, two controllers and none named, or the client is closed."""


class CommandRefused(RobotError, ValueError):
    """A value outside the command limits: nothing was sent."""


class CommandIgnored(RobotError):
    """The controller ignored or rejected the request; `status` is its event."""

    def __init__(self, status: StatusEvent):
        super().__init__(f"{status.code}: {status.text}")
        self.status = status


class CommandTimeout(RobotError, TimeoutError):
    """The outcome did not show within the timeout."""


def _mode_value(name: str) -> int:
    from quadctl.msgs.quadctl_lcm import controller_state_t
    return getattr(controller_state_t, "MODE_" + name.upper().replace("-", "_"))


class Robot:
    """A connection to one quadctl controller on an LCM URL (a context manager).

    url: the LCM provider (default: the controller's, host-only multicast).
    instance: the controller's instance id (quadctl prints it); None or 0: the only one on the
      URL (RobotError naming the ids when two publish there). The commands carry the id found.
    config: the run configuration whose safety.max_velocity bounds velocities (default
      models/go1/quadctl.yaml, what quadctl sim runs with by default).
    connect_timeout: seconds to wait for the first telemetry.
    """

    def __init__(self, url: Optional[str] = None, instance: Optional[int] = None,
                 config: Optional[str] = None, connect_timeout: float = 10.0):
        self.url = url or ch.default_url()
        self.instance = instance or None
        self._limits = commands.load_max_velocity(config)
        self._connect_timeout = connect_timeout
        self._conn: Optional[Connection] = None
        self._thread: Optional[threading.Thread] = None
        self._stop = threading.Event()
        self._cond = threading.Condition()      # a new controller_state_t or status event
        self._state_lock = threading.Lock()     # decoding the newest controller_state_t
        self._state: Optional[RobotState] = None
        self._estimate: Optional[Estimate] = None
        self._link: Optional[LinkHealth] = None
        self._events: collections.deque = collections.deque(maxlen=1000)
        self._event_seq = 0
        self._callbacks: List[Callable[[StatusEvent], None]] = []
        self._feed: Optional[tuple] = None
        self._publish_lock = threading.Lock()
        self.sent = 0  # commands published by this client
        # The gait move() and follow() start from stand when not named: the one the controller
        # runs with (its telemetry's gait when this client connects; set it to change).
        self.default_gait: Optional[str] = None

    # ---- connection ----------------------------------------------------------------------------

    def __enter__(self) -> "Robot":
        self.open()
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def open(self) -> None:
        """Find the controller and start the background thread (done by `with`)."""
        if self._conn is not None:
            return
        self._conn = Connection(self.url, instance=self.instance)
        try:
            if self.instance is None:
                self.instance = self._conn.instance = self._only_controller()
            self._conn.keep_latest(ch.CONTROLLER_STATE, on_message=self._on_state)
            self._conn.on_decoded(ch.ESTIMATE, self._on_estimate)
            self._conn.on_decoded(ch.LINK, self._on_link)
            self._conn.on_decoded(ch.STATUS, self._on_status)
            self._thread = threading.Thread(target=self._run, name="quadctl.Robot", daemon=True)
            self._thread.start()
            if not self.wait_for(lambda s: True, self._connect_timeout, _raise=False):
                raise RobotError(f"no telemetry from instance {self.instance} on {self.url}")
            if self.default_gait is None:  # the telemetry's gait before this client changed it
                self.default_gait = "walk" if self.state.gait_name == "walk" else "trot"
        except BaseException:
            self.close()
            raise

    def _only_controller(self) -> int:
        """The id of the one controller publishing on the URL (RobotError for none or two)."""
        seen: dict = {}
        end = time.monotonic() + self._connect_timeout
        while not seen and time.monotonic() < end:
            seen = self._conn.controllers()
            seen.pop(None, None)
        if len(seen) > 1:
            raise RobotError(f"{len(seen)} controllers publish on {self.url} "
                             f"({discovery.describe_instances(seen)}): Robot(instance=ID)")
        if not seen:
            raise RobotError(f"no controller publishes on {self.url}")
        return next(iter(seen))

    def close(self) -> None:
        """Stop feeding velocity (the controller's watchdog then stops a gait) and the thread."""
        self._feed = None
        if self._thread is not None:
            self._stop.set()
            self._thread.join(timeout=5.0)
            self._thread = None
        self._conn = None

    @property
    def bad_messages(self) -> int:
        """Messages of this controller's channels that did not decode (counted, never fatal)."""
        return self._conn.bad_messages if self._conn is not None else 0

    def _on_state(self, channel: str) -> None:  # 1 kHz: decoded when looked at (state)
        with self._cond:
            self._cond.notify_all()

    def _on_estimate(self, m) -> None:
        self._estimate = Estimate.from_message(m)

    def _on_link(self, m) -> None:
        self._link = LinkHealth.from_message(m)

    def _on_status(self, m) -> None:
        with self._cond:
            self._event_seq += 1
            ev = StatusEvent.from_message(m, self._event_seq)
            self._events.append(ev)
            self._cond.notify_all()
        for cb in list(self._callbacks):
            cb(ev)

    def _run(self) -> None:
        period = 1.0 / FEED_RATE
        next_feed = time.monotonic()
        conn = self._conn
        while not self._stop.is_set():
            now = time.monotonic()
            if self._feed is not None and now >= next_feed:
                self._publish(ch.CMD_VEL, commands.velocity_message(*self._feed))
                next_feed = max(next_feed + period, now - period)
            conn.handle(0.005)

    def _publish(self, channel: str, msg) -> None:
        conn = self._conn
        if conn is None:
            raise RobotError("the Robot is closed")
        with self._publish_lock:
            conn.publish(channel, msg)  # with the target: this controller's id
            self.sent += 1

    def _fresh(self) -> bool:
        conn = self._conn
        return conn is not None and conn.fresh(ch.CONTROLLER_STATE)

    # ---- state and events ------------------------------------------------------------------

    @property
    def state(self) -> RobotState:
        """The latest telemetry of the controller (decoded from its newest controller_state_t)."""
        with self._state_lock:
            if self._fresh():
                m = self._conn.latest(ch.CONTROLLER_STATE)
                if m is not None:
                    self._state = RobotState.from_messages(m, self._estimate, self._link)
        if self._state is None:
            raise RobotError("no telemetry yet")
        return self._state

    def wait_for(self, condition: Union[str, Callable[[RobotState], bool]], timeout: float,
                 _raise: bool = True) -> bool:
        """Block until condition (a mode name, e.g. "stand", or a predicate on RobotState) holds.

        Returns True; on timeout raises CommandTimeout (or returns False with _raise=False).
        """
        pred = (lambda s: s.mode_name == condition) if isinstance(condition, str) else condition
        end = time.monotonic() + timeout
        while True:
            with self._cond:
                if not self._fresh():
                    self._cond.wait(min(0.01, max(0.0, end - time.monotonic())))
            if self._fresh() or self._state is not None:
                if pred(self.state):
                    return True
            if time.monotonic() >= end:
                if _raise:
                    raise CommandTimeout(f"{condition!r} not reached within {timeout:g} s")
                return False

    def events(self, timeout: Optional[float] = None, since: int = 0) -> Iterator[StatusEvent]:
        """The status events heard after event number `since` (StatusEvent.seq), then each new one
        as it arrives; ends when none comes for `timeout` seconds (None: never)."""
        seq = since
        while True:
            with self._cond:
                new = [e for e in self._events if e.seq > seq]
                if not new and not self._cond.wait_for(
                        lambda after=seq: self._event_seq > after, timeout):
                    return
                new = new or [e for e in self._events if e.seq > seq]
            for e in new:
                seq = e.seq
                yield e

    def on_status(self, callback: Callable[[StatusEvent], None]) -> None:
        """Call callback(event) on the background thread for each status event."""
        self._callbacks.append(callback)

    @property
    def last_event_seq(self) -> int:
        """The number of status events heard so far (for events(since=...))."""
        return self._event_seq

    # ---- commands --------------------------------------------------------------------------

    def _await(self, since: int, done: Callable[[RobotState], bool], timeout: float,
               what: str, accept: Sequence[str] = (), quiet: bool = False) -> Optional[StatusEvent]:
        """Wait for done(state) or an event with a code in `accept` (returned); raise
        CommandIgnored on an ignored/rejected event after `since`, CommandTimeout (quiet: return
        None at the timeout)."""
        end = time.monotonic() + timeout
        while True:
            for e in [e for e in list(self._events) if e.seq > since]:
                if e.code in accept:
                    return e
                if e.code in _IGNORED_CODES:
                    raise CommandIgnored(e)
            if done is not None and self.wait_for(done, 0.02, _raise=False):
                return None
            if done is None:
                time.sleep(0.01)
            if time.monotonic() >= end:
                if quiet:
                    return None
                raise CommandTimeout(f"{what}: no outcome within {timeout:g} s "
                                     f"(mode {self.state.mode_name})")

    def _mode(self, request: str, target_modes: Sequence[str], timeout: float) -> RobotState:
        try:
            m = commands.checked_mode_message(request)
        except commands.UsageError as e:
            raise CommandRefused(str(e)) from None
        since = self._event_seq
        already = self.state.mode_name in target_modes
        self._publish(ch.CMD_MODE, m)
        if already:  # nothing to wait for but the controller's word, if it ignores the request
            self._await(since, None, IGNORE_GRACE, f"mode {request}", accept=(), quiet=True)
        else:
            self._await(since, lambda s: s.mode_name in target_modes, timeout, f"mode {request}")
        return self.state

    def _commanding(self) -> bool:
        return self.state.velocity_source == "command"

    def stand(self, timeout: float = 20.0) -> RobotState:
        """Stand (up from lying, or stop the gait); returns once the mode is stand."""
        self._feed = None
        return self._mode("stand", ("stand",), timeout)

    def lie_down(self, timeout: float = 20.0) -> RobotState:
        """Lie down; returns once the motors are off (mode passive)."""
        self._feed = None
        return self._mode("lie-down", ("passive",), timeout)

    def _gait(self, name: str, timeout: float) -> RobotState:
        if self._commanding() and self._feed is None:
            self._feed = (0.0, 0.0, 0.0)  # the watchdog is fed from the first tick of the gait
        try:
            return self._mode(name, (name,), timeout)
        except RobotError:
            self._feed = None
            raise

    def walk(self, timeout: float = 10.0) -> RobotState:
        """Start the static walk (from stand); with velocity_source=command the client feeds
        zero velocity until stand(), move() or close()."""
        return self._gait("walk", timeout)

    def trot(self, timeout: float = 10.0) -> RobotState:
        """Start the trot (from stand); zero velocity fed as for walk()."""
        return self._gait("trot", timeout)

    def estop(self, timeout: float = 5.0) -> RobotState:
        """E-stop: damping, latched until resume()."""
        self._feed = None
        return self._mode("estop", ("damping",), timeout)

    def resume(self, timeout: float = 5.0) -> RobotState:
        """Leave damping after an e-stop or fault (to passive)."""
        return self._mode("resume", ("passive",), timeout)

    def check_velocity(self, vx: float, vy: float, wz: float) -> None:
        """CommandRefused unless the controller accepts the twist (the bridge's own check)."""
        try:
            commands.check_velocity((vx, vy, wz), self._limits)
        except commands.UsageError as e:
            raise CommandRefused(str(e)) from None

    def move(self, vx: float, vy: float, wz: float, duration: float, gait: Optional[str] = None,
             stand: bool = True) -> RobotState:
        """Drive at the body twist (vx, vy [m/s], wz [rad/s], robot frame) for `duration` seconds
        of controller time, then zero velocity and (stand=True) stand.

        From stand it starts the gait (`gait`: "trot" or "walk"; None: default_gait, the
        configured one) and feeds the watchdog from the first tick. Needs the
        controller run with controller.velocity_source=command.
        """
        self.check_velocity(vx, vy, wz)
        if not (math.isfinite(duration) and duration > 0):
            raise CommandRefused(f"duration {duration} must be > 0 s")
        if gait not in (None, "trot", "walk"):
            raise CommandRefused(f"gait {gait!r}: 'trot' or 'walk'")
        s = self.state
        try:
            if s.mode_name in ("walk", "trot") and gait in (None, s.mode_name):
                self._feed = tuple(map(float, (vx, vy, wz)))
            else:
                name = gait or self.default_gait
                self._feed = tuple(map(float, (vx, vy, wz)))
                self._mode(name, (name,), 10.0)
            t0 = self.state.time
            self.wait_for(lambda st: st.time - t0 >= duration or st.mode_name not in ("walk", "trot"),
                          duration * 4 + 10.0)
            if self.state.mode_name not in ("walk", "trot"):
                raise RobotError(f"the gait stopped during move (mode {self.state.mode_name})")
        finally:
            if self._feed is not None and self._conn is not None:
                self._feed = (0.0, 0.0, 0.0)
        return self.stand() if stand else self.state

    def follow(self, path: dict, duration: Optional[float] = None, gait: Optional[str] = None,
               origin: Sequence[float] = (0.0, 0.0), rotation: float = 0.0,
               timeout: float = 300.0) -> RobotState:
        """Follow a reference path, then stand.

        path: a dict in the path file format of `quadctl sim --path` and `send path --file`
        ({"type": "waypoints", "speed": 0.2, "points": [[0, 0], [1, 0]], "from_start": True},
        lemniscate, circle, line), checked as `send path` checks it (CommandRefused); placed at
        origin, rotation [rad]. A waypoint path ends when the controller says path_done; the
        others after `duration` seconds of controller time (required for them). From stand it
        starts the gait (`gait` or the configured one). The path follower needs a pose
        (controller.pose_source); closing the client does not stop it (no watchdog on a path).
        """
        try:
            fields = commands.path_from_spec(path, self._limits, tuple(origin), rotation)
        except commands.UsageError as e:
            raise CommandRefused(str(e)) from None
        from quadctl.msgs.quadctl_lcm import path_command_t
        if fields[0] != path_command_t.WAYPOINTS and not (duration and duration > 0):
            raise CommandRefused(f"a {lcm_names.PATH_TYPES[fields[0]]} path has no end: give a duration > 0")
        if gait not in (None, "trot", "walk"):
            raise CommandRefused(f"gait {gait!r}: 'trot' or 'walk'")
        self._feed = None  # velocity commands would take over from the path
        since = self._event_seq
        self._publish(ch.CMD_PATH, commands.path_message(*fields, tuple(origin), rotation))
        self._await(since, None, 5.0, "path", accept=("velocity_source",))
        s = self.state
        if s.mode_name not in ("walk", "trot"):
            name = gait or self.default_gait
            self._mode(name, (name,), 10.0)
        t0 = self.state.time

        def over(st: RobotState) -> bool:
            return st.mode_name not in ("walk", "trot") or (duration is not None and st.time - t0 >= duration)
        done = self._await(since, over, timeout, "path", accept=("path_done", "no_pose"))
        if done is not None and done.code == "no_pose":
            raise CommandIgnored(done)
        return self.stand()

    def set_params(self, step_height: Optional[float] = None, occupancy: Optional[float] = None,
                   stiffness: Optional[float] = None, damping: Optional[float] = None,
                   k_x: Optional[float] = None, k_y: Optional[float] = None,
                   k_theta: Optional[float] = None, timeout: float = 5.0) -> str:
        """Change run-time parameters (the others stay); returns the controller's status text.
        Ranges: quadctl._core.parameter_ranges(). Step height and occupancy apply at the next stand."""
        try:
            m = commands.parameter_message(step_height=step_height, occupancy=occupancy,
                                           stiffness=stiffness, damping=damping, k_x=k_x, k_y=k_y,
                                           k_theta=k_theta)
        except commands.UsageError as e:
            raise CommandRefused(str(e)) from None
        since = self._event_seq
        self._publish(ch.CMD_PARAMS, m)
        return self._await(since, None, timeout, "parameters", accept=("parameters",)).text
