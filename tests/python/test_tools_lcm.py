"""The operator tools (python -m quadctl send / teleop / monitor) against a running
`quadctl sim --realtime` over LCM, all inside ONE private network namespace; argument checks and
teleop's key handling without one.
"""
import errno
import fcntl
import json
import math
import os
import pty
import select
import shutil
import signal
import struct
import subprocess
import sys
import termios
import textwrap
import time

import pytest

from conftest import REPO

ENV = {**os.environ, "PYTHONPATH": str(REPO / "python") + os.pathsep + os.environ.get("PYTHONPATH", ""),
       "TERM": "xterm"}
PY = sys.executable

# Records, with wall-clock stamps, every velocity and mode command on the wire and the
# controller's state at ~20 Hz, until its stdin closes; then prints JSON.
RECORDER = textwrap.dedent(r"""
    import json, select, sys, time
    import lcm
    from quadctl import lcm_channels as ch
    from quadctl.msgs.quadctl_lcm import controller_state_t, mode_command_t, velocity_command_t
    lc = lcm.LCM(ch.default_url())
    out = {"vel": [], "mode": [], "state": []}
    raw = {}
    def on_vel(c, d):
        m = velocity_command_t.decode(d); out["vel"].append([time.time(), m.vx, m.vy, m.wz])
    def on_mode(c, d):
        out["mode"].append([time.time(), mode_command_t.decode(d).mode])
    def on_state(c, d):
        raw["s"] = d
    lc.subscribe(ch.CMD_VEL, on_vel)
    lc.subscribe(ch.CMD_MODE, on_mode)
    lc.subscribe(ch.CONTROLLER_STATE, on_state)
    print("ready", flush=True)
    last = 0.0
    while True:
        r, _, _ = select.select([lc.fileno(), sys.stdin], [], [], 0.01)
        if sys.stdin in r:
            break
        if lc.fileno() in r:
            lc.handle()
        if "s" in raw and time.time() - last > 0.05:
            m = controller_state_t.decode(raw.pop("s"))
            last = time.time()
            out["state"].append([last, m.mode, list(m.twist_cmd), list(m.base_velocity)])
    print(json.dumps(out), flush=True)
""")


def quadctl(*args):
    return [PY, "-m", "quadctl", *args]


# ---- without a namespace: argument errors exit 2 and send nothing -------------------------------

BAD = [
    (["velocity", "0.5", "0", "0", "--duration", "1"], "beyond the limit"),
    (["velocity", "0", "-0.31", "0", "--duration", "1"], "beyond the limit"),
    (["velocity", "0", "0", "1.5", "--duration", "1"], "beyond the limit"),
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
    (["path", "waypoints", "--points", "0,0"], "2 to 64"),
    (["path", "--file", "/nonexistent/p.yaml"], "No such file"),
]


@pytest.mark.parametrize("argv,text", BAD, ids=[" ".join(a) for a, _ in BAD])
def test_bad_arguments_exit_2_and_send_nothing(argv, text, monkeypatch, capsys):
    from quadctl import commander
    opened = []
    monkeypatch.setattr(commander, "open_lcm", lambda url: opened.append(url))
    assert commander.run(argv) == 2
    err = capsys.readouterr().err
    assert text in err, err
    assert opened == []  # nothing was even connected, let alone sent


def test_bad_path_files(tmp_path, monkeypatch, capsys):
    from quadctl import commander
    monkeypatch.setattr(commander, "open_lcm", lambda url: pytest.fail("LCM opened"))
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


def test_messages_are_built_as_documented(tmp_path, monkeypatch):
    from quadctl import commander
    from quadctl.msgs.quadctl_lcm import parameter_command_t, path_command_t

    class Fake:
        def __init__(self):
            self.sent = []

        def publish(self, channel, data):
            self.sent.append((channel, data))
    fake = Fake()
    monkeypatch.setattr(commander, "open_lcm", lambda url: fake)
    f = tmp_path / "p.yaml"
    f.write_text("type: waypoints\nfrom_start: false\nspeed: 0.25\npoints: [[0, 0], [1, 0], [1, 1]]\n")
    assert commander.run(["path", "--file", str(f)]) == 0
    m = path_command_t.decode(fake.sent[-1][1])
    assert fake.sent[-1][0] == "QUADCTL_CMD_PATH"
    assert (m.type, m.p0, m.num_waypoints, list(m.waypoints_y)) == (4, 0.25, 3, [0.0, 0.0, 1.0])
    assert commander.run(["path", "lemniscate", "--length", "2", "--angular-speed-deg", "15"]) == 0
    m = path_command_t.decode(fake.sent[-1][1])
    assert m.type == 1 and m.p0 == 2.0 and abs(m.p1 - math.radians(15)) < 1e-12
    assert commander.run(["params", "--stiffness", "800"]) == 0
    m = parameter_command_t.decode(fake.sent[-1][1])
    assert m.stiffness == 800.0 and math.isnan(m.step_height) and math.isnan(m.occupancy)
    # --lcm-url before the subcommand is kept
    urls = []
    monkeypatch.setattr(commander, "open_lcm", lambda url: urls.append(url) or fake)
    assert commander.run(["--lcm-url", "memq://", "mode", "stand"]) == 0
    assert urls == ["memq://"]


