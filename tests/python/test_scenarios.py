"""The paper's scenarios run through the real executable (headless MuJoCo), plus the run-level
guarantees: determinism, clean shutdown, bad configuration, no allocation in the loop.

Each test runs `build/quadctl sim ...` and reads its summary JSON and LCM log.
"""
import json
import math
import signal
import subprocess
import time

import numpy as np
import pytest

from quadctl import _core, lcm_log, lcm_names
from quadctl.msgs.quadctl_lcm import controller_state_t, status_t

LEGS = ("FR", "FL", "RR", "RL")


@pytest.fixture(scope="module")
def quadctl(repo):
    exe = repo / "build" / "quadctl"
    assert exe.is_file(), "build/quadctl missing: run tools/setup.sh"
    return exe


def sim(quadctl, tmp_path, *args, log=True, timeout=300):
    summary = tmp_path / "summary.json"
    cmd = [str(quadctl), "sim", "--no-lcm", "--quiet", "--summary", str(summary), *args]
    if log:
        cmd += ["--log", str(tmp_path / "run.lcm")]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    assert r.returncode == 0, r.stdout + r.stderr
    print(r.stdout)
    return json.loads(summary.read_text()), (tmp_path / "run.lcm" if log else None), r.stdout


def gait_window(d, after=1.0):
    walking = np.isin(d["mode"], lcm_names.GAIT_MODES)
    assert walking.any(), "the gait never started"
    t0 = d["t"][np.argmax(walking)]
    return walking & (d["t"] >= t0 + after)


# ---- scenario 1: suspended leg following the Bezier step at 1 Hz (paper Fig. 8) --------------
@pytest.mark.parametrize("name,direction_deg", [("frontal", 0.0), ("lateral", 90.0)])
def test_suspended_leg_follows_bezier_step(quadctl, tmp_path, name, direction_deg):
    d_step, h, f = 0.1, 0.1, 1.0
    summary, log, _ = sim(quadctl, tmp_path, "--suspended", "--fixed-step", str(d_step), str(direction_deg),
                          str(f), "--set", f"gait.step_height={h}", "--duration", "9")
    assert summary["falls"] == 0
    d = lcm_log.controller_states(log)
    w = gait_window(d, after=1.0)  # the step curves have faded in (0.5 s)
    # the reference is the paper's Bezier step: re-evaluate it independently through the bindings
    cfg = _core.load_config(str(quadctl.parents[1] / "models/go1/quadctl.yaml"))
    model = _core.load_model_from_config(cfg)
    curve = _core.StepCurve(cfg.gait.curve_support_share)
    idx = np.flatnonzero(w)[::97]
    for leg in range(4):
        p3 = model.nominal_foot_position(leg, cfg.gait.base_height)
        curve.set_shape(p3, d_step, h, math.radians(direction_deg))
        for k in idx:
            ref = curve.evaluate(d["phase"][k, leg], f, cfg.gait.occupancy)
            np.testing.assert_allclose(d["foot_des"][k, leg], ref.position, atol=1e-9)
    err = np.linalg.norm(d["foot_error"][w], axis=2)  # N x 4
    rms, peak = np.sqrt((err**2).mean(axis=0)), err.max(axis=0)
    print(f"suspended {name}: RMS foot error [mm]", np.round(rms * 1e3, 2), "max", np.round(peak * 1e3, 2))
    assert np.all(rms < 0.005) and np.all(peak < 0.015)
    # the feet really move the step: stroke along the step direction ~ 2 * 0.7 * d
    axis = np.array([math.cos(math.radians(direction_deg)), math.sin(math.radians(direction_deg)), 0])
    stroke = np.ptp(d["foot"][w] @ axis, axis=0)
    assert np.all(np.abs(stroke - 1.4 * d_step) < 0.02), stroke


