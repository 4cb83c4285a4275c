"""What a replay shows, from the log alone (numbers, no MuJoCo renderer): the log's streams, the
trunk's pose from one of its sources, the footprints, and the plan of every frame a renderer draws
(replay_render.py). The command: replay.py.
"""
from __future__ import annotations

import math

import numpy as np

from . import lcm_log, lcm_names

POSE_SOURCES = ("truth", "estimate", "controller")
POSE_TEXT = {
    "truth": "ground truth (robot_state_t base_position, base_orientation)",
    "estimate": "the state estimate (body_estimate_t position, orientation)",
    "controller": "the controller's x, y, yaw (controller_state_t, moved from the robot frame to the trunk "
                  "origin), roll and pitch of the IMU, height of the nominal stance (gait.base_height + the "
                  "foot radius, assumed)",
}
MAX_PATH_POINTS = 300  # the reference path is drawn as this many segments at most
PATH_GAP = 0.2         # [m] at least, between two drawn samples of p_d: a new path (not joined)
TOUCHDOWN_GAP = 0.05   # [s] out of contact before a contact counts as a touchdown
FOOT_RADIUS = 0.02     # the foot sphere of models/go1/go1.xml


class ReplayError(ValueError):
    """Bad input: a one-line message for the user (exit 2)."""


# ---- the log ------------------------------------------------------------------------------------

def load(path, instance=None):
    """{'controller': {field: array}, 'robot': {...}, 'estimate': {...} or None} of a log, each with
    't' = utime in seconds. ReplayError when the log lacks robot_state_t or controller_state_t."""
    from . import lcm_channels as ch
    from .msgs import quadctl_lcm
    streams = {"controller": (ch.CONTROLLER_STATE, quadctl_lcm.controller_state_t),
               "robot": (ch.ROBOT_STATE, quadctl_lcm.robot_state_t),
               "estimate": (ch.ESTIMATE, quadctl_lcm.body_estimate_t)}
    msgs = lcm_log.scan(path, [c for c, _ in streams.values()])
    for key in ("controller", "robot"):
        channel, cls = streams[key]
        if not msgs[channel]:
            raise ReplayError(f"LCM log '{path}' has no {cls.__name__} messages ({channel}): the replay needs "
                              "the joint angles and the controller's telemetry")
    out = {key: lcm_log.decode_fixed(msgs[c], cls) if msgs[c] else None for key, (c, cls) in streams.items()}
    counts = lcm_log.count_ids(*(d["instance"] for d in out.values() if d is not None))
    keep = lcm_log.pick_instance(counts, instance, f"LCM log '{path}'")
    for key, d in out.items():
        if d is None:
            continue
        d = lcm_log.select(d, keep)
        d["t"] = d["utime"] * 1e-6
        out[key] = d if len(d["t"]) else None
    for key in ("controller", "robot"):
        if out[key] is None:
            raise ReplayError(f"LCM log '{path}' has no {key}_state_t messages of instance {keep}")
    return out


def latest(t_stream, t):
    """Index of the newest sample at or before each time `t` (the first sample before the stream)."""
    return np.clip(np.searchsorted(t_stream, t, side="right") - 1, 0, len(t_stream) - 1)


def quat_from_rpy(roll, pitch, yaw):
    """[w, x, y, z] of the Z-Y-X rotation (yaw, then pitch, then roll), arrays in."""
    cr, sr, cp, sp, cy, sy = (np.cos(roll / 2), np.sin(roll / 2), np.cos(pitch / 2), np.sin(pitch / 2),
                              np.cos(yaw / 2), np.sin(yaw / 2))
    return np.stack([cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
                     cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy], axis=-1)


def rotate(q, v):
    """Vectors v (..., 3) turned by the unit quaternions q (..., 4) [w, x, y, z]."""
    w, u = q[..., :1], q[..., 1:]
    return v + 2.0 * np.cross(u, np.cross(u, v) + w * v)


def choose_pose(log, wanted=None):
    """The pose source to use: `wanted` if the log has it (ReplayError otherwise), else ground truth,
    the estimate, the controller's pose, in that order."""
    have = {"truth": bool(np.any(log["robot"]["has_ground_truth"])),
            "estimate": log["estimate"] is not None, "controller": True}
    if wanted is not None:
        if wanted not in POSE_SOURCES:
            raise ReplayError(f"--pose '{wanted}': expected one of {', '.join(POSE_SOURCES)}")
        if not have[wanted]:
            why = {"truth": "its robot_state_t has no ground truth (has_ground_truth false: a robot run)",
                   "estimate": "it has no body_estimate_t (QUADCTL_ESTIMATE: the controller ran on "
                               "controller.pose_source ground_truth)"}[wanted]
            raise ReplayError(f"--pose {wanted}: the log has no such pose: {why}")
        return wanted
    return next(s for s in POSE_SOURCES if have[s])


