"""The Bezier step checker end to end: python -m quadctl bezier in a subprocess."""
import subprocess
import sys

import numpy as np
import pytest


def run(repo, *args, out=None):
    cmd = [sys.executable, "-m", "quadctl", "bezier", *args]
    if out is not None:
        cmd += ["--out", str(out)]
    return subprocess.run(cmd, cwd=repo, capture_output=True, text=True, timeout=120)


def table(stdout):
    rows = {}
    for line in stdout.splitlines():
        parts = line.split()
        if len(parts) >= 5 and parts[-1] in ("PASS", "FAIL", "info"):
            rows[(parts[0], parts[1])] = (float(parts[2]), parts[-1])
    return rows


def test_default_step_passes_and_writes_figures(repo, tmp_path):
    r = run(repo, "--height", "0.06", out=tmp_path)
    assert r.returncode == 0, r.stderr + r.stdout
    rows = table(r.stdout)
    assert rows[("FR", "fit_residual")][0] < 1e-12
    assert rows[("FR", "closure_position_jump")][1] == "PASS"
    # the printed curve's known properties (docs/paper-notes.md)
    assert rows[("FR", "support_speed_error")][0] == pytest.approx(0.75, abs=1e-6)
    assert rows[("FR", "closure_velocity_jump")][0] > 0.1
    assert "support length" in r.stdout and "0.1400 m" in r.stdout  # 2 * 0.7 d
    import matplotlib.image as mpimg
    for name in ("step_curves_3d.png", "foot_motion.png", "algorithm1.png", "gait_diagram.png"):
        img = mpimg.imread(tmp_path / name)
        assert img.shape[0] > 300 and img.shape[1] > 500
        # not blank: many distinct colours
        assert len(np.unique(img.reshape(-1, img.shape[-1])[:, :3], axis=0)) > 50


def test_body_velocity_chain(repo):
    r = run(repo, "--body-velocity", "0.2", "0.05", "0.3", "--no-plots")
    assert r.returncode == 0, r.stderr + r.stdout
    rows = table(r.stdout)
    assert {leg for leg, _ in rows} == {"FR", "FL", "RR", "RL"}
    assert "L = 0.2535 m, C = 0.3762 m" in r.stdout
    assert "shared step frequency 2.0000 Hz" in r.stdout


def test_limit_on_command_line_fails_the_check(repo):
    r = run(repo, "--limit", "support_speed_error=0.1", "--no-plots")
    assert r.returncode == 1
    assert "FR support_speed_error" in r.stdout and "FAIL" in r.stdout


def test_limits_file(repo, tmp_path):
    f = tmp_path / "limits.yaml"
    f.write_text("peak_foot_speed: 0.5\nfit_residual: 1.0e-9\n")
    r = run(repo, "--limits", str(f), "--no-plots")
    assert r.returncode == 1 and "FR peak_foot_speed" in r.stdout
    f.write_text("peak_foot_speed: 10\n")
    assert run(repo, "--limits", str(f), "--no-plots").returncode == 0


def test_workspace_check_catches_an_unreachable_step(repo):
    r = run(repo, "--length", "0.6", "--no-plots")
    assert r.returncode == 1
    rows = table(r.stdout)
    assert rows[("FR", "workspace_violations")][0] > 0


@pytest.mark.parametrize("args,message", [
    (["--beta-t", "1.5"], "duty factor"),
    (["--beta-u", "0"], "beta_u"),
    (["--frequency", "nan"], "frequency"),
    (["--height", "-0.1"], "step height"),
    (["--limit", "no_such_check=1"], "unknown check 'no_such_check'"),
    (["--limit", "fit_residual=abc"], "must be a number"),
    (["--config", "/nonexistent.yaml"], "cannot open"),
    (["--body-velocity", "nan", "0", "0"], "twist [v_rx, v_ry, omega_r] must be finite"),
])
def test_bad_input_is_a_clear_error(repo, args, message):
    r = run(repo, *args, "--no-plots")
    assert r.returncode == 2, r.stdout + r.stderr
    assert message in r.stderr
    assert "Traceback" not in r.stderr
