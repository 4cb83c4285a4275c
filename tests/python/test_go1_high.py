"""quadctl go1-high against the emulator's high level (quadctl emulate-go1 --level high), on the wire.

Every run happens inside one private network namespace whose only interface is loopback
(quadctl.netns), with --robot-ip 127.0.0.1 and QUADCTL_TEST set. The emulator's high level is a
stand-in for Unitree's sport mode (quadctl's own trot in velocity-command mode, its odometry from
quadctl's estimator on the simulated Go1 sensors); its ground truth (the MuJoCo trunk) comes over
LCM on GO1_EMULATOR_TRUTH and is the oracle of where the robot went.

  - refusals: a non-loopback robot under test, options the high level does not take, no robot;
  - the paper's Fig. 25 experiment: the lemniscate (2 m, 15 deg/s) one loop, the path error on the
    robot's odometry and against the ground truth, beside the same path through `quadctl sim`;
  - faults: HighState silent, stale (refreshed at 5 Hz), corrupted -> the documented outcome with a
    status reason (docs/real-robot.md, "The high level");
  - a signal ends with zero velocity, then the stand; LCM commands drive it.
"""
import json
import math
import os
import signal
import subprocess
import time

import lcm
import numpy as np
import pytest

from conftest import REPO, tool_env
from quadctl.msgs.quadctl_lcm import body_estimate_t, controller_state_t, status_t

QUADCTL = str(REPO / "build" / "quadctl")
PY = str(REPO / ".venv" / "bin" / "python") if (REPO / ".venv" / "bin" / "python").exists() else "python3"
ENV = tool_env(QUADCTL_TEST=1)
URL = "udpm://239.255.76.67:7667?ttl=0"
PATH = ["--set", "controller.velocity_source=path"]
# This shared 2-core machine can starve the emulator for more than go1-high's 0.1 s link timeout
# (measured under CI load: 0.156 s without a datagram). Runs that test something else allow 0.5 s;
# the fault tests give their timeouts explicitly.
RELAXED = ["--link-timeout", "0.5", "--state-timeout", "0.6"]


# The emulator's ground truth, every 10th physics tick: time, trunk x, y and yaw.
TRUTH_RECORDER = """
import json, math, select, sys, lcm
from quadctl.msgs.quadctl_lcm import robot_state_t
lc = lcm.LCM(sys.argv[1]); rows = []; n = [0]
def on(c, data):
    n[0] += 1
    if n[0] % 10:
        return
    m = robot_state_t.decode(data)
    w, x, y, z = m.base_orientation
    rows.append([m.utime * 1e-6, m.base_position[0], m.base_position[1],
                 math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))])
lc.subscribe("GO1_EMULATOR_TRUTH", on)
print("ready", flush=True)
while True:
    r, _, _ = select.select([lc.fileno(), sys.stdin], [], [], 0.2)
    if sys.stdin in r:
        break
    if r:
        lc.handle()
while select.select([lc.fileno()], [], [], 0.2)[0]:
    lc.handle()
json.dump({"n": n[0], "rows": rows}, open(sys.argv[2], "w"))
"""


class Run:
    """One go1-high run against one emulator, and what both left behind."""

    def __init__(self, tmp_path, name):
        self.dir = tmp_path / name
        self.dir.mkdir()
        self.emu_summary = self.dir / "emulator.json"
        self.summary = self.dir / "go1.json"
        self.log = self.dir / "go1.lcm"
        self.truth = self.dir / "truth.json"

    def emulator_argv(self, args, truth):
        return [QUADCTL, "emulate-go1", "--level", "high", "--lockstep", "--steps-per-command", "2", "--quiet",
                "--summary", str(self.emu_summary), *(["--lcm-url", URL] if truth else ["--no-lcm"]), *args]

    def go1_argv(self, args):
        relaxed = [] if "--link-timeout" in args or "--state-timeout" in args else RELAXED
        return [QUADCTL, "go1-high", "--robot-ip", "127.0.0.1", "--quiet", "--summary", str(self.summary),
                "--log", str(self.log), "--lcm-url", URL, *relaxed, *args]

    def events(self, channel, msg):
        return [(e.timestamp * 1e-6, msg.decode(e.data)) for e in lcm.EventLog(str(self.log), "r")
                if e.channel == channel]

    def statuses(self):
        return [s for _, s in self.events("QUADCTL_STATUS", status_t)]

    def go1(self):
        return json.loads(self.summary.read_text())

    def emulator(self):
        return json.loads(self.emu_summary.read_text())

    def truth_rows(self):
        return np.array(json.loads(self.truth.read_text())["rows"])


