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
