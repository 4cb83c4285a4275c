"""Leg model from the URDF against Pinocchio, finite differences and itself; impedance law."""
import math
import re

import numpy as np
import pytest

from quadctl import _core as c


@pytest.fixture(scope="module")
def urdf(repo):
    return str(repo / "models" / "go1" / "go1.urdf")


@pytest.fixture(scope="module")
def model(urdf):
    return c.QuadrupedModel(urdf)


@pytest.fixture(scope="module")
def pin():
    """Pinocchio, for the cross-check only. tools/setup.sh --test installs it
    (tools/requirements-test.txt): missing, the cross-check fails rather than skips."""
    try:
        import pinocchio
    except ImportError as e:
        pytest.fail(f"pinocchio is not installed (run tools/setup.sh --test): {e}")
    return pinocchio


@pytest.fixture(scope="module")
def pinocchio_model(pin, urdf):
    pm = pin.buildModelFromUrdf(urdf)  # fixed base: the trunk is the universe frame
    return pm, pm.createData()


def random_q(model, leg, rng, margin=0.05):
    lim = model.legs[leg].limits
    return np.array([rng.uniform(j.lower + margin, j.upper - margin) for j in lim])


def pin_index(pm, name):
    return pm.joints[pm.getJointId(name)].idx_q


def pin_leg(pin, pm, pd, model, leg, q, qd):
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


RTOL, ATOL = 1e-9, 1e-12  # per element: |ours - ref| <= ATOL + RTOL |ref| (numpy's allclose rule)


