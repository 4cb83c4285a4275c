"""Terrain, friction, payload and pushes in `quadctl sim`, end to end (docs/terrain-and-pushes.md):
a push changes the trunk's velocity by about F dt / m (from the command line and over LCM in a
private network namespace), the payload raises the stance forces by its weight, the terrain and the
pushes are in the summary, and bad values are refused with exit 2 and the key's name."""
import json
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from conftest import tool_env
from quadctl import lcm_channels as ch
from quadctl import lcm_log

ENV = tool_env(QUADCTL_TEST=1)


def quadctl(repo, *args, timeout=120):
    return subprocess.run([str(repo / "build" / "quadctl"), "sim", "--no-lcm", "--quiet", *args],
                          capture_output=True, text=True, timeout=timeout, env=ENV)


def total_mass(repo):
    """The Go1's mass in MuJoCo: every body's inertial mass in go1.xml."""
    root = ET.parse(repo / "models" / "go1" / "go1.xml").getroot()
    return sum(float(i.get("mass")) for i in root.iter("inertial"))


def robot_states(log):
    s = lcm_log.read_messages(log, channels=[ch.ROBOT_STATE])[ch.ROBOT_STATE]
    t = np.array([m.utime for m in s]) * 1e-6
    v = np.array([m.base_linear_velocity for m in s])
    f = np.array([m.foot_force for m in s])
    return t, v, f


@pytest.mark.parametrize("args, words", [
    (["--set", "terrain.step_height=-0.01"], "terrain.step_height"),
    (["--set", "terrain.step_height=0.09"], "terrain.step_height"),
    (["--terrain", "ramp", "--set", "terrain.ramp_angle=1.0472"], "terrain.ramp_angle"),  # 60 deg
    (["--terrain", "stairs"], "unknown terrain type 'stairs'"),
    (["--set", "terrain.rough_seed=-1"], "terrain.rough_seed"),
    (["--set", "sim.payload_mass=-1"], "sim.payload_mass"),
    (["--set", "sim.floor_friction=[0, 0.02, 0.01]"], "sim.floor_friction[0]"),
    (["--set", "terrain.bumpiness=1"], "--set terrain.bumpiness: unknown key"),
    (["--push", "5:1,2"], "FX,FY,FZ"),
    (["--push", "x:1,2,3"], "the time 'x' is not a number"),
    (["--push", "5:1,2,3:0"], "duration = 0 s is outside (0, 10] s"),
    (["--push", "5:3000,0,0"], "fx = 3000 N exceeds the limit 2000 N"),
    (["--push", "-1:1,2,3"], "the time must be >= 0"),
])
def test_bad_values_exit_2(repo, args, words):
    r = quadctl(repo, "--duration", "0.01", *args)
    assert r.returncode == 2, (r.stdout, r.stderr)
    assert words in r.stderr, r.stderr


def test_push_changes_the_trunk_velocity(repo, tmp_path):
    """A standing robot pushed sideways by 60 N for 0.1 s: its trunk's lateral velocity jumps by
    about F dt / m (less: the feet's friction pushes back during the push)."""
    log, summary = tmp_path / "push.lcm", tmp_path / "push.json"
    r = quadctl(repo, "--start", "stand", "--duration", "4", "--push", "3:0,60,0:0.1", "--terrain", "step",
                "--log", str(log), "--summary", str(summary))
    assert r.returncode == 0, r.stderr
    t, v, _ = robot_states(log)
    before = np.abs(v[(t > 2.8) & (t < 3.0), 1]).max()
    peak = np.abs(v[(t > 3.0) & (t < 3.3), 1]).max()
    expected = 60 * 0.1 / total_mass(repo)
    print(f"lateral speed before {before:.4f}, peak after {peak:.4f} m/s; F dt / m = {expected:.4f}")
    assert before < 0.02
    assert 0.3 * expected < peak < 1.1 * expected
    s = json.loads(summary.read_text())
    assert s["pushes"] == [{"time": 3, "force": [0, 60, 0], "duration": 0.1, "source": "command_line",
                            "applied": True}]
    assert s["pushes_refused"] == 0 and s["fell"] is False and s["fall_time"] is None
    assert s["world"]["terrain"]["type"] == "step" and s["world"]["terrain"]["step_height"] == 0.05
    events = [(e.code, e.text) for e in lcm_log.status_events(log)]
    assert any(c == "push" and "(0, 60, 0) N for 0.1 s" in text for c, text in events), events