def run_pair(netns, tmp_path, name, emu_args=(), go1_args=(), timeout=150, during=None, truth=False):
    """The emulator and go1-high in one namespace (and, with `truth`, a recorder of the emulator's
    ground truth); go1-high runs to its --duration or `during(ns, proc)` ends it."""
    r = Run(tmp_path, name)
    with netns.Namespace() as ns:
        rec = None
        if truth:
            rec = ns.popen([PY, "-c", TRUTH_RECORDER, URL, str(r.truth)], env=ENV, stdin=subprocess.PIPE,
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            assert rec.stdout.readline().strip() == "ready"
        emu = ns.popen(r.emulator_argv(list(emu_args), truth), env=ENV, stdout=subprocess.PIPE,
                       stderr=subprocess.PIPE, text=True)
        try:
            time.sleep(0.5)
            g = ns.popen(r.go1_argv(list(go1_args)), env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True)
            if during is not None:
                during(ns, g)
            out, err = g.communicate(timeout=timeout)
        finally:
            emu.send_signal(signal.SIGTERM)
            emu_out, emu_err = emu.communicate(timeout=30)
            if rec is not None:
                _, rec_err = rec.communicate("stop\n", timeout=60)
                assert rec.returncode == 0, rec_err
    assert emu.returncode == 0, emu_err
    return r, subprocess.CompletedProcess(g.args, g.returncode, out, err)


# ---- refusals ------------------------------------------------------------------------------------

@pytest.mark.parametrize("args, text", [
    (["--robot-ip", "192.168.123.161"], "refused: QUADCTL_TEST or CI is set"),
    (["--robot-ip", "192.168.12.1"], "refused: QUADCTL_TEST or CI is set"),
    (["--robot-ip", "127.0.0.1", "--start", "walk"], "the gait never starts by itself"),
    (["--robot-ip", "127.0.0.1", "--standing"], "--standing is an option of sim, not of go1-high"),
    (["--robot-ip", "127.0.0.1", "--power-level", "3"], "--power-level is an option of go1-low, not of"),
    (["--robot-ip", "127.0.0.1", "--fixed-step", "0.1", "0", "1"], "--fixed-step is an option of sim, go1-low, not of"),
    (["--robot-ip", "127.0.0.1", "--rate", "300"], "expected 1000, 500 or 250"),
    (["--robot-ip", "127.0.0.1", "--state-timeout", "0.01"], "expected 0.025 to 2 s"),
    (["--robot-ip", "127.0.0.1", "--set", "sensors.model=go1"], "sensors.model=go1 refused"),
])
def test_go1_high_refuses_with_a_message(netns, args, text):
    r = netns.run([QUADCTL, "go1-high", "--no-lcm", *args], env=ENV, capture_output=True, text=True, timeout=30)
    assert r.returncode == 2, r.stderr
    assert text in r.stderr, r.stderr


def test_high_level_options_are_refused_elsewhere():
    for cmd in (["sim"], ["go1-low", "--robot-ip", "127.0.0.1"]):
        r = subprocess.run([QUADCTL, *cmd, "--no-lcm", "--state-timeout", "0.2"], env=ENV, capture_output=True,
                           text=True, timeout=30)
        assert r.returncode == 2 and "--state-timeout" in r.stderr, r.stderr


def test_start_up_fails_when_no_robot_answers(netns, tmp_path):
    r = Run(tmp_path, "no_robot")
    g = netns.run(r.go1_argv(["--no-lcm", "--duration", "1"]), env=ENV, capture_output=True, text=True, timeout=60)
    assert g.returncode == 1, g.stderr
    assert "no fresh HighState from the robot at 127.0.0.1:8082 within 5.0 s" in g.stderr, g.stderr
    assert "sport mode" in g.stderr
    assert "backend_error" in [s.code for s in r.statuses()]


# ---- the paper's Fig. 25: the lemniscate on the robot's own gait ------------------------------------

def walked_on_the_reference(r):
    """Per controller_state_t while trotting: time, the reference point, the robot frame's point on
    the odometry, and that point offset into the trunk frame (from the odometry's trunk pose)."""
    est = {m.utime: m for _, m in r.events("QUADCTL_ESTIMATE", body_estimate_t)}
    rows = []
    for _, m in r.events("QUADCTL_CONTROLLER_STATE", controller_state_t):
        e = est.get(m.utime)
        if m.mode != controller_state_t.MODE_TROT or e is None or not e.valid:
            continue
        c, s = math.cos(e.rpy[2]), math.sin(e.rpy[2])
        dx, dy = m.x - e.position[0], m.y - e.position[1]
        rows.append([m.utime * 1e-6, *m.ref_position, m.x, m.y, c * dx + s * dy, -s * dx + c * dy])
    return np.array(rows)


@pytest.mark.long
def test_lemniscate_on_the_robots_own_gait_against_the_ground_truth(netns, tmp_path):
    """go1-high follows the configured lemniscate (2 m, 15 deg/s) one loop on the robot's odometry,
    the paper's Fig. 25 experiment, against the emulator's stand-in sport mode. The path error on the
    odometry (what the controller sees) and against the emulator's ground truth (the MuJoCo trunk,
    its robot-frame point, time-aligned), beside the same path through `quadctl sim`."""
    loop = 2 * math.pi / 0.2617993878
    r, g = run_pair(netns, tmp_path, "lemniscate", go1_args=[
        *PATH, "--start", "stand", "--at", "4:trot", "--duration", str(4 + loop + 1)], truth=True, timeout=200)
    assert g.returncode == 0, g.stderr
    go1, emu = r.go1(), r.emulator()
    assert go1["falls"] == 0 and go1["final_mode"] == "trot", go1
    assert [s.code for s in r.statuses() if s.severity != status_t.INFO] == []
    assert go1["path_error_pose"] == "odometry" and go1["distance"] > 5.0, go1
    walked = walked_on_the_reference(r)
    assert len(walked) > 10000, len(walked)
    offset = walked[:, 5:7].mean(axis=0)  # the robot frame's point in the trunk frame (constant)
    assert np.abs(walked[:, 5:7] - offset).max() < 1e-3 and 0.1 < offset[0] < 0.3, offset  # (tilt: < 1 mm)
    # The emulator's clock: 2 ms per HighCmd (lockstep), the activation's commands first.
    link = go1["link"]
    shutdown = 2 * round(0.5 / 0.002)
    activation = link["sent"] - go1["ticks"] - shutdown
    assert 10 <= activation < 100, activation
    truth = r.truth_rows()
    truth[:, 3] = np.unwrap(truth[:, 3])  # the yaw, interpolated across +-pi
    t_emu = walked[:, 0] + 0.002 * (activation + 1)
    gx, gy, gyaw = (np.interp(t_emu, truth[:, 0], truth[:, k]) for k in (1, 2, 3))
    px = gx + np.cos(gyaw) * offset[0] - np.sin(gyaw) * offset[1]  # the robot frame's point, truly
    py = gy + np.sin(gyaw) * offset[0] + np.cos(gyaw) * offset[1]
    late = walked[:, 0] - walked[0, 0] > 5.0
    err_truth = np.hypot(walked[late, 1] - px[late], walked[late, 2] - py[late])
    err_odom = np.hypot(walked[late, 1] - walked[late, 3], walked[late, 2] - walked[late, 4])
    drift = np.hypot(walked[:, 3] - px, walked[:, 4] - py)
    rms_truth, rms_odom = np.sqrt(np.mean(err_truth ** 2)), np.sqrt(np.mean(err_odom ** 2))
    assert abs(rms_odom - go1["rms_path_error"]) < 0.002, (rms_odom, go1["rms_path_error"])
    # The same path through the simulation (the full stack on MuJoCo's ground truth, 1 kHz).
    sim_summary = r.dir / "sim.json"
    s = subprocess.run([QUADCTL, "sim", "--no-lcm", "--quiet", "--gait", "trot", "--duration", str(4 + loop),
                        "--summary", str(sim_summary)], env=ENV, capture_output=True, text=True, timeout=300)
    assert s.returncode == 0, s.stderr
    sim = json.loads(sim_summary.read_text())
    cmd_rate = (link["sent"] - activation - shutdown) / go1["wall_time"]
    print(f"\ngo1-high lemniscate, one loop ({loop:.0f} s) on the stand-in sport mode: RMS path error "
          f"{rms_odom:.4f} m on the odometry, {rms_truth:.4f} m against the ground truth (max "
          f"{err_truth.max():.4f} m); odometry drift at the end {drift[-1]:.4f} m (max {drift.max():.4f} m) over "
          f"{go1['distance']:.2f} m; HighCmd rate {cmd_rate:.0f} Hz, HighState refreshed "
          f"{emu.get('state_refreshes', 0)} times; sim (full stack, ground truth): RMS {sim['rms_path_error']:.4f} m")
    assert rms_odom < 0.06, rms_odom
    assert rms_truth < 0.10, rms_truth
    assert drift.max() < 0.05 + 0.01 * go1["distance"], drift.max()
    assert 450 < cmd_rate < 550, cmd_rate


# ---- faults and shutdown -------------------------------------------------------------------------

TROT = ["--start", "stand", "--at", "4:trot", "--velocity", "0.2", "0", "0"]


def twists(r):
    """(time, mode, |twist|) of every controller_state_t."""
    return [(m.utime * 1e-6, m.mode, math.hypot(*m.twist_cmd[:2]))
            for _, m in r.events("QUADCTL_CONTROLLER_STATE", controller_state_t)]


def warnings(r):
    return [(s.utime * 1e-6, s.code, s.text) for s in r.statuses() if s.severity == status_t.WARNING]


@pytest.mark.long
def test_a_silent_robot_is_link_lost_stop_then_stand(netns, tmp_path):
    """HighState stops at 8 s (emulated; the robot keeps walking on our commands): link_lost after
    the link timeout (0.3 s here: the default 0.1 s can be starved on this shared machine); zero
    velocity from that tick, the stand 1 s later; no walk again."""
    r, g = run_pair(netns, tmp_path, "silent", ["--silence-after", "8"],
                    [*TROT, "--link-timeout", "0.3", "--state-timeout", "0.4", "--duration", "12"])
    assert g.returncode == 0, g.stderr
    w = warnings(r)
    assert [c for _, c, _ in w][:1] == ["link_lost"], w
    t_lost = w[0][0]
    assert 8.2 < t_lost < 8.45, t_lost  # the emulator's 8 s is go1-high's 8 s minus the activation
    tw = twists(r)
    assert any(m == controller_state_t.MODE_TROT and v > 0.15 for t, m, v in tw if t < t_lost)
    assert all(v == 0.0 for t, m, v in tw if t >= t_lost), "a non-zero twist after the link was lost"
    stand = next(t for t, m, v in tw if t > t_lost and m == controller_state_t.MODE_STAND)
    print(f"\nsilent from 8 s (emulated): link_lost at {t_lost:.3f} s, zero velocity from then, the stand at "
          f"{stand:.3f} s")
    assert abs(stand - t_lost - 1.0) < 0.01, stand - t_lost
    go1 = r.go1()
    assert go1["final_mode"] == "stand" and go1["link"]["link_lost"] == 1, go1["link"]


def test_a_stale_robot_at_5_hz_stops_and_refuses_to_walk(netns, tmp_path):
    """HighState refreshed at 5 Hz instead of ~50 Hz: stale_state (a refresh 0.2 s apart is later than
    the 0.15 s timeout) from the first slow refresh on; the robot stands and a trot request is
    refused with a reason, as long as it lasts."""
    r, g = run_pair(netns, tmp_path, "stale", ["--state-rate", "5"],
                    [*TROT, "--link-timeout", "0.3", "--state-timeout", "0.15", "--duration", "8"])
    assert g.returncode == 0, g.stderr
    w = warnings(r)
    assert "stale_state" in [c for _, c, _ in w], w
    assert any(c == "ignored" and "stale_state" in text for _, c, text in w), w
    go1 = r.go1()
    assert go1["final_mode"] == "stand" and go1["walk_time"] == 0.0, go1
    assert all(v == 0.0 for _, _, v in twists(r))
    emu = r.emulator()
    assert abs(emu["trunk_position"][0]) < 0.05, emu["trunk_position"]  # it never walked
    assert "fresh again" not in " ".join(s.text for s in r.statuses())


def test_corrupted_states_are_dropped_and_counted_the_walk_goes_on(netns, tmp_path):
    """30 % of the HighStates with a flipped byte: each is refused (CRC) and counted; the refreshes
    that arrive keep the state fresh and the robot walks."""
    r, g = run_pair(netns, tmp_path, "corrupt", ["--corrupt", "0.3", "--seed", "3"], [*TROT, "--duration", "10"])
    assert g.returncode == 0, g.stderr
    go1, emu = r.go1(), r.emulator()
    link = go1["link"]
    refused = link["crc_errors"] + link["bad_packets"]  # a flip in the head or level byte: bad_packets
    assert abs(refused - emu["corrupted"]) <= 2 and link["crc_errors"] > 0.25 * link["datagrams"], (link, emu)
    assert warnings(r) == [] and go1["final_mode"] == "trot", warnings(r)
    assert emu["trunk_position"][0] > 0.8, emu["trunk_position"]


def test_every_state_corrupted_fails_the_start_up(netns, tmp_path):
    r, g = run_pair(netns, tmp_path, "all_corrupt", ["--corrupt", "1"], ["--duration", "2"])
    assert g.returncode == 1, g.stderr
    assert "no fresh HighState" in g.stderr and " CRC errors" in g.stderr, g.stderr
    assert r.go1()["link"]["crc_errors"] > 1000


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM, signal.SIGHUP], ids=["SIGINT", "SIGTERM", "SIGHUP"])
def test_a_signal_ends_with_zero_velocity_then_the_stand(netns, tmp_path, sig):
    """Trotting at 0.2 m/s, a signal: go1-high sends zero velocity for 0.5 s, then the stand for 0.5 s,
    then exits 0; the robot (the stand-in) has stopped and stands."""
    def during(ns, g):
        time.sleep(7.5)  # trotting since 4 s
        g.send_signal(sig)

    r, g = run_pair(netns, tmp_path, "signal", go1_args=[*TROT, "--duration", "0"], during=during, truth=True)
    assert g.returncode == 0, g.stderr
    emu, go1 = r.emulator(), r.go1()
    assert go1["final_mode"] == "trot" and go1["walk_time"] > 2.0, go1  # the loop ended walking
    assert emu["controller_mode"] == "stand" and emu["reported_mode"] == 1, emu
    truth = r.truth_rows()
    end = truth[-1, 0]
    last = truth[truth[:, 0] > end - 0.3]
    moving = truth[(truth[:, 0] > end - 2.5) & (truth[:, 0] < end - 1.5)]

    def speed(rows):
        return math.hypot(rows[-1, 1] - rows[0, 1], rows[-1, 2] - rows[0, 2]) / (rows[-1, 0] - rows[0, 0])

    assert speed(moving) > 0.12 and speed(last) < 0.05, (speed(moving), speed(last))
    # A stop, not a backward walk: the stand-in trots with our velocity loop, whose integrator once
    # took the lag of a stop for an error (0.1 m/s backwards for 0.5 s, 5 cm; docs/design.md, Eq.
    # V7/V8). What is left is the trunk settling back as the feet return for the stand: measured
    # 1.0-1.2 cm of retreat (peaks of 0.035 m/s, up to 0.054 in CI, over 0.2 s), the same before and
    # after the velocity loop's Eq. V1 change.
    x = truth[truth[:, 0] > end - 1.2, 1]
    retreat = np.max(np.maximum.accumulate(x) - x)  # the furthest back from the furthest forward
    assert retreat < 0.025, retreat


