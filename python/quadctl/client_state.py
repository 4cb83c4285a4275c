"""The typed snapshots quadctl.Robot (client.py) gives: the latest telemetry of one controller
(controller_state_t, body_estimate_t, link_health_t) and its status events, as dataclasses."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Tuple

from quadctl import lcm_names

Vec3 = Tuple[float, float, float]


@dataclass(frozen=True)
class Estimate:
    """The body state estimate (body_estimate_t; controller.pose_source=estimator only)."""
    time: float          # controller time [s]
    valid: bool
    status: str          # lcm_names.ESTIMATE_STATUSES: "ok", "no_contact", ...
    position: Vec3       # trunk origin, world [m]
    velocity: Vec3       # world frame [m/s]
    rpy: Vec3            # [rad]
    position_std: Vec3   # [m]
    position_error: Optional[Vec3]  # estimate - ground truth [m] (None without ground truth)

    @classmethod
    def from_message(cls, m) -> "Estimate":
        return cls(time=m.utime * 1e-6, valid=bool(m.valid),
                   status=lcm_names.name_of(lcm_names.ESTIMATE_STATUSES, m.status),
                   position=tuple(m.position), velocity=tuple(m.velocity), rpy=tuple(m.rpy),
                   position_std=tuple(m.position_std),
                   position_error=tuple(m.position_error) if m.has_ground_truth else None)


@dataclass(frozen=True)
class LinkHealth:
    """The health of the link to a real robot (link_health_t; robot backends only)."""
    time: float
    backend: str
    sent: int
    valid: int
    crc_errors: int
    stale_ticks: int
    link_lost: int
    latency_mean: float  # [s]
    latency_max: float   # [s]
    last_state_age: float  # [s]

    @classmethod
    def from_message(cls, m) -> "LinkHealth":
        return cls(time=m.utime * 1e-6, backend=m.backend, sent=m.sent, valid=m.valid,
                   crc_errors=m.crc_errors, stale_ticks=m.stale_ticks, link_lost=m.link_lost,
                   latency_mean=m.latency_mean, latency_max=m.latency_max,
                   last_state_age=m.last_state_age)


@dataclass(frozen=True)
class RobotState:
    """One controller tick (controller_state_t) with the latest estimate and link health.

    `mode` and `gait` are the values of controller_state_t's MODE_* / GAIT_* constants;
    `mode_name` / `gait_name` their names ("stand", "trot", ...). `pose` is (x, y, yaw) of the
    robot frame as the controller uses it (its pose source: ground truth or the estimate);
    `base_position` / `base_velocity` are the simulator's ground truth (zeros on a robot).
    """
    time: float          # controller time of the sample [s]
    tick: int
    instance: int
    mode: int
    mode_name: str
    gait: int
    gait_name: str
    velocity_source: str  # "command", "path", ...
    pose: Vec3            # x [m], y [m], yaw [rad]
    twist_cmd: Vec3       # the body twist commanded [vx, vy, wz]
    base_position: Vec3   # ground truth [m]
    base_velocity: Vec3   # ground truth [m/s]
    roll: float
    pitch: float
    q: Tuple[float, ...]        # joint angles [rad], 3 * leg + joint, legs FR FL RR RL
    dq: Tuple[float, ...]       # [rad/s]
    tau: Tuple[float, ...]      # measured torques [N m]
    tau_cmd: Tuple[float, ...]  # commanded torques [N m]
    contact: Tuple[bool, ...]   # per leg
    support: Tuple[bool, ...]   # per leg, planned
    foot_des: Tuple[Vec3, ...]  # per leg, the foot's reference x_d, trunk frame [m]
    foot: Tuple[Vec3, ...]      # per leg, the foot's position (forward kinematics), trunk frame [m]
    estimate: Optional[Estimate]
    link: Optional[LinkHealth]

    @classmethod
    def from_messages(cls, m, estimate: Optional[Estimate], link: Optional[LinkHealth]) -> "RobotState":
        return cls(time=m.utime * 1e-6, tick=m.tick, instance=m.instance, mode=m.mode,
                   mode_name=lcm_names.name_of(lcm_names.MODES, m.mode), gait=m.gait,
                   gait_name=lcm_names.name_of(lcm_names.GAITS, m.gait),
                   velocity_source=lcm_names.name_of(lcm_names.VELOCITY_SOURCES, m.velocity_source),
                   pose=(m.x, m.y, m.yaw), twist_cmd=tuple(m.twist_cmd),
                   base_position=tuple(m.base_position), base_velocity=tuple(m.base_velocity),
                   roll=m.roll, pitch=m.pitch, q=tuple(m.q), dq=tuple(m.dq), tau=tuple(m.tau),
                   tau_cmd=tuple(m.tau_cmd), contact=tuple(bool(c) for c in m.contact),
                   support=tuple(bool(s) for s in m.support),
                   foot_des=tuple(tuple(f) for f in m.foot_des), foot=tuple(tuple(f) for f in m.foot),
                   estimate=estimate, link=link)


@dataclass(frozen=True)
class StatusEvent:
    """A status event of the controller (status_t)."""
    time: float     # controller time [s]
    severity: str   # "info", "warning", "fault"
    mode: str       # the mode after the event
    code: str       # "mode", "ignored", "watchdog", "bad_command", "parameters", ...
    text: str
    seq: int        # the client's count of events heard, from 1

    @classmethod
    def from_message(cls, m, seq: int) -> "StatusEvent":
        return cls(time=m.utime * 1e-6, severity=lcm_names.name_of(lcm_names.SEVERITIES, m.severity),
                   mode=lcm_names.name_of(lcm_names.MODES, m.mode), code=m.code, text=m.text, seq=seq)
