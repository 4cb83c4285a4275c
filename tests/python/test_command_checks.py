"""The tools say and refuse what the controller says and refuses: their name tables (one place,
quadctl.lcm_names, from the generated LCM constants) equal the C++ names; the command checks the
bindings expose (the LCM bridge's own, cpp/control/command_checks) refuse every limit's next double
beyond and accept the limit itself; and `send` refuses exactly what those checks refuse, with the
limits quadctl sim derives from the same configuration (tests/cpp/test_comm_commands.cpp
BoundaryTest holds the bridge to the same checks; tests/python/test_lcm_commanding.py a running sim)."""
import math

import pytest

from quadctl import _core as c
from quadctl import commander, commands, discovery, lcm_names, monitor, report, teleop
from quadctl.msgs.quadctl_lcm import controller_state_t, mode_command_t, path_command_t, status_t


def up(v):
    return math.nextafter(v, math.inf)


def down(v):
    return math.nextafter(v, -math.inf)


def cpp_name(fn, v):
    try:
        return fn(v)
    except ValueError:
        return None


# ---- names ------------------------------------------------------------------------------------------

def test_mode_names_are_the_controllers():
    assert lcm_names.MODES  # not vacuous
    for v in range(-2, 40):
        assert cpp_name(c.control_mode_name, v) == lcm_names.MODES.get(v), v
    assert lcm_names.MODES[controller_state_t.MODE_STAND_UP] == "stand_up"
    assert lcm_names.GAIT_MODES == (controller_state_t.MODE_WALK, controller_state_t.MODE_TROT)
    assert [lcm_names.MODES[m] for m in lcm_names.GAIT_MODES] == ["walk", "trot"]


def test_mode_request_names_are_the_controllers():
    for v in range(-2, 40):
        want = "none" if v == 0 else lcm_names.MODE_REQUESTS.get(v)  # 0 (none) is never sent
        assert cpp_name(c.mode_request_name, v) == want, v
        assert (c.check_mode_request(v) == "") == (v in lcm_names.MODE_REQUESTS), v
    assert lcm_names.MODE_REQUESTS[mode_command_t.ESTOP] == "estop"


def test_gait_and_path_type_names_are_the_readers():
    assert {int(g) for g in c.Gait.__members__.values()} == set(lcm_names.GAITS)
    for v, name in lcm_names.GAITS.items():
        assert c.gait_from_name(name) == c.Gait(v), name
    # the path reader of `quadctl sim --path` (cpp/app/config.cpp) gives each name its value
    specs = {"lemniscate": "length: 2\nangular_speed: 0.2\nstart_phase: 0", "line": "speed: 0.2",
             "circle": "radius: 1\nspeed: 0.2\nstart_angle: 0", "waypoints": "speed: 0.2\npoints: [[0, 0], [1, 0]]"}
    assert set(lcm_names.PATH_TYPES.values()) == {"none", *specs}
    for v, name in lcm_names.PATH_TYPES.items():
        if name == "none":
            assert "not a path" in c.check_path_command(v, 0, 0, 0)
            continue
        assert c.load_path_from_string(f"type: {name}\nfrom_start: true\n{specs[name]}\n")["type"] == v, name
    assert "unknown path type" in c.check_path_command(max(lcm_names.PATH_TYPES) + 1, 0, 0, 0)
    assert c.MAX_PATH_WAYPOINTS == path_command_t.MAX_WAYPOINTS


def test_the_tools_tables_come_from_the_one_place():
    assert commander.MODES == {"stand": mode_command_t.STAND, "walk": mode_command_t.WALK,
                               "trot": mode_command_t.TROT, "lie-down": mode_command_t.LIE_DOWN,
                               "estop": mode_command_t.ESTOP, "resume": mode_command_t.RESUME}
    for cli, v in commander.MODES.items():
        assert c.mode_request_name(v).replace("_", "-") == cli
    for table in (monitor.MODE_NAMES, teleop.MODE_NAMES):
        assert set(table) == set(lcm_names.MODES)
        assert all(table[v].startswith(n.upper().replace("_", "-")) for v, n in lcm_names.MODES.items())
    assert monitor.SOURCE_NAMES[controller_state_t.SOURCE_COMMAND] == "command"
    assert set(monitor.SOURCE_NAMES) == set(lcm_names.VELOCITY_SOURCES) == {0, 1, 2, 3}
    assert report.SEVERITY[status_t.FAULT] == "FAULT" and set(report.SEVERITY) == set(lcm_names.SEVERITIES)


