"""Standing still in the trot (issue 29; docs/terrain-and-pushes.md, "Standing still"): at a zero
twist command the trunk stays within 2 cm of where the gait started and its heading within 1 deg
over 30 s, measured on ground truth as tools/standing_still.py measures it. Without the terrain
following (recovery.terrain_following, Eq. R4), deciding the step placement's landing point before
touchdown (recovery.placement_decided_at, Eq. R2a) is what keeps it still: with the landing points
following the velocity error until touchdown the trunk rocks sideways, more each step (it falls
after 30 to 40 s); with Eq. R4 it does not rock either way. The place hold (Eq. V3b) has its own
test on a plant (tests/cpp/test_velocity_loop.cpp)."""
import json
import subprocess

import pytest

from conftest import load_tool, tool_env

ENV = tool_env(QUADCTL_TEST=1)


@pytest.fixture(scope="module")
def standing():
    return load_tool("standing_still")


@pytest.mark.long
def test_the_trot_stands_still_at_zero_twist_and_rocks_placing_until_touchdown(repo, tmp_path, standing):
    until_touchdown = ["--set", "recovery.placement_decided_at=1"]
    runs = {"ours": [], "until-touchdown": until_touchdown,
            "until-touchdown-without-R4": until_touchdown + ["--set", "recovery.terrain_following=false"]}
    procs = {}
    for name, extra in runs.items():  # all at once: each is one core for a few seconds
        args = standing.sim_args("trot", "ours", None, 30.0) + extra
        procs[name] = subprocess.Popen(
            [str(repo / "build" / "quadctl"), "sim", "--no-lcm", "--quiet", *args,
             "--log", str(tmp_path / f"{name}.lcm"), "--log-rate", "robot_state=50",
             "--log-rate", "controller_state=1", "--summary", str(tmp_path / f"{name}.json")],
            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=ENV)
    summaries = {}
    for name, proc in procs.items():
        _, err = proc.communicate(timeout=300)
        assert proc.returncode == 0, err
        summaries[name] = json.loads((tmp_path / f"{name}.json").read_text())
    ours = summaries["ours"]
    assert not ours["fell"] and ours["max_roll"] < 0.05, ours
    position, heading, _ = standing.wander(tmp_path / "ours.lcm", standing.START, 30.0)
    print(f"ours: {position * 100:.2f} cm, {heading * 57.2958:.2f} deg, max roll {ours['max_roll']:.3f}")
    assert position < 0.02 and heading < 0.0175
    late = summaries["until-touchdown"]
    print(f"placed until touchdown: fell {late['fell']}, max roll {late['max_roll']:.3f}")
    assert not late["fell"] and late["max_roll"] < 0.05, late
    raw = summaries["until-touchdown-without-R4"]
    print(f"placed until touchdown without Eq. R4: fell {raw['fell']}, max roll {raw['max_roll']:.3f}")
    assert raw["fell"] or raw["max_roll"] > 0.1, raw