def tolerance_ratio(a, b, rtol=RTOL, atol=ATOL):
    """max over the elements of |a - b| / (atol + rtol |b|): the comparison passes when <= 1."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return float(np.max(np.abs(a - b) / (atol + rtol * np.abs(b))))


def test_model_facts(model):
    assert model.total_mass == pytest.approx(13.100448, abs=1e-6)
    for leg in range(4):
        names = model.legs[leg].joint_names
        assert names == [f"{c.LEG_NAMES[leg]}_{j}_joint" for j in ("hip", "thigh", "calf")]
        assert [j.effort for j in model.legs[leg].limits] == [23.7, 23.7, 35.55]
        assert model.legs[leg].thigh_length == pytest.approx(0.213)
        assert model.legs[leg].hip_offset == pytest.approx(-0.08 if leg in (0, 2) else 0.08)


def test_against_pinocchio(pin, model, pinocchio_model, rng):
    pm, pd = pinocchio_model
    worst = {}
    for leg in range(4):
        for _ in range(50):
            q = random_q(model, leg, rng)
            qd = rng.normal(scale=5.0, size=3)
            ref = pin_leg(pin, pm, pd, model, leg, q, qd)
            ours = dict(M=model.mass_matrix(leg, q), nle=model.nonlinear_effects(leg, q, qd),
                        g=model.gravity_torque(leg, q), foot=model.foot_position(leg, q),
                        J=model.jacobian(leg, q), jdqd=model.jdot_qdot(leg, q, qd))
            for k in ours:
                worst[k] = max(worst.get(k, 0.0), tolerance_ratio(ours[k], ref[k]))
    print(f"worst |ours - Pinocchio| / ({ATOL:g} + {RTOL:g} |Pinocchio|) per element:", worst)
    for k, v in worst.items():
        assert v <= 1.0, (k, v)


def test_jacobian_and_jdot_against_finite_differences(model, rng):
    h = 1e-6
    for leg in range(4):
        for _ in range(20):
            q = random_q(model, leg, rng)
            qd = rng.normal(size=3)
            J = model.jacobian(leg, q)
            J_fd = np.column_stack([(model.foot_position(leg, q + h * e) - model.foot_position(leg, q - h * e))
                                    / (2 * h) for e in np.eye(3)])
            np.testing.assert_allclose(J, J_fd, atol=1e-8)
            Jdot_fd = (model.jacobian(leg, q + h * qd) - model.jacobian(leg, q - h * qd)) / (2 * h)
            np.testing.assert_allclose(model.jdot_qdot(leg, q, qd), Jdot_fd @ qd, atol=1e-7)


def test_dynamics_cross_checked_by_energy_and_rnea(model, rng):
    """M from the CRBA against RNEA columns; C q' from dM/dt (q'^T M' q' = 2 q'^T (C q'))."""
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
    """IK(FK(q)) over random angles within the limits. The IK takes the branch with the foot below
    the thigh joint (leg_model.hpp); the calf limits are all negative, so the knee branch always
    matches. A pose with the foot above the thigh joint is reached by the other hip branch only,
    whose hip angle can lie beyond the hip limits: that is the only failure allowed."""
    for leg in range(4):
        lg = model.legs[leg]
        n, failures = 300, 0
        for _ in range(n):
            q = random_q(model, leg, rng, margin=1e-3)
            foot = model.foot_position(leg, q)
            status, ok, qs, limit_joint = model.inverse_kinematics_status(leg, foot)
            z_leg = -lg.thigh_length * math.cos(q[1]) - lg.calf_length * math.cos(q[1] + q[2])
            if not ok:
                failures += 1
                assert "outside its limits" in status and limit_joint == 0, (q, status, limit_joint)
                assert z_leg > 0.0, (q, z_leg)  # foot above the thigh joint: the other hip branch
                continue
            np.testing.assert_allclose(model.foot_position(leg, qs), foot, atol=1e-12)
            if z_leg < -1e-3:  # foot below the thigh joint (the branch IK picks): the same angles
                np.testing.assert_allclose(qs, q, atol=1e-9)
        print(f"{c.LEG_NAMES[leg]}: IK(FK(q)) solved {n - failures}/{n}")
        assert (n - failures) / n >= 0.8  # measured 0.89 (the rest: foot above the thigh joint)


def test_ik_errors_are_clear(model):
    with pytest.raises(c.IkError, match="out of the leg's reach"):
        model.inverse_kinematics(0, [0.1881, -0.127, -0.6])  # farther than 0.426 m
    with pytest.raises(ValueError, match="out of the leg's reach"):
        model.inverse_kinematics(0, [0.1881, -0.05, -0.0])  # inside the hip offset circle
    with pytest.raises(ValueError, match=r"outside its limits \(FR_hip_joint"):
        model.inverse_kinematics(0, [0.1881, 0.2, -0.2])
    with pytest.raises(ValueError, match="not finite"):
        model.inverse_kinematics(0, [np.nan, 0, -0.3])


Q, NAN, INF = [0.0, 0.8, -1.6], float("nan"), float("inf")


@pytest.mark.parametrize("method,args,match", [
    ("foot_position", ([NAN, 0.8, -1.6],), "foot_position: q must be finite"),
    ("jacobian", ([0.0, INF, -1.6],), "jacobian: q must be finite"),
    ("jdot_qdot", ([0.0, 0.8, NAN], [0, 0, 0]), "jdot_qdot: q must be finite"),
    ("jdot_qdot", (Q, [0, NAN, 0]), "jdot_qdot: qd must be finite"),
    ("mass_matrix", ([NAN, 0.8, -1.6],), "mass_matrix: q must be finite"),
    ("nonlinear_effects", ([NAN, 0.8, -1.6], [0, 0, 0]), "nonlinear_effects: q must be finite"),
    ("nonlinear_effects", (Q, [0, 0, -INF]), "nonlinear_effects: qd must be finite"),
    ("gravity_torque", ([0.0, NAN, -1.6],), "gravity_torque: q must be finite"),
    ("inverse_dynamics", ([NAN, 0.8, -1.6], [0, 0, 0], [0, 0, 0]), "inverse_dynamics: q must be finite"),
    ("inverse_dynamics", (Q, [NAN, 0, 0], [0, 0, 0]), "inverse_dynamics: qd must be finite"),
    ("inverse_dynamics", (Q, [0, 0, 0], [0, INF, 0]), "inverse_dynamics: qdd must be finite"),
    ("nominal_foot_position", (NAN,), "base_height must be finite and > 0"),
    ("nominal_foot_position", (-0.27,), "base_height must be finite and > 0"),
])
def test_leg_model_non_finite_input_raises(model, method, args, match):
    with pytest.raises(ValueError, match=match):
        getattr(model, method)(0, *args)


@pytest.mark.parametrize("leg", [-1, 4])
def test_leg_index_out_of_range_raises(model, leg):
    with pytest.raises(ValueError, match=r"leg must be 0..3 \(FR, FL, RR, RL\), got " + str(leg)):
        model.foot_position(leg, Q)
    with pytest.raises(ValueError, match="leg must be 0..3"):
        c.impedance_control(model, leg, c.ImpedanceSettings(), Q, np.zeros(3), np.zeros(3), np.zeros(3),
                            np.zeros(3))


@pytest.mark.parametrize("g", [[0, 0, NAN], [INF, 0, -9.81]])
def test_gravity_setter_rejects_non_finite(urdf, g):
    m = c.QuadrupedModel(urdf)
    with pytest.raises(ValueError, match="gravity must be finite"):
        m.gravity = g
    np.testing.assert_array_equal(m.gravity, [0, 0, -9.81])  # unchanged
    m.gravity = [0.0, 0.0, -9.0]  # a finite one is taken
    np.testing.assert_array_equal(m.gravity, [0, 0, -9.0])
    m.gravity[2] = NAN  # the getter returns a copy: no way around the check
    np.testing.assert_array_equal(m.gravity, [0, 0, -9.0])


def test_damped_inverse_at_straight_knee(model):
    q = np.array([0.0, 0.0, -1e-9])  # calf nearly straight: J singular
    J = model.jacobian(0, q)
    Ji, sigma = c.damped_inverse(J, 0.02, 0.02)
    assert sigma < 1e-8
    assert np.all(np.isfinite(Ji))
    assert np.linalg.norm(Ji, 2) <= 1 / (2 * 0.02) + 1e-9  # at sigma_min = 0 (lambda = lambda_max)
    q = np.array([0.1, 0.8, -1.6])
    J = model.jacobian(0, q)
    Ji, sigma = c.damped_inverse(J)
    assert sigma > 0.02
    np.testing.assert_allclose(Ji, np.linalg.inv(J), atol=1e-12)


@pytest.mark.parametrize("J,eps,lam,match", [
    (np.full((3, 3), np.nan), 0.02, 0.02, "J must be finite"),
    (np.diag([1.0, np.inf, 1.0]), 0.02, 0.02, "J must be finite"),
    (np.eye(3), 0.0, 0.02, "epsilon and lambda_max"),
    (np.eye(3), -0.02, 0.02, "epsilon and lambda_max"),
    (np.eye(3), np.nan, 0.02, "epsilon and lambda_max"),
    (np.eye(3), 0.02, 0.0, "epsilon and lambda_max"),
    (np.eye(3), 0.02, np.inf, "epsilon and lambda_max"),
], ids=["J_nan", "J_inf", "eps_0", "eps_neg", "eps_nan", "lam_0", "lam_inf"])
def test_damped_inverse_bad_input_raises(J, eps, lam, match):
    with pytest.raises(ValueError, match=match):
        c.damped_inverse(J, eps, lam)


def damped_inverse_bound(eps, lam):
    """sup |J^+|_2 of the damped inverse documented in leg_model.hpp (docs/paper-notes.md item 22):
    with s = sigma_min < eps and a = 1 - lam^2/eps^2, the largest damped value is
    s / (lam^2 + a s^2); its maximum over [0, eps] is 1/eps at s = eps when lam >= eps/sqrt(2), else
    1/(2 lam sqrt(a)) at s = lam/sqrt(a); the other singular values give no more."""
    if lam >= eps / math.sqrt(2.0):
        return 1.0 / eps
    return 1.0 / (2.0 * lam * math.sqrt(1.0 - lam**2 / eps**2))


@pytest.mark.parametrize("eps,lam", [(0.02, 0.02), (0.02, 0.03), (0.02, 0.005), (0.03, 0.01)])
def test_damped_inverse_bound_over_a_knee_sweep(model, eps, lam):
    """Knee toward straight (beyond the calf limit: the algebra, not the robot): sigma_min from 0.09
    to 1e-7. |J^+| never exceeds the bound and reaches it; J^+ is continuous across sigma = eps."""
    leg, thigh = 0, 0.8
    knees = -np.geomspace(1.0, 1e-6, 3001)
    sigmas, norms = [], []
    for k in knees:
        Ji, sigma = c.damped_inverse(model.jacobian(leg, [0.0, thigh, k]), eps, lam)
        sigmas.append(sigma)
        norms.append(np.linalg.norm(Ji, 2))
    bound = damped_inverse_bound(eps, lam)
    print(f"eps {eps}, lambda_max {lam}: max |J^+| {max(norms):.3f}, bound {bound:.3f}, "
          f"1/(2 lambda_max) {1 / (2 * lam):.3f}")
    assert min(sigmas) < 1e-6 and max(sigmas) > 2 * eps
    assert max(norms) <= bound * (1 + 1e-9)
    assert max(norms) >= 0.99 * bound
    # continuity at sigma_min = eps (where the damping starts): find that knee angle by bisection
    lo, hi = -1.0, -1e-6  # sigma_min(lo) > eps > sigma_min(hi)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if c.damped_inverse(model.jacobian(leg, [0.0, thigh, mid]), eps, lam)[1] > eps:
            lo = mid
        else:
            hi = mid
    slopes = []
    for d in (1e-4, 1e-5, 1e-6):
        above = c.damped_inverse(model.jacobian(leg, [0.0, thigh, lo - d]), eps, lam)
        below = c.damped_inverse(model.jacobian(leg, [0.0, thigh, hi + d]), eps, lam)
        assert above[1] >= eps > below[1]
        slopes.append(np.linalg.norm(above[0] - below[0], 2) / (2 * d + hi - lo))
    print("|J+(above) - J+(below)| / dq across sigma = eps:", slopes)
    assert max(slopes) < 2 * min(slopes)  # a jump would grow like 1/dq


def test_sigma_min_in_the_walking_envelope_and_within_the_joint_limits(model, repo):
    """paper-notes item 22: sigma_min >= 0.08 m/rad where the feet walk (the step envelope the
    controller checks, the longest step in 8 directions, +-4 cm in z for the impedance's sag), but
    not over all joint limits, where the damped inverse is needed."""
    cfg = c.load_config(str(repo / "models" / "go1" / "quadctl.yaml"))
    curve = c.StepCurve(cfg.gait.curve_support_share)

    def smin(leg, q):
        return np.linalg.svd(model.jacobian(leg, q), compute_uv=False)[-1]

    walking = np.inf
    for leg in range(4):
        p3 = model.nominal_foot_position(leg, cfg.gait.base_height)
        for k in range(8):
            curve.set_shape(p3, cfg.gait.step_limits.max_length, cfg.gait.step_height, k * math.pi / 4)
            for u in np.linspace(0.0, 1.0, 41):
                for dz in (-0.04, 0.0, 0.04):
                    walking = min(walking, smin(leg, model.inverse_kinematics(leg, curve.position_at(u) + [0, 0, dz])))
    lim = model.legs[0].limits
    grid = [np.linspace(j.lower, j.upper, 25) for j in lim]
    limits = min(smin(0, [a, b, k]) for a in grid[0] for b in grid[1] for k in grid[2])
    print(f"sigma_min: walking envelope {walking:.4f}, within the joint limits (25^3 grid) {limits:.5f}")
    assert walking >= 0.08
    assert limits < 0.02  # the damping acts somewhere inside the limits (knee folded, foot near the hip axis)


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
            np.testing.assert_allclose(out.K_theta, J.T @ (1000 * J), rtol=1e-12, atol=1e-12)  # Eq. 50
            np.testing.assert_allclose(out.B_theta, J.T @ (44 * J), rtol=1e-12, atol=1e-12)
            if not out.ok:
                continue
            cmd = out.command
            np.testing.assert_allclose(model.foot_position(leg, cmd.q_des), x_d, atol=1e-12)  # IK
            np.testing.assert_allclose(cmd.qd_des, J_inv @ xd_d, atol=1e-9)
            np.testing.assert_array_equal(cmd.kp, np.diag(out.K_theta))  # Eq. 50, the paper's diagonal
            np.testing.assert_array_equal(cmd.kd, np.diag(out.B_theta))


EFFORT = np.array([23.7, 23.7, 35.55])  # docs/go1-protocol.md §11


def motor_law(cmd, q, qd):
    """What a Go1 motor produces at (q, q') from the command: tau_ff + Kp (q_d - q) + Kd (q'_d - q')."""
    return cmd.tau_ff + cmd.kp * (cmd.q_des - q) + cmd.kd * (cmd.qd_des - qd)


def feedback_residuals(model, settings, leg, q, qd, rng, scales=(1e-2, 1e-3, 1e-4)):
    """For foot errors e of shrinking size (position e u, velocity e w), the library's output and
    |K_theta (q_d - q) + B_theta (q'_d - q') - tau_fb| / |tau_fb| and
    |motor law - (tau_ff + tau_fb)| / |tau_fb| (Eq. 48 + 49 at the current state)."""
    u, w = rng.normal(size=3), rng.normal(size=3)
    u, w = u / np.linalg.norm(u), w / np.linalg.norm(w)
    x, xdot = model.foot_position(leg, q), model.jacobian(leg, q) @ qd
    rows = []
    for e in scales:
        out = c.impedance_control(model, leg, settings, q, qd, x + e * u, xdot + e * w, np.zeros(3))
        assert out.ok and not any(out.clamped)
        cmd = out.command
        full50 = out.K_theta @ (cmd.q_des - q) + out.B_theta @ (cmd.qd_des - qd)
        fb = np.linalg.norm(out.tau_fb)
        rows.append((e, out, np.linalg.norm(full50 - out.tau_fb) / fb,
                     np.linalg.norm(motor_law(cmd, q, qd) - (out.tau_ff + out.tau_fb)) / fb))
    return rows


@pytest.mark.parametrize("leg,q", [(1, [0.05, 0.85, -1.7]), (0, [0.0, 0.9, -1.8]), (3, [-0.1, 0.6, -1.2])])
def test_eq50_full_matrices_reproduce_eq49_to_first_order(model, rng, leg, q):
    """K_theta (q_d - q) + B_theta (q'_d - q') from the library equals its tau_fb (Eq. 49) up to
    O(e^2): relative to |tau_fb| ~ e the residual shrinks like e."""
    q = np.array(q)
    rows = feedback_residuals(model, c.ImpedanceSettings(), leg, q, rng.normal(size=3), rng)
    ratios = [r[2] for r in rows]
    print("relative residual of the full Eq. 50 at e = 1e-2, 1e-3, 1e-4:", ratios)
    assert ratios[0] < 0.1
    for a, b in zip(ratios, ratios[1:]):
        assert 0.05 < b / a < 0.2  # ~0.1: first order in e


def test_joint_coupling_feed_forward_reproduces_eq48_plus_eq49(model, rng):
    """Ours (impedance.joint_coupling_feed_forward): the motor law at the current state equals
    tau_ff (Eq. 48) + tau_fb (Eq. 49) to first order. The paper's diagonal gains (option off) miss
    the thigh-calf coupling: a relative error of order one that does not shrink with e."""
    leg, q = 0, np.array([0.0, 0.8, -1.6])
    qd = rng.normal(size=3)
    on = c.ImpedanceSettings(joint_coupling_feed_forward=True)
    off = c.ImpedanceSettings()
    seed = rng.integers(1 << 31)
    rows_on = feedback_residuals(model, on, leg, q, qd, np.random.default_rng(seed))
    rows_off = feedback_residuals(model, off, leg, q, qd, np.random.default_rng(seed))
    K = rows_on[0][1].K_theta
    coupling = K[1, 2] / math.sqrt(K[1, 1] * K[2, 2])
    for (e, out, _, rel_on), (_, out_off, _, rel_off) in zip(rows_on, rows_off):
        cmd = out.command
        # exactly the full Eq. 50 at this state, through the single motor gains
        np.testing.assert_allclose(motor_law(cmd, q, qd),
                                   out.tau_ff + out.K_theta @ (cmd.q_des - q) + out.B_theta @ (cmd.qd_des - qd),
                                   rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(out.tau_expected, motor_law(cmd, q, qd), rtol=1e-12, atol=1e-12)
        # only tau_ff changes; kp, kd, q_d, q'_d stay the paper's
        for f in ("kp", "kd", "q_des", "qd_des"):
            np.testing.assert_array_equal(getattr(cmd, f), getattr(out_off.command, f))
        print(f"e = {e:g}: |motor law - (tau_ff + tau_fb)| / |tau_fb| = {rel_on:.2e} with the coupling "
              f"option, {rel_off:.3f} with the paper's diagonal gains (thigh-calf coupling {coupling:.2f})")
    assert coupling > 0.5  # strongly coupled pose
    on_ratios = [r[3] for r in rows_on]
    assert on_ratios[0] < 0.1 and all(0.05 < b / a < 0.2 for a, b in zip(on_ratios, on_ratios[1:]))
    assert all(r[3] > 0.1 for r in rows_off)  # the paper's approximation: not small, not vanishing
    # over many error directions at e = 1 mm (the figure in docs/paper-notes.md item 21)
    rel = [feedback_residuals(model, off, leg, q, np.zeros(3), rng, scales=(1e-3,))[0][3] for _ in range(200)]
    print(f"diagonal approximation, 200 directions, e = 1 mm: median {np.median(rel):.2f}, max {np.max(rel):.2f}")
    assert np.median(rel) > 0.3


def test_impedance_clamps_and_reports(model):
    # joint_pd, K = 1e6 N/m, a 5 cm error straight up: the motor law saturates thigh and calf. The
    # hip angle does not change (the foot stays below the thigh joint at hip angle 0).
    s = c.ImpedanceSettings(K=1e6 * np.eye(3))
    q = np.array([0.0, 0.8, -1.6])
    x = model.foot_position(0, q)
    out = c.impedance_control(model, 0, s, q, np.zeros(3), x + [0.0, 0.0, 0.05], np.zeros(3), np.zeros(3))
    cmd = out.command
    assert out.ok
    law = motor_law(cmd, q, np.zeros(3))
    assert isinstance(out.clamped, np.ndarray) and out.clamped.dtype == bool and out.clamped.shape == (3,)
    assert list(out.clamped) == [False, True, True], (out.clamped, law)
    assert list(out.clamped) == list(np.abs(law) > EFFORT)
    assert np.all(np.abs(cmd.tau_ff) <= EFFORT)
    np.testing.assert_array_equal(cmd.tau_ff, out.tau_ff)  # Eq. 48 itself is within the limits
    np.testing.assert_allclose(out.tau_expected, np.clip(law, -EFFORT, EFFORT), rtol=1e-12)
    assert np.all(np.abs(out.tau_expected) <= EFFORT)


def test_impedance_task_torque_mode(model):
    s = c.ImpedanceSettings(mode=c.ImpedanceMode.TASK_TORQUE)
    q = np.array([0.0, 0.8, -1.6])
    x = model.foot_position(0, q)
    out = c.impedance_control(model, 0, s, q, np.zeros(3), x + 0.01, np.zeros(3), np.zeros(3))
    np.testing.assert_allclose(out.command.tau_ff, out.tau_ff + out.tau_fb)
    np.testing.assert_array_equal(out.command.kp, 0)
    np.testing.assert_array_equal(out.command.kd, 0)
    assert not any(out.clamped)
    # the coupling option is for joint_pd only: pure torque already is Eq. 48 + 49
    on = c.ImpedanceSettings(mode=c.ImpedanceMode.TASK_TORQUE, joint_coupling_feed_forward=True)
    out_on = c.impedance_control(model, 0, on, q, np.zeros(3), x + 0.01, np.zeros(3), np.zeros(3))
    np.testing.assert_array_equal(out_on.command.tau_ff, out.command.tau_ff)


def test_impedance_task_torque_clamps_a_large_acceleration(model):
    # x''_d = 1500 m/s^2 up: Eq. 48 needs ~31 / 44 / 30 N m; hip and thigh exceed 23.7, the calf
    # stays within its 35.55.
    s = c.ImpedanceSettings(mode=c.ImpedanceMode.TASK_TORQUE)
    q = np.array([0.0, 0.8, -1.6])
    x = model.foot_position(0, q)
    out = c.impedance_control(model, 0, s, q, np.zeros(3), x, np.zeros(3), [0.0, 0.0, 1500.0])
    want = out.tau_ff + out.tau_fb
    print("task_torque wants", want)
    assert list(out.clamped) == [True, True, False]
    assert list(out.clamped) == list(np.abs(want) > EFFORT)
    np.testing.assert_allclose(out.command.tau_ff, np.clip(want, -EFFORT, EFFORT), rtol=1e-12)
    assert np.all(np.abs(out.command.tau_ff) <= EFFORT)
    np.testing.assert_array_equal(out.tau_expected, out.command.tau_ff)  # kp = kd = 0


@pytest.mark.parametrize("mode", [c.ImpedanceMode.JOINT_PD, c.ImpedanceMode.TASK_TORQUE])
def test_foot_force_feed_forward_adds_jacobian_transpose_force(model, rng, mode):
    """Ours (stance force): a foot force f adds exactly J^T f to the torque sent; nothing else changes."""
    s = c.ImpedanceSettings(mode=mode)
    for _ in range(20):
        leg = int(rng.integers(4))
        q = np.array([0.05, 0.8, -1.6]) + rng.uniform(-0.1, 0.1, 3)
        qd = rng.uniform(-1, 1, 3)
        x_d = model.foot_position(leg, q) + rng.uniform(-0.005, 0.005, 3)
        f = rng.uniform(-40, 40, 3)
        args = (model, leg, s, q, qd, x_d, rng.uniform(-0.1, 0.1, 3), rng.uniform(-1, 1, 3))
        off, on = c.impedance_control(*args), c.impedance_control(*args, foot_force=f)
        J = model.jacobian(leg, q)
        np.testing.assert_allclose(on.tau_stance, J.T @ f, rtol=1e-12, atol=1e-12)
        np.testing.assert_array_equal(off.tau_stance, 0)
        assert not any(on.clamped) and not any(off.clamped)
        np.testing.assert_allclose(on.command.tau_ff - off.command.tau_ff, J.T @ f, rtol=1e-9, atol=1e-9)
        np.testing.assert_array_equal(on.tau_ff, off.tau_ff)  # Eq. 48 itself is reported unchanged
        for field in ("q_des", "qd_des", "kp", "kd"):
            np.testing.assert_array_equal(getattr(on.command, field), getattr(off.command, field))
    # still clamped at the effort limits
    q = np.array([0.0, 0.8, -1.6])
    x = model.foot_position(0, q)
    big = c.impedance_control(model, 0, s, q, np.zeros(3), x, np.zeros(3), np.zeros(3), foot_force=[0, 0, -2000])
    assert np.all(np.abs(big.command.tau_ff) <= EFFORT) and any(big.clamped)
    # non-finite force: the all-zero command of non-finite input
    bad = c.impedance_control(model, 0, s, q, np.zeros(3), x, np.zeros(3), np.zeros(3), foot_force=[0, np.nan, 0])
    assert not bad.ok
    np.testing.assert_array_equal(bad.command.tau_ff, 0)


def test_stance_foot_forces_share_the_weight_along_gravity(model):
    """Ours: f_i = w_i c_i / sum w * m * g: the support feet carry m g, the swing and unloaded none."""
    m = model.total_mass
    g = np.array([0.3, -0.2, -9.8])  # gravity in a tilted trunk frame
    f = c.stance_foot_forces([1, 1, 1, 1], [1, 1, 1, 1], m, g)
    assert isinstance(f, np.ndarray) and f.shape == (4, 3)  # rows FR, FL, RR, RL
    np.testing.assert_allclose(f, np.tile(m * g / 4, (4, 1)), rtol=1e-14)
    f = c.stance_foot_forces([1, 0, 0, 1], [1, 1, 1, 1], m, g)  # trot pair FR + RL
    np.testing.assert_allclose(f.sum(axis=0), m * g, rtol=1e-14)
    np.testing.assert_array_equal(f[1], 0)
    np.testing.assert_array_equal(f[2], 0)
    f = c.stance_foot_forces([1, 0.5, 0.25, 1], [1, 1, 1, 1], m, g)  # during the ramps
    np.testing.assert_allclose(f.sum(axis=0), m * g, rtol=1e-14)
    np.testing.assert_allclose(f[2], 0.25 / 2.75 * m * g, rtol=1e-14)
    # a foot without measured contact gets nothing, and the others do not take its share
    f = c.stance_foot_forces([1, 1, 1, 1], [1, 0, 1, 1], m, g)
    np.testing.assert_array_equal(f[1], 0)
    np.testing.assert_allclose(f[0], m * g / 4, rtol=1e-14)
    np.testing.assert_array_equal(c.stance_foot_forces([1, 1, 1, 1], [0] * 4, m, g), 0)  # suspended
    np.testing.assert_array_equal(c.stance_foot_forces([0] * 4, [1] * 4, m, g), 0)
    for fi in c.stance_foot_forces([1, 1, 0.3, 1], [1, 0.7, 1, 1], m, g):  # along gravity
        np.testing.assert_allclose(np.cross(fi, g), 0, atol=1e-12)
        assert fi @ g >= 0


@pytest.mark.parametrize("w,contact,mass,g,match", [
    ([1, 1, INF, 1], [1] * 4, 13.1, [0, 0, -9.81], "support_weight must be finite"),
    ([1, NAN, 1, 1], [1] * 4, 13.1, [0, 0, -9.81], "support_weight must be finite"),
    ([1] * 4, [1, 1, 1, NAN], 13.1, [0, 0, -9.81], "contact_weight must be finite"),
    ([1] * 4, [1] * 4, NAN, [0, 0, -9.81], "mass must be finite and > 0"),
    ([1] * 4, [1] * 4, INF, [0, 0, -9.81], "mass must be finite and > 0"),
    ([1] * 4, [1] * 4, -1.0, [0, 0, -9.81], "mass must be finite and > 0"),
    ([1] * 4, [1] * 4, 13.1, [0, NAN, -9.81], "gravity must be finite"),
], ids=["w_inf", "w_nan", "contact_nan", "mass_nan", "mass_inf", "mass_neg", "gravity_nan"])
def test_stance_foot_forces_bad_input_raises(w, contact, mass, g, match):
    with pytest.raises(ValueError, match="stance_foot_forces: " + match):
        c.stance_foot_forces(w, contact, mass, g)


def test_impedance_unreachable_target_gives_damping_command(model):
    q = np.array([0.0, 0.8, -1.6])
    out = c.impedance_control(model, 0, c.ImpedanceSettings(), q, np.zeros(3), [0.19, -0.13, -0.8],
                              np.zeros(3), np.zeros(3))
    assert not out.ok and "reach" in out.ik_status
    cmd = out.command
    np.testing.assert_array_equal(cmd.kp, 0)
    np.testing.assert_array_equal(cmd.qd_des, 0)
    np.testing.assert_array_equal(cmd.q_des, q)
    np.testing.assert_allclose(cmd.tau_ff, model.gravity_torque(0, q), rtol=1e-12)
    J = model.jacobian(0, q)
    np.testing.assert_allclose(cmd.kd, np.diag(J.T @ (44 * J)), rtol=1e-12)
    # non-finite input: nothing is computed from it; an all-zero command (impedance.hpp)
    for args in (([np.nan, 0, 0], [0.19, -0.13, -0.3]), (np.zeros(3), [0.19, np.inf, -0.3])):
        out = c.impedance_control(model, 0, c.ImpedanceSettings(), q, *args, np.zeros(3), np.zeros(3))
        assert not out.ok and out.ik_status == "foot target is not finite"
        for f in ("tau_ff", "q_des", "qd_des", "kp", "kd"):
            np.testing.assert_array_equal(getattr(out.command, f), 0)


def test_bad_settings():
    with pytest.raises(ValueError, match="ImpedanceMode: unknown value 2"):
        c.ImpedanceSettings(mode=c.ImpedanceMode(2))
    assert c.ImpedanceMode(1) == c.ImpedanceMode.TASK_TORQUE
    with pytest.raises(ValueError, match="damped inverse: epsilon and lambda_max"):
        c.ImpedanceSettings(epsilon=float("nan"))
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
    (lambda s: s.replace('<joint name="FL_thigh_joint" type="revolute">',
                         '<joint name="FL_thigh_joint" type="continuous">'),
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


FR_HIP_INERTIAL = re.compile(r'(<link name="FR_hip">\s*)<inertial>.*?</inertial>', re.S)
THIGH_IXX = 'ixx="0.004598796461"'  # first: FR_thigh
CALF_INERTIA = ('<inertia ixx="0.001484483955" iyy="0.001497635448" izz="3.606826942e-05" '
                'ixy="-6.188266348e-07" ixz="-1.77209168e-05" iyz="-3.566262379e-06"/>')  # first: FR_calf


@pytest.mark.parametrize("edit,link,match", [
    (lambda s: s.replace(THIGH_IXX, 'ixx="-0.004598796461"', 1), "FR_thigh", "non-physical inertia"),
    # urdfdom drops a tensor it cannot parse (a message on stderr only): the link would have none
    (lambda s: s.replace(THIGH_IXX, 'ixx="0.0045x"', 1), "FR_thigh", "positive definite inertia"),
    (lambda s: s.replace(CALF_INERTIA, '<inertia ixx="0.001" iyy="0.001" izz="0.0025" ixy="0" ixz="0" iyz="0"/>', 1),
     "FR_calf", "non-physical inertia"),  # positive moments, but Ixx + Iyy < Izz
    (lambda s: s.replace(CALF_INERTIA, '<inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/>', 1),
     "FR_calf", "positive definite inertia"),  # a point mass cannot be a moving link
    (lambda s: FR_HIP_INERTIAL.sub(r"\1", s, count=1), "FR_hip", "needs an <inertial>"),
    (lambda s: s.replace('<mass value="0.68"/>', '<mass value="-0.68"/>', 1), "FR_hip", "invalid mass"),
    # the checks hold for a fixed (lumped) link and the trunk too
    (lambda s: s.replace('<link name="FR_foot">', '<link name="FR_foot"><inertial><mass value="0.06"/>'
                         '<inertia ixx="-1e-5" iyy="1e-5" izz="1e-5" ixy="0" ixz="0" iyz="0"/></inertial>', 1),
     "FR_foot", "non-physical inertia"),
    (lambda s: s.replace('izz="0.07742208169"', 'izz="0.09"', 1), "trunk", "non-physical inertia"),
], ids=["negative_ixx", "unparsable_ixx", "triangle", "zero_tensor", "no_inertial", "negative_mass",
        "fixed_child", "trunk"])
def test_non_physical_inertia_names_the_link_and_file(urdf, tmp_path, edit, link, match):
    text = open(urdf).read()
    good = tmp_path / "go1.urdf"
    good.write_text(text)
    c.QuadrupedModel(str(good))  # the file itself loads from a tmp path
    bad = edit(text)
    assert bad != text
    path = tmp_path / "bad.urdf"
    path.write_text(bad)
    with pytest.raises(RuntimeError, match=rf"robot model '{re.escape(str(path))}': link '{link}' .*{match}"):
        c.QuadrupedModel(str(path))


def test_a_fixed_point_mass_is_physical(urdf):
    """A massive fixed child without rotational inertia (a point mass) is allowed: it is lumped."""
    text = open(urdf).read()
    point = text.replace('<link name="FR_foot">', '<link name="FR_foot"><inertial><mass value="0.1"/>'
                         '<inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial>', 1)
    m, m0 = c.QuadrupedModel.from_string(point), c.QuadrupedModel.from_string(text)
    assert m.total_mass == pytest.approx(m0.total_mass + 0.1, abs=1e-12)
    assert m.legs[0].links[2].mass == pytest.approx(m0.legs[0].links[2].mass + 0.1, abs=1e-12)
