"""The operator tools (python -m quadctl send / teleop / monitor) without a controller or a network
namespace: argument checks (exit 2, nothing sent), the messages send builds, the help, and teleop's
key handling. Live, in one namespace with `quadctl sim --realtime`: test_tools_lcm.py.
"""
import math
import subprocess

import pytest

from quadctl import discovery
from quadctl.msgs.quadctl_lcm import mode_command_t, path_command_t
from tool_terminal import ENV, quadctl

# ---- without a namespace: argument errors exit 2 and send nothing -------------------------------

BAD = [
    (["velocity", "0.5", "0", "0", "--duration", "1"], "vx = 0.5 m/s exceeds the limit 0.36 m/s"),
    (["velocity", "0", "-0.31", "0", "--duration", "1"], "vy = -0.31 m/s exceeds the limit 0.3 m/s"),
    (["velocity", "0", "0", "1.5", "--duration", "1"], "wz = 1.5 rad/s exceeds the limit 0.9 rad/s"),
    (["velocity", "nan", "0", "0", "--duration", "1"], "not a finite number"),
    (["velocity", "0.1", "0", "0", "--duration", "-1"], "must be > 0"),
    (["velocity", "0.1", "0", "0"], "--duration"),
    (["velocity", "0.1", "0", "0", "--duration", "2", "--rate", "1"], "watchdog"),
    (["velocity", "fast", "0", "0", "--duration", "1"], "not a number"),
    (["mode", "run"], "invalid choice"),
    (["params"], "nothing to change"),
    (["params", "--occupancy", "1.0"], "outside (0, 1)"),
    (["params", "--occupancy", "0"], "outside (0, 1)"),
    (["params", "--step-height", "0.5"], "outside [0, 0.3]"),
    (["params", "--stiffness", "inf"], "not a finite number"),
    (["path"], "give a path type"),
    (["path", "circle", "--speed", "0.6"], "exceeds the limit"),
    (["path", "lemniscate", "--length", "4", "--angular-speed-deg", "30"], "exceeds the limit"),
    (["path", "waypoints", "--points", "0,0"], f"2 to {path_command_t.MAX_WAYPOINTS}"),
    (["path", "--file", "/nonexistent/p.yaml"], "No such file"),
]


@pytest.mark.parametrize("argv,text", BAD, ids=[" ".join(a) for a, _ in BAD])
def test_bad_arguments_exit_2_and_send_nothing(argv, text, monkeypatch, capsys):
    from quadctl import commander
    opened = []
    monkeypatch.setattr(discovery, "open_lcm", lambda url: opened.append(url))
    assert commander.run(argv) == 2
    err = capsys.readouterr().err
    assert text in err, err
    assert opened == []  # nothing was even connected, let alone sent


def test_bad_path_files(tmp_path, monkeypatch, capsys):
    from quadctl import commander
    monkeypatch.setattr(discovery, "open_lcm", lambda url: pytest.fail("LCM opened"))
    cases = {
        "type: spiral\nfrom_start: true\n": "unknown path type",
        "type: circle\nfrom_start: true\nradius: 1\nspeed: 0.2\n": "path.start_angle: missing key",
        "type: line\nfrom_start: true\nspeed: 0.2\nradius: 3\n": "path.radius: unknown key",
        "type: line\nfrom_start: yes please\nspeed: 0.2\n": "from_start",
        "type: waypoints\nfrom_start: false\nspeed: 0.2\npoints: [[0, 0], [1]]\n": "points[1]",
        "type: [\n": "not valid YAML",
    }
    for i, (text, want) in enumerate(cases.items()):
        f = tmp_path / f"p{i}.yaml"
        f.write_text(text)
        assert commander.run(["path", "--file", str(f)]) == 2, text
        assert want in capsys.readouterr().err, text


def c_limits():
    from quadctl import _core
    return _core.CommandLimits()