# ---- the checks at each limit ---------------------------------------------------------------------

SIM = commands.command_limits(commands.load_max_velocity())  # what quadctl sim commands with
DEFAULT = c.CommandLimits()


def test_the_sims_limits():
    assert (SIM.max_vx, SIM.max_vy, SIM.max_wz) == (0.36, 0.3, 0.9)  # models/go1/quadctl.yaml
    assert SIM.max_path_speed == 0.36  # v_x: the robot faces the way it walks
    assert SIM.max_path_extent == DEFAULT.max_path_extent and SIM.max_body_gain == DEFAULT.max_body_gain
    with pytest.raises(ValueError, match="max_velocity must be finite and >= 0"):
        c.command_limits([0.4, -0.1, 1.0])
    with pytest.raises(ValueError, match="max_velocity must be finite and >= 0"):
        c.command_limits([math.nan, 0.3, 1.0])


def velocity_cases(L):
    for i, lim in enumerate((L.max_vx, L.max_vy, L.max_wz)):
        for v, inside in ((lim, True), (-lim, True), (up(lim), False), (down(-lim), False),
                          (math.nan, False), (math.inf, False)):
            yield [v if k == i else 0.0 for k in range(3)], inside


def test_velocity_checks_at_each_limit():
    for v, inside in velocity_cases(SIM):
        why = c.check_velocity_command(*v, SIM)
        assert (why == "") == inside, (v, why)
        if not inside:
            assert why.startswith("velocity command: ")


def path_cases(L):
    S, E = L.max_path_speed, L.max_path_extent
    T = path_command_t
    return [
        (dict(type=T.LINE, p0=S), True), (dict(type=T.LINE, p0=up(S)), False),
        (dict(type=T.CIRCLE, p0=1.0, p1=-S), True), (dict(type=T.CIRCLE, p0=1.0, p1=down(-S)), False),
        (dict(type=T.CIRCLE, p0=E, p1=0.2), True), (dict(type=T.CIRCLE, p0=up(E), p1=0.2), False),
        # a lemniscate of half length 2 m peaks at 2 omega (and turns at about 3 omega: within 1 rad/s)
        (dict(type=T.LEMNISCATE, p0=4.0, p1=S / 2), True), (dict(type=T.LEMNISCATE, p0=4.0, p1=up(S / 2)), False),
        # the turn rate: a circle turns at v / r, a lemniscate at about 3 omega at its tips
        (dict(type=T.CIRCLE, p0=0.2, p1=0.2 * L.max_wz), True),
        (dict(type=T.CIRCLE, p0=down(0.2), p1=0.2 * L.max_wz), False),
        (dict(type=T.CIRCLE, p0=1e-9, p1=0.2), False), (dict(type=T.LEMNISCATE, p0=0.5, p1=0.5), False),
        (dict(type=T.LEMNISCATE, p0=2 * E, p1=1e-3), True), (dict(type=T.LEMNISCATE, p0=up(2 * E), p1=1e-3), False),
        (dict(type=T.WAYPOINTS, p0=0.2, waypoints=[(0, 0), (E, 0)]), True),
        (dict(type=T.WAYPOINTS, p0=0.2, waypoints=[(0, 0), (up(E), 0)]), False),
        (dict(type=T.WAYPOINTS, p0=0.2, waypoints=[(i, 0) for i in range(T.MAX_WAYPOINTS)]), True),
        (dict(type=T.WAYPOINTS, p0=0.2, waypoints=[(i, 0) for i in range(T.MAX_WAYPOINTS + 1)]), False),
        (dict(type=T.LINE, p0=0.2, origin=(0, E)), True), (dict(type=T.LINE, p0=0.2, origin=(0, up(E))), False),
        (dict(type=T.LINE, p0=0.2, p2=math.nan), False), (dict(type=T.LINE, p0=0.2, rotation=math.inf), False),
    ]


