"""quadctl.Robot (python/quadctl/client.py) against a live `quadctl sim --realtime` over udpm, both
inside one private network namespace (docs/design.md §8, docs/python-api.md).

Each test runs a client script in the namespace; the script prints what it saw as JSON, and the
sim's summary says how many commands the controller received.
"""
import json
import shutil
import subprocess
import sys
import textwrap

import pytest

from conftest import tool_env

pytestmark = pytest.mark.skipif(shutil.which("unshare") is None, reason="unshare not available")
ENV = tool_env()
SIM = ["sim", "--realtime", "--start", "passive", "--quiet", "--duration", "600",
       "--set", "controller.velocity_source=command"]


def run_live(repo, tmp_path, script, sims=((None, []),), timeout=120):
    """Run the client `script` against the sims [(instance id or None, extra args)] in one
    namespace; (the script's JSON, [summary of each sim])."""
    from quadctl import netns
    ok, why = netns.available()
    assert ok, f"cannot make a private network namespace: {why}"
    exe = str(repo / "build" / "quadctl")
    summaries = [tmp_path / f"summary{i}.json" for i in range(len(sims))]
    with netns.Namespace() as ns:
        procs = []
        try:
            for (iid, extra), summary in zip(sims, summaries):
                ids = ["--instance-id", str(iid), "--allow-second-instance"] if iid else []
                procs.append(ns.popen([exe, *SIM, *ids, *extra, "--summary", str(summary)],
                                      stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True))
            client = ns.run([sys.executable, "-c", textwrap.dedent(script)], env=ENV,
                            capture_output=True, text=True, timeout=timeout)
        finally:
            errs = []
            for p in procs:
                p.send_signal(2)  # SIGINT: clean stop, the summary written
                errs.append(p.communicate(timeout=30)[1])
    assert client.returncode == 0, client.stdout + client.stderr
    for p, err in zip(procs, errs):
        assert p.returncode == 0, err
    out = json.loads(client.stdout.strip().splitlines()[-1])
    print(json.dumps(out, indent=1)[:3000])
    return out, [json.loads(s.read_text()) for s in summaries]


SESSION = r"""
    import json, math, signal
    import quadctl
    out = {}
    with quadctl.Robot() as robot:
        out["first_mode"] = robot.state.mode_name
        heard = []
        robot.on_status(lambda e: heard.append(e.code))
        out["stand"] = robot.stand().mode_name
        out["trot"] = robot.trot().mode_name
        out["stand_from_trot"] = robot.stand().mode_name
        out["walk"] = robot.walk().mode_name
        out["stand_from_walk"] = robot.stand().mode_name
        s0 = robot.state
        out["move_end"] = robot.move(0.2, 0.0, 0.0, 5.0).mode_name
        s1 = robot.state
        out["distance"] = math.dist(s0.base_position[:2], s1.base_position[:2])
        out["heading"] = s1.pose[2] - s0.pose[2]
        # a waypoint path, 0.4 m ahead, followed to its end
        a = robot.state
        b = robot.follow({"type": "waypoints", "from_start": True, "speed": 0.2,
                          "points": [[0.0, 0.0], [0.4, 0.0]]})
        out["follow"] = [b.mode_name, math.dist(a.base_position[:2], b.base_position[:2])]
        try:
            robot.follow({"type": "line", "from_start": True, "speed": 0.1})
        except quadctl.CommandRefused as e:
            out["follow_refused"] = str(e)
        # a refused value: raises before anything is sent
        sent = robot.sent
        try:
            robot.move(5.0, 0.0, 0.0, 1.0)
            out["refused"] = None
        except quadctl.CommandRefused as e:
            out["refused"] = str(e)
        out["sent_by_refused"] = robot.sent - sent
        # ignored requests: they raise with the controller's reason
        out["lie_down"] = robot.lie_down().mode_name
        try:
            robot.walk()
            out["ignored_walk"] = None
        except quadctl.CommandIgnored as e:
            out["ignored_walk"] = [e.status.code, e.status.text]
        try:
            robot.resume()
            out["ignored_resume"] = None
        except quadctl.CommandIgnored as e:
            out["ignored_resume"] = [e.status.code, e.status.text]
        out["estop"] = robot.estop().mode_name
        out["resume"] = robot.resume().mode_name
        out["heard"] = heard
        out["params"] = robot.set_params(step_height=0.07)
        robot.stand()
        sent = robot.sent
        # leave the context mid-move: the feeding stops, the controller's watchdog stops the gait
        def interrupt(signum, frame):
            raise KeyboardInterrupt
        signal.signal(signal.SIGALRM, interrupt)
        signal.setitimer(signal.ITIMER_REAL, 3.0)
        try:
            robot.move(0.2, 0.0, 0.0, 30.0)
        except KeyboardInterrupt:
            out["interrupted_in"] = robot.state.mode_name
    out["sent"] = sent = robot.sent
    with quadctl.Robot() as watcher:
        out["after_exit"] = [e.code for e in watcher.events(timeout=3.0)
                             if e.code in ("watchdog", "mode")]
        watcher.wait_for("stand", 10.0)
        out["final"] = watcher.state.mode_name
        out["sent"] += watcher.sent
    print(json.dumps(out))
"""


