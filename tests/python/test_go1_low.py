"""quadctl go1-low against the Go1 emulator (quadctl emulate-go1 --lockstep), end to end on the wire.

Every run here happens inside one private network namespace whose only interface is loopback
(quadctl.netns), with --robot-ip 127.0.0.1 and QUADCTL_TEST set (the backend then refuses any other
address). The emulator's --record (JSON lines of every command it received, decoded) is the oracle of
what the robot got; the controller's LCM log (status_t) says why it did what it did.

  - refusals: a non-loopback robot under test, options the robot does not take (--start walk,
    sim-only options), no robot answering (start-up fails with what to check), a joint
    offset that makes the start-up pose implausible;
  - on the robot the gait never starts by itself: --start passive sends zero-torque commands only;
  - the end-to-end scenario (stand up on request, trot 30 s straight, lie down) against the same
    scenario in `quadctl sim`: speed within 5 %, no fall; the monitor and the commander work
    against it unchanged (LCM inside the namespace);
  - every injected fault ends in its documented state with its status reason (docs/real-robot.md).
"""
import json
import os
import signal
import subprocess
import time

import lcm
import pytest

from conftest import REPO, tool_env
from quadctl.msgs.quadctl_lcm import body_estimate_t, robot_state_t, status_t

QUADCTL = str(REPO / "build" / "quadctl")
PY = str(REPO / ".venv" / "bin" / "python") if (REPO / ".venv" / "bin" / "python").exists() else "python3"
ENV = tool_env(QUADCTL_TEST=1)
DAMPING, SERVO = 0x00, 0x0A
# This shared 2-core machine can starve the emulator for more than go1-low's 15 ms link timeout
# (a true link loss on a robot). Runs that test something else allow 0.1 s (and as many stale
# ticks); the link-loss tests themselves keep the defaults.
RELAXED_LINK = ["--link-timeout", "0.1", "--set", "safety.max_stale_ticks=150"]


class Run:
    """One go1-low run against one emulator, and what both left behind."""

    def __init__(self, tmp_path, name):
        self.dir = tmp_path / name
        self.dir.mkdir()
        self.record = self.dir / "emulator.jsonl"
        self.emu_summary = self.dir / "emulator.json"
        self.summary = self.dir / "go1.json"
        self.log = self.dir / "go1.lcm"

    def emulator_argv(self, args):
        lcm_off = [] if "--lcm-url" in args else ["--no-lcm"]
        return [QUADCTL, "emulate-go1", "--lockstep", *lcm_off, "--quiet", "--record", str(self.record),
                "--summary", str(self.emu_summary), *args]

    def go1_argv(self, args, lcm_on=False):
        relaxed = [] if "--link-timeout" in args or "--check-offsets" in args else RELAXED_LINK
        return [QUADCTL, "go1-low", "--robot-ip", "127.0.0.1", "--quiet", "--summary", str(self.summary),
                "--log", str(self.log), *([] if lcm_on else ["--no-lcm"]), *relaxed, *args]

    def commands(self):
        out = []
        with open(self.record) as f:
            for line in f:
                e = json.loads(line)
                if e["type"] == "command":
                    out.append(e)
        return out

    def statuses(self):
        return [(e.timestamp * 1e-6, status_t.decode(e.data)) for e in lcm.EventLog(str(self.log), "r")
                if e.channel == "QUADCTL_STATUS"]

    def codes(self, severity=status_t.FAULT):
        return [s.code for _, s in self.statuses() if s.severity == severity]

    def go1(self):
        return json.loads(self.summary.read_text())

    def emulator(self):
        return json.loads(self.emu_summary.read_text())


