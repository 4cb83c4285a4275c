"""The controller step through the bindings is the executable's own: the robot states a real
`quadctl sim` run logged, replayed through `_core.QuadrupedController`, give the motor commands
that run logged (stand-up, stand and the trot on the lemniscate)."""
import pathlib
import subprocess

import numpy as np
import pytest

from quadctl import _core as c
from quadctl import lcm_channels as ch
from quadctl import lcm_log, lcm_names

REPO = pathlib.Path(__file__).resolve().parents[2]
CONFIG = REPO / "models/go1/quadctl.yaml"


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("replay")
    r = subprocess.run([str(REPO / "build/quadctl"), "sim", "--no-lcm", "--quiet", "--duration", "5",
                        "--log", str(out / "run.lcm")], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    msgs = lcm_log.read_messages(out / "run.lcm", {ch.ROBOT_STATE, ch.CONTROLLER_STATE})
    return msgs[ch.ROBOT_STATE], msgs[ch.CONTROLLER_STATE]


def robot_state(m):
    s = c.RobotState()
    s.time = m.utime * 1e-6
    s.q, s.dq = np.array(m.q), np.array(m.dq)
    s.imu_quaternion = np.array(m.imu_quaternion)
    s.imu_gyro = np.array(m.imu_gyro)
    s.foot_contact = [bool(x) for x in m.foot_contact]
    s.has_ground_truth = bool(m.has_ground_truth)
    s.base_position = np.array(m.base_position)
    s.base_orientation = np.array(m.base_orientation)
    s.base_linear_velocity = np.array(m.base_linear_velocity)
    s.base_angular_velocity = np.array(m.base_angular_velocity)  # the velocity loop measures it
    s.imu_accelerometer = np.array(m.imu_accelerometer)
    s.foot_force = np.array(m.foot_force)
    return s


def test_replayed_states_give_the_logged_commands(run):
    states, logged = run
    assert len(states) == len(logged) == 5000
    config = c.load_config(str(CONFIG))
    settings = c.controller_settings(config)
    settings.auto_walk = True  # as `quadctl sim` (default --start walk)
    ctl = c.QuadrupedController(c.load_model_from_config(config), settings)
    commands = c.CommandState()  # --no-lcm: no commands
    seen, compared = set(), 0
    for tick, (rs, cs) in enumerate(zip(states, logged)):
        assert cs.tick == tick
        out = ctl.step(robot_state(rs), commands, tick * 0.001)  # the executable's clock: tick x period
        assert out.mode == lcm_names.MODES[cs.mode], (rs.utime, out.mode, cs.mode)
        seen.add(out.mode)
        if out.mode in ("passive", "damping") or out.q[0] > 1e8:  # PosStopF: no position command
            continue
        # bit for bit: the same code on the same doubles
        np.testing.assert_array_equal(out.q, cs.q_des)
        np.testing.assert_array_equal(out.kp, cs.kp)
        np.testing.assert_array_equal(out.kd, cs.kd)
        np.testing.assert_array_equal(out.tau_cmd, cs.tau_cmd)
        compared += 1
    assert {"stand_up", "stand", "trot"} <= seen and compared > 4000


def test_bad_robot_state_is_refused_and_a_non_finite_step_means_damping():
    s = c.RobotState()
    with pytest.raises(ValueError, match="q must be finite"):
        s.q = np.full(12, np.nan)
    with pytest.raises(ValueError, match="imu_quaternion"):
        s.imu_quaternion = [0, 0, 0, 0]
    with pytest.raises(ValueError, match="mode must be 0..6"):
        c.CommandState().mode = 9
    config = c.load_config(str(CONFIG))
    settings = c.controller_settings(config)
    settings.auto_stand = True
    ctl = c.QuadrupedController(c.load_model_from_config(config), settings)
    s.q = np.tile([0.0, 1.14, -2.7], 4)  # lying
    s.has_ground_truth = True
    s.base_position = [0, 0, 0.1]
    out = ctl.step(s, c.CommandState(), 0.0)
    assert out.mode == "stand_up" and not out.damping
    s.imu_gyro = [np.nan, 0, 0]  # a sensor gone bad: the controller's own check, not the binding's
    out = ctl.step(s, c.CommandState(), 0.001)
    assert out.mode == "damping" and out.damping
    assert [code for code, _ in out.events] == ["bad_state"] and "non-finite" in out.events[0][1]