@pytest.mark.long
def test_a_session_stand_move_refused_ignored_and_the_watchdog_on_exit(repo, tmp_path):
    r, (summary,) = run_live(repo, tmp_path, SESSION)
    assert r["first_mode"] == "passive" and r["stand"] == "stand" and r["move_end"] == "stand"
    assert (r["trot"], r["stand_from_trot"], r["walk"], r["stand_from_walk"]) == ("trot", "stand", "walk", "stand")
    assert (r["estop"], r["resume"]) == ("damping", "passive"), r
    assert r["heard"].count("ignored") == 2 and "mode" in r["heard"], r["heard"]  # on_status callbacks
    assert abs(r["distance"] - 1.0) < 0.1, r  # move(0.2, 0, 0, 5): 1 m of ground truth
    assert "exceeds the limit" in r["refused"], r
    assert r["sent_by_refused"] == 0
    assert r["follow"][0] == "stand" and abs(r["follow"][1] - 0.4) < 0.06, r
    assert "no end" in r["follow_refused"]
    assert r["lie_down"] == "passive"
    assert r["ignored_walk"] == ["ignored", "walk/trot needs the robot standing"]
    assert r["ignored_resume"] == ["ignored", "resume: not in damping mode"]
    assert r["params"] == "parameters updated"
    assert r["interrupted_in"] == "trot"
    assert "watchdog" in r["after_exit"] and r["final"] == "stand", r
    # every command the clients sent reached the controller, the refused one never left
    assert summary["lcm_received"] == r["sent"], (summary["lcm_received"], r["sent"])
    assert summary["lcm_rejected"] == 0


TWO = r"""
    import json
    import quadctl
    out = {}
    try:
        quadctl.Robot(connect_timeout=5.0).open()
        out["error"] = None
    except quadctl.RobotError as e:
        out["error"] = str(e)
    with quadctl.Robot(instance=12) as b, quadctl.Robot(instance=11) as a:
        out["b"] = b.stand().mode_name
        out["a"] = a.state.mode_name
        out["instances"] = [a.state.instance, b.state.instance]
    print(json.dumps(out))
"""


@pytest.mark.long
def test_two_controllers_need_instance(repo, tmp_path):
    r, (s11, s12) = run_live(repo, tmp_path, TWO, sims=((11, []), (12, [])))
    assert "2 controllers" in r["error"] and "instance 11" in r["error"] and "instance 12" in r["error"]
    assert r["b"] == "stand" and r["a"] == "passive" and r["instances"] == [11, 12]
    assert s12["lcm_received"] >= 1 and s11["lcm_other_instance"] >= 1


@pytest.mark.long
def test_the_walk_square_example(repo, tmp_path):
    script = f"""
        import runpy, sys
        sys.argv = ["walk_square.py", "--side", "0.4"]
        runpy.run_path({str(repo / "examples" / "walk_square.py")!r}, run_name="__main__")
    """
    r, (summary,) = run_live(repo, tmp_path, script, timeout=150)
    import math
    assert len(r["sides"]) == 4 and all(abs(s - 0.4) < 0.06 for s in r["sides"]), r
    assert all(abs(t - math.pi / 2) < 0.25 for t in r["turns"]), r
    assert summary["lcm_rejected"] == 0


SHELL_SEQUENCE = r"""
    import json, subprocess, sys
    import quadctl
    def send(*args):
        r = subprocess.run([sys.executable, "-m", "quadctl", "send", *args], capture_output=True, text=True,
                           timeout=120)
        assert r.returncode == 0, r.stderr
        return r.stderr
    out = {}
    send("mode", "stand")
    with quadctl.Robot() as robot:
        robot.wait_for("stand", 30)
        out["stood"] = robot.state.mode_name
    out["sent"] = send("velocity", "0.2", "0", "0", "--duration", "4", "--gait", "trot")
    with quadctl.Robot() as robot:
        out["end_mode"] = robot.state.mode_name
    print(json.dumps(out))
"""