def run_pair(netns, tmp_path, name, emu_args=(), go1_args=(), timeout=120, during=None):
    """The emulator and go1-low in one namespace; go1-low runs to its --duration (or `during(ns, proc)`
    ends it); then the emulator is stopped. Returns (Run, go1-low's CompletedProcess-like result)."""
    r = Run(tmp_path, name)
    with netns.Namespace() as ns:
        emu = ns.popen(r.emulator_argv(list(emu_args)), env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                       text=True)
        try:
            time.sleep(0.5)  # bound before go1-low's first command (it would retry anyway)
            g = ns.popen(r.go1_argv(list(go1_args), lcm_on=during is not None), env=ENV, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
            if during is not None:
                during(ns, g)
            out, err = g.communicate(timeout=timeout)
        finally:
            emu.send_signal(signal.SIGTERM)
            emu_out, emu_err = emu.communicate(timeout=30)
    assert emu.returncode == 0, emu_err
    return r, subprocess.CompletedProcess(g.args, g.returncode, out, err)


# ---- refusals ------------------------------------------------------------------------------------

@pytest.mark.parametrize("args, text", [
    (["--robot-ip", "192.168.123.10"], "refused: QUADCTL_TEST or CI is set"),
    (["--robot-ip", "10.0.0.1"], "refused: QUADCTL_TEST or CI is set"),
    (["--robot-ip", "not-an-ip"], "is not an IPv4 address"),
    (["--robot-ip", "127.0.0.1", "--start", "walk"], "the gait never starts by itself"),
    (["--robot-ip", "127.0.0.1", "--standing"], "--standing is an option of sim, not of go1-low"),
    (["--robot-ip", "127.0.0.1", "--set", "sensors.model=go1"], "sensors.model=go1 refused: the robot has real"),
    (["--robot-ip", "127.0.0.1", "--rate", "300"], "expected 1000 or 500"),
    (["--robot-ip", "127.0.0.1", "--power-level", "11"], "expected 1..10"),
    (["--robot-ip", "127.0.0.1", "--link-timeout", "0.05"], "shorter than safety.max_stale_ticks"),
])
def test_go1_low_refuses_with_a_message(netns, args, text):
    r = netns.run([QUADCTL, "go1-low", "--no-lcm", *args], env=ENV, capture_output=True, text=True, timeout=30)
    assert r.returncode == 2, r.stderr
    assert text in r.stderr, r.stderr


def test_robot_options_are_refused_by_sim():
    r = subprocess.run([QUADCTL, "sim", "--no-lcm", "--robot-ip", "127.0.0.1"], env=ENV, capture_output=True,
                       text=True, timeout=30)
    assert r.returncode == 2 and "--robot-ip is an option of go1-low, go1-high, not of sim" in r.stderr, r.stderr


def test_start_up_fails_when_no_robot_answers(netns, tmp_path):
    r = Run(tmp_path, "no_robot")
    g = netns.run(r.go1_argv(["--duration", "1"]), env=ENV, capture_output=True, text=True, timeout=60)
    assert g.returncode == 1, g.stderr
    assert "no fresh state from the robot at 127.0.0.1:8007 within 5.0 s" in g.stderr, g.stderr
    assert "L2+A, L2+A, L2+B, then L1+L2+START" in g.stderr
    assert "backend_error" in [s.code for _, s in r.statuses()]


def test_start_up_refuses_an_implausible_pose(netns, tmp_path):
    """A 0.5 rad offset on FR_calf: the lying robot reads a pose it cannot be in; nothing moves."""
    r, g = run_pair(netns, tmp_path, "offset", ["--joint-offset", "2:0.5"], ["--start", "stand", "--duration", "2"])
    assert g.returncode == 1, g.stderr
    assert "start-up: FR_calf reads" in g.stderr and "lay the robot down" in g.stderr, g.stderr
    motion = [c for c in r.commands() if any(m["mode"] == SERVO and (m["Kp"] or m["Kd"] or m["tau"])
                                             for m in c["motors"])]
    assert motion == [], "the robot got a motion command"


# ---- start-up and shutdown --------------------------------------------------------------------------

def test_passive_start_sends_zero_torque_only_then_damping_on_exit(netns, tmp_path):
    r, g = run_pair(netns, tmp_path, "passive", go1_args=["--duration", "2"])
    assert g.returncode == 0, g.stderr
    cmds = r.commands()
    assert len(cmds) > 2000
    damping_tail = 0
    for c in reversed(cmds):
        if not all(m["mode"] == DAMPING for m in c["motors"]):
            break
        damping_tail += 1
    assert damping_tail >= 500, f"only {damping_tail} damping commands (0.5 s) at the end"
    for c in cmds[:-damping_tail]:  # start-up and passive: servo mode, no gains, no torque
        for m in c["motors"]:
            assert m["mode"] == SERVO and m["Kp"] == 0 and m["Kd"] == 0 and m["tau"] == 0, c
    assert r.go1()["final_mode"] == "passive"
    assert r.codes() == []


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM, signal.SIGHUP], ids=["SIGINT", "SIGTERM", "SIGHUP"])
def test_a_signal_ends_in_damping_for_half_a_second(netns, tmp_path, sig):
    def during(ns, g):
        time.sleep(4.0)  # standing by then (stand-up takes 2 s)
        g.send_signal(sig)

    r, g = run_pair(netns, tmp_path, "signal", go1_args=["--start", "stand", "--duration", "0"], during=during)
    assert g.returncode == 0, g.stderr
    cmds = r.commands()
    last_motion = max(i for i, c in enumerate(cmds) if any(m["mode"] == SERVO and m["Kp"] > 0 for m in c["motors"]))
    tail = cmds[last_motion + 1:]
    assert len(tail) >= 500 and all(all(m["mode"] == DAMPING for m in c["motors"]) for c in tail), len(tail)