def test_lcm_commands_drive_the_robot(netns, tmp_path):
    """The commander (what teleop sends), over LCM in the namespace: stand, trot, a velocity, e-stop."""
    def during(ns, g):
        time.sleep(1.0)
        ns.run([PY, "-m", "quadctl", "send", "mode", "stand"], env=ENV, check=True, timeout=30)
        time.sleep(3.0)
        drive = ns.popen([PY, "-m", "quadctl", "send", "velocity", "0.2", "0", "0", "--duration", "5"], env=ENV)
        time.sleep(1.0)  # streaming by now: the trot starts on a live velocity command
        ns.run([PY, "-m", "quadctl", "send", "mode", "trot"], env=ENV, check=True, timeout=30)
        assert drive.wait(timeout=30) == 0
        ns.run([PY, "-m", "quadctl", "send", "mode", "estop"], env=ENV, check=True, timeout=30)

    r, g = run_pair(netns, tmp_path, "lcm", go1_args=["--duration", "12"], during=during)
    assert g.returncode == 0, g.stderr
    texts = " | ".join(s.text for s in r.statuses())
    assert "stand_up" in texts and "trot" in texts and "estop" in [s.code for s in r.statuses()], texts
    assert r.go1()["final_mode"] == "damping"
    emu = r.emulator()
    assert emu["controller_mode"] == "damping" and emu["trunk_position"][0] > 0.3, emu


