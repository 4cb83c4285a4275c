"""Step curve: Eq. 19 points, the u_i, Eq. 20 time map, and the foot reference by the chain rule."""
import math

import numpy as np
import pytest

from quadctl import _core as c


def ref_eq19(p3, d, h, theta):
    dx, dy = d * 0.7 * math.cos(theta), d * 0.7 * math.sin(theta)
    x, y, z = p3
    return np.array([
        [x, y, z + h],
        [x + dx * 4 / 5, y + dy * 4 / 5, z + h * 3 / 5],
        [x + dx, y + dy, z + h / 5],
        [x, y, z],
        [x - dx, y - dy, z + h / 5],
        [x - dx * 4 / 5, y - dy * 4 / 5, z + h * 3 / 5],
        [x, y, z + h],
    ])


def ref_eq20(s, bu, bt):
    """Eq. 20 typed in from the paper, t/T_p = s."""
    if s < (1 - bt) / 2:
        return s * ((bu - 1) / (bt - 1))
    if s <= (bt + 1) / 2:
        return bu * (2 * s - 1) / (2 * bt) + 0.5
    return bu / 2 - (bu - 1) * (bt - 2 * s + 1) / (2 * (bt - 1)) + 0.5


def test_eq19_points(rng):
    for _ in range(20):
        p3 = rng.normal(size=3) * 0.2
        d, h, th = rng.uniform(0, 0.2), rng.uniform(0, 0.15), rng.uniform(-np.pi, np.pi)
        np.testing.assert_allclose(c.step_fit_points(p3, d, h, th), ref_eq19(p3, d, h, th), atol=1e-15)


def test_fit_parameters_span_beta_u():
    u = c.step_fit_parameters(0.6)
    assert isinstance(u, np.ndarray) and u.shape == (7,)
    np.testing.assert_array_equal(c.StepCurve(0.6).fit_parameters, u)
    np.testing.assert_allclose(u, [0, 0.1, 0.2, 0.5, 0.8, 0.9, 1.0], atol=1e-15)
    for bu in (0.3, 0.5, 0.75):
        u = c.step_fit_parameters(bu)
        assert u[4] - u[2] == pytest.approx(bu)  # support P2 -> P4 spans beta_u
        assert u[3] == 0.5 and u[0] == 0 and u[6] == 1


def test_curve_passes_through_points_and_closes(rng):
    sc = c.StepCurve(0.6)
    for _ in range(10):
        p3 = np.array([0.0, -0.085, -0.3]) + rng.normal(size=3) * 0.02
        d, h, th = rng.uniform(0, 0.18), rng.uniform(0.02, 0.12), rng.uniform(-np.pi, np.pi)
        sc.set_shape(p3, d, h, th)
        P = ref_eq19(p3, d, h, th)
        for ui, Pi in zip(sc.fit_parameters, P):
            np.testing.assert_allclose(sc.position_at(ui), Pi, atol=1e-12)
        np.testing.assert_allclose(sc.position_at(0.0), sc.position_at(1.0), atol=1e-13)
        # Points and u_i are mirror-symmetric about u = 1/2 (horizontal part odd, height even), so
        # at the closure the horizontal velocity and the vertical acceleration are continuous,
        # but the vertical velocity and the horizontal acceleration change sign: the printed
        # curve has a kink at the top of the swing (reported by the Bezier checker).
        v0, v1 = sc.derivative_at(0.0), sc.derivative_at(1.0)
        a0, a1 = sc.second_derivative_at(0.0), sc.second_derivative_at(1.0)
        np.testing.assert_allclose(v0[:2], v1[:2], atol=1e-9)
        np.testing.assert_allclose(v0[2], -v1[2], atol=1e-9)
        assert abs(v0[2]) > 0.1 * h  # a real jump, not rounding
        np.testing.assert_allclose(a0[2], a1[2], atol=1e-7)
        np.testing.assert_allclose(a0[:2], -a1[:2], atol=1e-7)


@pytest.mark.parametrize("bu,bt", [(0.6, 0.8), (0.6, 0.5), (0.4, 0.9), (0.6, 0.6)])
def test_eq20_matches_print_continuous_monotone(bu, bt):
    s = np.linspace(0, 1, 20001)
    u = np.array([c.step_time_map(si, bu, bt)[0] for si in s])
    np.testing.assert_allclose(u, [min(1.0, max(0.0, ref_eq20(si, bu, bt))) for si in s], atol=1e-15)
    assert u[0] == 0.0 and u[-1] == pytest.approx(1.0, abs=1e-15)
    assert np.all(np.diff(u) > 0)  # strictly monotone
    slope_max = max(bu / bt, (1 - bu) / (1 - bt))
    assert np.abs(np.diff(u)).max() <= slope_max * (s[1] - s[0]) * (1 + 1e-9)  # continuous
    # support window in time maps onto the support window in u
    lo, _, sup_lo = c.step_time_map((1 - bt) / 2, bu, bt)
    hi, _, sup_hi = c.step_time_map((1 + bt) / 2, bu, bt)
    assert lo == pytest.approx((1 - bu) / 2) and hi == pytest.approx((1 + bu) / 2)
    assert sup_lo and sup_hi
    assert not c.step_time_map(0.0, bu, bt)[2]