# ---- faults ------------------------------------------------------------------------------------------

def first_damping_after(cmds, t):
    return next(c for c in cmds if c["time"] >= t and all(m["mode"] == DAMPING for m in c["motors"]))


TROT = ["--at", "3:trot", "--velocity", "0.2", "0", "0"]
FAULTS = [
    # name, emulator faults, go1-low options, expected fault code (None: rides through), extra check
    ("silence", ["--silence-after", "3.5"], ["--link-timeout", "0.015"], "link_lost", "no_motion_after"),
    ("burst_loss", ["--burst-loss", "3.5:40"], ["--link-timeout", "0.015"], "link_lost", "no_motion_after"),
    ("overheat", ["--overheat", "4@3.5"], [], "motor_overheat", "no_motion_after"),
    ("power_cut", ["--power-cut", "3.5"], [], "motor_off", "no_motion_after"),
    # a trot at 0.2 m/s peaks near 140 W: over the 100 W of level 1 (the SDK examples' level)
    ("power_protect", [], ["--power-level", "1", *TROT], "power_protect", None),
    ("corrupt", ["--corrupt", "0.02"], [], None, "crc_errors"),
    ("loss", ["--loss", "0.02"], [], None, "stale"),
    ("reorder", ["--reorder", "0.05"], [], None, "old_states"),
    ("delay", ["--delay", "3"], [], None, None),
    ("no_foot_sensors", ["--no-foot-sensors"], TROT, None, None),
    ("imu_bias", ["--imu-bias", "0.01,-0.01,0.02"], TROT, None, None),
]


@pytest.mark.parametrize("name, faults, extra, code, check", FAULTS, ids=[f[0] for f in FAULTS])
def test_each_fault_ends_in_its_documented_state(netns, tmp_path, name, faults, extra, code, check):
    r, g = run_pair(netns, tmp_path, name, faults, ["--start", "stand", *extra, "--duration", "6"])
    assert g.returncode == 0, g.stderr
    go1 = r.go1()
    link = go1["link"]
    cmds = r.commands()
    if code is None:
        assert r.codes() == [], [(t, s.code, s.text) for t, s in r.statuses()]
        assert go1["final_mode"] == ("trot" if extra == TROT else "stand"), go1["final_mode"]
        assert go1["falls"] == 0
    else:
        statuses = [(t, s) for t, s in r.statuses() if s.severity == status_t.FAULT]
        assert [s.code for _, s in statuses][:1] == [code], [(t, s.code, s.text) for t, s in statuses]
        assert go1["final_mode"] == "damping"
    if check == "no_motion_after":  # from the fault on, the robot received damping only
        t_fault = float(faults[1].split(":")[0].split("@")[-1])
        first = first_damping_after(cmds, t_fault)
        assert first["time"] - t_fault < 0.05, first["time"]
        after = [c for c in cmds if c["time"] >= first["time"]]
        assert all(all(m["mode"] == DAMPING for m in c["motors"]) for c in after)
    elif check == "crc_errors":
        assert link["crc_errors"] > 50, link
    elif check == "stale":
        assert link["stale_ticks"] > 50, link
    elif check == "old_states":
        assert link["old_states"] > 50, link
    if code == "power_protect":
        assert link["power_trips"] > 0, link


def test_reordered_replies_do_not_defeat_the_start_up(netns, tmp_path):
    """A third of the replies reordered: the period of a held reply brings no new state (it comes a
    period late, after its successor). The start-up's run of 50 fresh states counts states, not
    periods, so the robot starts: a rule of 50 periods in a row each with a new state would need
    0.7^-50 (6e7) tries, and on a busy host, where replies bunch, did not start even at 5 %."""
    r, g = run_pair(netns, tmp_path, "reorder_start", ["--reorder", "0.3"],
                    ["--start", "stand", "--duration", "2"])
    assert g.returncode == 0, g.stderr
    link = r.go1()["link"]
    assert link["old_states"] > 100, link
    assert r.codes() == [], [(t, s.code, s.text) for t, s in r.statuses()]


