"""The Bezier step checker end to end: python -m quadctl bezier in a subprocess."""
import subprocess
import sys

import numpy as np
import pytest

from conftest import tool_env


def run(repo, *args, out=None):
    cmd = [sys.executable, "-m", "quadctl", "bezier", *args]
    if out is not None:
        cmd += ["--out", str(out)]
    return subprocess.run(cmd, cwd=repo, env=tool_env(), capture_output=True, text=True, timeout=120)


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


def step_table(stdout):
    """The per-leg step table: leg -> (d, curve d, support length, v = d f, mean support v)."""
    rows = {}
    for line in stdout.splitlines():
        parts = line.split()
        if len(parts) == 12 and parts[-1] == "rad" and parts[6] == "m":
            rows[parts[0]] = tuple(float(parts[i]) for i in (1, 2, 5, 7, 8))
    return rows


def config_with_stroke_option(repo, tmp_path, on):
    """A copy of the Go1 config with gait.support_stroke_matches_speed set, model paths absolute."""
    text = (repo / "models" / "go1" / "quadctl.yaml").read_text()
    model = repo / "models" / "go1"
    text = (text.replace("urdf: go1.urdf", f"urdf: {model / 'go1.urdf'}")
            .replace("mjcf: scene.xml", f"mjcf: {model / 'scene.xml'}")
            .replace("support_stroke_matches_speed: true", f"support_stroke_matches_speed: {str(on).lower()}"))
    path = tmp_path / f"stroke_{on}.yaml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("on", [True, False])
def test_body_velocity_draws_the_curve_the_controller_runs(repo, tmp_path, on):
    """gait.support_stroke_matches_speed from the config: the curve gets Eq. 21's d beta_t / 1.4
    (quadruped_controller.cpp), so its support moves the foot at v = d f; off, the paper's 1.75 v."""
    cfg = config_with_stroke_option(repo, tmp_path, on)
    r = run(repo, "--config", str(cfg), "--body-velocity", "0.2", "0", "0", "--no-plots")
    assert r.returncode == 0, r.stderr + r.stdout
    rows, steps = table(r.stdout), step_table(r.stdout)
    assert set(steps) == {"FR", "FL", "RR", "RL"}
    for leg, (d, curve_d, support, v, mean_v) in steps.items():
        assert curve_d == pytest.approx(d * 0.8 / 1.4 if on else d, abs=1e-4)
        assert support == pytest.approx(1.4 * curve_d, abs=1e-4)  # the stroke P2 -> P4 (Eq. 19)
        assert mean_v == pytest.approx(v * (1.0 if on else 1.75), abs=1e-4)
        assert rows[(leg, "support_speed_error")][0] == pytest.approx(0.0 if on else 0.75, abs=1e-9)
    assert ("Eq. 21's d · β_t / 1.4" if on else "Eq. 21's d (the paper)") in r.stdout


@pytest.mark.parametrize("flag,on", [("--support-stroke-matches-speed", True),
                                     ("--no-support-stroke-matches-speed", False)])
def test_stroke_option_flag_overrides_the_config(repo, tmp_path, flag, on):
    cfg = config_with_stroke_option(repo, tmp_path, not on)
    r = run(repo, "--config", str(cfg), "--body-velocity", "0.2", "0", "0", flag, "--no-plots")
    assert r.returncode == 0, r.stderr + r.stdout
    assert table(r.stdout)[("FR", "support_speed_error")][0] == pytest.approx(0.0 if on else 0.75, abs=1e-9)


@pytest.mark.parametrize("value", ["0", "-1", "inf", "abc"])
def test_non_positive_frequency_is_a_one_line_error(repo, value):
    r = run(repo, "--frequency", value)  # with the figures: f = 0 divided by zero there
    assert r.returncode == 2, r.stdout + r.stderr
    assert r.stderr.count("\n") == 1 and "--frequency" in r.stderr and "must be a finite number > 0" in r.stderr
    assert "Traceback" not in r.stderr


@pytest.mark.parametrize("vx,ok", [(0.2, True), (0.36, True), (0.5, False), (1e9, False)])
def test_leg_speed_beyond_what_the_step_can_produce_fails(repo, vx, ok):
    """Algorithm 1 caps the step at max_length f_max = 0.36 m/s (config): every other check passes
    a capped step, so a faster command has its own check."""
    r = run(repo, "--body-velocity", str(vx), "0", "0", "--no-plots")
    rows = table(r.stdout)
    value, result = rows[("FR", "leg_speed_achievable")]
    assert value == pytest.approx(vx / 0.36, rel=1e-5)  # printed to 6 digits
    assert result == ("PASS" if ok else "FAIL")
    assert r.returncode == (0 if ok else 1), r.stdout + r.stderr
    others = {k: v for k, v in rows.items() if k[1] != "leg_speed_achievable"}
    assert all(res != "FAIL" for _, res in others.values())
