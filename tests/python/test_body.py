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
    F, F_inv = c.body_forward_matrix(frame, GEOM), c.body_inverse_matrix(frame, GEOM)
    np.testing.assert_allclose(F @ F_inv, np.eye(3), atol=1e-12)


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
        assert isinstance(speed, np.ndarray) and isinstance(direction, np.ndarray)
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
    # an enum from an int: only the declared values (pybind's own constructor takes any int)
    assert c.BodyFrame(1) == c.BodyFrame.BODY_CENTRE
    for bad in (7, -1, 2):
        with pytest.raises(ValueError, match=f"BodyFrame: unknown value {bad}"):
            c.BodyFrame(bad)


def rotation(theta):
    """Planar rotation of the robot frame into the world (the 2 x 2 block of Eq. 43), in numpy."""
    ct, st = math.cos(theta), math.sin(theta)
    return np.array([[ct, -st], [st, ct]])


def test_body_twist_to_world_is_eq43(rng):
    for _ in range(50):
        theta, twist = rng.uniform(-7, 7), rng.normal(size=3)
        R = np.eye(3)
        R[:2, :2] = rotation(theta)
        np.testing.assert_allclose(c.body_twist_to_world(theta, twist), R @ twist, atol=1e-14)


def test_body_control_is_eq44_of_eq45(rng):
    """twist = R(theta)^T u_a (Eq. 44), u_a = v_d + K e and u_aw = k_theta e_theta (Eq. 45, with the
    feedback sign of item 15 in docs/paper-notes.md); Eq. 43 of the twist gives back u_a."""
    g = c.BodyControllerGains(k_x=0.4, k_y=0.9, k_theta=2.0)
    for _ in range(50):
        pose, p_d, v_d = rng.normal(size=3) * [1, 1, 3], rng.normal(size=2), rng.normal(size=2)
        out = c.body_control(g, pose, p_d, v_d)
        e = p_d - pose[:2]
        np.testing.assert_allclose(out.error[:2], e, atol=1e-15)
        np.testing.assert_allclose(out.auxiliary, [v_d[0] + g.k_x * e[0], v_d[1] + g.k_y * e[1],
                                                   g.k_theta * out.error[2]], atol=1e-14)
        np.testing.assert_allclose(out.twist[:2], rotation(pose[2]).T @ out.auxiliary[:2], atol=1e-14)
        assert out.twist[2] == pytest.approx(out.auxiliary[2], abs=1e-15)
        np.testing.assert_allclose(c.body_twist_to_world(pose[2], out.twist), out.auxiliary, atol=1e-14)


def simulate(path, pose0, T, gains=None, dt=1e-3, twist_of=None):
    """Kinematic planar body, integrated here in numpy (explicit Euler): the pose (x, y, theta)
    moves with the world velocity R(theta) [v_rx, v_ry] and the rate omega_r of the body twist that
    the C++ controller outputs (or that twist_of(pose, p_d, v_d, output) forms from it); gains
    None: the default BodyControllerGains()."""
    gains = c.BodyControllerGains() if gains is None else gains
    pose = np.array(pose0, float)
    n = int(round(T / dt))
    log = np.zeros((n + 1, 5))  # t, e_x, e_y, e_theta, |e|
    for k in range(n + 1):
        t = k * dt
        p_d, v_d = path.sample(t)
        out = c.body_control(gains, pose, p_d, v_d)
        log[k] = [t, *out.error, math.hypot(out.error[0], out.error[1])]
        twist = out.twist if twist_of is None else twist_of(pose, p_d, v_d, out)
        pose[:2] += dt * (rotation(pose[2]) @ twist[:2])
        pose[2] += dt * twist[2]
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


def printed_eq45_twist(pose, p_d, v_d, out):
    """The twist of the print's Eq. 45, u_a = v_d - K e, formed from the C++ controller: its
    feed-forward twist R^T v_d (its output with zero gains) and its twist R^T (v_d + K e):
    R^T (v_d - K e) = 2 R^T v_d - R^T (v_d + K e). The heading row is the controller's."""
    feed_forward = c.body_control(c.BodyControllerGains(0.0, 0.0, 0.0), pose, p_d, v_d).twist
    return np.r_[2 * feed_forward[:2] - out.twist[:2], out.twist[2]]


