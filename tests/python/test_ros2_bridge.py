"""python -m quadctl ros2 against a live controller: `quadctl sim --realtime`, and `go1-low` on
`emulate-go1 --lockstep`, each with the bridge and a plain rclpy node (tests/python/ros2_driver.py)
in one private network namespace (docs/design.md §8), ROS discovery kept on the host
(ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST). Real parts only: the executable, LCM, rclpy, Fast DDS.

Skipped, saying why, when the ROS 2 wheels are not installed (tools/setup.sh --ros2).
"""
import json
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET

import pytest

from conftest import REPO, tool_env

sys.path.insert(0, str(REPO / "python"))
from quadctl.ros2 import environment  # noqa: E402

ROS_OK, ROS_WHY = environment.available()
pytestmark = [pytest.mark.skipif(shutil.which("unshare") is None, reason="unshare not available"),
              pytest.mark.skipif(not ROS_OK, reason=ROS_WHY)]

WATCHDOG = 1.0   # safety.command_timeout of the runs [s]: a starved sender on a loaded machine
RATE = 50.0      # the bridge's --publish-rate [Hz]
COMMON = ["--set", "controller.velocity_source=command", "--set", f"safety.command_timeout={WATCHDOG}"]


def urdf_joints():
    """The URDF's revolute joints, by name (independent of the bridge's reading)."""
    root = ET.parse(REPO / "models" / "go1" / "go1.urdf").getroot()
    return {j.get("name") for j in root.findall("joint") if j.get("type") == "revolute"}


def run_session(tmp_path, controllers, bridges=((),), scenario="drive"):
    """Start `controllers` [(argv, env)] and one bridge per entry of `bridges` (extra arguments) in
    one namespace, run the driver's `scenario` (it may kill the first bridge); its JSON and the
    bridges' logs."""
    from quadctl import netns
    ok, why = netns.available()
    assert ok, f"cannot make a private network namespace: {why}"
    py = sys.executable
    env = environment.ros_env(tool_env(), py)
    logs, procs, started = [], [], []
    with netns.Namespace() as ns:
        try:
            for i, (argv, cenv) in enumerate(controllers):
                logs.append(open(tmp_path / f"controller{i}.log", "w"))
                procs.append(ns.popen(argv, env=cenv, stdout=logs[-1], stderr=subprocess.STDOUT))
            for i, extra in enumerate(bridges):
                logs.append(open(tmp_path / f"bridge{i}.log", "w"))
                started.append(ns.popen([py, "-m", "quadctl", "ros2", "--stamp", "controller", "--publish-rate",
                                         str(RATE), "--status-rate", "10", *extra],
                                        env=env, stdout=logs[-1], stderr=subprocess.STDOUT))
            driver = ns.run([py, str(REPO / "tests" / "python" / "ros2_driver.py"), "--scenario", scenario,
                             "--bridge-pid", str(started[0].pid), "--watchdog", str(WATCHDOG), "--rate", str(RATE)],
                            env=env, capture_output=True, text=True, timeout=300)
        finally:
            for p in started:
                p.send_signal(2)
            for p in started:
                try:
                    p.wait(timeout=30)
                except subprocess.TimeoutExpired:
                    p.kill()
            for p in reversed(procs):
                p.send_signal(2)  # SIGINT: a clean stop
                try:
                    p.wait(timeout=30)
                except subprocess.TimeoutExpired:
                    p.kill()
            for log in logs:
                log.close()
    bridge_log = "".join((tmp_path / f"bridge{i}.log").read_text() for i in range(len(bridges)))
    assert driver.returncode == 0, driver.stdout + driver.stderr + "\nbridges:\n" + bridge_log[-4000:]
    out = json.loads(driver.stdout.strip().splitlines()[-1])
    print(json.dumps(out))
    assert "Traceback" not in bridge_log, bridge_log[-4000:]
    for p in started[1:] if scenario == "drive" else started:
        assert p.returncode == 0, (p.returncode, bridge_log[-4000:])  # SIGINT: a clean stop
    return out, bridge_log


