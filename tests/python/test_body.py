"""Planar body kinematics (Eq. 33-42), body controller (Eq. 43-47) and reference paths."""
import math

import numpy as np
import pytest

from quadctl import _core as c

GEOM = c.BodyGeometry(width=0.2535, length=0.3762)
FRAMES = [c.BodyFrame.FRONT_SHOULDERS, c.BodyFrame.BODY_CENTRE]


def rigid_point_velocity(twist, point):
    """Velocity of a point of a planar rigid body: v + omega z x r."""
    vx, vy, w = twist
    return np.array([vx - w * point[1], vy + w * point[0]])


@pytest.mark.parametrize("frame", FRAMES)
def test_forward_inverse_identity(rng, frame):
    for _ in range(50):
        twist = rng.normal(size=3)
        sides = c.body_inverse_kinematics(frame, GEOM, twist)
        np.testing.assert_allclose(c.body_forward_kinematics(frame, GEOM, sides), twist, atol=1e-12)
    F, I = c.body_forward_matrix(frame, GEOM), c.body_inverse_matrix(frame, GEOM)
    np.testing.assert_allclose(F @ I, np.eye(3), atol=1e-12)


@pytest.mark.parametrize("frame", FRAMES)
def test_side_velocities_are_rigid_body_velocities_of_the_feet(rng, frame):
    """v_d/v_e are the x velocities of the right/left feet, v_f/v_t the y velocities of front/rear."""
    L, C = GEOM.width, GEOM.length
    x_front = 0.0 if frame == c.BodyFrame.FRONT_SHOULDERS else C / 2
    feet = {"FR": (x_front, -L / 2), "FL": (x_front, L / 2), "RR": (x_front - C, -L / 2),
            "RL": (x_front - C, L / 2)}
    for _ in range(20):
        twist = rng.normal(size=3)
        v_d, v_e, v_f, v_t = c.body_inverse_kinematics(frame, GEOM, twist)
        vel = {k: rigid_point_velocity(twist, p) for k, p in feet.items()}
        assert v_d == pytest.approx(vel["FR"][0]) and v_d == pytest.approx(vel["RR"][0])
        assert v_e == pytest.approx(vel["FL"][0]) and v_e == pytest.approx(vel["RL"][0])
        assert v_f == pytest.approx(vel["FR"][1]) and v_f == pytest.approx(vel["FL"][1])
        assert v_t == pytest.approx(vel["RR"][1]) and v_t == pytest.approx(vel["RL"][1])
        speed, direction = c.leg_velocities([v_d, v_e, v_f, v_t])
        for i, leg in enumerate(c.LEG_NAMES):
            assert speed[i] == pytest.approx(np.linalg.norm(vel[leg]))  # Eq. 41
            assert direction[i] == pytest.approx(math.atan2(vel[leg][1], vel[leg][0]))  # Eq. 42


def test_printed_matrices():
    L, C = GEOM.width, GEOM.length
    np.testing.assert_allclose(c.body_inverse_matrix(c.BodyFrame.FRONT_SHOULDERS, GEOM),
                               [[1, 0, L / 2], [1, 0, -L / 2], [0, 1, 0], [0, 1, -C]])  # Eq. 38
    np.testing.assert_allclose(c.body_forward_matrix(c.BodyFrame.BODY_CENTRE, GEOM),
                               [[.5, .5, 0, 0], [0, 0, .5, .5],
                                [1 / (2 * L), -1 / (2 * L), 1 / (2 * C), -1 / (2 * C)]])  # Eq. 39


def test_bad_geometry_and_frame():
    with pytest.raises(ValueError, match="width L and length C"):
        c.BodyGeometry(0.0, 0.3)
    with pytest.raises(ValueError, match="width L and length C"):
        c.BodyGeometry(float("nan"), 0.3)
    with pytest.raises(ValueError, match="unknown body frame"):
        c.body_frame_from_name("tail")


def simulate(path, pose0, T, gains=c.BodyControllerGains(), dt=1e-3, frame=c.BodyFrame.FRONT_SHOULDERS):
    """Kinematic body: integrates its own velocity output (twist -> sides -> twist -> world, Eq. 43)."""
    pose = np.array(pose0, float)
    n = int(round(T / dt))
    log = np.zeros((n + 1, 5))  # t, e_x, e_y, e_theta, |e|
    for k in range(n + 1):
        t = k * dt
        p_d, v_d = path.sample(t)
        out = c.body_control(gains, pose, p_d, v_d)
        log[k] = [t, *out.error, math.hypot(out.error[0], out.error[1])]
        sides = c.body_inverse_kinematics(frame, GEOM, out.twist)  # Eq. 38
        twist = c.body_forward_kinematics(frame, GEOM, sides)  # Eq. 33
        vx, vy, w = c.body_twist_to_world(pose[2], twist)  # Eq. 43
        pose += dt * np.array([vx, vy, w])
    return log


@pytest.mark.parametrize("path", [
    c.LemniscatePath(2.0, math.radians(15.0)),
    c.CirclePath(0.8, 0.25, 0.0, origin=[0.3, 0.2]),
], ids=["lemniscate", "circle"])
def test_closed_loop_converges_as_eq47(path):
    p0, v0 = path.sample(0.0)
    start = [p0[0] - 0.4, p0[1] + 0.3, 0.5]  # offset in position and heading
    log = simulate(path, start, T=20.0)
    t, ex, ey, eth, e = log.T
    k = 0.55
    # Eq. 47: e' = -K e, so e(t) = e(0) exp(-k t) for each coordinate
    expected = np.exp(-k * t)
    np.testing.assert_allclose(ex, ex[0] * expected, atol=2e-3 * abs(ex[0]) + 1e-6)
    np.testing.assert_allclose(ey, ey[0] * expected, atol=2e-3 * abs(ey[0]) + 1e-6)
    # exp(-0.55 * 20) ~ 1.7e-5; the explicit Euler step leaves a floor of about dt |a_d| / (2 k) ~ 1e-4
    assert e[-1] < 1e-3 * e[0]
    # heading follows the direction of motion (proportional only, so a small lag in turns)
    assert np.abs(eth[t > 5.0]).max() < 0.3


