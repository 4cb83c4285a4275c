"""Scenario 4: commanding a running `quadctl sim --realtime` over LCM (udpm, host-only) from a
Python client, both inside one private network namespace (DESIGN.md network rules).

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

pytestmark = pytest.mark.skipif(shutil.which("unshare") is None, reason="unshare not available")
ENV = tool_env()

CLIENT = textwrap.dedent(r"""
    import json, math, select, sys, time
    import lcm
    from quadctl import lcm_channels as ch
    from quadctl.msgs.quadctl_lcm import (controller_state_t, mode_command_t, status_t,
                                          velocity_command_t)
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
    out["standing"] = wait_for(lambda m: m.mode == 2, 20.0)
    mode(3)  # TROT
    out["trotting"] = wait_for(lambda m: m.mode == 4, 5.0)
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
    mode(2)  # WALK
    spin(4.0, each=lambda: vel(0.15))
    out["mode_after_switch"] = int(last["m"].mode)
    out["gait_after_switch"] = int(last["m"].gait)
    # and back to the trot while driving
    mode(3)  # TROT
    spin(3.0, each=lambda: vel(0.15))
    out["mode_after_switch_back"] = int(last["m"].mode)
    out["gait_after_switch_back"] = int(last["m"].gait)
    # go quiet: the watchdog stops the gait and the robot stands
    out["stood_after_silence"] = wait_for(lambda m: m.mode == 2, 5.0)
    # lie down (-> passive), stand up again, e-stop, resume
    mode(4)
    out["lying"] = wait_for(lambda m: m.mode == 5, 3.0) and wait_for(lambda m: m.mode == 0, 6.0)
    mode(1)
    out["standing_up"] = wait_for(lambda m: m.mode == 1, 3.0)
    mode(5)
    out["damping"] = wait_for(lambda m: m.mode == 6, 3.0)
    mode(6)
    out["resumed"] = wait_for(lambda m: m.mode == 0, 3.0)
    spin(0.2)
    out["seen"] = seen
    print(json.dumps(out))
""")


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
    assert r["mode_while_driving"] == 4
    assert abs(r["twist_cmd"][0] - 0.2) < 1e-9
    # 4 s at 0.2 m/s (less after the ramp; in controller time: a starved sim skips ticks)
    assert r["advance_time"] > 2.0 and r["advance"] > 0.1 * r["advance_time"], r
    assert abs(r["twist_after_bad"][0] - 0.2) < 1e-9  # the bad ones changed nothing
    codes = [c for c, _ in r["seen"]["status"]]
    bad = [t for c, t in r["seen"]["status"] if c == "bad_command"]
    assert len(bad) >= 2, r["seen"]["status"]
    assert any("nan" in t.lower() or "not finite" in t for t in bad)
    assert "watchdog" in codes
    assert r["mode_after_switch"] == 3 and r["gait_after_switch"] == 0  # walking, static walk
    assert r["mode_after_switch_back"] == 4 and r["gait_after_switch_back"] == 1  # trotting again
    assert r["stood_after_silence"]
    assert r["lying"] and r["standing_up"] and r["damping"] and r["resumed"]
    assert "estop" in codes and "resume" in codes
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["lcm_rejected"] >= 2 and summary["falls"] == 0
    # the real-time loop with LCM commands, mode changes and gait switches never allocated
    assert summary["allocations"] == 0 and summary["allocation_ticks"] > 5000, summary
