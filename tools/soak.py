#!/usr/bin/env python3
"""Soak: one hour (by default) of simulated walking as fast as possible, with LCM commands arriving
throughout; memory, allocations, events and the log checked at the end (issue 13, item 14).

    .venv/bin/python tools/soak.py [--hours H] [--out DIR]

Runs, inside a private network namespace (quadctl.netns):
  * build/quadctl sim --duration 3600*H --gait trot on the paper's lemniscate, logging every
    status event and received command, and controller_state / robot_state at 10 Hz
    (--log-rate: the full-rate log would be 9 GB an hour);
  * a sender that, for as long as the run lasts, sends a parameter command (stiffness, damping,
    k_x, alternating between two valid sets) every 0.2 s and a bad velocity command (NaN) every
    second: a steady stream of accepted and rejected commands.
Samples the controller's resident memory (VmRSS) every second. Prints: the wall time, the real-
time factor, the RSS at the start and end and the growth between the first and the last fifth of
the run, allocations in the loop, commands received / accepted / rejected and whether every one
is in the log or counted, dropped telemetry / status events, and whether the log reads to its
end. Exit 1 when a check fails (RSS grew by more than 5 MB between the first and last fifth,
an allocation in the loop, a lost event, an unreadable log).
"""
import argparse
import json
import pathlib
import subprocess
import sys
import tempfile
import time

REPO = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "python"))

from quadctl import netns  # noqa: E402

QUADCTL = str(REPO / "build" / "quadctl")
PY = str(REPO / ".venv" / "bin" / "python")
URL = "udpm://239.255.76.67:7667?ttl=0"

SENDER = """
import math, sys, time, lcm
from quadctl.msgs.quadctl_lcm import parameter_command_t, velocity_command_t
lc = lcm.LCM(sys.argv[1])
n = 0
print("ready", flush=True)
while True:
    p = parameter_command_t()
    p.utime = int(time.time() * 1e6)
    p.step_height = p.occupancy = math.nan
    p.stiffness, p.damping = (1000.0, 44.0) if n % 2 else (1200.0, 50.0)
    p.k_x = 0.55 if n % 2 else 0.6
    p.k_y = p.k_theta = math.nan
    lc.publish("QUADCTL_CMD_PARAMS", p.encode())
    if n % 5 == 0:
        v = velocity_command_t()
        v.utime = p.utime
        v.vx, v.vy, v.wz = math.nan, 0.0, 0.0   # rejected by the bridge's checks
        lc.publish("QUADCTL_CMD_VEL", v.encode())
    n += 1
    time.sleep(0.2)
"""


def rss_kb(pid):
    try:
        for line in open(f"/proc/{pid}/status"):
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    except OSError:
        return None
    return None


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--hours", type=float, default=1.0, help="simulated hours (default %(default)g)")
    p.add_argument("--out", type=pathlib.Path, default=None, help="keep the log and summary here")
    args = p.parse_args()
    out = args.out or pathlib.Path(tempfile.mkdtemp(prefix="quadctl-soak-"))
    out.mkdir(parents=True, exist_ok=True)
    log, summary = out / "soak.lcm", out / "soak.json"
    duration = 3600.0 * args.hours
    samples = []  # (wall s, rss kB)
    with netns.Namespace() as ns:
        sender = ns.popen([PY, "-c", SENDER, URL], stdout=subprocess.PIPE, text=True,
                          env={"PYTHONPATH": str(REPO / "python"), "PATH": "/usr/bin:/bin"})
        assert sender.stdout.readline().strip() == "ready"
        t0 = time.time()
        sim = ns.popen([QUADCTL, "sim", "--quiet", "--gait", "trot", "--duration", str(duration), "--lcm-url", URL,
                        "--log", str(log), "--log-rate", "controller_state=10", "--log-rate", "robot_state=10",
                        "--summary", str(summary)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        while sim.poll() is None:
            # the controller is the process nsenter started: its child
            kids = subprocess.run(["pgrep", "-P", str(sim.pid)], capture_output=True, text=True).stdout.split()
            pid = int(kids[0]) if kids else sim.pid
            r = rss_kb(pid)
            if r:
                samples.append((time.time() - t0, r))
            time.sleep(1.0)
        wall = time.time() - t0
        stdout, stderr = sim.communicate()
        sender.kill()
        sender.wait()
    if sim.returncode != 0:
        print(stderr)
        print(f"soak: quadctl sim exited {sim.returncode}")
        return 1
    s = json.loads(summary.read_text())
    import lcm
    events = 0
    last_utime = 0
    readable = True
    try:
        for ev in lcm.EventLog(str(log), "r"):
            events += 1
            last_utime = ev.timestamp
    except Exception as e:  # noqa: BLE001
        readable = False
        print(f"log unreadable after {events} events: {e}")
    fifth = max(1, len(samples) // 5)
    first = max(r for _, r in samples[:fifth]) if samples else 0
    last = max(r for _, r in samples[-fifth:]) if samples else 0
    unlogged = s["unlogged_oversize"] + s["unlogged_ring_full"]
    print(f"soak: {duration / 3600:g} h simulated in {wall:.0f} s wall ({duration / wall:.1f}x real time), "
          f"{s['ticks']} ticks, final mode {s['final_mode']}, falls {s['falls']}")
    print(f"  RSS: {samples[0][1] / 1024:.1f} MB at start, {samples[-1][1] / 1024:.1f} MB at the end; max of the "
          f"first fifth {first / 1024:.1f} MB, of the last fifth {last / 1024:.1f} MB (growth "
          f"{(last - first) / 1024:+.2f} MB) over {len(samples)} samples")
    print(f"  allocations in the loop: {s['allocations']} over {s['allocation_ticks']} ticks")
    print(f"  LCM commands: {s['lcm_received']} received, {s['lcm_rejected']} rejected, {unlogged} not in the log; "
          f"status events {s['status_events']} (+{s['suppressed_status']} folded); dropped: "
          f"{s['dropped_telemetry']} telemetry, {s['dropped_robot_state']} robot states, "
          f"{s['dropped_status']} status")
    print(f"  log: {s['log_bytes'] / 1e6:.1f} MB, {s['logged']} events logged, {events} read back "
          f"({'to the end' if readable else 'NOT readable to the end'}; last at {last_utime * 1e-6:.1f} s), "
          f"{s['log_errors']} errors")
    print(f"  RMS path error {s['rms_path_error']:.4f} m over {s['walk_time']:.0f} s of walking")
    ok = (readable and events == s["logged"] and s["allocations"] == 0 and last - first < 5 * 1024 and
          s["log_errors"] == 0 and s["dropped_status"] == 0 and s["dropped_telemetry"] == 0 and
          s["dropped_robot_state"] == 0 and unlogged == 0 and s["lcm_received"] > 0)
    print("soak: " + ("passed" if ok else "FAILED"))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