def test_printed_sign_of_eq45_diverges():
    """The print's u_a = v_d - K (p_d - p) gives e' = +K e: the error grows (why we flipped it)."""
    k, dt, e = 0.55, 1e-3, 0.1
    for _ in range(5000):
        e += dt * (k * e)  # e' = v_d - u_a = +K e
    assert e > 0.1 * math.exp(0.55 * 5.0) * 0.99


def test_heading_uses_atan2_y_x():
    out = c.body_control(c.BodyControllerGains(), [0, 0, 0], [0, 0], [0.0, 0.3])  # moving +y
    assert out.heading_reference == pytest.approx(math.pi / 2)
    assert out.twist[2] > 0  # turns left towards +y


def test_heading_held_at_rest():
    out = c.body_control(c.BodyControllerGains(), [1.0, 2.0, 0.7], [1.0, 2.0], [0.0, 0.0])
    assert out.heading_reference == pytest.approx(0.7)
    np.testing.assert_allclose(out.twist, 0, atol=1e-15)


def test_body_control_bad_input():
    g = c.BodyControllerGains()
    with pytest.raises(ValueError, match="finite"):
        c.body_control(g, [0, float("nan"), 0], [0, 0], [0, 0])
    with pytest.raises(ValueError, match="gains"):
        c.BodyControllerGains(k_x=-1)


def test_wrap_angle():
    assert c.wrap_angle(3 * math.pi) == pytest.approx(math.pi)
    assert c.wrap_angle(-math.pi) == pytest.approx(math.pi)
    assert c.wrap_angle(0.1 - 4 * math.pi) == pytest.approx(0.1)


# ---- reference paths --------------------------------------------------------------------------
PATHS = {
    "lemniscate": c.LemniscatePath(2.0, math.radians(15), 0.3, origin=[0.5, -0.2], rotation=0.4),
    "circle": c.CirclePath(1.2, -0.3, 1.0, origin=[1, 1], rotation=0.1),
    "line": c.LinePath(0.2, origin=[0, 1], rotation=2.0),
    "waypoints": c.WaypointPath(np.array([[0, 0], [1, 0], [1, 1], [0, 1.5]]), 0.25),
}


@pytest.mark.parametrize("name", PATHS)
def test_path_velocity_is_derivative_of_position(name):
    path = PATHS[name]
    h = 1e-6
    for t in np.linspace(0.01, 20.0, 157):
        p_lo, _ = path.sample(t - h)
        p_hi, _ = path.sample(t + h)
        _, v = path.sample(t)
        np.testing.assert_allclose(v, (p_hi - p_lo) / (2 * h), atol=1e-6)


def test_lemniscate_as_read_from_paper():
    path = c.LemniscatePath(2.0, math.radians(15.0))
    assert path.duration == pytest.approx(24.0)
    p, v = path.sample(0.0)
    np.testing.assert_allclose(p, [1.0, 0.0], atol=1e-15)  # tip at a = length / 2
    p_end, _ = path.sample(24.0)
    np.testing.assert_allclose(p_end, p, atol=1e-12)
    t = np.linspace(0, 24.0, 240001)
    P, V = path.sample_many(t)
    assert P[:, 0].max() - P[:, 0].min() == pytest.approx(2.0, abs=1e-6)
    length = np.trapezoid(np.linalg.norm(V, axis=1), t)
    assert length == pytest.approx(path.arc_length, rel=1e-6)
    assert path.arc_length == pytest.approx(5.2441, abs=1e-4)
    # mean speed 0.22 m/s: within the 0.36 m/s that Algorithm 1 allows
    assert np.linalg.norm(V, axis=1).max() < 0.36


def test_waypoints_timing_and_arrival():
    path = PATHS["waypoints"]
    total = 1 + 1 + math.hypot(1, 0.5)
    assert path.total_length == pytest.approx(total)
    assert path.duration == pytest.approx(total / 0.25)
    p, v = path.sample(4.0)  # 1 m along: the corner
    np.testing.assert_allclose(p, [1, 0], atol=1e-12)
    p, v = path.sample(100.0)
    np.testing.assert_allclose(p, [0, 1.5])
    np.testing.assert_allclose(v, [0, 0])


def test_path_bad_input():
    with pytest.raises(ValueError, match="length must be > 0"):
        c.LemniscatePath(0.0, 0.2)
    with pytest.raises(ValueError, match="angular speed"):
        c.LemniscatePath(2.0, float("nan"))
    with pytest.raises(ValueError, match="radius"):
        c.CirclePath(-1, 0.2)
    with pytest.raises(ValueError, match="at least two"):
        c.WaypointPath(np.array([[0.0, 0.0]]), 0.2)
    with pytest.raises(ValueError, match="coincide"):
        c.WaypointPath(np.array([[0.0, 0.0], [0.0, 0.0]]), 0.2)
    with pytest.raises(ValueError, match="time"):
        PATHS["line"].sample(-1.0)
    with pytest.raises(ValueError, match="time"):
        PATHS["line"].sample(float("nan"))