def test_payload_raises_the_stance_forces(repo, tmp_path):
    def stance_force(*args):
        log = tmp_path / "stand.lcm"
        r = quadctl(repo, "--start", "stand", "--duration", "4", "--log", str(log), *args)
        assert r.returncode == 0, r.stderr
        t, _, f = robot_states(log)
        return f[t > 3.5].sum(axis=1).mean()
    plain, loaded = stance_force(), stance_force("--set", "sim.payload_mass=3", "--set",
                                                 "sim.payload_position=[0.05, 0, 0.06]")
    print(f"feet carry {plain:.1f} N, with 3 kg {loaded:.1f} N")
    assert abs(plain - total_mass(repo) * 9.81) < 0.1 * plain
    assert abs((loaded - plain) - 3 * 9.81) < 0.15 * 3 * 9.81


def test_floor_friction_acts(repo, tmp_path):
    """A slippery floor (mu 0.1 instead of 0.8) changes where the trot goes."""
    def run(*args):
        p = tmp_path / "s.json"
        r = quadctl(repo, "--gait", "trot", "--velocity", "0.2", "0", "0", "--duration", "8",
                    "--summary", str(p), *args)
        assert r.returncode == 0, r.stderr
        return json.loads(p.read_text())
    default, slippery = run(), run("--set", "sim.floor_friction=[0.1, 0.02, 0.01]")
    assert slippery["world"]["floor_friction"] == [0.1, 0.02, 0.01]
    print(default["distance"], slippery["distance"])
    assert abs(default["distance"] - slippery["distance"]) > 0.01