def test_suspended_legs_step_in_the_air(netns, tmp_path):
    """The paper's Fig. 8 on a hung robot: stand, then fixed steps on request; no fault."""
    r, g = run_pair(netns, tmp_path, "fig8", ["--suspended"],
                    ["--suspended", "--start", "stand", "--fixed-step", "0.1", "0", "1", "--set",
                     "gait.step_height=0.1", "--at", "3:walk", "--duration", "6"])
    assert g.returncode == 0, g.stderr
    assert r.codes() == [] and r.go1()["final_mode"] == "walk"
    # the feet swing: the thigh command of FR spans a range once stepping
    thigh = [c["motors"][1]["q"] for c in r.commands() if 4.0 <= c["time"] <= 6.0]
    assert max(thigh) - min(thigh) > 0.2, (min(thigh), max(thigh))


# ---- end to end: the same scenario as quadctl sim -----------------------------------------------------

SCENARIO = ["--velocity", "0.2", "0", "0", "--at", "1:stand", "--at", "4:trot", "--at", "34:lie_down"]


def final_base_position(log):
    last = None
    for e in lcm.EventLog(str(log), "r"):
        if e.channel == "QUADCTL_ROBOT_STATE":
            last = e
    return robot_state_t.decode(last.data).base_position


@pytest.mark.long
def test_end_to_end_trot_matches_sim_and_the_tools_work(netns, tmp_path):
    # the simulation's run of the scenario: the reference
    sim_log, sim_summary = tmp_path / "sim.lcm", tmp_path / "sim.json"
    s = subprocess.run([QUADCTL, "sim", "--no-lcm", "--quiet", "--start", "passive", *SCENARIO, "--duration", "38",
                        "--log", str(sim_log), "--summary", str(sim_summary)], env=ENV, capture_output=True, text=True,
                       timeout=300)
    assert s.returncode == 0, s.stderr
    sim = json.loads(sim_summary.read_text())
    sim_xy = final_base_position(sim_log)[:2]

    seen = {}

    def during(ns, g):  # the operator's tools against the robot run, over LCM in the namespace
        time.sleep(8.0)
        m = ns.run([PY, "-m", "quadctl", "monitor", "--once", "--timeout", "5"], env=ENV, capture_output=True,
                   text=True, timeout=30)
        seen["monitor"] = (m.returncode, m.stdout, m.stderr)

    r, g = run_pair(netns, tmp_path, "e2e", go1_args=[*SCENARIO, "--duration", "38"], during=during, timeout=200)
    assert g.returncode == 0, g.stderr
    go1 = r.go1()
    emu = r.emulator()
    assert go1["falls"] == 0 and go1["final_mode"] == "passive", go1
    assert go1["allocations"] == 0 and go1["allocation_ticks"] > 37000, go1  # the real-time loop
    assert r.codes() == []
    # speed over the walk: the emulator's ground truth (its trunk) against the simulation's
    dx = emu["trunk_position"][0]
    dy = emu["trunk_position"][1]
    robot_speed = (dx * dx + dy * dy) ** 0.5 / go1["walk_time"]
    sim_speed = (sim_xy[0] ** 2 + sim_xy[1] ** 2) ** 0.5 / sim["walk_time"]
    print(f"\nend to end: go1-low {robot_speed:.4f} m/s, sim {sim_speed:.4f} m/s "
          f"({100 * (robot_speed / sim_speed - 1):+.2f} %); link {go1['link']}")
    assert abs(robot_speed / sim_speed - 1) < 0.05
    assert abs(go1["walk_time"] - sim["walk_time"]) < 0.1
    # the pose is the estimator's (no ground truth on a robot): its net displacement against the
    # emulator's trunk (its ground truth)
    assert go1["pose_known"] is True and go1["path_error_pose"] == "estimator", go1
    truth = (dx * dx + dy * dy) ** 0.5
    print(f"estimated displacement {go1['displacement']:.4f} m, emulator's trunk {truth:.4f} m")
    assert abs(go1["displacement"] - truth) < 0.02 + 0.03 * truth, (go1["displacement"], truth)
    # plot and report read the robot's log as they read a simulation's, and say what is not known
    figs = tmp_path / "figures"
    p = subprocess.run([PY, "-m", "quadctl", "plot", str(r.log), "--out", str(figs)], env=ENV, capture_output=True,
                       text=True, timeout=300)
    assert p.returncode == 0 and (figs / "body.png").exists() and (figs / "torques.png").exists(), p.stderr
    rep = subprocess.run([PY, "-m", "quadctl", "report", str(r.log), "--summary", str(r.summary), "--out",
                          str(tmp_path / "report.html")], env=ENV, capture_output=True, text=True, timeout=300)
    assert rep.returncode == 0, rep.stderr
    html = (tmp_path / "report.html").read_text()
    assert "distance travelled</td><td>n/a" not in html, html[:2000]
    # the monitor saw the robot's telemetry and its link
    rc, out, err = seen["monitor"]
    assert rc == 0, err
    assert "mode TROT" in out and "link  go1-low: sent" in out, out