def check_session(out, bridge_log, frame):
    """What both controllers must show through the bridge."""
    assert out["stand"] == [True, "accepted: mode stand"], out
    assert out["resume_while_standing"] == [False, "ignored: resume: not in damping mode"], out
    # the NaN twist: refused, counted, a ROS warning; nothing else happened
    assert out["refused_cmd_vel"] == 1 and "non-finite" in out["last_refusal"], out
    assert "cmd_vel refused: non-finite twist" in bridge_log
    assert out["mode_after_nan"] == "stand"
    # 5 s at 0.2 m/s: the gait started by cmd_vel itself, about 1 m forward on /odom
    assert out["mode_while_driving"] in ("walk", "trot"), out
    assert out["forward"] >= 0.8, out
    assert out["frame"] == frame, out
    # cmd_vel ended: the watchdog stops the gait, on time, and the robot stands still
    assert out["watchdog_after"] is not None and out["watchdog_after"] <= WATCHDOG + 0.3, out
    assert out["speed_after"] < 0.05, out
    # /joint_states: the URDF's 12 joints in quadctl's order, at the configured rate (controller time)
    legs, parts = ("FR", "FL", "RR", "RL"), ("hip", "thigh", "calf")
    assert out["joint_names"] == [f"{leg}_{p}_joint" for leg in legs for p in parts], out
    assert set(out["joint_names"]) == urdf_joints()
    assert 0.9 * RATE <= out["joint_rate"] <= 1.01 * RATE, out
    assert out["joint_stamps_increasing"]
    # the bridge killed mid-walk: the controller's watchdog stops the gait by itself
    assert out["mode_before_kill"] in ("walk", "trot"), out
    assert out["watchdog_after_kill"] is not None and out["watchdog_after_kill"] <= WATCHDOG + 0.3, out
    assert out["mode_after_kill"], out


@pytest.mark.long
def test_a_ros2_node_drives_the_sim_through_the_bridge(repo, tmp_path):
    exe = str(repo / "build" / "quadctl")
    sim = [exe, "sim", "--realtime", "--start", "passive", "--quiet", "--duration", "600", *COMMON]
    out, log = run_session(tmp_path, [(sim, tool_env())])
    check_session(out, log, "world")  # ground truth: the world frame, exact
    assert out["pose_covariance"] == [0.0] * 6, out


@pytest.mark.long
def test_the_same_node_drives_go1_low_on_the_emulator(repo, tmp_path):
    """go1-low on `emulate-go1 --lockstep` (127.0.0.1 only, QUADCTL_TEST set): /odom from the
    estimator, in the odom frame, with its covariance."""
    exe = str(repo / "build" / "quadctl")
    env = tool_env(QUADCTL_TEST=1)
    emu = [exe, "emulate-go1", "--lockstep", "--no-lcm", "--quiet"]
    go1 = [exe, "go1-low", "--robot-ip", "127.0.0.1", "--quiet", "--duration", "0", "--link-timeout", "0.1",
           "--set", "safety.max_stale_ticks=150", *COMMON]
    out, log = run_session(tmp_path, [(emu, env), (go1, env)])
    check_session(out, log, "odom")
    assert all(c > 0 for c in out["pose_covariance"][:3]), out  # the estimator's position variance


@pytest.mark.long
def test_refusals_and_a_path_through_the_bridge(repo, tmp_path):
    """A bridge for an instance that is not there says so and refuses; paths beyond the limits, in
    another frame or not finite are refused with the reason, counted; a parameter out of range is
    refused; a 2-point path is walked to its end from stand."""
    exe = str(repo / "build" / "quadctl")
    sim = [exe, "sim", "--realtime", "--start", "passive", "--quiet", "--duration", "600",
           "--instance-id", "5", "--allow-second-instance", *COMMON]
    out, log = run_session(tmp_path, [(sim, tool_env())],
                           bridges=([], ["--instance", "7", "--ros-args", "-r", "__ns:=/wrong"]), scenario="paths")
    level, message = out["wrong_status"]
    assert level == 2 and "instance 7 not heard" in message and "5" in message, out
    assert out["wrong_stand"] == [False, "refused: no controller heard (see /quadctl/status)"], out
    assert "instance 7 not heard" in log
    too_many, frame, nan = out["path_refusals"]
    assert "70 poses" in too_many and "2 to 64" in too_many, out
    assert "frame 'map'" in frame and "world" in frame, out
    assert "not finite" in nan, out
    assert out["parameter"][0] is False and "path_speed" in out["parameter"][1], out
    assert out["stand"][0] and out["source_on_path"] == "path", out
    assert out["accepted_paths"] == 1 and abs(out["walked"] - 0.3) < 0.08, out
    assert out["trail_points"] >= 3, out