@pytest.mark.parametrize("printed", [True, False], ids=["printed_sign", "our_sign"])
def test_printed_sign_of_eq45_diverges(printed):
    """Closed loop from an offset start: the print's u_a = v_d - K (p_d - p) gives e' = +K e, the
    error grows as e(0) exp(k t) (why we flipped the sign); ours decays as e(0) exp(-k t)."""
    path = c.CirclePath(0.8, 0.25, 0.0, origin=[0.3, 0.2])
    p0, _ = path.sample(0.0)
    log = simulate(path, [p0[0] - 0.04, p0[1] + 0.03, 1.2], T=6.0,
                   twist_of=printed_eq45_twist if printed else None)
    t, ex, ey, _, e = log.T
    rate = 0.55 if printed else -0.55
    # tolerances: the explicit Euler step, relative while the error grows, absolute while it decays
    tol = dict(rtol=5e-3, atol=0) if printed else dict(rtol=0, atol=2e-3 * e[0])
    np.testing.assert_allclose(ex, ex[0] * np.exp(rate * t), **tol)
    np.testing.assert_allclose(ey, ey[0] * np.exp(rate * t), **tol)
    if printed:
        assert e[-1] > 25 * e[0]  # exp(0.55 * 6) = 27
    else:
        assert e[-1] < 0.04 * e[0]


@pytest.mark.parametrize("offset", [0.8, -2.5])
def test_heading_row_of_eq47_decays_exponentially(offset):
    """Eq. 47, third row: on a straight line (constant theta_d) started on the line with a heading
    offset, e_theta(t) = e_theta(0) exp(-k_theta t), while the position error stays zero."""
    direction = 0.3
    path = c.LinePath(0.2, origin=[0.5, -0.2], rotation=direction)
    gains = c.BodyControllerGains()
    log = simulate(path, [0.5, -0.2, direction + offset], T=3.0, gains=gains)
    t, _, _, eth, e = log.T
    assert eth[0] == pytest.approx(-offset)
    # explicit Euler deviates from the exponential by at most k_theta dt / (2 e) ~ 6e-4 of e(0)
    np.testing.assert_allclose(eth, eth[0] * np.exp(-gains.k_theta * t), rtol=0, atol=1e-3 * abs(offset))
    assert np.abs(e).max() < 1e-12


def test_heading_uses_atan2_y_x():
    out = c.body_control(c.BodyControllerGains(), [0, 0, 0], [0, 0], [0.0, 0.3])  # moving +y
    assert out.heading_reference == pytest.approx(math.pi / 2)
    assert out.twist[2] > 0  # turns left towards +y


def test_heading_held_at_rest():
    out = c.body_control(c.BodyControllerGains(), [1.0, 2.0, 0.7], [1.0, 2.0], [0.0, 0.0])
    assert out.heading_reference == pytest.approx(0.7)
    np.testing.assert_allclose(out.twist, 0, atol=1e-15)


NAN, INF = float("nan"), float("inf")


@pytest.mark.parametrize("call,match", [
    (lambda: c.leg_velocities([NAN, 0, 0, 0]), "side velocities"),
    (lambda: c.leg_velocities([0, 0, -INF, 0]), "side velocities"),
    (lambda: c.body_inverse_kinematics(FRAMES[0], GEOM, [0, NAN, 0]), "twist"),
    (lambda: c.body_inverse_kinematics(FRAMES[1], GEOM, [0, 0, INF]), "twist"),
    (lambda: c.body_forward_kinematics(FRAMES[0], GEOM, [0, 0, 0, NAN]), "side velocities"),
    (lambda: c.body_forward_kinematics(FRAMES[1], GEOM, [INF, 0, 0, 0]), "side velocities"),
    (lambda: c.body_twist_to_world(NAN, [0, 0, 0]), "theta"),
    (lambda: c.body_twist_to_world(INF, [0, 0, 0]), "theta"),
    (lambda: c.body_twist_to_world(0.3, [0, NAN, 0]), "twist"),
], ids=["legvel_nan", "legvel_inf", "ik_nan", "ik_inf", "fk_nan", "fk_inf", "world_theta_nan",
        "world_theta_inf", "world_twist_nan"])