# ---- scenario 2: on the ground, straight ahead for 30 s --------------------------------------
@pytest.mark.parametrize("gait", ["trot", "walk"])
def test_walks_straight_30_s_without_falling(quadctl, tmp_path, gait):
    v = 0.2
    summary, log, _ = sim(quadctl, tmp_path, "--gait", gait, "--velocity", str(v), "0", "0",
                          "--duration", "33.5")  # 3.5 s to stand up and start, then 30 s of gait
    assert summary["falls"] == 0
    assert summary["final_mode"] == gait
    assert summary["walk_time"] >= 30.0
    achieved = summary["displacement"] / summary["walk_time"]
    print(f"{gait}: commanded {v} m/s, achieved {achieved:.3f} m/s ({achieved / v:.2f}x)")
    assert 0.6 * v < achieved < 1.4 * v
    d = lcm_log.controller_states(log)
    w = gait_window(d)
    assert np.abs(d["roll"][w]).max() < 0.3 and np.abs(d["pitch"][w]).max() < 0.3
    # it went forward: heading kept, little sideways drift compared with the distance
    assert abs(d["yaw"][w][-1] - d["yaw"][w][0]) < 0.5


# ---- stepping in place: the stance-force feed-forward (ours) against the paper's law -----------
PAPER_LEG_LAW = ("--set", "impedance.stance_force_feed_forward=false",
                 "--set", "gait.support_stroke_matches_speed=false")


@pytest.mark.parametrize("gait,max_drift", [("trot", 0.20), ("walk", 0.60)])
def test_stepping_in_place_barely_drifts_with_the_stance_force(quadctl, tmp_path, gait, max_drift):
    """Zero twist for 20 s (17 s of gait). With the paper's leg law the K_xd spring alone carries
    the trunk; its diagonal joint gains (Eq. 50) couple the sag to a fore-aft deflection, and the
    robot walks backwards ~6 cm/s (0.90 m trot / 1.04 m walk over the last 15 s, measured). With the
    stance force (default) 0.09 m / 0.30 m. docs/paper-notes.md item 28."""
    def drift(tag, *extra):
        d_ = tmp_path / tag
        d_.mkdir()
        # the leg laws open loop: the velocity loop and recovery (ours, command mode) would hide the
        # drift and level the pitch
        summary, log, _ = sim(quadctl, d_, "--gait", gait, "--velocity", "0", "0", "0", "--duration", "20",
                              "--set", "velocity_loop.enabled=false", "--set", "recovery.enabled=false", *extra)
        assert summary["falls"] == 0 and summary["final_mode"] == gait
        d = lcm_log.controller_states(log)
        w = d["t"] >= d["t"][-1] - 15.0
        p = d["base_position"][w]
        return np.hypot(*(p[-1, :2] - p[0, :2])), p[:, 2].mean(), d["pitch"][w].mean()
    on, off = drift("stance_force"), drift("paper", *PAPER_LEG_LAW)
    print(f"{gait} in place, last 15 s: stance force: drift {on[0]:.3f} m, trunk z {on[1]:.4f} m, "
          f"pitch {on[2]:.4f} rad; paper: {off[0]:.3f} m, {off[1]:.4f} m, {off[2]:.4f} rad")
    assert on[0] < max_drift and off[0] > 0.6  # the paper's law drifts; the option fixes most of it
    assert on[1] > off[1] + 0.015  # the sag is gone (~3 cm with the spring alone)
    assert abs(on[2]) < 0.015 and abs(off[2]) > 0.02


# ---- scenario 3: the lemniscate, 2 m at 15 deg/s, one full loop (paper Fig. 17) ----------------
# bounds about 1.6x the measured 3.7 / 3.5 / 6.0 cm (the paper's law alone: 4.6 / 11.6 / 10.7 cm)
@pytest.mark.parametrize("gait,mode,max_rms", [("trot", "joint_pd", 0.06), ("walk", "joint_pd", 0.06),
                                               ("trot", "task_torque", 0.10)])
