"""What the bridge knows of the controller it bridges, shared between the LCM thread (which writes
it) and the ROS executor's threads (services, diagnostics, which read it and wait on it).
"""
from __future__ import annotations

import collections
import threading
import time
from dataclasses import dataclass
from typing import Callable, Deque, List, Optional, Sequence

from quadctl import lcm_names

# Status codes that say a request was not acted on (as quadctl.Robot reads them).
NOT_ACTED_ON = ("ignored", "bad_command", "bad_parameter")


@dataclass(frozen=True)
class Event:
    """One status_t of the controller, numbered in the order heard."""
    seq: int
    time: float      # controller time [s]
    severity: str    # info, warning, fault
    mode: str
    code: str
    text: str


class ControllerView:
    """The latest mode, gait and times of the controller, and its status events (the last 200)."""

    def __init__(self) -> None:
        self._cond = threading.Condition()
        self.instance: Optional[int] = None
        self.mode = "unknown"
        self.gait = "unknown"          # the configured gait ("static_walk" or "trot")
        self.velocity_source = "unknown"
        self.time = float("nan")       # controller time [s] of the newest controller_state_t
        self.twist_cmd = (0.0, 0.0, 0.0)
        self.last_heard = 0.0          # monotonic time of the newest controller_state_t
        self.estimate_valid: Optional[bool] = None
        self.estimate_status = ""
        self.estimate_heard = 0.0
        self.link = None               # the newest link_health_t (robots only)
        self.events: Deque[Event] = collections.deque(maxlen=200)
        self.event_seq = 0

    # ---- written by the LCM thread ---------------------------------------------------------------

    def on_controller_state(self, m) -> None:
        with self._cond:
            self.instance = m.instance
            self.mode = lcm_names.MODES.get(m.mode, str(m.mode))
            self.gait = lcm_names.GAITS.get(m.gait, str(m.gait))
            self.velocity_source = lcm_names.VELOCITY_SOURCES.get(m.velocity_source, str(m.velocity_source))
            self.time = m.utime * 1e-6
            self.twist_cmd = tuple(m.twist_cmd)
            self.last_heard = time.monotonic()
            self._cond.notify_all()

    def note_estimate(self) -> None:
        """A body_estimate_t arrived (decoded later, when it is published)."""
        self.estimate_heard = time.monotonic()

    def on_estimate(self, m) -> None:
        self.estimate_valid = bool(m.valid)
        self.estimate_status = lcm_names.ESTIMATE_STATUSES.get(m.status, str(m.status))

    def on_status(self, m) -> Event:
        with self._cond:
            self.event_seq += 1
            ev = Event(self.event_seq, m.utime * 1e-6, lcm_names.SEVERITIES.get(m.severity, str(m.severity)),
                       lcm_names.MODES.get(m.mode, str(m.mode)), m.code, m.text)
            self.events.append(ev)
            self._cond.notify_all()
        return ev

    # ---- read by the ROS side --------------------------------------------------------------------

    def heard_within(self, seconds: float) -> bool:
        """Whether controller_state_t arrived in the last `seconds`."""
        return time.monotonic() - self.last_heard <= seconds

    def estimator_runs(self) -> bool:
        """Whether the controller publishes its estimate (body_estimate_t) now."""
        return time.monotonic() - self.estimate_heard <= 1.0

    def events_after(self, seq: int) -> List[Event]:
        with self._cond:
            return [e for e in self.events if e.seq > seq]

    def wait(self, until: Callable[[], Optional[object]], timeout: float) -> Optional[object]:
        """Block until until() gives something (returned) or `timeout` s pass (None); until() is
        called with the view locked, again after each telemetry message or event."""
        end = time.monotonic() + timeout
        with self._cond:
            while True:
                got = until()
                if got is not None:
                    return got
                left = end - time.monotonic()
                if left <= 0:
                    return None
                self._cond.wait(min(left, 0.05))

    def outcome(self, since: int, target_modes: Sequence[str]) -> Optional[tuple]:
        """For wait(): ("ignored", event) after an event that says the request was not acted on,
        ("accepted", None) once the mode is one of target_modes; else None."""
        for e in self.events:
            if e.seq > since and e.code in NOT_ACTED_ON:
                return ("ignored", e)
        if self.mode in target_modes:
            return ("accepted", None)
        return None
