"""Leg model from the URDF against Pinocchio, finite differences and itself; impedance law."""
import math

import numpy as np
import pytest

from quadctl import _core as c

pin = pytest.importorskip("pinocchio")  # installed by tools/setup.sh (tools/requirements-test.txt)


@pytest.fixture(scope="module")
def urdf(repo):
    return str(repo / "models" / "go1" / "go1.urdf")


@pytest.fixture(scope="module")
def model(urdf):
    return c.QuadrupedModel(urdf)


@pytest.fixture(scope="module")
def pinocchio_model(urdf):
    pm = pin.buildModelFromUrdf(urdf)  # fixed base: the trunk is the universe frame
    return pm, pm.createData()


def random_q(model, leg, rng, margin=0.05):
    lim = model.legs[leg].limits
    return np.array([rng.uniform(l.lower + margin, l.upper - margin) for l in lim])


def pin_index(pm, name):
    return pm.joints[pm.getJointId(name)].idx_q


def pin_leg(pm, pd, model, leg, q, qd):
    """Pinocchio quantities of one leg, reordered by joint name to hip, thigh, calf."""
    idx = [pin_index(pm, n) for n in model.legs[leg].joint_names]
    Q = pin.neutral(pm)
    V = np.zeros(pm.nv)
    Q[idx], V[idx] = q, qd
    M = pin.crba(pm, pd, Q)
    M = np.triu(M) + np.triu(M, 1).T
    nle = pin.nonLinearEffects(pm, pd, Q, V)
    g = pin.computeGeneralizedGravity(pm, pd, Q)
    pin.forwardKinematics(pm, pd, Q, V, np.zeros(pm.nv))
    pin.updateFramePlacements(pm, pd)
    fid = pm.getFrameId(c.LEG_NAMES[leg] + "_foot")
    foot = pd.oMf[fid].translation.copy()
    J6 = pin.computeFrameJacobian(pm, pd, Q, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    acc = pin.getFrameClassicalAcceleration(pm, pd, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    return dict(M=M[np.ix_(idx, idx)], nle=nle[idx], g=g[idx], foot=foot, J=J6[:3, idx],
                jdqd=acc.linear.copy())


def close(a, b, rel=1e-9, abs_=1e-12):
    a, b = np.asarray(a), np.asarray(b)
    scale = max(np.abs(b).max(), 1.0)
    return np.abs(a - b).max() <= rel * scale + abs_


def test_model_facts(model):
    assert model.total_mass == pytest.approx(13.100448, abs=1e-6)
    for leg in range(4):
        names = model.legs[leg].joint_names
        assert names == [f"{c.LEG_NAMES[leg]}_{j}_joint" for j in ("hip", "thigh", "calf")]
        assert [l.effort for l in model.legs[leg].limits] == [23.7, 23.7, 35.55]
        assert model.legs[leg].thigh_length == pytest.approx(0.213)
        assert model.legs[leg].hip_offset == pytest.approx(-0.08 if leg in (0, 2) else 0.08)


def test_against_pinocchio(model, pinocchio_model, rng):
    pm, pd = pinocchio_model
    worst = {}
    for leg in range(4):
        for _ in range(50):
            q = random_q(model, leg, rng)
            qd = rng.normal(scale=5.0, size=3)
            ref = pin_leg(pm, pd, model, leg, q, qd)
            ours = dict(M=model.mass_matrix(leg, q), nle=model.nonlinear_effects(leg, q, qd),
                        g=model.gravity_torque(leg, q), foot=model.foot_position(leg, q),
                        J=model.jacobian(leg, q), jdqd=model.jdot_qdot(leg, q, qd))
            for k in ours:
                err = np.abs(ours[k] - ref[k]).max() / max(np.abs(ref[k]).max(), 1.0)
                worst[k] = max(worst.get(k, 0.0), err)
    print("worst relative error vs Pinocchio:", worst)
    for k, v in worst.items():
        assert v < 1e-9, (k, v)


def test_jacobian_and_jdot_against_finite_differences(model, rng):
    h = 1e-6
    for leg in range(4):
        for _ in range(20):
            q = random_q(model, leg, rng)
            qd = rng.normal(size=3)
            J = model.jacobian(leg, q)
            J_fd = np.column_stack([(model.foot_position(leg, q + h * e) - model.foot_position(leg, q - h * e)) / (2 * h)
                                    for e in np.eye(3)])
            np.testing.assert_allclose(J, J_fd, atol=1e-8)
            Jdot_fd = (model.jacobian(leg, q + h * qd) - model.jacobian(leg, q - h * qd)) / (2 * h)
            np.testing.assert_allclose(model.jdot_qdot(leg, q, qd), Jdot_fd @ qd, atol=1e-7)


def test_dynamics_cross_checked_by_energy_and_rnea(model, rng):
    """M from the composite-body sum against RNEA columns; C q' from dM/dt (q'^T M' q' = 2 q'^T (C q'))."""
    g0 = model.gravity.copy()
    h = 1e-6
    for leg in range(4):
        for _ in range(10):
            q = random_q(model, leg, rng)
            qd = rng.normal(size=3)
            M = model.mass_matrix(leg, q)
            g = model.gravity_torque(leg, q)
            cols = np.column_stack([model.inverse_dynamics(leg, q, np.zeros(3), e) - g for e in np.eye(3)])
            np.testing.assert_allclose(M, cols, atol=1e-12)
            assert np.all(np.linalg.eigvalsh(M) > 0)
            Cqd = model.nonlinear_effects(leg, q, qd) - g
            Mdot = (model.mass_matrix(leg, q + h * qd) - model.mass_matrix(leg, q - h * qd)) / (2 * h)
            # power balance of the Coriolis term: q'^T C q' = 1/2 q'^T M' q'
            assert qd @ Cqd == pytest.approx(0.5 * qd @ Mdot @ qd, rel=1e-6, abs=1e-9)
    np.testing.assert_array_equal(model.gravity, g0)


def test_ik_fk_identity_over_workspace(model, rng):
    for leg in range(4):
        for _ in range(300):
            q = random_q(model, leg, rng, margin=1e-3)
            foot = model.foot_position(leg, q)
            ok, qs = model.inverse_kinematics_status(leg, foot)[1:3]
            if not ok:
                continue  # a pose can also be reached by the other (knee) branch only
            np.testing.assert_allclose(model.foot_position(leg, qs), foot, atol=1e-12)
            lg = model.legs[leg]
            z_leg = -lg.thigh_length * math.cos(q[1]) - lg.calf_length * math.cos(q[1] + q[2])
            if z_leg < -1e-3:  # foot below the thigh joint (the branch IK picks): the same angles
                np.testing.assert_allclose(qs, q, atol=1e-9)


def test_ik_errors_are_clear(model):
    with pytest.raises(c.IkError, match="out of the leg's reach"):
        model.inverse_kinematics(0, [0.1881, -0.127, -0.6])  # farther than 0.426 m
    with pytest.raises(ValueError, match="out of the leg's reach"):
        model.inverse_kinematics(0, [0.1881, -0.05, -0.0])  # inside the hip offset circle
    with pytest.raises(ValueError, match=r"outside its limits \(FR_hip_joint"):
        model.inverse_kinematics(0, [0.1881, 0.2, -0.2])
    with pytest.raises(ValueError, match="not finite"):
        model.inverse_kinematics(0, [np.nan, 0, -0.3])


def test_damped_inverse_at_straight_knee(model):
    q = np.array([0.0, 0.0, -1e-9])  # calf nearly straight: J singular
    J = model.jacobian(0, q)
    Ji, sigma = c.damped_inverse(J, 0.02, 0.02)
    assert sigma < 1e-8
    assert np.all(np.isfinite(Ji))
    assert np.linalg.norm(Ji, 2) <= 1 / (2 * 0.02) + 1e-9
    q = np.array([0.1, 0.8, -1.6])
    J = model.jacobian(0, q)
    Ji, sigma = c.damped_inverse(J)
    assert sigma > 0.02
    np.testing.assert_allclose(Ji, np.linalg.inv(J), atol=1e-12)


def ref_damped_inverse(J, eps=0.02, lam=0.02):
    """J^-1, or the damped least-squares inverse when sigma_min < eps (documented in leg_model.hpp)."""
    U, S, Vt = np.linalg.svd(J)
    if S[-1] >= eps:
        return np.linalg.inv(J)
    lam2 = (1 - (S[-1] / eps) ** 2) * lam**2
    return Vt.T @ np.diag(S / (S**2 + lam2)) @ U.T


def test_impedance_equations(model, rng):
    s = c.ImpedanceSettings()
    for leg in range(4):
        for _ in range(20):
            q = random_q(model, leg, rng, margin=0.2)
            qd = rng.normal(size=3)
            x = model.foot_position(leg, q)
            x_d = x + rng.normal(scale=0.01, size=3)
            xd_d, xdd_d = rng.normal(scale=0.3, size=3), rng.normal(scale=2.0, size=3)
            out = c.impedance_control(model, leg, s, q, qd, x_d, xd_d, xdd_d)
            J, M = model.jacobian(leg, q), model.mass_matrix(leg, q)
            h = model.nonlinear_effects(leg, q, qd)
            Jdqd = model.jdot_qdot(leg, q, qd)
            J_inv = ref_damped_inverse(J)
            tau_ff = M @ J_inv @ (xdd_d - Jdqd) + h  # Eq. 48
            tau_fb = J.T @ (1000 * (x_d - x) + 44 * (xd_d - J @ qd))  # Eq. 49
            np.testing.assert_allclose(out.tau_ff, tau_ff, rtol=1e-9, atol=1e-9)
            np.testing.assert_allclose(out.tau_fb, tau_fb, rtol=1e-9, atol=1e-9)
            if not out.ok:
                continue
            cmd = out.command
            np.testing.assert_allclose(model.foot_position(leg, cmd.q_des), x_d, atol=1e-12)  # IK
            np.testing.assert_allclose(cmd.qd_des, J_inv @ xd_d, atol=1e-9)
            np.testing.assert_allclose(cmd.kp, np.diag(J.T @ (1000 * J)), rtol=1e-12)  # Eq. 50
            np.testing.assert_allclose(cmd.kd, np.diag(J.T @ (44 * J)), rtol=1e-12)


def test_eq50_reproduces_eq49_to_first_order(model, rng):
    """With the full J^T K J and J^T B J, Eq. 50 equals Eq. 49 up to O(|e|^2)."""
    leg, K, B = 1, 1000.0, 44.0
    q = np.array([0.05, 0.85, -1.7])
    qd = rng.normal(size=3)
    J = model.jacobian(leg, q)
    for eps in (1e-3, 1e-4):
        dq = rng.normal(size=3)
        dq *= eps / np.linalg.norm(dq)
        q_d = q + dq
        x_d = model.foot_position(leg, q_d)
        x = model.foot_position(leg, q)
        xd_d = J @ (qd + dq)
        tau49 = J.T @ (K * (x_d - x) + B * (xd_d - J @ qd))
        qd_d = np.linalg.solve(J, xd_d)
        tau50 = J.T @ (K * J) @ (q_d - q) + J.T @ (B * J) @ (qd_d - qd)
        err = np.linalg.norm(tau49 - tau50)
        assert err < 50 * K * eps**2 * 10, (eps, err)
        if eps == 1e-3:
            err_big = err
    assert err < err_big / 20  # second order: 10x smaller error -> ~100x smaller residual


def test_impedance_clamps_and_reports(model):
    s = c.ImpedanceSettings(K=1e6 * np.eye(3))
    q = np.array([0.0, 0.8, -1.6])
    x = model.foot_position(0, q)
    out = c.impedance_control(model, 0, s, q, np.zeros(3), x + [0.0, 0.0, 0.05], np.zeros(3), np.zeros(3))
    assert any(out.clamped)
    assert np.all(np.abs(out.tau_expected) <= np.array([23.7, 23.7, 35.55]) + 1e-12)


def test_impedance_task_torque_mode(model):
    s = c.ImpedanceSettings(mode=c.ImpedanceMode.TASK_TORQUE)
    q = np.array([0.0, 0.8, -1.6])
    x = model.foot_position(0, q)
    out = c.impedance_control(model, 0, s, q, np.zeros(3), x + 0.01, np.zeros(3), np.zeros(3))
    np.testing.assert_allclose(out.command.tau_ff, out.tau_ff + out.tau_fb)
    np.testing.assert_array_equal(out.command.kp, 0)
    np.testing.assert_array_equal(out.command.kd, 0)


def test_impedance_unreachable_target_gives_damping_command(model):
    q = np.array([0.0, 0.8, -1.6])
    out = c.impedance_control(model, 0, c.ImpedanceSettings(), q, np.zeros(3), [0.19, -0.13, -0.8],
                              np.zeros(3), np.zeros(3))
    assert not out.ok and "reach" in out.ik_status
    np.testing.assert_array_equal(out.command.kp, 0)
    np.testing.assert_array_equal(out.command.qd_des, 0)
    out = c.impedance_control(model, 0, c.ImpedanceSettings(), q, [np.nan, 0, 0], [0.19, -0.13, -0.3],
                              np.zeros(3), np.zeros(3))
    assert not out.ok and out.ik_status == "foot target is not finite"
    assert np.all(np.isfinite(out.command.tau_ff)) and np.all(out.command.kp == 0)


def test_bad_settings():
    with pytest.raises(ValueError, match="stiffness"):
        c.ImpedanceSettings(K=-np.eye(3))
    with pytest.raises(ValueError, match="damping"):
        c.ImpedanceSettings(B=np.array([[1.0, 2.0, 0], [0, 1, 0], [0, 0, 1]]))


# ---- bad model files ---------------------------------------------------------------------------
def test_missing_file():
    with pytest.raises(RuntimeError, match="'/nonexistent.urdf': cannot open"):
        c.QuadrupedModel("/nonexistent.urdf")


def test_not_a_urdf():
    with pytest.raises(RuntimeError, match="not a valid URDF"):
        c.QuadrupedModel.from_string("<robot name='x'><link name='a'/><joint></robot>")


@pytest.mark.parametrize("edit,match", [
    (lambda s: s.replace('name="RL_calf_joint"', 'name="RL_knee_joint"'), "joint 'RL_calf_joint' not found"),
    (lambda s: s.replace('<joint name="FL_thigh_joint" type="revolute">', '<joint name="FL_thigh_joint" type="continuous">'),
     "'FL_thigh_joint' must be revolute"),
    (lambda s: s.replace('<mass value="1.009"/>', '<mass value="0"/>', 1), "must have a positive mass"),
    (lambda s: s.replace('name="FR_foot_fixed" type="fixed"', 'name="FR_foot_fixed" type="continuous"'),
     "'FR_foot' must be fixed"),
])
def test_inconsistent_urdf_names_the_problem(urdf, edit, match):
    text = open(urdf).read()
    bad = edit(text)
    assert bad != text
    with pytest.raises(RuntimeError, match=match):
        c.QuadrupedModel.from_string(bad)