def poses(log, source, t, config=None):
    """(position (n, 3), orientation (n, 4) [w, x, y, z]) of the trunk origin at the times t."""
    if source == "truth":
        r = log["robot"]
        i = latest(r["t"], t)
        return r["base_position"][i], r["base_orientation"][i]
    if source == "estimate":
        e = log["estimate"]
        i = latest(e["t"], t)
        return e["position"][i], e["orientation"][i]
    from . import _core, robot_config
    cfg = robot_config.load(config)
    model = _core.load_model_from_config(cfg)
    h = cfg.gait.base_height
    feet = np.array([model.nominal_foot_position(leg, h) for leg in range(4)])
    front = cfg.body_frame == _core.BodyFrame.FRONT_SHOULDERS  # the robot frame (Eq. 33 / 39)
    point = np.array([*(feet[:2, :2].mean(axis=0) if front else feet[:, :2].mean(axis=0)), 0.0])
    c, r = log["controller"], log["robot"]
    i, j = latest(c["t"], t), latest(r["t"], t)
    imu = r["imu_quaternion"][j]
    w, x, y, z = imu.T
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1, 1))
    quat = quat_from_rpy(roll, pitch, c["yaw"][i])
    # the robot frame's point at the nominal stance's height: the feet's centres base_height below
    # the trunk, on the floor
    frame = np.stack([c["x"][i], c["y"][i], np.full(len(t), h + FOOT_RADIUS)], axis=-1)
    pos = frame - rotate(quat, np.broadcast_to(point, (len(t), 3)))
    return pos, quat


def footprints(model, log, t_end, pose_source, config=None):
    """(times (n,), legs (n,), world positions (n, 3)) of the touchdowns up to t_end: a foot's logged
    contact (controller_state_t.contact) after TOUCHDOWN_GAP s without, and the feet in contact at the
    log's start; the position from the model's kinematics at that tick, put on the floor."""
    c = log["controller"]
    contact = np.asarray(c["contact"], dtype=bool)
    tc = c["t"]
    events = []
    for leg in range(4):
        last_off = -math.inf
        if contact[0, leg]:
            events.append((0, leg))
        on = contact[0, leg]
        for k in np.flatnonzero(contact[1:, leg] != contact[:-1, leg]) + 1:
            if contact[k, leg] and not on:
                if tc[k] - last_off >= TOUCHDOWN_GAP:
                    events.append((k, leg))
            elif not contact[k, leg]:
                last_off = tc[k]
            on = contact[k, leg]
    events = [e for e in events if tc[e[0]] <= t_end]
    events.sort()
    if not events:
        return np.zeros(0), np.zeros(0, dtype=int), np.zeros((0, 3))
    idx = np.array([e[0] for e in events])
    legs = np.array([e[1] for e in events])
    times = tc[idx]
    pos, quat = poses(log, pose_source, times, config)
    q = log["robot"]["q"][latest(log["robot"]["t"], times)]
    world = np.zeros((len(idx), 3))
    for n in range(len(idx)):
        d = model.kinematics(model.qpos(pos[n], quat[n], q[n]))
        world[n] = d.geom_xpos[model.feet[legs[n]]]
    world[:, 2] = np.maximum(world[:, 2] - FOOT_RADIUS, 0.0) + 0.001
    return times, legs, world


# ---- the frames ----------------------------------------------------------------------------------

def frame_times(t0, t1, fps, speed):
    """Log times of the frames: t0 + k * speed / fps while within [t0, t1]."""
    n = int(math.floor((t1 - t0) * fps / speed + 1e-9)) + 1
    return t0 + np.arange(n) * speed / fps


def plan(log, model, times, pose_source, config=None):
    """Everything a worker needs to draw the frames at `times` (arrays, picklable)."""
    c = log["controller"]
    pos, quat = poses(log, pose_source, times, config)
    r = latest(log["robot"]["t"], times)
    q = log["robot"]["q"][r]
    i = latest(c["t"], times)
    qpos = np.array([model.qpos(pos[k], quat[k], q[k]) for k in range(len(times))])
    foot_des = pos[:, None, :] + rotate(np.repeat(quat[:, None, :], 4, axis=1), c["foot_des"][i])
    from .msgs.quadctl_lcm import controller_state_t
    following = np.isin(c["mode"], lcm_names.GAIT_MODES) & (c["velocity_source"] == controller_state_t.SOURCE_PATH)
    path = c["ref_position"][following]
    if len(path) > MAX_PATH_POINTS:
        path = path[np.linspace(0, len(path) - 1, MAX_PATH_POINTS).astype(int)]
    steps = np.hypot(*np.diff(path, axis=0).T) if len(path) > 1 else np.zeros(1)
    gap = max(PATH_GAP, 3.0 * float(np.median(steps)))  # a jump much longer than the sampling's
    ft, fl, fw = footprints(model, log, times[-1], pose_source, config)
    modes = lcm_names.shown(lcm_names.MODES)
    return {
        "times": times, "qpos": qpos, "lookat": pos, "foot_des": foot_des,
        "ref": c["ref_position"][i], "ref_on": following[i],
        "mode": [lcm_names.name_of(modes, int(m)) for m in c["mode"][i]],
        "path": path, "path_gap": gap, "footprint_t": ft, "footprint_leg": fl, "footprint_pos": fw,
    }


