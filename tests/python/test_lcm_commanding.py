"""Scenario 4: commanding a running `quadctl sim --realtime` over LCM (udpm, host-only) from a
Python client, both inside one private network namespace (docs/design.md §8).

The client waits for the robot to stand, switches it to trot, drives it forward with velocity
commands at 20 Hz, sends a malformed (truncated) and a NaN-carrying command (both must be rejected
with a status message and change nothing), switches to the static walk while driving, then goes
quiet: the watchdog must stop the gait and return the robot to standing. Then lie down, stand up,
e-stop (damping) and resume. The client prints what it saw as JSON.
"""
import json
import shutil
import subprocess
import sys
import textwrap

import pytest

from conftest import tool_env
from quadctl.msgs.quadctl_lcm import controller_state_t as S

pytestmark = pytest.mark.skipif(shutil.which("unshare") is None, reason="unshare not available")
ENV = tool_env()

CLIENT = textwrap.dedent(r"""
    import json, math, select, sys, time
    import lcm
    from quadctl import lcm_channels as ch
    from quadctl.msgs.quadctl_lcm import (controller_state_t, mode_command_t, status_t,
                                          velocity_command_t)
    S, R = controller_state_t, mode_command_t
    lc = lcm.LCM(ch.default_url())
    seen = {"modes": [], "status": [], "states": 0}
    last = {}
    def on_state(channel, data):  # 1 kHz: decoded only when looked at (below)
        seen["states"] += 1
        last["data"] = data
    def on_status(channel, data):
        s = status_t.decode(data)
        seen["status"].append([s.code, s.text])
    lc.subscribe(ch.CONTROLLER_STATE, on_state)
    lc.subscribe(ch.STATUS, on_status)
    def handle(wait):
        # everything that has arrived (a client that falls behind would look at old telemetry);
        # then the newest state
        r, _, _ = select.select([lc.fileno()], [], [], wait)
        while r and lc.handle_timeout(0) > 0:
            pass
        if "data" in last:
            last["m"] = controller_state_t.decode(last.pop("data"))
            if not seen["modes"] or seen["modes"][-1] != last["m"].mode:
                seen["modes"].append(last["m"].mode)
    def spin(seconds, each=None, period=0.05):
        end = time.time() + seconds
        next_send = time.time()
        while time.time() < end:
            handle(0.01)
            if each and time.time() >= next_send:
                each()
                next_send = max(next_send + period, time.time() - period)  # no burst after a stall
    def wait_for(pred, timeout):
        end = time.time() + timeout
        while time.time() < end:
            handle(0.01)
            if "m" in last and pred(last["m"]):
                return True
        return False
    def mode(value):
        c = mode_command_t(); c.utime = 0; c.mode = value
        lc.publish(ch.CMD_MODE, c.encode())
    def vel(vx, vy=0.0, wz=0.0):
        c = velocity_command_t(); c.utime = 0; c.vx, c.vy, c.wz = vx, vy, wz
        lc.publish(ch.CMD_VEL, c.encode())
    out = {}
    out["telemetry"] = wait_for(lambda m: True, 20.0)
    out["standing"] = wait_for(lambda m: m.mode == S.MODE_STAND, 20.0)
    mode(R.TROT)
    out["trotting"] = wait_for(lambda m: m.mode == S.MODE_TROT, 5.0)
    x0, t0 = last["m"].base_position[0], last["m"].utime
    spin(4.0, each=lambda: vel(0.2))
    out["twist_cmd"] = list(last["m"].twist_cmd)
    out["advance"] = last["m"].base_position[0] - x0
    out["advance_time"] = (last["m"].utime - t0) * 1e-6  # controller time
    out["mode_while_driving"] = int(last["m"].mode)
    # a truncated message and a NaN velocity: rejected, nothing changes
    # (sent without good commands in between: the twist must stay the last good one, 0.2)
    vel(0.2)
    trunc = velocity_command_t(); trunc.utime = 0; trunc.vx = 0.35
    lc.publish(ch.CMD_VEL, trunc.encode()[:-5])
    bad = velocity_command_t(); bad.utime = 0; bad.vx = float("nan")
    lc.publish(ch.CMD_VEL, bad.encode())
    spin(0.25)
    out["twist_after_bad"] = list(last["m"].twist_cmd)
    spin(0.2, each=lambda: vel(0.2))
    # switch to the static walk while driving
    mode(R.WALK)
    spin(4.0, each=lambda: vel(0.15))
    out["mode_after_switch"] = int(last["m"].mode)
    out["gait_after_switch"] = int(last["m"].gait)
    # and back to the trot while driving
    mode(R.TROT)
    spin(3.0, each=lambda: vel(0.15))
    out["mode_after_switch_back"] = int(last["m"].mode)
    out["gait_after_switch_back"] = int(last["m"].gait)
    # go quiet: the watchdog stops the gait and the robot stands
    out["stood_after_silence"] = wait_for(lambda m: m.mode == S.MODE_STAND, 5.0)
    # lie down (-> passive), stand up again, e-stop, resume
    mode(R.LIE_DOWN)
    out["lying"] = (wait_for(lambda m: m.mode == S.MODE_LIE_DOWN, 3.0)
                    and wait_for(lambda m: m.mode == S.MODE_PASSIVE, 6.0))
    mode(R.STAND)
    out["standing_up"] = wait_for(lambda m: m.mode == S.MODE_STAND_UP, 3.0)
    mode(R.ESTOP)
    out["damping"] = wait_for(lambda m: m.mode == S.MODE_DAMPING, 3.0)
    mode(R.RESUME)
    out["resumed"] = wait_for(lambda m: m.mode == S.MODE_PASSIVE, 3.0)
    # At the limits the sim derives from the run configuration's safety.max_velocity, and the next
    # double beyond: the bridge refuses exactly what `send` refuses. Each case is followed by a
    # marker the bridge refuses for sure (mode 100 + i), so that its events tell which it refused.
    from quadctl import commands
    from quadctl.msgs.quadctl_lcm import path_command_t
    mv = commands.load_max_velocity()  # the configuration the sim runs with (the default)
    beyond = lambda v: math.nextafter(v, math.copysign(math.inf, v))
    speed = mv[0]  # a path is walked at v_x (the robot faces the way it walks)
    cases = [("velocity", (mv[0], 0.0, 0.0)), ("velocity", (beyond(mv[0]), 0.0, 0.0)),
             ("velocity", (0.0, -mv[1], 0.0)), ("velocity", (0.0, beyond(-mv[1]), 0.0)),
             ("velocity", (0.0, 0.0, mv[2])), ("velocity", (0.0, 0.0, beyond(mv[2]))),
             ("line", speed), ("line", beyond(speed)),
             # the most waypoints a path holds, and one more (the bridge reads the count first)
             ("waypoints", path_command_t.MAX_WAYPOINTS), ("waypoints", path_command_t.MAX_WAYPOINTS + 1)]

    def path_of(kind, v):
        if kind == "line":
            return {"type": path_command_t.LINE, "p0": v, "p1": 0.0, "p2": 0.0, "waypoints": []}
        return {"type": path_command_t.WAYPOINTS, "p0": 0.2, "p1": 0.0, "p2": 0.0,
                "waypoints": [(0.1 * k, 0.0) for k in range(v)]}

    sent_refused, first = [], len(seen["status"])
    for i, (kind, v) in enumerate(cases):
        try:
            if kind == "velocity":
                commands.check_velocity(v, mv)
            else:
                commands.check_path_limits(path_of(kind, v), mv)
            sent_refused.append(False)
        except commands.UsageError:  # sent anyway: what does the bridge say?
            sent_refused.append(True)
        if kind == "velocity":
            vel(*v)
        else:
            p = path_of(kind, v)
            lc.publish(ch.CMD_PATH, commands.path_message(p["type"], p["p0"], 0.0, 0.0, p["waypoints"]).encode())
        mode(100 + i)
        spin(0.05)
    spin(0.5)
    bridge_refused, refused = [], False  # the bridge's events since the first case, in order
    for code, text in seen["status"][first:]:
        if code != "bad_command":
            continue
        if f"unknown mode {100 + len(bridge_refused)} " in text:  # the marker after the case
            bridge_refused.append(refused)
            refused = False
        else:
            refused = True
    out["limits"] = [[repr(case), sent, bridge] for case, sent, bridge in zip(cases, sent_refused, bridge_refused)]
    out["limit_events"] = [t for c, t in seen["status"][first:] if c == "bad_command"]
    spin(0.2)
    out["seen"] = seen
    print(json.dumps(out))
""")


