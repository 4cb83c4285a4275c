"""The mode requests as std_srvs/Trigger services: quadctl/stand, walk, trot, lie_down, estop,
resume. Each answers once the controller's telemetry or status shows the outcome:

  success true,  "accepted: mode stand"              the controller reached the mode asked for
  success false, "ignored: <the controller's text>"  it answered with an ignored/bad_command event
  success false, "refused: <why>"                    the bridge sent nothing (no controller heard, ...)
  success false, "timeout: ..."                      no outcome within the service's time
"""
from __future__ import annotations

from typing import Callable, Dict, Tuple

from quadctl import commands
from quadctl import lcm_channels as ch
from quadctl.ros2.controller_view import NOT_ACTED_ON, ControllerView
from quadctl.ros2.diagnostics import BridgeCounts

# service -> (mode request, the modes that mean it was carried out, timeout [s])
REQUESTS: Dict[str, Tuple[str, Tuple[str, ...], float]] = {
    "stand": ("stand", ("stand",), 30.0),
    "walk": ("walk", ("walk",), 15.0),
    "trot": ("trot", ("trot",), 15.0),
    "lie_down": ("lie-down", ("passive",), 30.0),
    "estop": ("estop", ("damping",), 5.0),
    "resume": ("resume", ("passive",), 5.0),
}
ALREADY_GRACE = 0.3  # [s] a request for the mode the robot is in: how long to listen for "ignored"


class ModeServices:
    """Carries out one Trigger request at a time per service (the executor's threads)."""

    def __init__(self, view: ControllerView, counts: BridgeCounts, send: Callable[[str, object], None],
                 warn: Callable[[str], None]):
        self.view = view
        self.counts = counts
        self.send = send
        self.warn = warn

    def request(self, service: str) -> Tuple[bool, str]:
        """(success, message) of one mode request."""
        name, targets, timeout = REQUESTS[service]
        if not self.view.heard_within(1.0):
            return self._refused(service, "no controller heard (see /quadctl/status)")
        try:
            m = commands.checked_mode_message(name)
        except commands.UsageError as e:
            return self._refused(service, str(e))
        since = self.view.event_seq
        already = self.view.mode in targets
        self.send(ch.CMD_MODE, m)
        if already:
            got = self.view.wait(lambda: self._ignored(since), ALREADY_GRACE)
            got = got or ("accepted", None)
        else:
            got = self.view.wait(lambda: self.view.outcome(since, targets), timeout)
        if got is None:
            self.counts.refuse(service, "timeout")
            msg = f"timeout: mode {self.view.mode} after {timeout:g} s"
            self.warn(f"{service}: {msg}")
            return False, msg
        kind, event = got
        if kind == "ignored":
            self.counts.refuse(service, f"ignored: {event.text}")
            self.warn(f"{service} ignored by the controller: {event.code}: {event.text}")
            return False, f"ignored: {event.text}"
        self.counts.accept(service)
        return True, f"accepted: mode {self.view.mode}"

    def _ignored(self, since: int):
        for e in self.view.events:
            if e.seq > since and e.code in NOT_ACTED_ON:
                return ("ignored", e)
        return None

    def _refused(self, service: str, why: str) -> Tuple[bool, str]:
        self.counts.refuse(service, why)
        self.warn(f"{service} refused: {why}")
        return False, f"refused: {why}"

    def callback(self, service: str):
        """The rclpy service callback for `service`."""
        def handle(request, response):
            response.success, response.message = self.request(service)
            return response
        return handle
