"""The Go1 in 3D from a quadctl LCM log: python -m quadctl replay LOG --video run.mp4 [--png-every S].

Renders the logged run with MuJoCo's offscreen renderer (the `mujoco` wheel, headless: EGL with
Mesa's llvmpipe by default, MUJOCO_GL) and encodes it with imageio-ffmpeg's ffmpeg: the robot at
the logged base pose (ground truth in simulation, the estimate on the robot, else the controller's
x, y, yaw) with its 12 logged joint angles; the reference path (p_d) and the footprints (each
touchdown's foot position, from the logged contact flags and the model's kinematics) on the floor;
the feet's desired positions (x_d) as small spheres; a camera that follows the trunk; time and
mode in the corner. --png-every S writes stills instead of (or beside) the video. docs/replay.md.
Bad input exits 2 with a one-line message.
"""
from __future__ import annotations

import argparse
import math
import multiprocessing
import os
import pathlib
import sys
import time

import numpy as np

from . import lcm_log, lcm_names
from .progress import Progress

REPO = pathlib.Path(__file__).resolve().parents[2]
SCENE = REPO / "models" / "go1" / "scene.xml"
LEGS = ("FR", "FL", "RR", "RL")
JOINTS = ("hip", "thigh", "calf")
POSE_SOURCES = ("truth", "estimate", "controller")
POSE_TEXT = {
    "truth": "ground truth (robot_state_t base_position, base_orientation)",
    "estimate": "the state estimate (body_estimate_t position, orientation)",
    "controller": "the controller's x, y, yaw (controller_state_t, moved from the robot frame to the trunk "
                  "origin), roll and pitch of the IMU, height of the nominal stance (gait.base_height + the "
                  "foot radius, assumed)",
}
# The follow camera: looks at the trunk origin from a fixed world direction (so the floor's path
# moves under it), at this distance [m], azimuth and elevation [deg] (MuJoCo's free camera).
CAMERA_DISTANCE = 1.6
CAMERA_AZIMUTH = -130.0
CAMERA_ELEVATION = -25.0
LEG_RGBA = ((0.90, 0.25, 0.20, 1.0), (0.20, 0.45, 0.90, 1.0), (0.95, 0.65, 0.10, 1.0), (0.20, 0.70, 0.30, 1.0))
PATH_RGBA = (0.15, 0.15, 0.15, 1.0)
FLOOR_RGBA = (0.80, 0.82, 0.85, 1.0)
MAX_FOOTPRINTS = 80    # the newest footprints drawn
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


# ---- the model -----------------------------------------------------------------------------------

