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
import re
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

from conftest import tool_env
from quadctl.msgs.quadctl_lcm import controller_state_t, mode_command_t, path_command_t

ENV = tool_env(TERM="xterm")
PY = sys.executable

# Records, with wall-clock stamps, every velocity and mode command and status event on the wire,
# and the controller's state at ~20 Hz (every controller_state_t is decoded: the foot reference's
# height range over each 50 ms window is kept, for the step height). Answers "dump SINCE" on stdin
# with one JSON line of what it recorded from wall time SINCE on; "stop" ends it.
RECORDER = textwrap.dedent(r"""
    import json, select, sys, time
    import lcm
    from quadctl import lcm_channels as ch
    from quadctl.msgs.quadctl_lcm import (controller_state_t, mode_command_t, status_t,
                                          velocity_command_t)
    lc = lcm.LCM(ch.default_url())
    out = {"vel": [], "mode": [], "state": [], "status": []}
    win = {}
    def on_vel(c, d):
        m = velocity_command_t.decode(d); out["vel"].append([time.time(), m.vx, m.vy, m.wz])
    def on_mode(c, d):
        out["mode"].append([time.time(), mode_command_t.decode(d).mode])
    def on_status(c, d):
        s = status_t.decode(d); out["status"].append([time.time(), s.severity, s.mode, s.code, s.text])
    def on_state(c, d):
        m = controller_state_t.decode(d)
        z = [m.foot_des[leg][2] for leg in range(4)]
        win["zmax"] = [max(a, b) for a, b in zip(win.get("zmax", z), z)]
        win["zmin"] = [min(a, b) for a, b in zip(win.get("zmin", z), z)]
        win["m"] = m
    lc.subscribe(ch.CMD_VEL, on_vel)
    lc.subscribe(ch.CMD_MODE, on_mode)
    lc.subscribe(ch.STATUS, on_status)
    lc.subscribe(ch.CONTROLLER_STATE, on_state)
    print("ready", flush=True)
    last = 0.0
    while True:
        r, _, _ = select.select([lc.fileno(), sys.stdin], [], [], 0.01)
        # every message waiting first, so that a dump holds all that arrived before it was asked for
        # (after a stall too)
        for _ in range(100000):
            if lc.handle_timeout(0) <= 0:
                break
        if "m" in win and time.time() - last > 0.05:
            m = win["m"]
            last = time.time()
            out["state"].append({"t": last, "ut": m.utime * 1e-6, "mode": m.mode, "gait": m.gait,
                                 "source": m.velocity_source,
                                 "twist": list(m.twist_cmd), "vel": list(m.base_velocity),
                                 "xy": [m.x, m.y], "ref": list(m.ref_position),
                                 "ref_vel": list(m.ref_velocity), "kp": list(m.kp[:3]),
                                 "kd": list(m.kd[:3]), "zmax": win["zmax"], "zmin": win["zmin"]})
            win.clear()
        if sys.stdin in r:
            cmd = sys.stdin.readline().split()
            if not cmd or cmd[0] == "stop":
                break
            since = float(cmd[1])
            print(json.dumps({k: [e for e in v if e[0] >= since] if k != "state" else
                              [e for e in v if e["t"] >= since] for k, v in out.items()}), flush=True)
""")

def quadctl(*args):
    return [PY, "-m", "quadctl", *args]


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
    monkeypatch.setattr(commander, "open_lcm", lambda url: fake)
    heard = {}  # the controllers send hears on the URL (test_instances.py runs it live)
    monkeypatch.setattr(commander, "listen_for_instances", lambda lc, seconds: heard)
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
    monkeypatch.setattr(commander, "open_lcm", lambda url: urls.append(url) or fake)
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


# ---- monitor without a controller -----------------------------------------------------------------

