"""Replay a log through the estimator: python -m quadctl replay-estimator LOG [--config FILE] [--set K=V].

Reads a log of `quadctl sim --log LOG --set controller.pose_source=estimator` (robot_state_t and
body_estimate_t at full rate), runs each tick's robot state through LegInertialOdometry (the C++
filter through quadctl._core) with the configuration's estimator settings and the logged inputs
(dt, planned support weights, standing, motors off), and compares what it gives with what the
controller logged, field by field, bit for bit. With the run's configuration the two are the same;
--set estimator.KEY=VALUE shows what another setting would have given (drift, yaw and velocity error
against the ground truth). Exit 0 when identical, 1 when not, 2 on bad input.
"""
from __future__ import annotations

import argparse
import dataclasses
import math
import pathlib
import sys

import numpy as np

from . import input_files, lcm_log
from . import lcm_channels as ch
from .arg_types import file_name

REPO = pathlib.Path(__file__).resolve().parents[2]
DEFAULT_CONFIG = REPO / "models" / "go1" / "quadctl.yaml"

# body_estimate_t fields the replay reproduces (all but utime and tick, which pair the messages)
FIELDS = ("valid", "status", "position", "velocity", "orientation", "rpy", "angular_velocity", "position_std",
          "velocity_std", "gyro_bias", "contact_probability", "force_threshold", "updated", "dt", "planned_weight",
          "standing", "motors_off", "has_ground_truth", "position_error", "velocity_error", "yaw_error")


def ticks(path):
    """(robot_state_t, body_estimate_t) of each tick of an LCM log, in order. The controller pushes a
    tick's robot state before its controller state, and the estimate follows the controller state,
    so each estimate pairs with the robot state logged last; their utime must agree (ValueError
    otherwise: a decimated log cannot be replayed)."""
    from .msgs.quadctl_lcm import body_estimate_t, robot_state_t
    state, last_tick = None, None
    for ev in lcm_log.events(path, (ch.ROBOT_STATE, ch.ESTIMATE)):
        if ev.channel == ch.ROBOT_STATE:
            state = robot_state_t.decode(ev.data)
            state.foot_contact = list(state.foot_contact)  # lcm-gen decodes boolean arrays as map objects
        elif ev.channel == ch.ESTIMATE:
            est = body_estimate_t.decode(ev.data)
            if state is None or state.utime != est.utime or (last_tick is not None and est.tick != last_tick + 1):
                raise ValueError(f"{path}: the estimate of tick {est.tick} (utime {est.utime}) has no robot state "
                                 "of its own or follows a gap: replaying needs robot_state and estimate logged at "
                                 "full rate (no --log-rate for them)")
            last_tick = est.tick
            yield state, est
            state = None


def robot_state(m):
    """A logged robot_state_t as the _core.RobotState the controller was given."""
    from . import _core as c
    s = c.RobotState()
    s.time = m.utime * 1e-6
    s.q, s.dq, s.tau = np.array(m.q), np.array(m.dq), np.array(m.tau)
    s.imu_quaternion = np.array(m.imu_quaternion)
    s.imu_gyro = np.array(m.imu_gyro)
    s.imu_accelerometer = np.array(m.imu_accelerometer)
    s.foot_contact = [bool(x) for x in m.foot_contact]
    s.foot_force = np.array(m.foot_force)
    s.has_ground_truth = bool(m.has_ground_truth)
    s.base_position = np.array(m.base_position)
    s.base_orientation = np.array(m.base_orientation)
    s.base_linear_velocity = np.array(m.base_linear_velocity)
    s.base_angular_velocity = np.array(m.base_angular_velocity)
    return s


def leg_contacts(est_msg):
    """The LegContacts the controller gave the estimator, from the logged inputs (as
    QuadrupedController::update_estimate makes them)."""
    from . import _core as c
    lc = c.LegContacts()
    lc.planned_weight = np.array(est_msg.planned_weight)
    lc.standing = bool(est_msg.standing)
    lc.motors_off = bool(est_msg.motors_off)
    return lc


def _bits(v):
    """A field's value as bytes: doubles compared bit for bit (NaN equals NaN, -0 is not 0)."""
    if isinstance(v, (bool, np.bool_)):
        return b"T" if v else b"F"
    if isinstance(v, (int, np.integer)) and not isinstance(v, bool):
        return int(v).to_bytes(8, "little", signed=True)
    return np.asarray(v, dtype=np.float64).tobytes()