def import_mujoco():
    """The mujoco module, with MUJOCO_GL=egl unless the user set it (read when mujoco is imported:
    headless, Mesa's llvmpipe without a GPU; worker processes inherit it)."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    import mujoco
    return mujoco


class Model:
    """models/go1/scene.xml in the mujoco wheel, with the qpos addresses of the trunk's free joint and
    of the 12 joints in the log's order (FR, FL, RR, RL x hip, thigh, calf), looked up by name as the
    C++ backend does (cpp/backends/mujoco/mujoco_backend.cpp)."""

    def __init__(self, width=640, height=480, samples=0):
        mujoco = self.mj = import_mujoco()
        self.model = mujoco.MjModel.from_xml_path(str(SCENE))
        # The offscreen buffer of exactly the frame's size: a smaller viewport in a larger buffer
        # renders with another frustum (seen with the wheel 4.1 on EGL).
        self.model.vis.global_.offwidth, self.model.vis.global_.offheight = width, height
        # llvmpipe's cost is multisampling (4 samples: 3x the time of none at 640x480) and the
        # shadow map (4096 by default; 1024 looks the same here)
        self.model.vis.quality.offsamples = samples
        self.model.vis.quality.shadowsize = 1024
        m = self.model
        floor = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_MATERIAL, "floor")
        if floor >= 0:  # lighter than the simulation's scene: the dark robot stands out on it
            m.mat_rgba[floor] = FLOOR_RGBA
        self.data = mujoco.MjData(m)
        trunk = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "trunk")
        if trunk < 0 or m.body_jntnum[trunk] < 1 or m.jnt_type[m.body_jntadr[trunk]] != mujoco.mjtJoint.mjJNT_FREE:
            raise ReplayError(f"{SCENE}: body 'trunk' with a free joint not found")
        self.trunk = trunk
        self.trunk_qpos = m.jnt_qposadr[m.body_jntadr[trunk]]
        self.joint_qpos = []
        for leg in LEGS:
            for joint in JOINTS:
                jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"{leg}_{joint}_joint")
                if jid < 0:
                    raise ReplayError(f"{SCENE}: joint '{leg}_{joint}_joint' not found")
                self.joint_qpos.append(m.jnt_qposadr[jid])
        self.feet = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"{leg}_foot") for leg in LEGS]
        self.robot_geoms = [g for g in range(m.ngeom) if m.geom_bodyid[g] != 0]

    def qpos(self, position, orientation, q):
        out = self.model.qpos0.copy()
        out[self.trunk_qpos:self.trunk_qpos + 3] = position
        out[self.trunk_qpos + 3:self.trunk_qpos + 7] = orientation
        out[self.joint_qpos] = q
        return out

    def kinematics(self, qpos):
        self.data.qpos[:] = qpos
        self.mj.mj_kinematics(self.model, self.data)
        return self.data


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


class Renderer:
    """One offscreen OpenGL context and scene (one per worker process)."""

    def __init__(self, width, height, hide_robot=False, samples=0):
        self.m = Model(width, height, samples)
        mj = self.mj = self.m.mj
        self.width, self.height = width, height
        if hide_robot:  # for the tests: the same frame without the robot
            for g in self.m.robot_geoms:
                self.m.model.geom_rgba[g, 3] = 0.0
        try:
            self.gl = mj.GLContext(width, height)
            self.gl.make_current()
            self.ctx = mj.MjrContext(self.m.model, mj.mjtFontScale.mjFONTSCALE_150)
        except Exception as exc:  # mujoco.FatalError, or PyOpenGL's errors without EGL
            raise ReplayError(f"no offscreen OpenGL context (MUJOCO_GL={os.environ.get('MUJOCO_GL')}): {exc}; "
                              "on Debian: apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri") from None
        mj.mjr_setBuffer(mj.mjtFramebuffer.mjFB_OFFSCREEN, self.ctx)
        self.scene = mj.MjvScene(self.m.model, maxgeom=2000)
        # The floor reflects nothing (reflectance 0 in scene.xml): skip the mirrored pass.
        self.scene.flags[mj.mjtRndFlag.mjRND_REFLECTION] = 0
        self.option = mj.MjvOption()
        self.camera = mj.MjvCamera()
        self.camera.type = mj.mjtCamera.mjCAMERA_FREE
        self.camera.distance, self.camera.azimuth, self.camera.elevation = (
            CAMERA_DISTANCE, CAMERA_AZIMUTH, CAMERA_ELEVATION)
        self.rect = mj.MjrRect(0, 0, width, height)
        self.rgb = np.zeros((height, width, 3), dtype=np.uint8)

    def _geom(self, type_, size, pos, rgba, mat=None):
        s = self.scene
        if s.ngeom >= s.maxgeom:
            return None
        g = s.geoms[s.ngeom]
        self.mj.mjv_initGeom(g, type_, np.asarray(size, float), np.asarray(pos, float),
                             np.eye(3).ravel() if mat is None else mat, np.asarray(rgba, np.float32))
        g.category = self.mj.mjtCatBit.mjCAT_DECOR
        s.ngeom += 1
        return g

    def _line(self, a, b, width, rgba):
        """A line `width` pixels wide (no lighting: far cheaper than a capsule in llvmpipe)."""
        g = self._geom(self.mj.mjtGeom.mjGEOM_LINE, [0, 0, 0], [0, 0, 0], rgba)
        if g is not None:
            self.mj.mjv_connector(g, self.mj.mjtGeom.mjGEOM_LINE, width, np.asarray(a, float),
                                  np.asarray(b, float))

    def render(self, plan_, k, overlay=True):
        mj, m = self.mj, self.m
        m.kinematics(plan_["qpos"][k])
        self.camera.lookat[:] = plan_["lookat"][k]
        mj.mjv_updateScene(m.model, m.data, self.option, None, self.camera, mj.mjtCatBit.mjCAT_ALL, self.scene)
        t = plan_["times"][k]
        path = plan_["path"]
        z = 0.002
        for a, b in zip(path[:-1], path[1:]):  # the reference path p_d, broken where a new path starts
            if np.hypot(*(b - a)) > plan_["path_gap"]:
                continue
            self._line([a[0], a[1], z], [b[0], b[1], z], 2.0, PATH_RGBA)
        if plan_["ref_on"][k]:
            ref = plan_["ref"][k]
            self._geom(mj.mjtGeom.mjGEOM_CYLINDER, [0.02, 0.002, 0], [ref[0], ref[1], z], (0.1, 0.1, 0.1, 1.0))
        shown = np.flatnonzero(plan_["footprint_t"] <= t)[-MAX_FOOTPRINTS:]
        for n in shown:  # the footprints, per leg colour
            rgba = LEG_RGBA[plan_["footprint_leg"][n]]
            self._geom(mj.mjtGeom.mjGEOM_CYLINDER, [0.022, 0.001, 0], plan_["footprint_pos"][n],
                       (*rgba[:3], 0.8))
        for leg in range(4):  # the feet's desired positions x_d
            self._geom(mj.mjtGeom.mjGEOM_SPHERE, [0.012, 0, 0], plan_["foot_des"][k][leg],
                       (*LEG_RGBA[leg][:3], 0.6))
        mj.mjr_render(self.rect, self.scene, self.ctx)
        if overlay:
            mj.mjr_overlay(mj.mjtFont.mjFONT_NORMAL, mj.mjtGridPos.mjGRID_TOPLEFT, self.rect,
                           f"t {t:6.2f} s", plan_["mode"][k], self.ctx)
        mj.mjr_readPixels(self.rgb, None, self.rect, self.ctx)
        return np.flipud(self.rgb).copy()

    def close(self):
        self.ctx.free()
        self.gl.free()


# ---- workers -------------------------------------------------------------------------------------

_worker = {}


def _init_worker(plan_, width, height, samples):
    _worker["plan"] = plan_
    _worker["renderer"] = Renderer(width, height, samples=samples)


def _render_one(k):
    return k, _worker["renderer"].render(_worker["plan"], k)


def render_frames(plan_, width, height, workers, samples=0):
    """The frames in order (generator); `workers` > 1 renders in that many processes."""
    n = len(plan_["times"])
    if workers <= 1 or n < 2:
        r = Renderer(width, height, samples=samples)
        try:
            for k in range(n):
                yield r.render(plan_, k)
        finally:
            r.close()
        return
    ctx = multiprocessing.get_context("spawn")  # a fresh process per worker: its own GL context
    with ctx.Pool(workers, initializer=_init_worker, initargs=(plan_, width, height, samples)) as pool:
        for _, img in pool.imap(_render_one, range(n), chunksize=4):
            yield img


# ---- the tool ------------------------------------------------------------------------------------

def parse_size(text):
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise ReplayError(f"--size '{text}': expected WIDTHxHEIGHT, e.g. 640x480") from None
    if not (16 <= w <= 4096 and 16 <= h <= 4096) or w % 2 or h % 2:
        raise ReplayError(f"--size '{text}': width and height must be even and within 16 to 4096 "
                          "(the H.264 encoder needs even sizes)")
    return w, h


def _positive(name, value):
    if not (value > 0 and math.isfinite(value)):
        raise ReplayError(f"{name} {value}: must be a finite number > 0")


def run(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m quadctl replay", description=__doc__.split("\n\n")[0])
    p.add_argument("log", type=pathlib.Path, help="LCM log of quadctl sim, emulate-go1 or go1-low (--log)")
    p.add_argument("--video", type=pathlib.Path, default=None, help="the MP4 file to write (H.264)")
    p.add_argument("--png-every", type=float, default=None, metavar="S",
                   help="write a PNG still every S seconds of log time into --png-dir")
    p.add_argument("--png-dir", type=pathlib.Path, default=pathlib.Path("replay_png"),
                   help="folder of the stills (default: replay_png)")
    p.add_argument("--start", type=float, default=None, help="log time to start at [s] (default: the log's start)")
    p.add_argument("--end", type=float, default=None, help="log time to end at [s] (default: the log's end)")
    p.add_argument("--speed", type=float, default=1.0, help="playback speed factor (default 1: real time)")
    p.add_argument("--fps", type=float, default=25.0, help="video frames per second (default 25)")
    p.add_argument("--size", default="640x480", help="WIDTHxHEIGHT of the frames (default 640x480)")
    p.add_argument("--workers", type=int, default=min(2, os.cpu_count() or 1),
                   help="render processes, each with its own renderer (default min(2, CPUs))")
    p.add_argument("--samples", type=int, default=0, metavar="N",
                   help="multisampling anti-aliasing samples (default 0; 4 smooths the edges at 3x the "
                        "time in software OpenGL)")
    p.add_argument("--pose", default=None, metavar="SOURCE",
                   help="base pose: truth, estimate or controller (default: truth if the log has it, "
                        "else the estimate, else the controller's)")
    p.add_argument("--config", type=pathlib.Path, default=None,
                   help="run configuration for --pose controller (default models/go1/quadctl.yaml)")
    p.add_argument("--instance", type=int, default=None, metavar="ID",
                   help="the controller to replay, when the log holds several")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    try:
        args = p.parse_args(argv)
    except SystemExit as e:
        return e.code if isinstance(e.code, int) else 2
    try:
        return _run(args)
    except ImportError as exc:  # mujoco or imageio-ffmpeg missing
        print(f"error: {exc}: the replay needs the mujoco and imageio-ffmpeg wheels of pyproject.toml "
              "(tools/setup.sh installs them)", file=sys.stderr)
        return 2
    except (OSError, ValueError) as exc:  # ReplayError, MixedInstancesError, FileNotFoundError
        print(f"error: {getattr(exc, 'strerror', None) and f'{exc.filename}: {exc.strerror}' or exc}",
              file=sys.stderr)
        return 2


def _run(args) -> int:
    if args.video is None and args.png_every is None:
        raise ReplayError("nothing to write: give --video FILE and/or --png-every S")
    width, height = parse_size(args.size)
    for name, value in (("--speed", args.speed), ("--fps", args.fps)):
        _positive(name, value)
    if args.png_every is not None:
        _positive("--png-every", args.png_every)
    if not 0 <= args.samples <= 16:
        raise ReplayError(f"--samples {args.samples}: expected 0 to 16")
    if args.workers < 1:
        raise ReplayError(f"--workers {args.workers}: must be >= 1")
    if args.video is not None and args.video.suffix.lower() != ".mp4":
        raise ReplayError(f"--video {args.video}: the file must end in .mp4")
    if args.pose is not None and args.pose not in POSE_SOURCES:
        raise ReplayError(f"--pose '{args.pose}': expected one of {', '.join(POSE_SOURCES)}")
    started = time.monotonic()
    log = load(args.log, args.instance)
    t_log0 = max(log["controller"]["t"][0], log["robot"]["t"][0])
    t_log1 = min(log["controller"]["t"][-1], log["robot"]["t"][-1])
    t0 = t_log0 if args.start is None else args.start
    t1 = t_log1 if args.end is None else args.end
    if not (t0 < t1):
        raise ReplayError(f"--start {t0:g} must be before --end {t1:g}")
    if t0 < t_log0 - 1e-9 or t1 > t_log1 + 1e-9:
        raise ReplayError(f"--start {t0:g} .. --end {t1:g} is outside the log's {t_log0:g} .. {t_log1:g} s")
    source = choose_pose(log, args.pose)
    print(f"replay: {args.log}, {t0:g} to {t1:g} s; pose: {POSE_TEXT[source]}")
    try:
        model = Model(width, height, args.samples)
    except Exception as exc:  # the wheel is missing or cannot load the scene
        raise ReplayError(f"cannot load {SCENE} with mujoco: {exc}") from None
    if args.video is not None:
        _video(args, log, model, source, frame_times(t0, t1, args.fps, args.speed), width, height, started)
    if args.png_every is not None:
        _stills(args, log, model, source, np.arange(t0, t1 + 1e-9, args.png_every), width, height)
    return 0


def _video(args, log, model, source, times, width, height, started):
    import imageio_ffmpeg
    plan_ = plan(log, model, times, source, args.config)
    args.video.parent.mkdir(parents=True, exist_ok=True)
    n = len(times)
    workers = min(args.workers, n)
    writer = imageio_ffmpeg.write_frames(str(args.video), (width, height), fps=args.fps, codec="libx264",
                                         pix_fmt_out="yuv420p", quality=7, macro_block_size=2,
                                         output_params=["-preset", "veryfast"])
    writer.send(None)
    progress = Progress(n, "rendering", enabled=not args.quiet)
    t_render = time.monotonic()
    try:
        for k, img in enumerate(render_frames(plan_, width, height, workers, args.samples)):
            writer.send(np.ascontiguousarray(img))
            progress.update(k + 1)
    except BaseException:
        progress.close()
        writer.close()
        args.video.unlink(missing_ok=True)  # no half video
        raise
    progress.close()
    writer.close()
    took = time.monotonic() - t_render
    print(f"video: {args.video}, {n} frames {width}x{height} at {args.fps:g} fps ({n / args.fps:.2f} s, "
          f"speed {args.speed:g}); rendered in {took:.1f} s with {workers} worker(s): {n / took:.2f} frames/s, "
          f"{took / n:.3f} s/frame; {time.monotonic() - started:.1f} s in all")


def _stills(args, log, model, source, times, width, height):
    plan_ = plan(log, model, times, source, args.config)
    args.png_dir.mkdir(parents=True, exist_ok=True)
    from matplotlib import image as mpimg
    started = time.monotonic()
    r = Renderer(width, height, samples=args.samples)
    written = []
    try:
        for k, t in enumerate(times):
            path = args.png_dir / f"replay_{t:08.3f}.png"
            mpimg.imsave(path, r.render(plan_, k))
            written.append(path)
    finally:
        r.close()
    print(f"stills: {len(written)} PNG files {width}x{height} in {args.png_dir} (every {args.png_every:g} s), "
          f"rendered in {time.monotonic() - started:.1f} s")