def test_lemniscate_one_loop(quadctl, tmp_path, gait, mode, max_rms):
    """joint_pd is the paper's Eq. 50 on the motors; task_torque the full law as pure torque."""
    summary, log, out = sim(quadctl, tmp_path, "--gait", gait, "--duration", "28",
                            "--set", f"impedance.mode={mode}")
    assert summary["falls"] == 0 and summary["final_mode"] == gait
    assert summary["walk_time"] >= 24.0  # one loop of the 24 s lemniscate
    print(f"lemniscate {gait} {mode}: RMS path error after 5 s = {summary['rms_path_error']:.4f} m")
    assert summary["rms_path_error"] < max_rms
    assert summary["allocations"] == 0 and summary["allocation_ticks"] > 27000
    # the command rarely asks for more than a motor can give (the thigh at the swing's start)
    d = lcm_log.controller_states(log)
    sat = np.asarray(summary["saturated_ticks"])
    assert np.array_equal(sat, d["saturated"].sum(axis=0)), (sat, d["saturated"].sum(axis=0))
    assert sat.max() < 0.005 * summary["ticks"], sat
    warnings = [e for e in lcm_log.status_events(log) if e.code == "torque_limit"]
    assert (len(warnings) > 0) == (sat.sum() > 0)
    w = gait_window(d, after=5.0)
    # the robot really went round: the reference covers the figure eight and the robot follows it
    ref = d["ref_position"][w]
    assert np.ptp(ref[:, 0]) > 1.0 or np.ptp(ref[:, 1]) > 1.0
    err = np.linalg.norm(ref - np.c_[d["x"][w], d["y"][w]], axis=1)
    assert err.max() < 3 * max_rms


def test_waypoint_path_file(quadctl, tmp_path):
    f = tmp_path / "square.yaml"
    f.write_text("type: waypoints\nfrom_start: true\nspeed: 0.2\n"
                 "points: [[0, 0], [1.0, 0], [1.0, 1.0], [0, 1.0]]\n")
    summary, log, _ = sim(quadctl, tmp_path, "--path", str(f), "--duration", "24")
    assert summary["falls"] == 0
    assert summary["final_mode"] == "stand"  # stops at the end of the path
    assert any(e.code == "path_done" for e in lcm_log.status_events(log))
    d = lcm_log.controller_states(log)
    # placed at the robot's start, tangent to its heading: the last waypoint is 1 m to its left
    w = gait_window(d, after=0.0)
    start = np.array([d["x"][w][0], d["y"][w][0]])
    yaw0 = d["yaw"][w][0]
    goal = start + np.array([-np.sin(yaw0), np.cos(yaw0)])
    end = np.array([d["x"][-1], d["y"][-1]])
    print("waypoints: end", end, "goal", goal)
    assert np.linalg.norm(end - goal) < 0.15


def test_fall_detection_goes_to_damping(quadctl, tmp_path):
    """A tilt limit the trot exceeds: the fall path (damping, status 'fall') really runs."""
    summary, log, _ = sim(quadctl, tmp_path, "--set", "safety.max_tilt=0.02", "--velocity", "0.3", "0", "0",
                          "--duration", "8")
    assert summary["falls"] == 1 and summary["final_mode"] == "damping"
    events = lcm_log.status_events(log)
    fall = [e for e in events if e.code == "fall"]
    assert fall and fall[0].severity == status_t.FAULT and "beyond 0.02" in fall[0].text
    d = lcm_log.controller_states(log)
    assert d["mode"][-1] == controller_state_t.MODE_DAMPING