def test_foot_reference_chain_rule_against_finite_differences():
    sc = c.StepCurve(0.6)
    sc.set_shape([0.0, -0.085, -0.3], 0.12, 0.08, 0.4)
    f, bt = 1.7, 0.8
    T = 1.0 / f
    h = 1e-6
    # avoid the kinks of Eq. 20 at s = 0.1 and 0.9
    for s in np.r_[np.linspace(0.01, 0.09, 5), np.linspace(0.11, 0.89, 15), np.linspace(0.91, 0.99, 5)]:
        r = sc.evaluate(s, f, bt)
        lo, hi = sc.evaluate(s - h / T, f, bt), sc.evaluate(s + h / T, f, bt)
        np.testing.assert_allclose(r.velocity, (hi.position - lo.position) / (2 * h), atol=1e-6)
        np.testing.assert_allclose(r.acceleration, (hi.velocity - lo.velocity) / (2 * h), atol=1e-4)
        np.testing.assert_allclose(r.position, sc.position_at(r.u), atol=1e-15)


def time_curve():
    sc = c.StepCurve(0.6)
    sc.set_shape([0.02, -0.085, -0.3], 0.12, 0.08, -0.5)
    return sc


def test_foot_reference_at_time_wraps_by_the_period_with_the_phase_offset():
    sc, f, bt, offset = time_curve(), 1.7, 0.8, 0.25
    for t in np.linspace(-2.0, 5.0, 113):
        r = sc.evaluate_at_time(t, f, bt, offset)
        s = (t * f - offset) % 1.0  # t / T_p - offset, wrapped into one period
        ref = sc.evaluate(s, f, bt)
        assert r.u == pytest.approx(ref.u, abs=1e-12) and r.support == ref.support
        np.testing.assert_allclose(r.position, ref.position, atol=1e-12)
        # periodic in T_p = 1/f; the offset is a shift by offset T_p
        for k in (1, 3, -2):
            np.testing.assert_allclose(sc.evaluate_at_time(t + k / f, f, bt, offset).position, r.position,
                                       atol=1e-12)
        shifted = sc.evaluate_at_time(t - offset / f, f, bt)
        np.testing.assert_allclose(shifted.position, r.position, atol=1e-12)
        np.testing.assert_allclose(shifted.velocity, r.velocity, atol=1e-9)


def test_foot_reference_at_time_derivatives_against_finite_differences():
    sc, f, bt, offset = time_curve(), 1.3, 0.7, 0.6
    kinks = np.array([0.0, (1 - bt) / 2, (1 + bt) / 2, 1.0])  # Eq. 20 pieces, closure of the curve
    h = 1e-6
    checked = 0
    for t in np.linspace(-1.0, 4.0, 301):
        s = (t * f - offset) % 1.0
        if np.abs(s - kinks).min() < 0.01:
            continue
        r = sc.evaluate_at_time(t, f, bt, offset)
        lo, hi = sc.evaluate_at_time(t - h, f, bt, offset), sc.evaluate_at_time(t + h, f, bt, offset)
        np.testing.assert_allclose(r.velocity, (hi.position - lo.position) / (2 * h), atol=1e-6)
        np.testing.assert_allclose(r.acceleration, (hi.velocity - lo.velocity) / (2 * h), atol=1e-4)
        checked += 1
    assert checked > 250
    # d/dt = f d/ds: at a higher frequency the same phase is traversed faster
    r1, r2 = sc.evaluate_at_time(0.4 / 1.0, 1.0, bt), sc.evaluate_at_time(0.4 / 2.0, 2.0, bt)
    np.testing.assert_allclose(r2.position, r1.position, atol=1e-12)
    np.testing.assert_allclose(r2.velocity, 2 * r1.velocity, atol=1e-12)
    np.testing.assert_allclose(r2.acceleration, 4 * r1.acceleration, atol=1e-9)


def test_support_moves_foot_backwards_along_theta():
    sc = c.StepCurve(0.6)
    th = 0.7
    sc.set_shape([0.0, 0.0, -0.3], 0.1, 0.06, th)
    r = sc.evaluate(0.5, 1.0, 0.8)
    assert r.support
    direction = r.velocity[:2] / np.linalg.norm(r.velocity[:2])
    np.testing.assert_allclose(direction, [-math.cos(th), -math.sin(th)], atol=1e-9)