def test_path_checks_at_each_limit():
    for spec, inside in path_cases(SIM):
        args = {"p1": 0.0, "p2": 0.0, **spec}
        why = c.check_path_command(limits=SIM, **args)
        assert (why == "") == inside, (spec, why)


OPTION = {"step_height": "--step-height", "occupancy": "--occupancy", "stiffness": "--stiffness",
          "damping": "--damping", "k_x": "--kx", "k_y": "--ky", "k_theta": "--ktheta"}


def parameter_cases(L):
    return [("step_height", L.min_step_height, True), ("step_height", down(L.min_step_height), False),
            ("step_height", L.max_step_height, True), ("step_height", up(L.max_step_height), False),
            ("occupancy", L.min_occupancy, False), ("occupancy", up(L.min_occupancy), True),
            ("occupancy", L.max_occupancy, False), ("occupancy", down(L.max_occupancy), True),
            ("stiffness", 0.0, False), ("stiffness", L.max_stiffness, True), ("stiffness", up(L.max_stiffness), False),
            ("damping", 0.0, True), ("damping", down(0.0), False),
            ("damping", L.max_damping, True), ("damping", up(L.max_damping), False),
            *[(k, v, inside) for k in ("k_x", "k_y", "k_theta")
              for v, inside in ((0.0, False), (L.max_body_gain, True), (up(L.max_body_gain), False))]]


def test_parameter_checks_at_each_limit():
    assert set(c.parameter_ranges()) == set(OPTION)
    # every parameter has its rows at both ends (a new one fails here until it gets them)
    rows = parameter_cases(DEFAULT)
    assert all(sum(n == name for n, _, _ in rows) >= 3 for name in c.parameter_ranges()), rows
    for name, v, inside in parameter_cases(DEFAULT):
        why = c.check_parameter_update(**{name: v})
        assert (why == "") == inside, (name, v, why)
        if not inside:
            assert why.startswith(f"parameter command: {name} = ") and c.parameter_ranges()[name] in why
    assert "nothing to change" in c.check_parameter_update()


# ---- send refuses what the checks refuse -------------------------------------------------------------

@pytest.fixture
def wire(monkeypatch):
    """What `send` published: [(channel, bytes)]."""
    sent = []

    class Lcm:
        def publish(self, channel, data):
            sent.append((channel, data))
    monkeypatch.setattr(discovery, "open_lcm", lambda url: Lcm())
    # send listens for the controllers on the URL first (test_instances.py runs that live): none here
    monkeypatch.setattr(discovery, "listen_for_instances", lambda lc, seconds: {})
    return sent


def expect_send(argv, why, wire, capsys):
    n = len(wire)
    rc = commander.run(argv)
    err = capsys.readouterr().err
    if why:
        assert rc == 2 and why in err and len(wire) == n, (argv, err)
    else:
        assert rc == 0 and len(wire) > n, (argv, err)


def test_send_refuses_exactly_what_the_checks_refuse(wire, capsys):
    for v, _ in velocity_cases(SIM):
        if all(math.isfinite(x) for x in v):  # (non-finite numbers: refused by the argument parser)
            expect_send(["velocity", *map(repr, v), "--duration", "0.01"], c.check_velocity_command(*v, SIM),
                        wire, capsys)
    for spec, _ in path_cases(SIM):
        if spec["type"] == path_command_t.LINE and "p2" not in spec and "rotation" not in spec:
            origin = spec.get("origin", (0.0, 0.0))
            why = c.check_path_command(spec["type"], spec["p0"], 0.0, 0.0, origin=origin, limits=SIM)
            expect_send(["path", "line", f"--speed={spec['p0']!r}", "--origin", *map(repr, origin)], why,
                        wire, capsys)
    for name, v, _ in parameter_cases(DEFAULT):
        expect_send(["params", f"{OPTION[name]}={v!r}"], c.check_parameter_update(**{name: v}), wire, capsys)
    for name in commander.MODES:
        expect_send(["mode", name], "", wire, capsys)