# ---- commands beyond the step envelope (issue 16 item 9) -------------------------------------
def test_a_combined_command_beyond_the_envelope_is_scaled_keeping_its_direction(quadctl, tmp_path):
    """(0.36, 0.3, 0.9): each axis at safety.max_velocity, far beyond the step envelope combined.
    The twist is scaled as a whole (not each leg by Algorithm 1, which cut the turn rate), the
    telemetry says both, and 10 s of it are about 10 velocity_capped events, not 10000."""
    asked = np.array([0.36, 0.3, 0.9])
    # the cap alone: the velocity loop (ours) adds its correction to the capped twist
    summary, log, _ = sim(quadctl, tmp_path, "--velocity", *map(str, asked), "--duration", "13.5",
                          "--set", "velocity_loop.enabled=false")
    cfg = _core.load_config(str(quadctl.parents[1] / "models/go1/quadctl.yaml"))
    v_max = cfg.gait.step_limits.max_length * cfg.gait.step_limits.max_frequency
    d = lcm_log.controller_states(log)
    w = gait_window(d, after=0.01)  # from the gait's second tick (the first is the mode change)
    assert w.sum() >= 10000
    np.testing.assert_allclose(d["twist_cmd"][w], np.tile(asked, (w.sum(), 1)), rtol=0, atol=1e-15)
    planned = d["twist_planned"][w]
    # direction kept: the ratios of the planned twist are the command's
    np.testing.assert_allclose(planned[:, 2] / planned[:, 0], asked[2] / asked[0], rtol=1e-12)
    np.testing.assert_allclose(planned[:, 1] / planned[:, 0], asked[1] / asked[0], rtol=1e-12)
    # inside the envelope, at its edge: the fastest leg at 0.36 m/s (Eq. 41, the telemetry's speeds)
    fastest = d["leg_speed"][w].max(axis=1)
    np.testing.assert_allclose(fastest, v_max, rtol=1e-12)
    model = _core.load_model_from_config(cfg)
    geom = _core.body_geometry_from_feet([model.nominal_foot_position(leg, cfg.gait.base_height) for leg in range(4)])
    asked_fastest = _core.fastest_leg_speed(cfg.body_frame, geom, asked)
    np.testing.assert_allclose(planned, np.tile(asked * v_max / asked_fastest, (len(planned), 1)), rtol=1e-12)
    capped = [e for e in lcm_log.status_events(log) if e.code == "velocity_capped"]
    print(f"{len(capped)} velocity_capped events; planned {planned[0]} for {asked}; first: {capped[0].text}")
    assert 10 <= len(capped) <= 12 and all(e.severity == status_t.WARNING for e in capped)
    assert capped[0].text.startswith(f"1 tick capped (fastest leg {asked_fastest:.4f} > step envelope 0.3600 m/s)")
    assert "ticks capped" in capped[1].text