@pytest.mark.long
def test_teleop_drives_the_robot_and_the_monitor_shows_it(netns, tmp_path):
    """The keyboard teleop, unchanged, on a pseudo-terminal in the namespace: stand (g), trot (t),
    forward (w w), e-stop (x), quit (q); the monitor beside it sees the telemetry and the link."""
    from tool_terminal import Terminal, _spawn_in_pty, _wait
    seen = {}

    def during(ns, g):
        mon = ns.popen([PY, "-m", "quadctl", "monitor", "--duration", "6"], env=ENV, stdout=subprocess.PIPE,
                       stderr=subprocess.PIPE, text=True)
        pid, fd = _spawn_in_pty(ns, [PY, "-m", "quadctl", "teleop"])
        term = Terminal(fd)
        term.until_teleop_up()
        term.until_robot_seen()
        os.write(fd, b"g")
        # what the screen shows, not a fixed time: on a loaded machine the stand-up takes longer
        term.until(lambda text: "robot     mode STAND " in text, 60, "standing")
        os.write(fd, b"t")
        term.until(lambda text: "robot     mode TROT " in text, 60, "trotting")
        term.drive(b"ww", 0.10)
        term.until(lambda text: "measured  v_x +0.0" in text or "measured  v_x +0.1" in text, 60, "moving")
        term.read_for(5.0)
        os.write(fd, b"x")
        term.read_for(1.0)
        os.write(fd, b"q")
        assert _wait(pid, 30) == 0
        os.close(fd)
        out, err = mon.communicate(timeout=60)
        seen["monitor"] = (mon.returncode, out, err)

    r, g = run_pair(netns, tmp_path, "teleop", go1_args=["--duration", "40"], during=during)
    assert g.returncode == 0, g.stderr
    codes = [s.code for s in r.statuses()]
    texts = " | ".join(s.text for s in r.statuses())
    assert "stand_up" in texts and "trot" in texts and "estop" in codes, texts
    assert r.go1()["final_mode"] == "damping"
    assert r.emulator()["trunk_position"][0] > 0.2, r.emulator()["trunk_position"]  # it walked forward
    rc, out, err = seen["monitor"]
    assert rc == 0, err
    assert "link  go1-high: sent" in out, out
