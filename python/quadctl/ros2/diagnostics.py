"""/quadctl/status (diagnostic_msgs/DiagnosticArray): the controller's mode, its last faults and
events, the link to the robot, the estimator, and what the bridge refused.

Every refusal of the bridge (a NaN twist, a path beyond the limits, a service while no controller
is heard, ...) is a ROS warning and a count here, with its reason; never an exception.
"""
from __future__ import annotations

import threading
import time
from collections import Counter
from dataclasses import dataclass, field
from typing import List, Optional, Tuple

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from quadctl.ros2.controller_view import ControllerView

OK, WARN, ERROR, STALE = DiagnosticStatus.OK, DiagnosticStatus.WARN, DiagnosticStatus.ERROR, DiagnosticStatus.STALE
RECENT = 10.0  # [s] a refusal or fault this recent keeps its entry at WARN / ERROR


@dataclass
class BridgeCounts:
    """What went through the bridge and what it refused, by kind."""
    accepted: Counter = field(default_factory=Counter)   # cmd_vel, path, stand, ... gait_started
    refused: Counter = field(default_factory=Counter)
    last_refusal: str = ""
    last_refusal_time: float = -1e9                       # monotonic
    lock: threading.Lock = field(default_factory=threading.Lock)

    def accept(self, kind: str) -> None:
        with self.lock:
            self.accepted[kind] += 1

    def refuse(self, kind: str, why: str) -> None:
        with self.lock:
            self.refused[kind] += 1
            self.last_refusal = f"{kind}: {why}"
            self.last_refusal_time = time.monotonic()


def _kv(pairs: List[Tuple[str, object]]) -> List[KeyValue]:
    return [KeyValue(key=k, value=str(v)) for k, v in pairs]


def _status(name: str, level: int, message: str, pairs: List[Tuple[str, object]], hardware_id: str):
    return DiagnosticStatus(level=level, name=name, message=message, hardware_id=hardware_id, values=_kv(pairs))


def build(view: ControllerView, counts: BridgeCounts, url: str, wanted_instance: Optional[int],
          heard: dict, pose_source: str, stamp, published: int = 0) -> DiagnosticArray:
    """The DiagnosticArray of the bridge's present state (`heard`: {instance: messages} heard on the
    URL in the last second; `pose_source`: /odom's source, '' before the first; `published`: the
    times the state topics were published)."""
    hw = f"quadctl instance {view.instance}" if view.instance else "quadctl"
    arr = DiagnosticArray()
    arr.header.stamp = stamp
    alive = view.heard_within(1.0)
    if alive:
        level, msg = OK, f"mode {view.mode}"
    elif len(heard) > 1 and wanted_instance is None:
        level, msg = ERROR, f"{len(heard)} controllers on {url} ({', '.join(map(str, heard))}): --instance ID"
    elif wanted_instance is not None and heard:
        level, msg = ERROR, f"instance {wanted_instance} not heard on {url} (heard: {', '.join(map(str, heard))})"
    else:
        level, msg = STALE, f"no controller heard on {url}"
    arr.status.append(_status("quadctl: controller", level, msg, [
        ("mode", view.mode), ("gait", view.gait), ("velocity_source", view.velocity_source),
        ("controller_time", f"{view.time:.3f}"), ("twist_cmd", " ".join(f"{v:.4f}" for v in view.twist_cmd)),
        ("instance", view.instance), ("pose_source", pose_source)], hw))

    events = view.events_after(0)
    faults = [e for e in events if e.severity == "fault"]
    recent = faults and view.time - faults[-1].time <= RECENT
    arr.status.append(_status(
        "quadctl: faults", ERROR if view.mode == "damping" else WARN if recent else OK,
        f"{faults[-1].code}: {faults[-1].text}" if faults else "none",
        [("faults", len(faults))] + [(f"event {e.seq}", f"t={e.time:.3f} {e.severity} {e.code}: {e.text}")
                                     for e in events[-8:]], hw))

    link = view.link
    if link is not None:
        age = float(link.last_state_age)
        arr.status.append(_status(
            "quadctl: link", WARN if age > 0.1 else OK, f"{link.backend}: last state {age * 1000:.1f} ms ago",
            [(k, getattr(link, k)) for k in ("sent", "valid", "crc_errors", "stale_ticks", "link_lost",
                                             "latency_mean", "latency_max", "last_state_age")], hw))

    if view.estimator_runs():
        arr.status.append(_status(
            "quadctl: estimator", OK if view.estimate_valid else WARN,
            "valid" if view.estimate_valid else f"not valid: {view.estimate_status}",
            [("valid", view.estimate_valid), ("status", view.estimate_status)], hw))

    with counts.lock:
        refused = sum(counts.refused.values())
        recent_refusal = time.monotonic() - counts.last_refusal_time <= RECENT
        pairs = [(f"accepted {k}", v) for k, v in sorted(counts.accepted.items())]
        pairs += [(f"refused {k}", v) for k, v in sorted(counts.refused.items())]
        pairs += [("refused", refused), ("last_refusal", counts.last_refusal), ("telemetry_published", published)]
    arr.status.append(_status("quadctl: bridge", WARN if recent_refusal else OK,
                              counts.last_refusal if recent_refusal else "ok", pairs, "quadctl ros2 bridge"))
    return arr
