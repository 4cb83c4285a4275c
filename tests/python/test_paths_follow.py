"""Following paths in both gaits (issue 29; docs/terrain-and-pushes.md, "Following paths"): on
MuJoCo's exact state, with the paper's gains, the robot frame stays within 3 cm RMS of the
reference on the paper's lemniscate and on a circle of radius 0.5 m at 0.2 m/s (after the first
5 s of walking, as the summary measures it), with the defaults: Eq. P1 (the path's time scaled
into the step envelope) and the velocity loop inside the pose loop. With both switches off (the
paper's follower) the walk's lemniscate misses by more than 5 cm: the reference runs ahead of a
robot that cannot step faster. tools/sweeps/paths.yaml measures the whole table."""
import json
import subprocess

import pytest

from conftest import tool_env

ENV = tool_env(QUADCTL_TEST=1)
PAPER = ["--set", "body_controller.path_time_scaling=false", "--set", "velocity_loop.path_follower=false"]


def rms_path_error(repo, tmp_path, gait, path, extra=()):
    summary = tmp_path / "summary.json"
    r = subprocess.run([str(repo / "build" / "quadctl"), "sim", "--no-lcm", "--quiet", "--duration", "30",
                        "--gait", gait, "--path", str(repo / "tools" / "sweeps" / "paths" / f"{path}.yaml"),
                        *extra, "--summary", str(summary)],
                       capture_output=True, text=True, timeout=300, env=ENV)
    assert r.returncode == 0, r.stderr
    s = json.loads(summary.read_text())
    assert not s["fell"], s
    print(f"{gait} {path} {' '.join(extra)}: {s['rms_path_error_ground_truth'] * 100:.2f} cm")
    return s["rms_path_error_ground_truth"]


@pytest.mark.long
@pytest.mark.parametrize("gait", ["trot", "walk"])
@pytest.mark.parametrize("path", ["lemniscate", "circle_r0.5"])
def test_the_path_is_followed_within_3_cm(repo, tmp_path, gait, path):
    assert rms_path_error(repo, tmp_path, gait, path) <= 0.03


@pytest.mark.long
def test_the_papers_follower_lets_the_walks_reference_run_ahead(repo, tmp_path):
    assert rms_path_error(repo, tmp_path, "walk", "lemniscate", PAPER) > 0.05