@pytest.mark.parametrize("bt,ramp", [(0.8, 0.05), (0.8, 0.0), (0.6, 0.2), (0.8, 0.9)])
def test_stance_weight_is_the_support_window_with_smooth_edges(bt, ramp):
    """Ours (stance force): 0 in swing (the support window of Eq. 20), 1 deep in support, and
    minimum-jerk ramps of `ramp` (capped at beta_t / 2) after touchdown and before lift-off."""
    s = np.linspace(0.0, 1.0, 20001)
    w = np.array([c.stance_weight(x, bt, ramp) for x in s])
    support = np.array([c.step_time_map(x, 0.6, bt)[2] for x in s])
    s0, s1, r = (1 - bt) / 2, (1 + bt) / 2, min(ramp, bt / 2)
    assert np.all(w[~support] == 0.0) and np.all((w >= 0) & (w <= 1))
    assert np.all(w[(s > s0) & (s < s1) & (s >= s0 + r) & (s <= s1 - r)] == pytest.approx(1.0))
    if r > 0:
        # continuous across both edges: the largest step between neighbours is the ramp's slope
        # (at most 1.875 / r per unit phase) times the grid spacing
        assert np.abs(np.diff(w)).max() <= 1.875 / r * (s[1] - s[0]) * 1.001
        assert c.stance_weight(s0 + 1e-9, bt, ramp) < 1e-12 and c.stance_weight(s1 - 1e-9, bt, ramp) < 1e-12
        # rises monotonically after touchdown, falls before lift-off, symmetric about mid-support
        rise = w[(s >= s0) & (s <= 0.5)]
        assert np.all(np.diff(rise) >= -1e-15)
        np.testing.assert_allclose([c.stance_weight(0.5 - x, bt, ramp) for x in (0.1, 0.3)],
                                   [c.stance_weight(0.5 + x, bt, ramp) for x in (0.1, 0.3)], atol=1e-12)
    with pytest.raises(ValueError, match="ramp"):
        c.stance_weight(0.5, bt, -0.1)
    with pytest.raises(ValueError, match="phase"):
        c.stance_weight(1.5, bt, ramp)
    with pytest.raises(ValueError, match="duty factor"):
        c.stance_weight(0.5, 1.0, ramp)


@pytest.mark.parametrize(
    "call,match",
    [
        (lambda: c.StepCurve(1.0), "beta_u"),
        (lambda: c.StepCurve(0.0), "beta_u"),
        (lambda: c.StepCurve(float("nan")), "beta_u"),
        (lambda: c.step_time_map(0.5, 0.6, -0.2), "duty factor"),
        (lambda: c.step_time_map(0.5, 0.6, 1.0), "duty factor"),
        (lambda: c.step_time_map(1.5, 0.6, 0.8), r"\[0, 1\]"),
        (lambda: c.step_time_map(float("nan"), 0.6, 0.8), r"\[0, 1\]"),
        (lambda: c.StepCurve().evaluate(0.2, -1.0, 0.8), "frequency"),
        (lambda: c.StepCurve().evaluate(0.2, 1.0, 1.3), "duty factor"),
        (lambda: c.StepCurve().set_shape([0, 0, float("nan")], 0.1, 0.05, 0), "finite"),
        (lambda: c.StepCurve().set_shape([0, 0, 0], -0.1, 0.05, 0), "step length"),
        (lambda: c.StepCurve().set_shape([0, 0, 0], 0.1, -0.05, 0), "step height"),
        (lambda: c.StepCurve().evaluate_at_time(float("nan"), 1.0), "time t"),
        (lambda: c.StepCurve().evaluate_at_time(float("inf"), 1.0), "time t"),
        (lambda: c.StepCurve().evaluate_at_time(0.3, 1.0, 0.8, float("nan")), "phase_offset"),
        (lambda: c.StepCurve().evaluate_at_time(0.3, float("nan")), "frequency"),
        (lambda: c.StepCurve().evaluate_at_time(0.3, -2.0), "frequency"),
        (lambda: c.StepCurve().evaluate_at_time(0.3, 1.0, 1.2), "duty factor"),
    ],
)
def test_bad_input_raises(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_bad_shape_leaves_curve_unchanged():
    sc = c.StepCurve()
    sc.set_shape([0, 0, -0.3], 0.1, 0.05, 0.0)
    W = sc.weights.copy()
    with pytest.raises(ValueError):
        sc.set_shape([0, 0, float("inf")], 0.1, 0.05, 0.0)
    np.testing.assert_array_equal(sc.weights, W)