def test_a_velocity_beyond_max_velocity_is_refused_not_capped_silently(quadctl):
    """--velocity 0.40 0 0 ran bit for bit as 0.36 (Algorithm 1 capped every leg), the telemetry
    saying 0.40: max_velocity is now within the envelope, and a command beyond it is refused."""
    r = subprocess.run([str(quadctl), "sim", "--no-lcm", "--quiet", "--duration", "1", "--velocity", "0.40", "0",
                        "0"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 2, r.stdout + r.stderr
    assert "--velocity: component 0 (0.4) exceeds safety.max_velocity[0] 0.36" in r.stderr


# ---- run-level guarantees -------------------------------------------------------------------
def test_deterministic_log_bit_for_bit(quadctl, tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    a.mkdir(), b.mkdir()
    sim(quadctl, a, "--duration", "6")
    sim(quadctl, b, "--duration", "6")
    da, db = (a / "run.lcm").read_bytes(), (b / "run.lcm").read_bytes()
    assert len(da) > 100000
    assert da == db


def test_log_is_standard_lcm_with_every_tick(quadctl, tmp_path):
    summary, log, _ = sim(quadctl, tmp_path, "--duration", "2")
    d = lcm_log.controller_states(log)
    assert len(d["t"]) == 2000 and np.allclose(np.diff(d["t"]), 0.001)
    events = lcm_log.status_events(log)
    assert any(e.code == "mode" for e in events)


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_signal_stops_cleanly_and_flushes_the_log(quadctl, tmp_path, sig):
    log = tmp_path / "run.lcm"
    p = subprocess.Popen([str(quadctl), "sim", "--no-lcm", "--quiet", "--duration", "0", "--realtime",
                          "--log", str(log), "--summary", str(tmp_path / "s.json")],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    # running, and logging, for a while (~1.6 s: 4 MB; whatever the start-up takes on a loaded machine)
    end = time.time() + 60
    while not (log.exists() and log.stat().st_size > 4_000_000):
        assert p.poll() is None and time.time() < end, p.communicate()[1] if p.poll() is not None else "no log"
        time.sleep(0.1)
    p.send_signal(sig)
    out, err = p.communicate(timeout=30)
    assert p.returncode == 0, err
    assert "quadctl sim summary" in out
    d = lcm_log.controller_states(log)
    assert len(d["t"]) > 1000
    s = json.loads((tmp_path / "s.json").read_text())
    assert s["ticks"] == len(d["t"]) + s["dropped_telemetry"]  # the log holds every tick it was given
    assert s["dropped_telemetry"] < s["ticks"] / 10


@pytest.mark.parametrize("args,message", [
    (["--set", "gait.occupancy=1.5"], "gait.occupancy: value 1.5 is out of range"),
    (["--set", "gait.nosuch=1"], "--set gait.nosuch: unknown key"),
    (["--set", "impedance.mode=magic"], "impedance.mode: unknown impedance mode 'magic'"),
    (["--config", "/nonexistent.yaml"], "config '/nonexistent.yaml': cannot open"),
    (["--gait", "gallop"], "gait.type: unknown gait 'gallop'"),
    (["--duration", "abc"], "--duration: expected a number"),
    (["--velocity", "9", "0", "0"], "exceeds safety.max_velocity"),
    (["--bogus"], "The following argument was not expected: --bogus"),  # CLI11's words
    (["--set", "model.rotor_armature=[0.01, 0.01, 0.01]"], "but the MJCF joint FR_hip_joint has armature"),
    (["--set", 'gait.occupancy="0.8"'], "gait.occupancy: expected a number, got the quoted string '0.8'"),
    (["--rt-priority", "5"], "--rt-priority needs --realtime"),
    (["--suspended", "--suspended-height", "-5"], "--suspended-height must be in [0.4, 5] m"),
    (["--at", "3:gallop"], "--at: unknown mode 'gallop'"),
    (["--at", "soon:walk"], "--at: expected a number"),
    (["--duration", "1e12"], "--duration must be in [0, 1e7] s"),
    (["--summary", "/proc/no/such/summary.json"], "--summary '/proc/no/such/summary.json': cannot write"),
    (["--set", "model.mjcf=go1.urdf"], "is a URDF (<robot>), not an MJCF scene (<mujoco>)"),
    # issue 13 item 10: one range per quantity (the config's number rules, the backend's step range)
    (["--velocity", "0", "0", "0x1"], "--velocity: expected a number, got '0x1' (decimal notation, finite)"),
    (["--duration", "inf"], "--duration: expected a number, got 'inf'"),
    (["--physics-dt", "1e-7"], "physics_timestep must be 0 (the model's) or in [1e-05, the control period] s"),
    (["--physics-dt", "0.002"], "physics_timestep must be 0 (the model's) or in [1e-05, the control period] s"),
    (["--set", "impedance.stiffness=[1e5, 1e5, 1e5]"],
     "impedance.stiffness[0][0]: value 100000 is out of range (0, 10000]"),
])
def test_bad_start_up_is_a_clear_error(quadctl, args, message):
    r = subprocess.run([str(quadctl), "sim", "--no-lcm", "--quiet", "--duration", "1", *args],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2, r.stdout + r.stderr
    assert message in r.stderr


def test_a_broken_urdf_is_one_clear_line(quadctl, tmp_path, repo):
    """urdfdom's own multi-line console errors are folded into the project's one message."""
    bad = tmp_path / "bad.urdf"
    bad.write_text((repo / "models/go1/go1.urdf").read_text().replace(
        '<joint name="FL_thigh_joint" type="revolute">', '<joint name="FL_thigh_joint" type="revolute"', 1))
    r = subprocess.run([str(quadctl), "sim", "--no-lcm", "--quiet", "--duration", "1", "--set", f"model.urdf={bad}"],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2
    assert r.stderr.strip().splitlines() == [
        f"quadctl: robot model '{bad}': is not a valid URDF (urdfdom: Error reading Attributes.)"], r.stderr


def test_missing_model_file_is_named(quadctl, tmp_path, repo):
    cfg = (repo / "models/go1/quadctl.yaml").read_text().replace("urdf: go1.urdf", "urdf: missing.urdf")
    f = tmp_path / "quadctl.yaml"
    f.write_text(cfg)
    for name in ("go1.xml", "scene.xml"):
        (tmp_path / name).write_text((repo / "models/go1" / name).read_text())
    r = subprocess.run([str(quadctl), "sim", "--no-lcm", "--config", str(f), "--duration", "1"],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2
    assert "model.urdf: model file" in r.stderr and "missing.urdf" in r.stderr


def test_quoted_number_in_a_config_file_is_rejected(quadctl, tmp_path, repo):
    cfg = (repo / "models/go1/quadctl.yaml").read_text()
    assert "occupancy: 0.8" in cfg
    f = tmp_path / "quadctl.yaml"
    f.write_text(cfg.replace("occupancy: 0.8", 'occupancy: "0.8"'))
    for name in ("go1.urdf", "go1.xml", "scene.xml"):
        (tmp_path / name).write_text((repo / "models/go1" / name).read_text())
    r = subprocess.run([str(quadctl), "sim", "--no-lcm", "--quiet", "--config", str(f), "--duration", "1"],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2, r.stdout + r.stderr
    assert "gait.occupancy: expected a number, got the quoted string" in r.stderr


def test_gait_switch_walk_trot_walk_on_the_ground(quadctl, tmp_path):
    """Scripted mode requests (--at), as LCM would send them: walk -> trot -> walk, then lie down."""
    summary, log, _ = sim(quadctl, tmp_path, "--start", "stand", "--at", "3:walk", "--at", "12:trot",
                          "--at", "20:walk", "--at", "27:lie_down", "--duration", "30")
    assert summary["falls"] == 0 and summary["final_mode"] == "passive"
    d = lcm_log.controller_states(log)
    modes = d["mode"]
    # the sequence of modes, collapsed
    seq = [int(modes[0])] + [int(m) for a, m in zip(modes[:-1], modes[1:]) if m != a]
    walk, trot = controller_state_t.MODE_WALK, controller_state_t.MODE_TROT
    assert seq.count(walk) == 2 and seq.count(trot) == 1, seq
    i_trot = seq.index(trot)
    assert seq[i_trot - 1] == walk and seq[i_trot + 1] == walk, seq
    # still walking forward after each switch: the trunk height never sagged to a fall
    assert np.min(d["base_position"][:, 2][(d["t"] > 3) & (d["t"] < 27)]) > 0.2


def test_refused_real_time_priority_is_a_clear_error(quadctl):
    """In a user namespace SCHED_FIFO / mlockall are refused: a message and exit 2, not a crash."""
    import shutil
    if shutil.which("unshare") is None or subprocess.run(["unshare", "-rn", "true"]).returncode != 0:
        pytest.skip("no user namespaces here")
    r = subprocess.run(["unshare", "-rn", str(quadctl), "sim", "--no-lcm", "--realtime", "--rt-priority", "5",
                        "--duration", "1"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 2, r.stdout + r.stderr
    assert "--rt-priority:" in r.stderr and "terminate" not in r.stderr