def test_cli_exit_code_and_help():
    r = subprocess.run(quadctl("send", "velocity", "0.9", "0", "0", "--duration", "1"), env=ENV,
                       capture_output=True, text=True, timeout=30)
    assert r.returncode == 2 and "0.4" in r.stderr, r.stderr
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


# ---- end to end in one namespace ------------------------------------------------------------------

def _spawn_in_pty(ns, argv):
    """(pid, master fd) of argv inside the namespace on a new pseudo-terminal (80x24)."""
    pid, fd = pty.fork()
    if pid == 0:  # child: the pty is its controlling terminal
        try:
            fcntl.ioctl(0, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 80, 0, 0))
            cmd = ns.wrap(argv)
            os.execvpe(cmd[0], cmd, ENV)
        finally:
            os._exit(127)
    return pid, fd


def _read_for(fd, seconds):
    out = b""
    end = time.time() + seconds
    while time.time() < end:
        r, _, _ = select.select([fd], [], [], 0.05)
        if r:
            try:
                chunk = os.read(fd, 65536)
            except OSError as e:
                if e.errno == errno.EIO:
                    break
                raise
            if not chunk:
                break
            out += chunk
    return out.decode(errors="replace")


def _wait(pid, timeout):
    end = time.time() + timeout
    while time.time() < end:
        done, status = os.waitpid(pid, os.WNOHANG)
        if done:
            return os.waitstatus_to_exitcode(status)
        time.sleep(0.05)
    os.kill(pid, signal.SIGKILL)
    os.waitpid(pid, 0)
    raise AssertionError(f"pid {pid} did not exit within {timeout} s")