@pytest.mark.long
def test_the_path_follower_walks_on_the_estimate(netns, tmp_path):
    """go1-low follows the configured lemniscate (2 m, 15 deg/s) on its state estimate, a robot having
    no ground truth: lying 3 s (the gyro bias), standing up, trotting one loop. The estimate's final
    position against the emulator's trunk (its ground truth), and the path error on the estimate."""
    r, g = run_pair(netns, tmp_path, "path", go1_args=[
        "--set", "controller.velocity_source=path", "--at", "3:stand", "--at", "8:trot", "--duration", "34"],
        timeout=200)
    assert g.returncode == 0, g.stderr
    go1, emu = r.go1(), r.emulator()
    assert go1["falls"] == 0 and r.codes() == [], (go1, r.codes())
    assert go1["path_error_pose"] == "estimator" and go1["distance"] > 5.0, go1
    est = [body_estimate_t.decode(e.data) for e in lcm.EventLog(str(r.log), "r") if e.channel == "QUADCTL_ESTIMATE"]
    assert len(est) > 30000 and all(m.valid for m in est[1:]), len(est)
    last = est[-1]
    assert not last.has_ground_truth
    truth = emu["trunk_position"]
    err = ((last.position[0] - truth[0]) ** 2 + (last.position[1] - truth[1]) ** 2) ** 0.5
    print(f"\ngo1-low on the estimate: walked {go1['distance']:.2f} m, RMS path error {go1['rms_path_error']:.4f} m "
          f"(on the estimate), final estimate {err:.4f} m from the emulator's trunk")
    assert err < 0.05 + 0.01 * go1["distance"], err
    assert go1["rms_path_error"] < 0.06, go1["rms_path_error"]


def test_lcm_mode_commands_drive_the_robot(netns, tmp_path):
    """The commander (what teleop sends) stands the robot up and e-stops it, over LCM."""
    def during(ns, g):
        time.sleep(1.5)
        ns.run([PY, "-m", "quadctl", "send", "mode", "stand"], env=ENV, check=True, timeout=30)
        time.sleep(3.0)
        ns.run([PY, "-m", "quadctl", "send", "mode", "estop"], env=ENV, check=True, timeout=30)

    r, g = run_pair(netns, tmp_path, "lcm_modes", go1_args=["--duration", "7"], during=during)
    assert g.returncode == 0, g.stderr
    texts = [(s.code, s.text) for _, s in r.statuses()]
    assert any("stand_up" in t for _, t in texts), texts
    assert r.go1()["final_mode"] == "damping"
    assert "estop" in [c for c, _ in texts], texts


def test_joint_offset_check(netns, tmp_path):
    """--check-offsets on the lying robot: clean -> exit 0; a 0.1 rad offset on FL_thigh (the emulator's
    --joint-offset) -> exit 1, FL_thigh off the reference by the offset, and off its mirror FR_thigh."""
    r, g = run_pair(netns, tmp_path, "offsets_clean", [], ["--check-offsets"])
    assert g.returncode == 0, g.stdout + g.stderr
    assert "all joints agree" in g.stdout, g.stdout
    r, g = run_pair(netns, tmp_path, "offsets_bad", ["--joint-offset", "4:0.1"], ["--check-offsets"])
    assert g.returncode == 1, g.stdout + g.stderr
    rows = {line.split()[0]: line.split() for line in g.stdout.splitlines() if line.startswith("  F") or
            line.startswith("  R")}
    assert abs(float(rows["FL_thigh_joint"][4]) - 0.1) < 0.01, rows["FL_thigh_joint"]
    assert "<--" in " ".join(rows["FL_thigh_joint"]) and "<--" not in " ".join(rows["RL_thigh_joint"])
    # nothing but zero torque and the final damping reached the robot
    for c in r.commands():
        assert all(m["mode"] == DAMPING or (m["Kp"] == 0 and m["Kd"] == 0 and m["tau"] == 0) for m in c["motors"])