@pytest.mark.long
def test_the_shell_sequence_walks_send_velocity_with_gait(repo, tmp_path):
    """Issue 26's shell sequence: `send mode stand`, then `send velocity 0.2 0 0 --duration 4 --gait
    trot` in a second process starts the trot and feeds it from its first tick: about 0.8 m, then
    the stand (before, the watchdog stopped the trot before the second process's first message)."""
    out, (summary,) = run_live(repo, tmp_path, SHELL_SEQUENCE)
    assert out["stood"] == "stand" and out["end_mode"] == "stand", out
    assert "in trot, then zero and the stand" in out["sent"], out
    print("distance walked", summary["distance"])
    assert 0.7 <= summary["distance"] <= 0.9, summary["distance"]  # 4 s at 0.2 m/s


ON_THE_ROBOT = r"""
    import json, math
    import quadctl
    out = {}
    with quadctl.Robot(connect_timeout=30) as robot:
        out["first_mode"] = robot.state.mode_name
        out["stand"] = robot.stand(timeout=30).mode_name
        x0, y0, _ = robot.state.pose
        out["after_move"] = robot.move(0.15, 0.0, 0.0, 4.0, gait="trot").mode_name
        x1, y1, _ = robot.state.pose
        out["walked"] = math.hypot(x1 - x0, y1 - y0)
        out["link"] = robot.state.link is not None
        out["lie_down"] = robot.lie_down(timeout=30).mode_name
    print(json.dumps(out))
"""


@pytest.mark.long
def test_the_same_client_drives_go1_low_on_the_emulator(repo, tmp_path):
    """quadctl.Robot against `quadctl go1-low` and `emulate-go1 --lockstep` on loopback (one private
    namespace, QUADCTL_TEST set): stand up on request, trot 4 s at 0.15 m/s on the estimator's pose,
    lie down; the link health reaches the client."""
    from quadctl import netns
    ok, why = netns.available()
    assert ok, f"cannot make a private network namespace: {why}"
    exe = str(repo / "build" / "quadctl")
    env = tool_env(QUADCTL_TEST=1)
    summary = tmp_path / "go1.json"
    with netns.Namespace() as ns:
        emu = ns.popen([exe, "emulate-go1", "--lockstep", "--no-lcm", "--quiet"], env=env,
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        go1 = ns.popen([exe, "go1-low", "--robot-ip", "127.0.0.1", "--quiet", "--duration", "0", "--link-timeout",
                        "0.1", "--set", "safety.max_stale_ticks=150", "--summary", str(summary)],
                       env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            client = ns.run([sys.executable, "-c", textwrap.dedent(ON_THE_ROBOT)], env=ENV, capture_output=True,
                            text=True, timeout=180)
        finally:
            go1.send_signal(2)  # SIGINT: damping for 0.5 s, the summary written
            go1_err = go1.communicate(timeout=30)[1]
            emu.send_signal(2)
            emu.communicate(timeout=30)
    assert client.returncode == 0, client.stdout + client.stderr + go1_err
    assert go1.returncode == 0, go1_err
    out = json.loads(client.stdout.strip().splitlines()[-1])
    print(out)
    assert out["first_mode"] == "passive" and out["stand"] == "stand" and out["after_move"] == "stand", out
    assert out["lie_down"] == "passive" and out["link"], out
    assert 0.4 <= out["walked"] <= 0.8, out  # 4 s at 0.15 m/s, on the estimator's pose
    s = json.loads(summary.read_text())
    assert s["backend"] == "go1-low" and s["falls"] == 0, s


@pytest.mark.long
def test_the_step_height_and_estimate_examples(repo, tmp_path):
    """examples/step_height.py: the swing follows a step height set between two walks (0.06 m, the
    config's, then 0.09 m): its apex above the median support height rises by the 0.03 m asked (the
    apex measured this way, in the trunk frame, is about 0.04 m above h at both heights: not
    analysed here, so the test checks the change); examples/estimate_vs_truth.py: the estimate's planar error while
    trotting stays within a few centimetres (docs/estimation.md)."""
    script = f"""
        import io, json, runpy, sys, contextlib
        out = {{}}
        for name, argv in (("step_height", ["--height", "0.09"]), ("estimate_vs_truth", ["--duration", "5"])):
            sys.argv = [name + ".py", *argv]
            buf = io.StringIO()
            with contextlib.redirect_stdout(buf):
                runpy.run_path({str(repo / "examples")!r} + "/" + name + ".py", run_name="__main__")
            out[name] = json.loads(buf.getvalue().strip().splitlines()[-1])
        print(json.dumps(out))
    """
    r, (summary,) = run_live(repo, tmp_path, script, sims=((None, ["--set", "controller.pose_source=estimator"]),),
                             timeout=200)
    step = r["step_height"]
    assert step["reply"] == "parameters updated" and step["before"] > 0.06, step
    assert abs((step["after"] - step["before"]) - 0.03) < 0.0075, step
    est = r["estimate_vs_truth"]
    assert len(est["samples"]) >= 3 and all(s["valid"] for s in est["samples"]), est
    assert est["max_error"] < 0.1, est
    assert summary["falls"] == 0