@pytest.mark.skipif(shutil.which("unshare") is None, reason="unshare not available")
def test_tools_against_running_sim(repo):
    from quadctl import netns
    ok, why = netns.available()
    assert ok, f"cannot make a private network namespace: {why}"
    exe = repo / "build" / "quadctl"
    with netns.Namespace() as ns:
        sim = ns.popen([str(exe), "sim", "--realtime", "--start", "stand", "--quiet",
                        "--set", "controller.velocity_source=command", "--duration", "40"],
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        rec = ns.popen([PY, "-c", RECORDER], env=ENV, stdin=subprocess.PIPE,
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            assert rec.stdout.readline().strip() == "ready"

            def run(*args, timeout=30):
                return ns.run(quadctl(*args), env=ENV, capture_output=True, text=True, timeout=timeout)

            # monitor --once: a snapshot as soon as telemetry flows; wait until standing
            first = run("monitor", "--once", "--timeout", "15")
            assert first.returncode == 0, first.stdout + first.stderr
            assert "mode " in first.stdout and "torque" in first.stdout
            end = time.time() + 15
            snap = first.stdout
            while "mode STAND " not in snap and time.time() < end:
                time.sleep(0.3)
                snap = run("monitor", "--once").stdout
            assert "mode STAND " in snap, snap

            # send mode trot, then drive; monitor --once while driving
            r = run("send", "mode", "trot")
            assert r.returncode == 0, r.stderr
            # at once: in command mode the 0.5 s watchdog returns a gait without commands to stand
            t_drive = time.time()
            drive = ns.popen(quadctl("send", "velocity", "0.2", "0", "0", "--duration", "3"),
                             env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            time.sleep(2.0)
            during = run("monitor", "--once")
            _, drive_err = drive.communicate(timeout=15)
            t_drive_end = time.time()
            assert drive.returncode == 0, drive_err
            assert "mode TROT " in during.stdout, during.stdout
            assert "command v_x +0.200" in during.stdout, during.stdout

            # teleop on a pseudo-terminal: t (trot), w w w w (0.2 m/s), a (0.05 left), then q
            time.sleep(0.3)
            pid, fd = _spawn_in_pty(ns, quadctl("teleop"))
            screen = _read_for(fd, 2.0)
            t_keys = time.time()
            for k in "twwwwa":
                os.write(fd, k.encode())
                time.sleep(0.05)
            screen += _read_for(fd, 1.5)
            t_quit = time.time()
            os.write(fd, b"q")
            screen += _read_for(fd, 2.0)
            teleop_rc = _wait(pid, 10)
            t_exit1 = time.time()
            os.close(fd)
            assert teleop_rc == 0, screen[-2000:]
            assert "quadctl teleop" in screen and "TROT" in screen, screen[-2000:]

            # teleop again, the terminal goes away (SIGHUP) while driving
            pid2, fd2 = _spawn_in_pty(ns, quadctl("teleop"))
            _read_for(fd2, 2.0)
            os.write(fd2, b"ww")
            _read_for(fd2, 0.8)
            t_hup = time.time()
            os.close(fd2)  # hang up
            hup_rc = _wait(pid2, 10)
            time.sleep(0.3)
        finally:
            if rec.poll() is None:
                out, rec_err = rec.communicate("stop\n", timeout=20)
            else:
                out, rec_err = rec.communicate()
            sim.send_signal(signal.SIGINT)
            _, sim_err = sim.communicate(timeout=30)
    assert sim.returncode == 0, sim_err
    rec_data = json.loads(out.strip().splitlines()[-1])
    vel, modes, states = rec_data["vel"], rec_data["mode"], rec_data["state"]

    # send velocity: ~20 Hz for 3 s, then one zero; the robot trotted at about 0.2 m/s
    sent = [v for v in vel if t_drive <= v[0] <= t_drive_end]
    nonzero = [v for v in sent if v[1] == 0.2]
    assert 50 <= len(nonzero) <= 66, len(nonzero)
    assert sent[-1][1:] == [0.0, 0.0, 0.0]
    gaps = [b[0] - a[0] for a, b in zip(nonzero, nonzero[1:])]
    assert max(gaps) < 0.25, max(gaps)  # the watchdog (0.5 s) stays fed
    driving = [s for s in states if t_drive + 1.5 <= s[0] <= t_drive + 3.0]
    assert driving and all(s[1] == 4 for s in driving)  # TROT
    assert all(abs(s[2][0] - 0.2) < 1e-9 for s in driving)
    speed = sum(s[3][0] for s in driving) / len(driving)
    assert 0.1 < speed < 0.3, speed
    assert [m for m in modes if m[0] < t_drive] and modes[0][1] == 3  # the trot request

    # teleop: the trot request, then 0.2 (then 0.2, 0.05) at ~20 Hz, zero on quit
    tele = [v for v in vel if t_keys <= v[0] <= t_exit1]  # the second teleop starts later
    assert any(m[1] == 3 for m in modes if t_keys <= m[0] <= t_quit)
    at = [v for v in tele if abs(v[1] - 0.2) < 1e-9 and abs(v[2] - 0.05) < 1e-9 and v[3] == 0.0]
    assert len(at) >= 15, tele[-30:]  # >= 0.75 s at 20 Hz
    assert tele[-1][1:] == [0.0, 0.0, 0.0]
    assert tele[-2][1:] == [0.2, 0.05, 0.0]  # it drove right up to the quit
    moving = [s for s in states if t_quit - 0.5 <= s[0] <= t_quit]
    assert moving and all(abs(s[2][0] - 0.2) < 1e-9 for s in moving)

    # teleop after the hang-up: it was sending 0.1, and the last message is zero
    hup = [v for v in vel if t_hup - 0.6 <= v[0] <= t_hup + 3.0]
    assert hup_rc == 0
    assert any(abs(v[1] - 0.1) < 1e-9 for v in hup)
    assert hup[-1][1:] == [0.0, 0.0, 0.0] and vel[-1][1:] == [0.0, 0.0, 0.0]


def test_path_designer_sends_the_path_live(tmp_path):
    """python -m quadctl path ... --send: the checked path arrives as a path_command_t."""
    from quadctl import netns
    ok, why = netns.available()
    assert ok, why
    listener = textwrap.dedent("""
        import select, sys, time
        import lcm
        from quadctl import lcm_channels as ch
        from quadctl.msgs.quadctl_lcm import path_command_t
        lc = lcm.LCM(ch.default_url())
        got = []
        lc.subscribe(ch.CMD_PATH, lambda c, d: got.append(path_command_t.decode(d)))
        print("ready", flush=True)
        end = time.time() + 20
        while time.time() < end and not got:
            if select.select([lc.fileno()], [], [], 0.05)[0]:
                lc.handle()
        m = got[0]
        print(m.type, m.p0, m.p1)
    """)
    with netns.Namespace() as ns:
        sub = ns.popen([sys.executable, "-c", listener], env=ENV, stdout=subprocess.PIPE, text=True)
        assert sub.stdout.readline().strip() == "ready"
        r = ns.run([sys.executable, "-m", "quadctl", "path", "circle", "--radius", "1.0", "--speed", "0.2",
                    "--out", str(tmp_path / "c.yaml"), "--no-png", "--send"],
                   env=ENV, capture_output=True, text=True, timeout=60)
        out, _ = sub.communicate(timeout=30)
    assert r.returncode == 0, r.stdout + r.stderr
    t, p0, p1 = out.split()
    assert int(t) == 2 and float(p0) == 1.0 and float(p1) == 0.2  # CIRCLE, radius, speed
