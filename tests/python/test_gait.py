"""Gaits, Algorithm 1 (literal vs closed form) and the shared step frequency (Eq. 21)."""
import numpy as np
import pytest

from quadctl import _core as c

LIM = c.StepLimits(0.18, 1.0, 2.0)


def test_algorithm1_literal_vs_closed_form_dense_grid():
    speeds = np.linspace(0.0, 0.4, 4001)
    for v in speeds:
        cp_l, f_l = c.step_length_frequency_algorithm1(v, LIM)
        cp_c, f_c = c.step_length_frequency(v, LIM)
        assert abs(f_l - f_c) <= 0.001 + 1e-9, (v, f_l, f_c)  # the algorithm's frequency grid
        # both realise v = d f (Eq. 21) up to the speed limit cp_max f_max
        v_real = min(v, 0.36)
        assert cp_c * f_c == pytest.approx(v_real, abs=1e-12)
        assert cp_l * f_l == pytest.approx(v_real, abs=1e-12)
        assert abs(cp_l - cp_c) <= v * 0.001 / 1.0**2 + 1e-12
        assert 0 <= cp_c <= 0.18 and 1.0 <= f_c <= 2.0


def test_algorithm1_shape_as_fig5():
    # frequency linear in speed up to f_max at v = cp_max (f_max - f_min) = 0.18 m/s,
    # step length reaches cp_max only at v = cp_max f_max = 0.36 m/s
    assert c.step_length_frequency(0.09, LIM) == pytest.approx((0.06, 1.5))
    assert c.step_length_frequency(0.18, LIM) == pytest.approx((0.09, 2.0))
    assert c.step_length_frequency(0.36, LIM) == pytest.approx((0.18, 2.0))
    assert c.step_length_frequency(0.50, LIM) == pytest.approx((0.18, 2.0))
    assert c.step_length_frequency(0.0, LIM) == pytest.approx((0.0, 1.0))


def test_other_limits_agree_too():
    lim = c.StepLimits(0.12, 0.8, 2.5)
    for v in np.linspace(0, 0.35, 351):
        f_l = c.step_length_frequency_algorithm1(v, lim)[1]
        f_c = c.step_length_frequency(v, lim)[1]
        assert abs(f_l - f_c) <= 0.001 + 1e-9


def test_plan_steps_fastest_leg_sets_frequency():
    speeds = [0.2, 0.1, 0.05, 0.0]
    f, d = c.plan_steps(speeds, LIM)
    assert isinstance(d, np.ndarray) and d.shape == (4,)
    assert f == pytest.approx(c.step_length_frequency(0.2, LIM)[1])
    np.testing.assert_allclose(d * f, speeds, atol=1e-12)  # Eq. 21 for every leg


@pytest.mark.parametrize("bad", [-0.1, float("nan"), float("inf")])
def test_bad_speed_raises(bad):
    with pytest.raises(ValueError, match="leg speed"):
        c.step_length_frequency(bad, LIM)
    with pytest.raises(ValueError, match="leg speed"):
        c.step_length_frequency_algorithm1(bad, LIM)
    with pytest.raises(ValueError, match="leg speed"):
        c.plan_steps([0.1, bad, 0.0, 0.0], LIM)


@pytest.mark.parametrize("args", [(0.0, 1, 2), (0.18, 0.0, 2), (0.18, 2.0, 1.0), (float("nan"), 1, 2)])
def test_bad_limits_raise(args):
    with pytest.raises(ValueError, match="step limits"):
        c.StepLimits(*args)


def swing_intervals(offsets, duty, n=4000):
    """Which legs are in swing at each clock phase (support: |s - 0.5| <= duty/2)."""
    clock = (np.arange(n) + 0.5) / n
    swing = np.zeros((4, n), bool)
    for leg, off in enumerate(offsets):
        s = np.array([c.leg_phase(ph, off) for ph in clock])
        swing[leg] = np.abs(s - 0.5) > duty / 2
    return clock, swing


def test_static_walk_one_leg_at_a_time_lateral_sequence():
    offsets = c.gait_phase_offsets(c.Gait.STATIC_WALK)
    assert isinstance(offsets, np.ndarray) and offsets.shape == (4,)
    clock, swing = swing_intervals(offsets, 0.8)
    assert swing.sum(axis=0).max() == 1  # never more than one foot in the air
    assert swing.mean(axis=1) == pytest.approx([0.2] * 4, abs=1e-3)
    # order of swing (mid-swing is s = 0, i.e. clock = offset): RL, FL, RR, FR
    order = np.argsort(offsets)
    assert [c.LEG_NAMES[i] for i in order] == ["RL", "FL", "RR", "FR"]


def test_trot_diagonal_pairs():
    offsets = c.gait_phase_offsets(c.Gait.TROT)
    clock, swing = swing_intervals(offsets, 0.8)
    np.testing.assert_array_equal(swing[0], swing[3])  # FR with RL
    np.testing.assert_array_equal(swing[1], swing[2])  # FL with RR
    assert not np.any(swing[0] & swing[1])


def test_leg_phase_wraps():
    assert c.leg_phase(0.1, 0.25) == pytest.approx(0.85)
    assert c.leg_phase(1.75, 0.75) == pytest.approx(0.0)
    assert 0.0 <= c.leg_phase(-1e-17, 0.0) < 1.0


@pytest.mark.parametrize("clock,offset", [(float("nan"), 0.0), (float("inf"), 0.25),
                                          (-float("inf"), 0.0), (0.3, float("nan"))])
def test_leg_phase_non_finite_raises(clock, offset):
    with pytest.raises(ValueError, match="clock_phase and offset must be finite"):
        c.leg_phase(clock, offset)


def test_gait_names():
    assert c.gait_from_name("trot") == c.Gait.TROT
    assert c.gait_from_name("walk") == c.Gait.STATIC_WALK
    with pytest.raises(ValueError, match="unknown gait 'gallop'"):
        c.gait_from_name("gallop")
    assert c.Gait(1) == c.Gait.TROT
    for bad in (2, -1):
        with pytest.raises(ValueError, match=f"Gait: unknown value {bad}"):
            c.Gait(bad)