def test_monitor_without_a_sim():
    """No controller: `monitor --once` says so and exits 1; the live loop says "no telemetry for
    N s" in every frame; `monitor | head` stops with a one-line message (exit 2), no traceback."""
    from quadctl import netns
    ok, why = netns.available()
    assert ok, why
    with netns.Namespace() as ns:
        once = ns.run(quadctl("monitor", "--once", "--timeout", "1"), env=ENV, capture_output=True,
                      text=True, timeout=30)
        loop = ns.run(quadctl("monitor", "--duration", "1"), env=ENV, capture_output=True, text=True,
                      timeout=30)
        head = ns.popen(quadctl("monitor", "--rate", "20"), env=ENV, stdout=subprocess.PIPE,
                        stderr=subprocess.PIPE, text=True)
        first = [head.stdout.readline() for _ in range(3)]
        head.stdout.close()  # as `head -3` does
        head.wait(timeout=10)
        head_err = head.stderr.read()
    assert once.returncode == 1, once.stderr
    assert once.stdout.strip() == "no telemetry on QUADCTL_CONTROLLER_STATE for 1 s (url udpm://239.255.76.67:7667?ttl=0)"
    assert loop.returncode == 0, loop.stderr
    frames = [f.splitlines() for f in loop.stdout.split("\n\n") if f.strip()]
    assert 3 <= len(frames) <= 11  # 10 Hz for 1 s (fewer on a loaded machine)
    ages = []
    for f in frames:
        assert f[0] == "quadctl monitor  udpm://239.255.76.67:7667?ttl=0" and f[2] == "status -", f
        m = re.fullmatch(r"no telemetry for (\d+\.\d) s \(is quadctl sim running, with LCM on the URL above\?\)",
                         f[1])
        assert m, f
        ages.append(float(m[1]))
    assert ages == sorted(ages) and ages[-1] >= 0.8
    assert max(len(line) for f in frames for line in f) <= 80
    assert first[0].startswith("quadctl monitor") and "no telemetry" in first[1]
    assert head.returncode == 2, head_err
    assert head_err.strip() == "python -m quadctl monitor: error: output closed (broken pipe), stopped", head_err


def test_monitor_survives_malformed_telemetry():
    """Garbage on the telemetry channels is counted and shown, never a traceback."""
    from quadctl import netns
    ok, why = netns.available()
    assert ok, why
    spam = ("import lcm, time\n"
            "from quadctl import lcm_channels as ch\n"
            "lc = lcm.LCM(ch.default_url())\n"
            "while True:  # until stopped\n"
            "    for c in (ch.STATUS, ch.CONTROLLER_STATE, ch.TIMING):\n"
            "        lc.publish(c, b'not an lcm message')\n"
            "    print('sending', flush=True)\n"
            "    time.sleep(0.02)\n")
    with netns.Namespace() as ns:
        junk = ns.popen([sys.executable, "-c", spam], env=ENV, stdout=subprocess.PIPE, text=True)
        try:
            assert junk.stdout.readline() == "sending\n"
            mon = ns.run(quadctl("monitor", "--duration", "1"), env=ENV, capture_output=True, text=True,
                         timeout=30)
        finally:
            junk.kill()
            junk.wait(timeout=10)
    assert mon.returncode == 0, mon.stderr
    assert "Traceback" not in mon.stderr
    assert re.search(r"!! \d+ telemetry messages did not decode \(skipped\)", mon.stdout), mon.stdout[-800:]


# ---- end to end in one namespace ------------------------------------------------------------------

def _spawn_in_pty(ns, argv):
    """(pid, master fd) of argv inside the namespace on a new pseudo-terminal (80x24) that is its
    controlling terminal (closing the master sends it SIGHUP)."""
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


class Terminal:
    """The master side of a pseudo-terminal and everything read from it. until() waits on what
    the screen shows, not for a fixed time, which keeps the tests right on a loaded machine."""

    def __init__(self, fd):
        self.fd, self.raw = fd, ""

    def read_for(self, seconds):
        self.raw += _read_for(self.fd, seconds)

    def screen(self):
        screen = Screen()  # the whole output again: curses only redraws what changed
        screen.feed(self.raw)
        return screen

    def until(self, pred, timeout, what):
        """The screen once pred(its text) holds; an AssertionError showing it after timeout s."""
        end = time.time() + timeout
        while True:
            self.read_for(0.1)
            screen = self.screen()
            text = "\n".join(screen.lines())
            if pred(text):
                return screen
            if time.time() > end:
                raise AssertionError(f"not shown within {timeout} s: {what}\n{text}")

    def until_teleop_up(self):
        return self.until(lambda text: text.startswith("quadctl teleop"), 30, "teleop's first screen")

    def until_robot_seen(self):
        """Teleop shows the controller's telemetry: the controller is up and listening (a key typed
        before it would be sent to nobody)."""
        return self.until(lambda text: "robot     mode" in text, 60, "the robot's telemetry in teleop")

    def drive(self, keys, vx):
        """Types keys at teleop, waits until it shows v_x commanded, then lets it send a few times."""
        os.write(self.fd, keys)
        self.until(lambda text: f"command   v_x {vx:+.2f}" in text, 30, f"v_x {vx:.2f} commanded")
        self.read_for(0.3)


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