@pytest.mark.long
def test_commands_and_telemetry_over_lcm(repo, tmp_path):
    from quadctl import netns
    ok, why = netns.available()
    assert ok, f"cannot make a private network namespace: {why}"
    exe = repo / "build" / "quadctl"
    with netns.Namespace() as ns:
        sim = ns.popen([str(exe), "sim", "--realtime", "--start", "stand", "--quiet",
                        "--set", "controller.velocity_source=command", "--duration", "600",
                        # the watchdog at 1 s rather than 0.5: the client's 0.25 s without commands
                        # (after the bad ones) plus a stall of this Python client on a loaded test
                        # machine must not trip it (the 0.5 s default: tests/cpp/test_controller.cpp)
                        "--set", "safety.command_timeout=1.0", "--summary", str(tmp_path / "summary.json")],
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            client = ns.run([sys.executable, "-c", CLIENT], env=ENV, capture_output=True, text=True,
                            timeout=90)
        finally:
            sim.send_signal(2)  # SIGINT: clean stop
            sim_out, sim_err = sim.communicate(timeout=30)
    assert client.returncode == 0, client.stderr
    assert sim.returncode == 0, sim_err
    r = json.loads(client.stdout.strip().splitlines()[-1])
    print(json.dumps(r, indent=1)[:3000])
    assert r["telemetry"] and r["standing"] and r["trotting"]
    assert r["mode_while_driving"] == S.MODE_TROT
    assert abs(r["twist_cmd"][0] - 0.2) < 1e-9
    # 4 s at 0.2 m/s (less after the ramp; in controller time: a starved sim skips ticks)
    assert r["advance_time"] > 2.0 and r["advance"] > 0.1 * r["advance_time"], r
    assert abs(r["twist_after_bad"][0] - 0.2) < 1e-9  # the bad ones changed nothing
    codes = [c for c, _ in r["seen"]["status"]]
    bad = [t for c, t in r["seen"]["status"] if c == "bad_command"]
    assert len(bad) >= 2, r["seen"]["status"]
    assert any("nan" in t.lower() or "not finite" in t for t in bad)
    assert "watchdog" in codes
    assert r["mode_after_switch"] == S.MODE_WALK and r["gait_after_switch"] == S.GAIT_STATIC_WALK
    assert r["mode_after_switch_back"] == S.MODE_TROT and r["gait_after_switch_back"] == S.GAIT_TROT
    assert r["stood_after_silence"]
    assert r["lying"] and r["standing_up"] and r["damping"] and r["resumed"]
    # the sim's bridge and `send` agree at every limit: the limit in, the next double out
    assert len(r["limits"]) == 10, r["limit_events"]
    assert [refused for _, refused, _ in r["limits"]] == [False, True] * 5, r["limits"]
    assert all(sent == bridge for _, sent, bridge in r["limits"]), (r["limits"], r["limit_events"])
    assert "estop" in codes and "resume" in codes
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["lcm_rejected"] >= 2 and summary["falls"] == 0
    # the real-time loop with LCM commands, mode changes and gait switches never allocated
    assert summary["allocations"] == 0 and summary["allocation_ticks"] > 5000, summary