def test_messages_are_built_as_documented(tmp_path, monkeypatch):
    from quadctl import commander
    from quadctl.msgs.quadctl_lcm import parameter_command_t, path_command_t

    class Fake:
        def __init__(self):
            self.sent = []

        def publish(self, channel, data):
            self.sent.append((channel, data))
    fake = Fake()
    monkeypatch.setattr(discovery, "open_lcm", lambda url: fake)
    heard = {}  # the controllers send hears on the URL (test_instances.py runs it live)
    monkeypatch.setattr(discovery, "listen_for_instances", lambda lc, seconds: heard)
    f = tmp_path / "p.yaml"
    f.write_text("type: waypoints\nfrom_start: false\nspeed: 0.25\npoints: [[0, 0], [1, 0], [1, 1]]\n")
    assert commander.run(["path", "--file", str(f)]) == 0
    m = path_command_t.decode(fake.sent[-1][1])
    assert fake.sent[-1][0] == "QUADCTL_CMD_PATH"
    assert (m.type, m.p0, m.num_waypoints, list(m.waypoints_y)) == (path_command_t.WAYPOINTS, 0.25, 3, [0.0, 0.0, 1.0])
    assert commander.run(["path", "lemniscate", "--length", "2", "--angular-speed-deg", "15"]) == 0
    m = path_command_t.decode(fake.sent[-1][1])
    assert m.type == path_command_t.LEMNISCATE and m.p0 == 2.0 and abs(m.p1 - math.radians(15)) < 1e-12
    assert commander.run(["params", "--stiffness", "800"]) == 0
    m = parameter_command_t.decode(fake.sent[-1][1])
    assert m.stiffness == 800.0 and math.isnan(m.step_height) and math.isnan(m.occupancy)
    assert commander.run(["params", "--kx", "0.8", "--ktheta", "4"]) == 0
    m = parameter_command_t.decode(fake.sent[-1][1])
    assert (m.k_x, m.k_theta) == (0.8, 4.0) and math.isnan(m.k_y) and math.isnan(m.stiffness)
    assert commander.run(["params", "--ky", "25"]) == 2  # beyond CommandLimits.max_body_gain
    assert commander.run(["params", "--ky", repr(c_limits().max_body_gain)]) == 0  # (0, max]: max is in
    # --lcm-url before the subcommand is kept
    urls = []
    monkeypatch.setattr(discovery, "open_lcm", lambda url: urls.append(url) or fake)
    assert commander.run(["--lcm-url", "memq://", "mode", "stand"]) == 0
    assert urls == ["memq://"]
    # the target: any (0) when one controller is heard, --instance's when given, refused for two heard
    heard.update({3: 100})
    assert commander.run(["mode", "stand"]) == 0 and mode_command_t.decode(fake.sent[-1][1]).target == 0
    assert commander.run(["mode", "stand", "--instance", "3"]) == 0
    assert mode_command_t.decode(fake.sent[-1][1]).target == 3
    heard.update({4: 90})
    n = len(fake.sent)
    assert commander.run(["params", "--kx", "0.8"]) == 2 and len(fake.sent) == n
    assert commander.run(["--instance", "4", "params", "--kx", "0.8"]) == 0
    assert parameter_command_t.decode(fake.sent[-1][1]).target == 4


def test_cli_exit_code_and_help():
    r = subprocess.run(quadctl("send", "velocity", "0.9", "0", "0", "--duration", "1"), env=ENV,
                       capture_output=True, text=True, timeout=30)
    assert r.returncode == 2 and "0.36" in r.stderr, r.stderr
    for tool in (["send", "velocity"], ["send", "path", "circle"], ["teleop"], ["monitor"]):
        r = subprocess.run(quadctl(*tool, "--help"), env=ENV, capture_output=True, text=True, timeout=30)
        assert r.returncode == 0 and "usage:" in r.stdout, (tool, r.stderr)


# ---- teleop's key handling ------------------------------------------------------------------------

def test_teleop_keys():
    import curses

    from quadctl.teleop import TeleopState, handle_key
    s = TeleopState(limits=(0.4, 0.3, 1.0))
    for k in "wwww":
        s = handle_key(s, k)
    assert s.vx == pytest.approx(0.2)
    s = handle_key(s, curses.KEY_UP)
    assert s.vx == pytest.approx(0.25)
    for _ in range(10):
        s = handle_key(s, "w")
    assert s.vx == pytest.approx(0.4) and s.message == "at the limit"  # clamped
    s = handle_key(s, curses.KEY_DOWN)
    assert s.vx == pytest.approx(0.35)
    s = handle_key(handle_key(s, "a"), "a")
    assert s.vy == pytest.approx(0.1)
    s = handle_key(s, "d")
    assert s.vy == pytest.approx(0.05)
    s = handle_key(s, curses.KEY_LEFT)
    assert s.wz == pytest.approx(0.1)
    s = handle_key(handle_key(s, curses.KEY_RIGHT), "c")
    assert s.wz == pytest.approx(-0.1)
    stopped = handle_key(s, " ")
    assert (stopped.vx, stopped.vy, stopped.wz) == (0.0, 0.0, 0.0) and not stopped.quit
    assert handle_key(s, "t").mode_request == "trot"
    assert handle_key(s, "k").mode_request == "walk"
    assert handle_key(s, "g").mode_request == "stand"
    assert handle_key(s, "r").mode_request == "resume"
    assert handle_key(handle_key(s, "t"), "w").mode_request is None  # sent once only
    e = handle_key(s, "x")
    assert e.mode_request == "estop" and (e.vx, e.vy, e.wz) == (0.0, 0.0, 0.0)
    for k in ("q", 27, 3):
        q = handle_key(s, k)
        assert q.quit and (q.vx, q.vy, q.wz) == (0.0, 0.0, 0.0)
    assert handle_key(s, "?") == s and handle_key(s, -1) == s  # unknown keys and timeouts
    assert s.vx == pytest.approx(0.35)  # the input state is never changed