class Screen:
    """What a terminal shows after the given output: enough of VT100/xterm for curses (cursor
    addressing and moves, erase in line / display, erase / repeat / insert / delete characters);
    attributes, modes and character sets are ignored."""

    CSI = re.compile(r"\x1b\[([?>=]?)([\d;]*)([ -/]*)([@-~])")

    def __init__(self, rows=24, cols=80):
        self.rows, self.cols = rows, cols
        self.grid = [[" "] * cols for _ in range(rows)]
        self.y = self.x = 0
        self.last = " "

    def _put(self, ch):
        if self.x >= self.cols:
            self.x, self.y = 0, min(self.y + 1, self.rows - 1)
        self.grid[self.y][self.x] = ch
        self.last = ch
        self.x += 1

    def feed(self, text):
        i = 0
        while i < len(text):
            c = text[i]
            if c == "\x1b":
                m = self.CSI.match(text, i)
                if m:
                    self._csi(m.group(1), [int(v) if v else None for v in m.group(2).split(";")], m.group(4))
                    i = m.end()
                    continue
                nxt = text[i + 1:i + 2]
                i += 3 if nxt in ("(", ")", "*", "+", "#") else 2  # charset designations and the like
                if nxt == "M":
                    self.y = max(0, self.y - 1)
                continue
            if c == "\r":
                self.x = 0
            elif c == "\n":
                self.y = min(self.y + 1, self.rows - 1)
            elif c == "\b":
                self.x = max(0, self.x - 1)
            elif c == "\t":
                self.x = min(self.cols - 1, (self.x // 8 + 1) * 8)
            elif c >= " ":
                self._put(c)
            i += 1

    def _csi(self, private, args, final):
        n = args[0] if args and args[0] is not None else None
        one = n or 1
        row = self.grid[self.y]
        if private:
            return  # modes (?1049h, ?25l, ...)
        if final in "Hf":
            self.y = min(self.rows - 1, (n or 1) - 1)
            self.x = min(self.cols - 1, ((args[1] if len(args) > 1 and args[1] else 1) - 1))
        elif final == "A":
            self.y = max(0, self.y - one)
        elif final == "B":
            self.y = min(self.rows - 1, self.y + one)
        elif final == "C":
            self.x = min(self.cols - 1, self.x + one)
        elif final == "D":
            self.x = max(0, self.x - one)
        elif final == "G":
            self.x = min(self.cols - 1, one - 1)
        elif final == "d":
            self.y = min(self.rows - 1, one - 1)
        elif final == "K":
            lo, hi = {0: (self.x, self.cols), 1: (0, self.x + 1), 2: (0, self.cols)}[n or 0]
            row[lo:hi] = [" "] * (hi - lo)
        elif final == "J":
            if (n or 0) == 0:
                row[self.x:] = [" "] * (self.cols - self.x)
                rows = range(self.y + 1, self.rows)
            else:
                rows = range(self.rows) if n == 2 else range(self.y)
            for r in rows:
                self.grid[r] = [" "] * self.cols
        elif final == "X":
            end = min(self.cols, self.x + one)
            row[self.x:end] = [" "] * (end - self.x)
        elif final == "b":
            for _ in range(one):
                self._put(self.last)
        elif final == "@":
            row[self.x:self.x] = [" "] * one
            del row[self.cols:]
        elif final == "P":
            del row[self.x:self.x + one]
            row += [" "] * (self.cols - len(row))

    def lines(self):
        return ["".join(r).rstrip() for r in self.grid]


MODE = {name: getattr(controller_state_t, "MODE_" + name)
        for name in ("PASSIVE", "STAND_UP", "STAND", "WALK", "TROT", "LIE_DOWN", "DAMPING")}


class Live:
    """One `quadctl sim --realtime` (standing, velocity commands) and the recorder in one namespace."""

    def __init__(self, ns, sim, rec):
        self.ns, self.sim, self.rec = ns, sim, rec

    def run(self, *args, timeout=30):
        return self.ns.run(quadctl(*args), env=ENV, capture_output=True, text=True, timeout=timeout)

    def popen(self, *args):
        """Starts `ARGS` with SIGINT ignored, as a shell starts a background job (and as a test runner
        may have been started): a tool stopped with SIGINT must reset it."""
        return self.ns.popen(quadctl(*args), env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                             preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN))

    def send(self, *args):
        """Runs `send ARGS`; the wall time just before it."""
        t = time.time()
        r = self.run("send", *args)
        assert r.returncode == 0, r.stderr
        return t

    def dump(self, since=0.0):
        self.rec.stdin.write(f"dump {since!r}\n")
        self.rec.stdin.flush()
        return json.loads(self.rec.stdout.readline())

    # Bounds of the waits below: generous, for a loaded machine (a wait ends as soon as what it
    # waits for is there, and it looks at everything recorded since `since`, so a short-lived state
    # is not missed).
    @staticmethod
    def until(take, what, timeout=20):
        """take() again and again until it returns something true (within timeout s); that value.
        `what`: what is awaited, for the failure (a string, or a function giving one)."""
        end = time.time() + timeout
        while not (got := take()):
            assert time.time() < end, f"not within {timeout} s: " + (what() if callable(what) else what)
            time.sleep(0.05)
        return got

    def wait(self, pred, since, timeout=20):
        """The first state recorded from `since` on that satisfies pred (within timeout s)."""
        def seen():
            states = self.dump(since)["state"]
            return f"such a state; modes seen {sorted({x['mode'] for x in states})}, last {states[-1:]}"
        return self.until(lambda: next((s for s in self.dump(since)["state"] if pred(s)), None), seen,
                          timeout)

    def wait_sending(self, since, timeout=20):
        """Until a few velocity commands sent from `since` on have arrived."""
        self.until(lambda: len(self.dump(since)["vel"]) >= 3, "velocity commands", timeout)

    def velocities_until_zero(self, since, zeros=1, timeout=20):
        """The velocity commands recorded from `since` on, once the last `zeros` of them are zero."""
        def zeros_last():
            vel = self.dump(since)["vel"]
            return vel if len(vel) >= zeros and all(v[1:] == [0.0, 0.0, 0.0] for v in vel[-zeros:]) else None
        return self.until(zeros_last, lambda: f"{zeros} zero velocities last: {self.dump(since)['vel'][-5:]}",
                          timeout)

    def wait_mode(self, mode, since, timeout=20):
        return self.wait(lambda s: s["mode"] == MODE[mode], since, timeout)

    def latest(self):
        """The state recorded last (waiting for one after a stall)."""
        since = time.time() - 1.0
        self.wait(lambda s: True, since)
        return self.dump(since)["state"][-1]

    def status(self, since, code):
        return [e for e in self.dump(since)["status"] if e[3] == code]


@pytest.fixture(scope="module")
def live(repo):
    from quadctl import netns
    if shutil.which("unshare") is None:
        pytest.skip("unshare not available")
    ok, why = netns.available()
    assert ok, f"cannot make a private network namespace: {why}"
    with netns.Namespace() as ns:
        sim = ns.popen([str(repo / "build" / "quadctl"), "sim", "--realtime", "--start", "stand", "--quiet",
                        "--set", "controller.velocity_source=command",
                        # the watchdog at 1.5 s, not 0.5: a Python sender starved for half a second
                        # on a loaded test machine must not stop the gait under test (the watchdog's
                        # own tests: test_lcm_commanding.py and the C++ controller tests)
                        "--set", "safety.command_timeout=1.5",
                        # the step curve as planned: test_send_params_and_velocity checks the step
                        # height sent exactly (recovery, ours, raises and turns the swing, Eq. R1/R3)
                        "--set", "recovery.enabled=false", "--duration", "3600"],  # SIGINT ends it
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        rec = ns.popen([PY, "-c", RECORDER], env=ENV, stdin=subprocess.PIPE,
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            assert rec.stdout.readline().strip() == "ready"
            lv = Live(ns, sim, rec)
            # monitor --once: a snapshot as soon as telemetry flows
            first = lv.run("monitor", "--once", "--timeout", "15")
            assert first.returncode == 0, first.stdout + first.stderr
            assert "mode " in first.stdout and "torque" in first.stdout
            lv.wait_mode("STAND", since=0.0)
            yield lv
        finally:
            if rec.poll() is None:
                rec.communicate("stop\n", timeout=20)
            sim.send_signal(signal.SIGINT)
            _, sim_err = sim.communicate(timeout=30)
    assert sim.returncode == 0, sim_err


def test_send_mode_walk_stand_lie_down_estop_resume(live):
    """Every `send mode` request, seen in the telemetry's mode (and the status events)."""
    # walk, with velocity commands from before the gait starts (the watchdog stays fed)
    t = time.time()
    drive = live.popen("send", "velocity", "0.1", "0", "0", "--duration", "60")  # ended below
    live.wait_sending(t)
    t = live.send("mode", "walk")
    s = live.wait_mode("WALK", since=t)
    assert s["gait"] == controller_state_t.GAIT_STATIC_WALK
    live.wait(lambda x: x["t"] > s["t"] + 1.0, since=s["t"])  # 1 s of walking
    walking = live.dump(s["t"])["state"]
    assert len(walking) > 5 and all(x["mode"] == MODE["WALK"] for x in walking)
    assert any(abs(x["twist"][0] - 0.1) < 1e-9 for x in walking)
    # stand while the velocity commands still flow: the request stops the gait, not the watchdog
    t = live.send("mode", "stand")
    s = live.wait_mode("STAND", since=t)
    live.until(lambda: any(v[0] > s["t"] + 0.2 and v[1] == 0.1 for v in live.dump(s["t"])["vel"]),
               "velocity commands after the robot stood (they stopped before it)")
    assert drive.poll() is None, "stood only when the velocity commands stopped"
    drive.send_signal(signal.SIGTERM)  # its zero on the way out
    _, err = drive.communicate(timeout=15)
    assert drive.returncode == 130 and "then zero (interrupted)" in err, err
    assert not live.status(t, "watchdog")
    # lie down: LIE_DOWN, then PASSIVE once down (2 s)
    t = live.send("mode", "lie-down")
    live.wait_mode("LIE_DOWN", since=t)
    live.wait_mode("PASSIVE", since=t)
    # e-stop: DAMPING, latched: a stand request is ignored until resume
    t = live.send("mode", "estop")
    live.wait_mode("DAMPING", since=t)
    assert live.status(t, "estop")
    t = live.send("mode", "stand")
    live.until(lambda: any("send resume first" in e[4] for e in live.status(t, "ignored")),
               "an 'ignored' status for the stand request in damping")
    time.sleep(0.5)
    assert {x["mode"] for x in live.dump(t)["state"]} == {MODE["DAMPING"]}
    t = live.send("mode", "resume")
    live.wait_mode("PASSIVE", since=t)
    assert live.status(t, "resume")
    t = live.send("mode", "stand")
    live.wait_mode("STAND_UP", since=t)
    live.wait_mode("STAND", since=t)


def _trot_while_driving(live, vx, seconds):
    """send velocity VX for `seconds` with a trot requested once the commands flow; (t_drive, the
    first trotting state's time, t_end, how many commands the sender says it sent)."""
    t_drive = time.time()
    drive = live.popen("send", "velocity", str(vx), "0", "0", "--duration", str(seconds))
    live.wait_sending(t_drive)
    t_trot = live.wait_mode("TROT", since=live.send("mode", "trot"))["t"]
    _, err = drive.communicate(timeout=seconds + 15)
    assert drive.returncode == 0, err
    m = re.search(rf"sent velocity \({vx:g}, 0, 0\) (\d+) times at 20 Hz, then zero", err)
    assert m, err
    return t_drive, t_trot, time.time(), int(m[1])


def test_send_params_and_velocity(live):
    """send params: the gains show at once in the joint gains kp = diag(J^T K J), kd = diag(J^T B J);
    the step height in the foot reference of the next gait. send velocity: ~20 Hz, then zero."""
    live.wait_mode("STAND", since=0.0)
    before = live.latest()
    t = live.send("params", "--stiffness", "500", "--damping", "22")
    live.wait(lambda s: s["kp"][2] < 0.75 * before["kp"][2], since=t)
    time.sleep(0.3)
    soft = live.latest()
    # the calf's column of J is the calf's length whatever the pose: its gains scale exactly; hip and
    # thigh roughly (J changes as the legs settle, softer)
    assert soft["kp"][2] / before["kp"][2] == pytest.approx(0.5, rel=1e-6), (soft, before)
    assert soft["kd"][2] / before["kd"][2] == pytest.approx(0.5, rel=1e-6), (soft, before)
    for j in range(2):
        assert soft["kp"][j] / before["kp"][j] == pytest.approx(0.5, rel=0.2), (soft, before)
        assert soft["kd"][j] / before["kd"][j] == pytest.approx(0.5, rel=0.2), (soft, before)
    assert any(e[4] == "parameters updated" for e in live.status(t, "parameters"))
    t = live.send("params", "--stiffness", "1000", "--damping", "44", "--step-height", "0.04")
    live.wait(lambda s: s["kp"][2] == pytest.approx(before["kp"][2], rel=1e-6), since=t)

    t_drive, t_trot, t_end, n_sent = _trot_while_driving(live, 0.2, 4.0)
    vel = live.velocities_until_zero(t_drive)
    states = live.dump(t_drive)["state"]
    # send velocity: ~20 Hz for 4 s (fewer when the sender runs late: it skips rather than bursts),
    # then one zero; all of them arrive (the odd UDP datagram may be lost)
    assert 60 <= n_sent <= 81, n_sent
    nonzero = [v for v in vel if v[1] == 0.2]
    assert n_sent - 2 <= len(nonzero) <= n_sent, (len(nonzero), n_sent)
    assert vel[-2][1] == 0.2  # one zero at the end
    gaps = sorted(b[0] - a[0] for a, b in zip(nonzero, nonzero[1:]))
    assert 0.04 < gaps[len(gaps) // 2] < 0.065, gaps  # 20 Hz
    assert gaps[-1] < 0.5, gaps[-1]  # the watchdog (0.5 s by default) stays fed
    # trotting at about 0.2 m/s
    driving = [s for s in states if t_trot + 1.0 <= s["t"] <= nonzero[-1][0]]
    assert len(driving) > 15 and all(s["mode"] == MODE["TROT"] for s in driving)
    assert all(abs(s["twist"][0] - 0.2) < 1e-9 for s in driving)
    speed = sum(s["vel"][0] for s in driving) / len(driving)
    assert 0.1 < speed < 0.3, speed
    # the new step height: the feet's reference rises 0.04 m (not the configured 0.06)
    zmax = [max(s["zmax"][leg] for s in driving) for leg in range(4)]
    zmin = [min(s["zmin"][leg] for s in driving) for leg in range(4)]
    for leg in range(4):
        assert zmax[leg] - zmin[leg] == pytest.approx(0.04, abs=0.004), (zmax, zmin)
    # after the commands stop the watchdog brings it back to stand; restore the step height there
    live.wait_mode("STAND", since=t_end)
    t = live.send("params", "--step-height", "0.06")
    assert live.status(t, "parameters")


MONITOR_LINES = {  # the dashboard lines that carry values, as regular expressions
    "mode": r"mode TROT\s+gait trot\s+velocity source path",
    "path": r"path  error\s+(?P<err>[\d.]+) cm   ref \((?P<rx>[-+\d.]+), (?P<ry>[-+\d.]+)\) m"
            r"   step frequency (?P<f>[\d.]+) Hz",
    "timing": r"timing compute mean\s+(?P<mean>\d+) us   max\s+(?P<max>\d+) us   period error max\s+"
              r"(?P<per>[-+\d.]+) ms\n       overruns (?P<over>\d+)   timing_t received at (?P<hz>\d+) Hz "
              r"\(last (?P<n>\d+), (?P<span>[\d.]+) s\)",
    "speed": r"speed measured v_x (?P<vx>[-+\d.]+)  v_y (?P<vy>[-+\d.]+) m/s   \|v\| (?P<v>[\d.]+) m/s\n"
             r"      command  v_x (?P<cx>[-+\d.]+)  v_y (?P<cy>[-+\d.]+) m/s   w_z (?P<cw>[-+\d.]+) rad/s",
    "status": r"status\s+(?P<t>[\d.]+) s  INFO  parameters: \w",
}
LEG_LINE = (r"{leg}\s+(?P<phase>[\d.]+)\s+(?P<sup>[S-])\s+(?P<cont>[C-])\s+(?P<d>[-\d.]+) cm\s+"
            r"(?P<ex>[-+\d.]+)\s+(?P<ey>[-+\d.]+)\s+(?P<ez>[-+\d.]+)\s+(?P<e>[\d.]+)")
TORQUE_LINE = r"  {leg}\s+" + r"\s+".join(rf"{j}\s+(?P<{j}>[\d.]+)/(?P<{j}_lim>[\d.]+)!?"
                                         for j in ("hip", "thigh", "calf"))


def test_send_path_and_the_monitor_loop(live):
    """send path: the telemetry switches to the path follower and its reference p_d moves along
    the circle at the commanded speed; `monitor` meanwhile shows it with values (and a status event
    sent while it runs), and stops cleanly on Ctrl-C."""
    live.wait_mode("STAND", since=0.0)
    t = live.send("path", "circle", "--radius", "0.5", "--speed", "0.15")
    live.wait(lambda s: s["source"] == controller_state_t.SOURCE_PATH, since=t)
    assert live.status(t, "velocity_source")
    t_trot = live.send("mode", "trot")
    live.wait_mode("TROT", since=t_trot)
    time.sleep(0.5)
    # the monitor until Ctrl-C; a status event once it draws, then frames until one shows it (and
    # 1 s of frames at least)
    mon = live.popen("monitor")

    def next_frame(deadline):
        lines = []
        while not lines or lines[-1] != "\n":
            assert time.time() < deadline, "the monitor stopped drawing: " + "".join(lines)
            lines.append(mon.stdout.readline())
            assert lines[-1], "the monitor ended: " + mon.stderr.read()
        return "".join(lines[:-1])

    deadline = time.time() + 30
    frames = [next_frame(deadline)]
    t_params = live.send("params", "--damping", "44")
    while not (re.search(MONITOR_LINES["status"], frames[-1]) and len(frames) >= 10):
        frames.append(next_frame(deadline))
    t_mon = time.time()
    mon.send_signal(signal.SIGINT)
    _, mon_err = mon.communicate(timeout=30)
    time.sleep(0.5)
    states = [s for s in live.dump(t_trot + 0.5)["state"] if s["mode"] == MODE["TROT"]]
    t_stand = live.send("mode", "stand")
    live.wait_mode("STAND", since=t_stand)

    # p_d moves along a circle of radius 0.5 m at 0.15 m/s; the robot follows it
    assert len(states) > 30 and all(s["source"] == controller_state_t.SOURCE_PATH for s in states)
    assert all(math.hypot(*s["ref_vel"]) == pytest.approx(0.15, rel=1e-6) for s in states)
    dt = states[-1]["ut"] - states[0]["ut"]  # controller time
    heading = [math.atan2(s["ref_vel"][1], s["ref_vel"][0]) for s in states]
    turned = sum((b - a + math.pi) % (2 * math.pi) - math.pi for a, b in zip(heading, heading[1:]))
    assert abs(turned) == pytest.approx(0.3 * dt, rel=1e-3)  # speed / radius = 0.3 rad/s
    moved = math.dist(states[0]["ref"], states[-1]["ref"])
    assert moved == pytest.approx(abs(2 * 0.5 * math.sin(0.15 * dt / (2 * 0.5))), rel=1e-3)  # the chord
    assert max(math.dist(s["ref"], s["xy"]) for s in states) < 0.2

    # monitor: frames of the dashboard (not a terminal: separated by blank lines), with values
    assert mon.returncode == 0, mon_err
    last = frames[-1]
    found = {k: re.search(v, last) for k, v in MONITOR_LINES.items()}
    assert all(found.values()), (found, last)
    assert float(found["path"]["err"]) < 15 and 1.0 <= float(found["path"]["f"]) <= 2.0
    ref_shown = (float(found["path"]["rx"]), float(found["path"]["ry"]))
    during = [s for s in states if t_mon - 3.0 <= s["t"] <= t_mon + 1.0]
    assert min(math.dist(ref_shown, s["ref"]) for s in during) < 0.02  # the reference of that time
    # wall-clock figures: only their consistency is checked (a shared VM preempts a tick now and
    # then for a 4 ms scheduler slice)
    assert 0 < int(found["timing"]["mean"]) <= int(found["timing"]["max"])
    assert int(found["timing"]["mean"]) < 1000
    assert 100 < int(found["timing"]["hz"]) < 1300 and 0.5 <= float(found["timing"]["span"]) <= 1.0  # 1 kHz
    sp = found["speed"]
    assert float(sp["v"]) == pytest.approx(math.hypot(float(sp["vx"]), float(sp["vy"])), abs=0.002)
    assert 0 < float(sp["v"]) < 0.4 and abs(float(sp["cw"])) > 0  # it turns along the circle
    assert max(len(line) for line in last.splitlines()) <= 80  # fits an 80-column terminal
    status_t = float(found["status"]["t"])  # controller time of the event, as the recorder saw it
    assert live.status(t_params, "parameters") and status_t > 0
    thigh_torques = []
    for leg in ("FR", "FL", "RR", "RL"):
        m = re.search(LEG_LINE.format(leg=leg), last)
        assert m, (leg, last)
        assert 0 <= float(m["phase"]) < 1 and 0 <= float(m["d"]) <= 18.0 and float(m["e"]) < 150
        e = [float(m[k]) for k in ("ex", "ey", "ez")]
        assert float(m["e"]) == pytest.approx(math.hypot(*e), abs=0.15)  # |e| of the x / y / z shown
        tq = re.search(TORQUE_LINE.format(leg=leg), last)
        assert tq, (leg, last)
        assert [float(tq[j + "_lim"]) for j in ("hip", "thigh", "calf")] == [23.7, 23.7, 35.55]
        assert 0 <= float(tq["thigh"]) <= 23.7  # |tau| may pass through 0.0 at the instant shown
        thigh_torques.append(float(tq["thigh"]))
    assert max(thigh_torques) > 0  # the legs carry the robot
    phases = {float(re.search(LEG_LINE.format(leg=leg), f)["phase"]) for f in frames for leg in ("FR",)}
    assert len(phases) >= 4  # the gait runs between frames


def test_teleop_drives_and_shows_the_speed(live):
    """teleop on a pseudo-terminal: t (trot), w w w w (0.2 m/s), a (0.05 left), then q. The screen
    shows the command, the controller's twist and the measured speed."""
    pid, fd = _spawn_in_pty(live.ns, quadctl("teleop"))
    term = Terminal(fd)
    term.until_teleop_up()
    t_keys = time.time()
    for k in "twwwwa":
        os.write(fd, k.encode())
        time.sleep(0.05)
    sent = r"command   v_x \+0\.20 m/s   v_y \+0\.05 m/s   w_z \+0\.00 rad/s   sent (\d+)"
    twist = r"twist     v_x \+0\.20   v_y \+0\.05   w_z \+0\.00   \(controller\)"
    screen = term.until(lambda text: re.search(sent, text) and re.search(twist, text)
                         and "mode TROT" in text, 30, "the command, the controller's twist, the trot")
    n = int(re.search(sent, "\n".join(screen.lines()))[1])
    screen = term.until(lambda text: int(re.search(sent, text)[1]) >= max(40, n + 16), 30,
                         "0.8 s more of trotting at the command")
    shown = screen.lines()
    t_quit = time.time()
    os.write(fd, b"q")
    _read_for(fd, 2.0)
    rc = _wait(pid, 10)
    os.close(fd)
    assert rc == 0, "\n".join(shown)
    text = "\n".join(shown)
    assert shown[0].startswith("quadctl teleop"), text
    assert "limits    |v_x| 0.36 m/s   |v_y| 0.3 m/s   |w_z| 0.9 rad/s" in text, text
    assert max(len(line) for line in shown) < 79  # nothing cut off at the 79 columns drawn
    assert "robot     mode TROT   source command" in text, text
    assert re.search(r"twist     v_x \+0\.20   v_y \+0\.05   w_z \+0\.00   \(controller\)", text), text
    m = re.search(r"measured  v_x (?P<vx>[-+]\d\.\d\d)   v_y (?P<vy>[-+]\d\.\d\d)   w_z [-+]\d\.\d\d", text)
    assert m, text
    assert 0.03 <= float(m["vx"]) <= 0.35 and abs(float(m["vy"])) < 0.2, m.group(0)

    tele = live.velocities_until_zero(t_keys, zeros=3)
    data = live.dump(t_keys)
    modes, states = data["mode"], data["state"]
    assert any(m[1] == mode_command_t.TROT for m in modes if m[0] <= t_quit)
    at = [v for v in tele if abs(v[1] - 0.2) < 1e-9 and abs(v[2] - 0.05) < 1e-9 and v[3] == 0.0]
    assert len(at) >= 15, tele[-30:]  # >= 0.75 s at 20 Hz
    assert [v[1:] for v in tele[-3:]] == [[0.0, 0.0, 0.0]] * 3  # zero, three times, on quit
    assert tele[-4][1:] == [0.2, 0.05, 0.0]  # it drove right up to the quit
    moving = [s for s in states if s["t"] <= t_quit][-5:]
    assert len(moving) == 5 and all(abs(s["twist"][0] - 0.2) < 1e-9 for s in moving)


def test_teleop_stops_the_robot_on_sighup(live):
    """The controlling terminal goes away while driving: SIGHUP, then zero velocity 3 times."""
    pid, fd = _spawn_in_pty(live.ns, quadctl("teleop"))
    term = Terminal(fd)
    term.until_teleop_up()
    term.drive(b"ww", 0.10)
    t_hup = time.time()
    os.close(fd)  # hang up
    assert _wait(pid, 10) == 0
    hup = live.velocities_until_zero(t_hup - 0.6, zeros=3)
    assert any(abs(v[1] - 0.1) < 1e-9 for v in hup)  # it was sending 0.1
    assert [v[1:] for v in hup[-3:]] == [[0.0, 0.0, 0.0]] * 3


def test_teleop_stops_the_robot_when_its_input_hangs_up(live):
    """A terminal that is not the controlling one (no SIGHUP) closes: teleop sees the hang-up on
    stdin, sends zero velocity 3 times and exits 0."""
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 80, 0, 0))
    proc = subprocess.Popen(live.ns.wrap(quadctl("teleop")), stdin=slave, stdout=slave,
                            stderr=subprocess.PIPE, env=ENV, text=True, start_new_session=True)
    os.close(slave)
    try:
        term = Terminal(master)
        term.until_teleop_up()
        term.drive(b"www", 0.15)
        t_close = time.time()
    finally:
        os.close(master)
    _, err = proc.communicate(timeout=10)
    assert proc.returncode == 0, err
    assert "teleop: terminal lost: the terminal hung up; sent zero velocity 3 times" in err, err
    assert "Traceback" not in err
    vel = live.velocities_until_zero(t_close - 0.6, zeros=3)
    assert any(abs(v[1] - 0.15) < 1e-9 for v in vel)  # it was sending 0.15
    assert [v[1:] for v in vel[-3:]] == [[0.0, 0.0, 0.0]] * 3
    assert vel[-1][0] - t_close < 5.0  # at once (within the recorder's delay on a loaded machine)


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
    assert int(t) == path_command_t.CIRCLE and float(p0) == 1.0 and float(p1) == 0.2  # radius, speed