@dataclasses.dataclass
class Replay:
    ticks: int = 0            # estimate messages in the log
    compared: int = 0         # ticks the estimator ran (updated) and whose fields were compared
    skipped: int = 0          # ticks the controller did not run the estimator (a bad robot state)
    differing_ticks: int = 0
    first_difference: tuple | None = None  # (tick, field, logged, replayed)
    differing_fields: dict = dataclasses.field(default_factory=dict)  # field -> ticks
    # the replayed estimate against the ground truth (simulation logs)
    final_drift: float = math.nan          # planar |position error| at the last tick [m]
    final_yaw_error: float = math.nan      # [rad]
    max_position_error: float = math.nan   # [m]
    rms_velocity_error: float = math.nan   # planar, every compared tick [m/s]
    invalid_ticks: int = 0

    @property
    def identical(self):
        return self.compared > 0 and self.differing_ticks == 0


def replay(path, settings=None, config=DEFAULT_CONFIG, overrides=()):
    """Runs the log's robot states through a fresh LegInertialOdometry (settings: an
    EstimatorSettings, default the config's estimator section with `overrides`) and compares each
    tick with the logged estimate. Returns a Replay."""
    from . import _core as c
    from . import robot_config
    cfg = robot_config.read(config, overrides)  # the C++ loader, after input_files' 1 MB limit
    if settings is None:
        settings = cfg.estimator
    odometry = c.LegInertialOdometry(c.load_model_from_config(cfg), settings)
    r = Replay()
    v_sq, v_n, max_pos = 0.0, 0, 0.0
    for sm, em in ticks(path):
        r.ticks += 1
        if not em.updated:  # the controller skipped the estimator (and marked its estimate not valid)
            r.skipped += 1
            if em.valid:
                raise ValueError(f"{path}: tick {em.tick} is valid though the estimator did not run")
            continue
        state, contacts = robot_state(sm), leg_contacts(em)
        est = odometry.update(state, contacts, em.dt)
        got = c.estimate_telemetry(est, contacts, True, em.dt, state)
        r.compared += 1
        bad = [f for f in FIELDS if _bits(got[f]) != _bits(getattr(em, f))]
        if bad:
            r.differing_ticks += 1
            for f in bad:
                r.differing_fields[f] = r.differing_fields.get(f, 0) + 1
            if r.first_difference is None:
                r.first_difference = (em.tick, bad[0], getattr(em, bad[0]), got[bad[0]])
        r.invalid_ticks += 0 if got["valid"] else 1
        if got["has_ground_truth"]:
            pe, ve = got["position_error"], got["velocity_error"]
            r.final_drift = float(np.hypot(pe[0], pe[1]))
            r.final_yaw_error = float(got["yaw_error"])
            max_pos = max(max_pos, float(np.linalg.norm(pe)))
            v_sq += float(ve[0] ** 2 + ve[1] ** 2)
            v_n += 1
    if v_n:
        r.max_position_error = max_pos
        r.rms_velocity_error = math.sqrt(v_sq / v_n)
    return r


def run(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m quadctl replay-estimator", description=__doc__.split("\n\n")[0])
    p.add_argument("log", type=file_name, help="LCM log of quadctl sim --set controller.pose_source=estimator")
    p.add_argument("--config", type=file_name, default=DEFAULT_CONFIG, help="run configuration (the run's)")
    p.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                   help="override a config key, as quadctl --set (repeatable)")
    try:
        args = p.parse_args(argv)
    except SystemExit as e:
        return e.code if isinstance(e.code, int) else 2
    try:
        r = replay(args.log, config=args.config, overrides=args.sets)
    except (OSError, ValueError, RuntimeError) as e:
        print(f"error: {input_files.one_line(e)}", file=sys.stderr)
        return 2
    if r.ticks == 0:
        print(f"error: {args.log} has no {ch.ESTIMATE} messages (run with --set controller.pose_source=estimator)",
              file=sys.stderr)
        return 2
    print(f"{args.log}: {r.ticks} estimator ticks, {r.compared} replayed, {r.skipped} skipped (estimator not run)")
    if r.identical:
        print("replayed estimate: bit for bit the logged one (every field, every tick)")
    else:
        tick, field, logged, got = r.first_difference
        print(f"replayed estimate differs on {r.differing_ticks} ticks; first at tick {tick}, field {field}: "
              f"logged {logged}, replayed {got}")
        print("  fields: " + ", ".join(f"{f} ({n})" for f, n in sorted(r.differing_fields.items())))
    if math.isfinite(r.final_drift):
        print(f"replayed vs ground truth: final drift {r.final_drift:.3f} m, final yaw error "
              f"{math.degrees(r.final_yaw_error):+.2f} deg, max position error {r.max_position_error:.3f} m, "
              f"RMS planar velocity error (every tick) {r.rms_velocity_error:.3f} m/s; "
              f"not valid on {r.invalid_ticks} ticks")
    return 0 if r.identical else 1