@pytest.mark.skipif(shutil.which("unshare") is None, reason="unshare not available")
def test_push_command_over_lcm(repo, tmp_path):
    from quadctl import netns
    ok, why = netns.available()
    assert ok, f"cannot make a private network namespace: {why}"
    summary, log = tmp_path / "summary.json", tmp_path / "lcm.lcm"
    waiter = ("import lcm, sys\nfrom quadctl import lcm_channels as ch\n"
              "from quadctl.msgs.quadctl_lcm import controller_state_t as S\n"
              "lc = lcm.LCM(ch.default_url()); seen = []\n"
              "lc.subscribe(ch.CONTROLLER_STATE, lambda c, d: seen.append(S.decode(d).mode))\n"
              "while not seen or seen[-1] != S.MODE_STAND: lc.handle_timeout(100)\n")
    with netns.Namespace() as ns:
        sim = ns.popen([str(repo / "build" / "quadctl"), "sim", "--realtime", "--start", "stand", "--quiet",
                        "--duration", "60", "--summary", str(summary), "--log", str(log)],
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            ns.run([sys.executable, "-c", waiter], env=ENV, timeout=30, check=True)
            bad = ns.run([sys.executable, "-m", "quadctl", "send", "push", "0", "0", "0", "--duration", "20"],
                         env=ENV, capture_output=True, text=True, timeout=30)
            sent = ns.run([sys.executable, "-m", "quadctl", "send", "push", "0", "60", "0", "--duration", "0.1"],
                          env=ENV, capture_output=True, text=True, timeout=30)
            ns.run([sys.executable, "-c", "import time; time.sleep(1.0)"], timeout=10)
        finally:
            sim.send_signal(2)
            _, sim_err = sim.communicate(timeout=30)
    assert bad.returncode == 2 and "duration = 20 s is outside (0, 10] s" in bad.stderr, bad.stderr
    assert sent.returncode == 0, sent.stderr
    assert "sent push (0, 60, 0) N for 0.1 s on QUADCTL_CMD_PUSH" in sent.stderr
    assert sim.returncode == 0, sim_err
    s = json.loads(summary.read_text())
    assert len(s["pushes"]) == 1, s["pushes"]
    p = s["pushes"][0]
    assert p["source"] == "lcm" and p["applied"] and p["force"] == [0, 60, 0] and p["duration"] == 0.1
    t, v, _ = robot_states(log)
    peak = np.abs(v[(t > p["time"]) & (t < p["time"] + 0.3), 1]).max()
    assert peak > 0.3 * 60 * 0.1 / total_mass(repo)
    assert s["allocations"] == 0  # the push path on the control thread allocates nothing


def test_recovery_crosses_the_5cm_step(repo, tmp_path):
    """Issue 14 item 3 (docs/terrain-and-pushes.md, "Recovery"): trotting at 0.2 m/s in command
    mode onto a 5 cm step, with the edge at three distances (the feet meet it at different gait
    phases), the defaults (velocity loop and recovery on) cross it: no fall and the trunk past the
    step's far end; the paper's law (velocity loop and recovery off) does not cross it with the edge
    at 1 m (it falls there; elsewhere it may stall at the riser). The four runs go two at a time."""
    def start(name, edge, *args):
        p = tmp_path / f"{name}.json"
        proc = subprocess.Popen(
            [str(repo / "build" / "quadctl"), "sim", "--no-lcm", "--quiet", "--standing", "--gait", "trot",
             "--velocity", "0.2", "0", "0", "--duration", "20", "--terrain", "step",
             "--set", "terrain.step_height=0.05", "--set", "terrain.length=1.0",
             "--set", f"terrain.start={edge}", "--summary", str(p), *args],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV)
        return proc, p

    def finish(job):
        proc, p = job
        _, err = proc.communicate(timeout=300)
        assert proc.returncode == 0, err
        return json.loads(p.read_text())

    runs = [("on", 0.8), ("on", 1.0), ("on", 1.3), ("paper", 1.0)]
    paper = ["--set", "recovery.enabled=false", "--set", "velocity_loop.enabled=false"]
    results = []
    for i in range(0, len(runs), 2):
        jobs = [start(f"{law}_{edge}", edge, *(paper if law == "paper" else [])) for law, edge in runs[i:i + 2]]
        results += [finish(j) for j in jobs]
    for (law, edge), s in zip(runs, results):
        print(law, edge, s["fell"], s["fall_time"], s["walk_end_x"], s["max_roll"], s["max_pitch"])
        assert s["world"]["terrain"]["start"] == edge
    for (law, edge), s in zip(runs[:3], results[:3]):
        assert not s["fell"] and s["walk_end_x"] > edge + 1.0, (law, edge, s)
    assert results[3]["fell"] or results[3]["walk_end_x"] < 1.0 + 1.0, results[3]


STEP7_EDGE = 1.25  # with Eq. R4 off the trot falls on this step (15.96 s); with it, it crosses


def test_recovery_climbs_7cm_and_catches_100N_pushes(repo, tmp_path):
    """Issue 29 (docs/terrain-and-pushes.md, "Higher steps and stronger pushes"): trotting at
    0.2 m/s in command mode, the defaults cross a 7 cm step (up, 1 m, down) and walk on after a
    100 N x 0.1 s push sideways and one forward; with Eq. R4 off (terrain following) the same step
    is a fall, and with Eq. R1a off (the swing feet turned with the tilt) the same sideways push
    is. The six runs go two at a time."""
    walk = ["--standing", "--gait", "trot", "--velocity", "0.2", "0", "0", "--duration", "20"]
    step = ["--terrain", "step", "--set", "terrain.step_height=0.07", "--set", "terrain.length=1.0",
            "--set", f"terrain.start={STEP7_EDGE}"]
    side = ["--push", "8.1:0,100,0:0.1"]
    runs = {
        "step7": step,
        "step7_without_R4": step + ["--set", "recovery.terrain_following=false"],
        "sideways": side,
        "sideways_without_R1a": side + ["--set", "recovery.attitude_swing_height_only=false"],
        "forward": ["--push", "8.4:100,0,0:0.1"],
        "step7_at_0.825": step[:-1] + ["terrain.start=0.825"],
    }

    def start(name, args):
        p = tmp_path / f"{name}.json"
        proc = subprocess.Popen([str(repo / "build" / "quadctl"), "sim", "--no-lcm", "--quiet", *walk, *args,
                                 "--summary", str(p)],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV)
        return proc, p

    names, results = list(runs), {}
    for i in range(0, len(names), 2):
        jobs = {n: start(n, runs[n]) for n in names[i:i + 2]}
        for n, (proc, p) in jobs.items():
            _, err = proc.communicate(timeout=300)
            assert proc.returncode == 0, err
            results[n] = json.loads(p.read_text())
    for n, s in results.items():
        print(n, s["fell"], s["fall_time"], round(s["walk_end_x"], 2), round(s["max_roll"], 3))
    edge = {"step7": STEP7_EDGE, "step7_at_0.825": 0.825}
    for n in ("step7", "step7_at_0.825", "sideways", "forward"):
        s = results[n]
        assert not s["fell"] and s["walk_end_x"] > edge.get(n, 1.0) + 1.0, (n, s)
    assert results["sideways"]["pushes"][0]["applied"] and results["forward"]["pushes"][0]["applied"]
    assert results["step7_without_R4"]["fell"], results["step7_without_R4"]
    assert results["sideways_without_R1a"]["fell"], results["sideways_without_R1a"]