def test_non_finite_kinematics_input_raises(call, match):
    with pytest.raises(ValueError, match=match):
        call()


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
def test_path_velocity_and_turn_rate_are_derivatives(name):
    """v_d is the derivative of p_d, and turn_rate that of the tangent's direction atan2(v_y, v_x)."""
    path = PATHS[name]
    h = 1e-6
    for t in np.linspace(0.01, 20.0, 157):
        p_lo, v_lo = path.sample(t - h)
        p_hi, v_hi = path.sample(t + h)
        _, v = path.sample(t)
        np.testing.assert_allclose(v, (p_hi - p_lo) / (2 * h), atol=1e-6)
        if np.linalg.norm(v_hi - v_lo) > 1e-3:  # a waypoint corner: a jump of the direction, no rate
            continue
        turn = math.remainder(math.atan2(v_hi[1], v_hi[0]) - math.atan2(v_lo[1], v_lo[0]), 2 * math.pi)
        assert path.turn_rate(t) == pytest.approx(turn / (2 * h), abs=1e-6)


def test_lemniscate_turn_rate_is_its_classical_curvature_times_speed():
    # The lemniscate of Bernoulli with half-width a has curvature 3 rho / a^2 (rho: the distance
    # from its centre): a closed form from outside the code, unsigned.
    a = 1.5
    path = c.LemniscatePath(2 * a, math.radians(15), 0.0)
    for t in np.linspace(0.0, 24.0, 97):
        p, v = path.sample(t)
        curvature = 3.0 * np.linalg.norm(p) / a**2
        assert abs(path.turn_rate(t)) == pytest.approx(curvature * np.linalg.norm(v), abs=1e-12)
    circle = c.CirclePath(0.5, -0.2, 0.0)
    assert circle.turn_rate(3.0) == pytest.approx(-0.4)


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


# ---- the step envelope (issue 16 item 9) ------------------------------------------------------
def fastest_by_eq41(frame, g, twist):
    """The fastest leg from Eq. 38/40 and Eq. 41 themselves (not fastest_leg_speed)."""
    speeds, _ = c.leg_velocities(c.body_inverse_kinematics(frame, g, twist))
    return max(speeds)


@pytest.mark.parametrize("frame", FRAMES)
def test_envelope_per_axis_is_the_largest_twist_inside_by_a_finite_search(frame):
    lim = c.StepLimits(0.18, 1.0, 2.0)
    v_max = lim.max_length * lim.max_frequency
    env = c.twist_envelope(frame, GEOM, lim)
    for axis in range(3):
        grid = np.linspace(0.0, 3.0, 300001)  # 1e-5 steps, up to 3 m/s or rad/s
        inside = [x for x in grid[::100] if fastest_by_eq41(frame, GEOM, np.eye(3)[axis] * x) <= v_max]
        coarse = max(inside)  # then refine around it on the fine grid
        fine = [x for x in grid[(grid > coarse - 1e-3) & (grid < coarse + 2e-3)]
                if fastest_by_eq41(frame, GEOM, np.eye(3)[axis] * x) <= v_max]
        assert env[axis] == pytest.approx(max(fine), abs=1e-5), axis
    # and by hand from the geometry (Eq. 38 / 40): omega alone moves the rear legs fastest
    L, C = GEOM.width, GEOM.length
    arm = math.hypot(C, L / 2) if frame == c.BodyFrame.FRONT_SHOULDERS else math.hypot(C / 2, L / 2)
    np.testing.assert_allclose(env, [v_max, v_max, v_max / arm], rtol=1e-12)


def test_envelope_scale_puts_the_fastest_leg_on_the_edge_keeping_the_direction(rng):
    lim = c.StepLimits(0.18, 1.0, 2.0)
    v_max = c.max_leg_speed(lim)
    frame = c.BodyFrame.FRONT_SHOULDERS
    for _ in range(200):
        twist = rng.uniform([-0.6, -0.6, -2.0], [0.6, 0.6, 2.0])
        s = c.envelope_scale(frame, GEOM, lim, twist)
        if fastest_by_eq41(frame, GEOM, twist) <= v_max:
            assert s == 1.0
            continue
        # the largest factor whose twist is inside, by bisection on Eq. 41
        lo, hi = 0.0, 1.0
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if fastest_by_eq41(frame, GEOM, twist * mid) <= v_max else (lo, mid)
        assert s == pytest.approx(lo, rel=1e-12)
    # at an envelope figure itself: inside (not capped by the last bit)
    assert c.envelope_scale(frame, GEOM, lim, [0.0, 0.0, c.twist_envelope(frame, GEOM, lim)[2]]) == 1.0
    assert c.envelope_scale(frame, GEOM, lim, [0.36, 0.0, 0.0]) == 1.0