@pytest.mark.long
def test_teleop_drives_the_robot(netns, tmp_path):
    """The keyboard teleop, unchanged, on a pseudo-terminal in the namespace: stand (g), trot (t),
    forward (w w), e-stop (x), quit (q): the robot stands, trots forward and ends in damping."""
    from tool_terminal import Terminal, _spawn_in_pty, _wait

    def during(ns, g):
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

    r, g = run_pair(netns, tmp_path, "teleop", go1_args=["--duration", "40"], during=during)
    assert g.returncode == 0, g.stderr
    codes = [s.code for _, s in r.statuses()]
    texts = " | ".join(s.text for _, s in r.statuses())
    assert "stand_up" in texts and "trot" in texts and "estop" in codes, texts
    assert r.go1()["final_mode"] == "damping"
    assert r.emulator()["trunk_position"][0] > 0.2, r.emulator()["trunk_position"]  # it walked forward


def test_500_hz(netns, tmp_path):
    """--rate 500 against an emulator stepping 2 ms of physics per command: the trot keeps its speed."""
    r, g = run_pair(netns, tmp_path, "rate500", ["--steps-per-command", "2"],
                    ["--rate", "500", "--start", "stand", *TROT, "--duration", "10"])
    assert g.returncode == 0, g.stderr
    go1, emu = r.go1(), r.emulator()
    assert r.codes() == [] and go1["final_mode"] == "trot" and go1["falls"] == 0, go1
    assert go1["ticks"] == 5000 and go1["link"]["max_tick_gap"] == 2, go1["link"]
    speed = emu["trunk_position"][0] / go1["walk_time"]
    assert abs(speed / 0.2 - 1) < 0.15, speed


TRUTH_LISTENER = """
import json, select, sys, lcm
from quadctl.msgs.quadctl_lcm import robot_state_t
lc = lcm.LCM(sys.argv[1]); seen = {"n": 0, "last": None}
def on(c, data):
    m = robot_state_t.decode(data); seen["n"] += 1; seen["last"] = [list(m.base_position), m.has_ground_truth]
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
json.dump(seen, open(sys.argv[2], "w"))
"""


def test_emulator_ground_truth_goes_out_on_its_own_channel(netns, tmp_path):
    """GO1_EMULATOR_TRUTH (robot_state_t with ground truth) for test oracles: one message per physics
    tick, ending at the trunk position of the emulator's summary; go1-low reads none of it."""
    url = "udpm://239.255.76.67:7667?ttl=0"
    out = tmp_path / "truth.json"

    def during(ns, g):
        pass

    r = Run(tmp_path, "truth")
    with netns.Namespace() as ns:
        listener = ns.popen([PY, "-c", TRUTH_LISTENER, url, str(out)], env=ENV, stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, text=True)
        assert listener.stdout.readline().strip() == "ready"
        emu = ns.popen(r.emulator_argv(["--lcm-url", url]), env=ENV, stderr=subprocess.PIPE, text=True)
        time.sleep(0.5)
        g = ns.run(r.go1_argv(["--start", "stand", "--duration", "3"]), env=ENV, capture_output=True, text=True,
                   timeout=60)
        time.sleep(0.5)
        emu.send_signal(signal.SIGTERM)
        emu.communicate(timeout=30)
        listener.communicate("stop\n", timeout=30)
    assert g.returncode == 0, g.stderr
    seen = json.loads(out.read_text())
    emu_summary = r.emulator()
    assert seen["n"] == emu_summary["steps"] and seen["n"] > 3000, (seen["n"], emu_summary["steps"])
    assert seen["last"][1] is True
    assert seen["last"][0] == pytest.approx(emu_summary["trunk_position"], abs=1e-6)
    # standing: the trunk is up
    assert emu_summary["trunk_position"][2] > 0.25
