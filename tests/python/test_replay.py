"""python -m quadctl replay: the video and stills of a real log of build/quadctl (docs/replay.md).

The video is decoded with imageio-ffmpeg's ffmpeg (not the encoder's code path) for its frame
count, size and duration; one decoded frame is checked for the robot's pixels at the logged trunk
position, projected through the follow camera with this file's own pinhole model, against the same
frame rendered without the robot; a point 0.5 m aside is background, and a rendering with the robot
moved by 1 m fails the same check. The wheel's kinematics of the model (models/go1/scene.xml) is
checked against the controller's own (URDF) feet in the log, which pins the joint order.
"""
import math
import subprocess
import sys

import numpy as np
import pytest

from conftest import tool_env
from quadctl import lcm_channels, lcm_log, replay_plan, replay_render

W, H = 160, 120


@pytest.fixture(scope="module")
def exe(repo):
    e = repo / "build" / "quadctl"
    assert e.is_file(), "build/quadctl missing: run tools/setup.sh"
    return e


def _sim(exe, log, *args):
    r = subprocess.run([str(exe), "sim", "--no-lcm", "--quiet", "--gait", "trot", "--log", str(log), *args],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    return log


@pytest.fixture(scope="module")
def trot_log(exe, tmp_path_factory):
    """6 s: stand-up, then the trot on the default path from about 3.3 s."""
    return _sim(exe, tmp_path_factory.mktemp("replay") / "trot.lcm", "--duration", "6")


def _replay(*args):
    return subprocess.run([sys.executable, "-m", "quadctl", "replay", *map(str, args)], capture_output=True,
                          text=True, timeout=300, env=tool_env(MUJOCO_GL="egl"))


def _decode(path):
    import imageio_ffmpeg
    reader = imageio_ffmpeg.read_frames(str(path))
    meta = next(reader)
    frames = [np.frombuffer(f, dtype=np.uint8).reshape(meta["size"][1], meta["size"][0], 3) for f in reader]
    return meta, frames


def _logged_trunk(log, t):
    """The trunk origin's ground-truth position at log time t, read with lcm's own decoder."""
    states = lcm_log.read_messages(log, {lcm_channels.ROBOT_STATE})[lcm_channels.ROBOT_STATE]
    best = max((m for m in states if m.utime * 1e-6 <= t + 1e-9), key=lambda m: m.utime)
    return np.array(best.base_position)


def _project(lookat, fovy, p):
    """(column, row) of the world point p in the follow camera looking at `lookat`: the camera sits
    CAMERA_DISTANCE from it, against the direction of (azimuth, elevation), y of the image down."""
    az, el = math.radians(replay_render.CAMERA_AZIMUTH), math.radians(replay_render.CAMERA_ELEVATION)
    forward = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
    eye = np.asarray(lookat) - replay_render.CAMERA_DISTANCE * forward
    right = np.cross(forward, [0, 0, 1])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    v = np.asarray(p) - eye
    f = 0.5 * H / math.tan(math.radians(fovy) / 2)
    return 0.5 * W + f * (v @ right) / (v @ forward), 0.5 * H - f * (v @ up) / (v @ forward)


def _robot_at(frame, background, pixel, half=2, threshold=25.0):
    """Whether the frame differs from the robot-less rendering around `pixel` (the robot is there)."""
    c, r = (int(round(x)) for x in pixel)
    assert half <= c < W - half and half <= r < H - half, f"pixel {pixel} outside the {W}x{H} frame"
    a = frame[r - half:r + half + 1, c - half:c + half + 1].astype(float)
    b = background[r - half:r + half + 1, c - half:c + half + 1].astype(float)
    diff = float(np.abs(a - b).mean())
    print(f"pixel {pixel}: mean |frame - no robot| {diff:.1f}")
    return diff > threshold


def test_video_frames_size_duration_and_the_robot_where_the_log_puts_it(trot_log, tmp_path):
    video = tmp_path / "run.mp4"
    r = _replay(trot_log, "--video", video, "--start", 4.0, "--end", 4.6, "--fps", 10, "--size", f"{W}x{H}",
                "--workers", 2)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "pose: ground truth" in r.stdout
    assert "7 frames 160x120 at 10 fps" in r.stdout
    meta, frames = _decode(video)
    assert len(frames) == 7  # 4.0, 4.1, ..., 4.6 s
    assert tuple(meta["size"]) == (W, H)
    assert meta["fps"] == pytest.approx(10.0)
    assert meta["duration"] == pytest.approx(0.7, abs=0.051)

    # frame 3: log time 4.3 s, mid-trot
    k, t = 3, 4.3
    log = replay_plan.load(trot_log)
    model = replay_render.Model(W, H)
    plan = replay_plan.plan(log, model, replay_plan.frame_times(4.0, 4.6, 10, 1), "truth")
    assert plan["times"][k] == pytest.approx(t)
    empty = replay_render.Renderer(W, H, hide_robot=True)
    background = empty.render(plan, k)
    empty.close()
    fovy = model.model.vis.global_.fovy
    trunk = _logged_trunk(trot_log, t)
    lookat = plan["lookat"][k]  # where the replay pointed its camera
    azimuth = math.radians(replay_render.CAMERA_AZIMUTH)
    right = np.cross([math.cos(azimuth), math.sin(azimuth), 0.0], [0, 0, 1])
    assert _robot_at(frames[k], background, _project(lookat, fovy, trunk)), "no robot at the logged pose"
    for side in (-0.5, 0.5):  # a pose 0.5 m aside: background there
        assert not _robot_at(frames[k], background, _project(lookat, fovy, trunk + side * right)), side

    # the check would fail for a robot drawn 1 m off its logged position
    moved = dict(plan, qpos=plan["qpos"].copy())
    moved["qpos"][k, model.trunk_qpos] += 1.0
    shifted = replay_render.Renderer(W, H)
    wrong = shifted.render(moved, k)
    shifted.close()
    assert not _robot_at(wrong, background, _project(lookat, fovy, trunk))


def test_the_model_moves_as_the_controller_computes(trot_log):
    """The wheel's kinematics of scene.xml with the logged pose and joints puts each foot where the
    controller's URDF model (controller_state_t.foot, trunk frame) has it: same joint order, same
    frames. From 2.5 s (standing, trotting): lying, the controller clamps the joint angles into their
    limits before its kinematics (LegDriver::measure)."""
    log = replay_plan.load(trot_log)
    model = replay_render.Model()
    c, rs = log["controller"], log["robot"]
    for k in np.linspace(np.searchsorted(c["t"], 2.5), len(c["t"]) - 1, 25).astype(int):
        j = replay_plan.latest(rs["t"], c["t"][k])
        d = model.kinematics(model.qpos(rs["base_position"][j], rs["base_orientation"][j], rs["q"][j]))
        rot, origin = d.xmat[model.trunk].reshape(3, 3), d.xpos[model.trunk]
        for leg in range(4):
            foot = rot.T @ (d.geom_xpos[model.feet[leg]] - origin)
            np.testing.assert_allclose(foot, c["foot"][k][leg], atol=1e-9, err_msg=f"tick {k} leg {leg}")


def test_controller_pose_is_the_trunk_origin(trot_log):
    """--pose controller: the robot frame's logged x, y, yaw moved back to the trunk origin lands on the
    ground truth in x, y (the frame point and the yaw are the controller's)."""
    log = replay_plan.load(trot_log)
    t = np.linspace(3.5, 5.9, 50)
    truth, _ = replay_plan.poses(log, "truth", t)
    ctrl, quat = replay_plan.poses(log, "controller", t)
    np.testing.assert_allclose(ctrl[:, :2], truth[:, :2], atol=1e-6)
    # the robot frame's point at the nominal stance's height (gait.base_height 0.3 m + the foot
    # radius), the trunk's pitch from the IMU: the trunk origin within 1.5 cm of the truth
    assert np.abs(ctrl[:, 2] - truth[:, 2]).max() < 0.015
    np.testing.assert_allclose(np.linalg.norm(quat, axis=1), 1.0, atol=1e-12)


def test_stills(trot_log, tmp_path):
    from matplotlib import image as mpimg
    r = _replay(trot_log, "--png-every", 0.25, "--png-dir", tmp_path / "png", "--start", 4.0, "--end", 4.5,
                "--size", f"{W}x{H}", "--pose", "controller")
    assert r.returncode == 0, r.stdout + r.stderr
    assert "pose: the controller's" in r.stdout
    files = sorted((tmp_path / "png").glob("*.png"))
    assert [f.name for f in files] == ["replay_0004.000.png", "replay_0004.250.png", "replay_0004.500.png"]
    images = [mpimg.imread(f) for f in files]
    assert all(i.shape[:2] == (H, W) for i in images)
    assert np.abs(images[0] - images[2]).mean() > 0.002  # the robot moved


def test_estimate_pose(exe, tmp_path):
    log = _sim(exe, tmp_path / "est.lcm", "--duration", "4.2", "--set", "controller.pose_source=estimator")
    r = _replay(log, "--pose", "estimate", "--png-every", 1, "--start", 4.0, "--end", 4.1, "--png-dir",
                tmp_path / "png", "--size", f"{W}x{H}")
    assert r.returncode == 0, r.stdout + r.stderr
    assert "pose: the state estimate" in r.stdout
    assert len(list((tmp_path / "png").glob("*.png"))) == 1


def _controller_only(src, dst):
    import lcm
    out = lcm.EventLog(str(dst), "w", overwrite=True)
    for ev in lcm.EventLog(str(src), "r"):
        if ev.channel == lcm_channels.CONTROLLER_STATE:
            out.write_event(ev.timestamp, ev.channel, ev.data)
    out.close()
    return dst


@pytest.mark.parametrize("case", ["missing", "no_robot_state", "size", "odd_size", "start_end", "outside",
                                  "pose", "no_estimate", "nothing", "suffix", "samples", "workers", "speed"])
def test_bad_input(trot_log, tmp_path, case):
    video = tmp_path / "v.mp4"
    args, want = {
        "missing": ([tmp_path / "nope.lcm", "--video", video], "does not exist"),
        "no_robot_state": ([None, "--video", video], "no robot_state_t messages"),
        "size": ([trot_log, "--video", video, "--size", "640x"], "--size '640x'"),
        "odd_size": ([trot_log, "--video", video, "--size", "641x480"], "must be even"),
        "start_end": ([trot_log, "--video", video, "--start", 5, "--end", 5], "must be before --end"),
        "outside": ([trot_log, "--video", video, "--end", 60], "outside the log"),
        "pose": ([trot_log, "--video", video, "--pose", "gps"], "--pose 'gps'"),
        "no_estimate": ([trot_log, "--video", video, "--pose", "estimate"], "has no body_estimate_t"),
        "nothing": ([trot_log], "nothing to write"),
        "suffix": ([trot_log, "--video", tmp_path / "v.avi"], "must end in .mp4"),
        "samples": ([trot_log, "--video", video, "--samples", 17], "--samples 17"),
        "workers": ([trot_log, "--video", video, "--workers", 0], "--workers 0"),
        "speed": ([trot_log, "--video", video, "--speed", 0], "--speed 0"),
    }[case]
    if args[0] is None:
        args[0] = _controller_only(trot_log, tmp_path / "ctrl.lcm")
    r = _replay(*args)
    assert r.returncode == 2, r.stdout + r.stderr
    assert r.stderr.startswith("error: ") and want in r.stderr, r.stderr
    assert "Traceback" not in r.stderr
    assert not video.exists()


def test_pose_source_order():
    """Ground truth when the log has it (simulation), else the estimate (go1-low), else the
    controller's pose; a forced source the log lacks is refused."""
    robot = {"has_ground_truth": np.array([False, False])}
    assert replay_plan.choose_pose({"robot": robot, "estimate": {"t": np.zeros(2)}}) == "estimate"
    assert replay_plan.choose_pose({"robot": robot, "estimate": None}) == "controller"
    truth = {"robot": {"has_ground_truth": np.array([True, True])}, "estimate": {"t": np.zeros(2)}}
    assert replay_plan.choose_pose(truth) == "truth"
    assert replay_plan.choose_pose(truth, "estimate") == "estimate"
    with pytest.raises(replay_plan.ReplayError, match="no ground truth"):
        replay_plan.choose_pose({"robot": robot, "estimate": None}, "truth")
