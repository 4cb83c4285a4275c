"""The MuJoCo side of a replay: models/go1/scene.xml in the mujoco wheel (class Model), the
offscreen renderer of a frame's plan (replay_plan.py; class Renderer) and the render processes.
"""
from __future__ import annotations

import multiprocessing
import os
import pathlib

import numpy as np

from .replay_plan import ReplayError

REPO = pathlib.Path(__file__).resolve().parents[2]
SCENE = REPO / "models" / "go1" / "scene.xml"
LEGS = ("FR", "FL", "RR", "RL")
JOINTS = ("hip", "thigh", "calf")
# The follow camera: looks at the trunk origin from a fixed world direction (so the floor's path
# moves under it), at this distance [m], azimuth and elevation [deg] (MuJoCo's free camera).
CAMERA_DISTANCE = 1.6
CAMERA_AZIMUTH = -130.0
CAMERA_ELEVATION = -25.0
LEG_RGBA = ((0.90, 0.25, 0.20, 1.0), (0.20, 0.45, 0.90, 1.0), (0.95, 0.65, 0.10, 1.0), (0.20, 0.70, 0.30, 1.0))
PATH_RGBA = (0.15, 0.15, 0.15, 1.0)
FLOOR_RGBA = (0.80, 0.82, 0.85, 1.0)
MAX_FOOTPRINTS = 80    # the newest footprints drawn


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


