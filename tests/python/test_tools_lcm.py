"""The operator tools (python -m quadctl send / teleop / monitor) against a running
`quadctl sim --realtime` over LCM, all inside ONE private network namespace. Argument checks and
teleop's key handling without one: test_tools_args.py; the tools in a namespace without a
controller: test_tools_netns.py; the pseudo-terminal they run on here: tool_terminal.py.
"""
import fcntl
import json
import math
import os
import pty
import re
import shutil
import signal
import struct
import subprocess
import termios
import textwrap
import time

import pytest

from quadctl.msgs.quadctl_lcm import controller_state_t, mode_command_t
from tool_terminal import ENV, PY, Terminal, _read_for, _spawn_in_pty, _wait, quadctl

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

# ---- end to end in one namespace ------------------------------------------------------------------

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

