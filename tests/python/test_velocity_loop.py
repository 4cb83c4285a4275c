"""The velocity loop (ours, config velocity_loop) end to end in MuJoCo: trotting backwards at
-0.2 m/s, the paper's open-loop chain overshoots by about 30 %; with the loop the robot does what
was commanded, within 5 %, and holds its heading. The achieved twist is measured as
tools/velocity_tracking.py measures it: ground truth, at the robot frame's point, heading frame."""
import json
import math
import subprocess

import numpy as np
import pytest

from conftest import load_tool


@pytest.fixture(scope="module")
def tracking():
    return load_tool("velocity_tracking")


@pytest.mark.parametrize("enabled", [True, False])
def test_backwards_trot_achieves_the_commanded_speed_only_with_the_loop(repo, tmp_path, tracking, enabled):
    command = (-0.2, 0.0, 0.0)
    log, summary = tmp_path / "run.lcm", tmp_path / "summary.json"
    r = subprocess.run([str(repo / "build" / "quadctl"), "sim", "--no-lcm", "--quiet", "--gait", "trot",
                        "--duration", "15", "--velocity", *map(str, command), "--set",
                        f"velocity_loop.enabled={'true' if enabled else 'false'}",
                        # off: the paper's chain (recovery's step placement, Eq. R2, feeds the velocity back too)
                        "--set", f"recovery.enabled={'true' if enabled else 'false'}", "--log", str(log),
                        "--log-rate", "robot_state=50", "--log-rate", "controller_state=10", "--summary",
                        str(summary)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    assert json.loads(summary.read_text())["falls"] == 0
    got = tracking.achieved(log, tracking.frame_point(repo / "models" / "go1" / "quadctl.yaml"), 6.0)
    ratio = got[0] / command[0]
    drift = math.degrees(got[2]) * 10.0  # deg per 10 s
    if enabled:
        assert abs(ratio - 1.0) < 0.05, f"achieved {got} for {command}"
        assert abs(got[1]) < 0.01 and abs(drift) < 2.0, f"achieved {got}: slides or turns"
    else:  # the paper's chain: the measured gain error this loop is for
        assert abs(ratio - 1.0) > 0.05, f"open loop achieved {got} for {command}"
    # the loop's correction is in the log: the twist planned differs from the one asked for
    from quadctl import lcm_log
    d = lcm_log.controller_states(log)
    late = d["t"] > 10.0
    differs = np.any(np.abs(d["twist_planned"][late] - d["twist_cmd"][late]) > 1e-3, axis=1)
    assert differs.all() if enabled else not differs.any()


@pytest.mark.parametrize("wz", [0.9, -0.9])
def test_the_walk_turns_in_place_within_5_percent_at_the_limit(repo, tmp_path, tracking, wz):
    """Issue 29: the static walk's turn in place at safety.max_velocity's 0.9 rad/s, the defaults
    (velocity loop on in the walk): within 5 % of the command (ground truth, the last 10 s of 20 s of
    gait, as tools/velocity_tracking.py measures it; 2026-12-24: -1.2 % and -3.0 %)."""
    log, summary = tmp_path / "run.lcm", tmp_path / "summary.json"
    r = subprocess.run([str(repo / "build" / "quadctl"), "sim", "--no-lcm", "--quiet", "--gait", "walk",
                        "--duration", str(tracking.START + 20.0), "--velocity", "0", "0", str(wz),
                        "--log", str(log), "--log-rate", "robot_state=50", "--log-rate", "controller_state=1",
                        "--summary", str(summary)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    assert json.loads(summary.read_text())["falls"] == 0
    got = tracking.achieved(log, tracking.frame_point(repo / "models" / "go1" / "quadctl.yaml"), 10.0)
    print(f"walk at {wz} rad/s: achieved {got}")
    assert abs(got[2] / wz - 1.0) < 0.05, f"achieved {got}"
    assert np.hypot(got[0], got[1]) < 0.02, f"achieved {got}: the frame point wanders while turning"
