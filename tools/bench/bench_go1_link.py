#!/usr/bin/env python3
"""Benchmark of the Go1 link: quadctl go1-low against the real-time emulator (emulate-go1 --realtime)
on loopback, beside the same loop pacing itself alone (quadctl sim --realtime), and go1-low with
and without the real-time set-up (--cpu, --rt-priority, docs/real-robot.md), all in one run.

    .venv/bin/python tools/bench/bench_go1_link.py [--duration S] [--rate 1000|500] [--plain-only]

Everything runs inside a private network namespace (quadctl.netns), against 127.0.0.1 only.
The robot stands up and trots in place for S seconds (default 20) in each run. Prints, for the
plain run, the loop's period error (worst, and the ticks it missed), the command -> state latency
(kernel receive time stamps), the stale ticks and robot tick gaps of go1-low, the emulator's own
period error, and the ratio of go1-low's worst period error to the baseline's (the same loop with
MuJoCo in-process): what the UDP link adds to the loop's timing on this machine. Then one line per
set-up (plain, --cpu N, --rt-priority 80, both; N the last CPU the process may use): the period
error's p99 and worst (from every tick's controller_state_t.period_error in the run's log), the
stale ticks, each as a ratio to the plain run's. --rt-priority needs the privilege (root,
CAP_SYS_NICE, or the limits of docs/real-robot.md): without it those runs are reported refused.
"""
import argparse
import json
import os
import pathlib
import signal
import subprocess
import sys
import tempfile
import time

import numpy as np

REPO = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "python"))

from quadctl import lcm_log, netns  # noqa: E402

QUADCTL = str(REPO / "build" / "quadctl")
SCENARIO = ["--at", "3:trot", "--velocity", "0", "0", "0"]
ENV = {"QUADCTL_TEST": "1", "PATH": "/usr/bin:/bin:/usr/sbin:/sbin"}


def go1_run(tmp, name, rate, duration, extra):
    """go1-low (with `extra` options) against a fresh real-time emulator: (its summary, the emulator's,
    the period errors of every tick [s]), or None with the refusal."""
    robot, emu, log = tmp / f"{name}.json", tmp / f"{name}-emu.json", tmp / f"{name}.lcm"
    with netns.Namespace() as ns:
        e = ns.popen([QUADCTL, "emulate-go1", "--realtime", "--no-lcm", "--quiet", "--summary", str(emu)],
                     env=ENV, stdout=subprocess.DEVNULL)
        try:
            time.sleep(0.5)
            g = ns.run([QUADCTL, "go1-low", "--robot-ip", "127.0.0.1", "--no-lcm", "--quiet", "--rate", str(rate),
                        "--start", "stand", *SCENARIO, "--duration", str(duration), "--summary", str(robot),
                        "--log", str(log), *extra], env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                       text=True)
        finally:
            e.send_signal(signal.SIGINT)
            e.wait(30)
    if g.returncode != 0:
        return None, g.stderr.strip().splitlines()[-1] if g.stderr.strip() else f"exit {g.returncode}"
    errors = lcm_log.controller_states(log)["period_error"][1:]
    log.unlink()
    return (json.loads(robot.read_text()), json.loads(emu.read_text()), np.asarray(errors)), None


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--duration", type=float, default=20.0, help="seconds of each run (default %(default)g)")
    p.add_argument("--rate", type=int, default=1000, choices=(1000, 500), help="go1-low's rate [Hz]")
    p.add_argument("--plain-only", action="store_true", help="only the plain run (no --cpu / --rt-priority)")
    args = p.parse_args()
    cpu = sorted(os.sched_getaffinity(0))[-1]
    setups = [("plain", [])]
    if not args.plain_only:
        setups += [(f"--cpu {cpu}", ["--cpu", str(cpu)]), ("--rt-priority 80", ["--rt-priority", "80"]),
                   (f"--cpu {cpu} --rt-priority 80", ["--cpu", str(cpu), "--rt-priority", "80"])]
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        base = tmp / "sim.json"
        subprocess.run([QUADCTL, "sim", "--realtime", "--no-lcm", "--quiet", "--start", "stand", *SCENARIO,
                        "--duration", str(args.duration), "--summary", str(base)], env=ENV, check=True,
                       stdout=subprocess.DEVNULL)
        b = json.loads(base.read_text())
        runs = [(name, *go1_run(tmp, name.replace(" ", "_"), args.rate, args.duration, extra))
                for name, extra in setups]
    name, plain, why = runs[0]
    if plain is None:
        sys.exit(f"go1-low failed: {why}")
    r, m, _ = plain
    link = r["link"]
    print(f"go1-low at {args.rate} Hz against emulate-go1 --realtime, {args.duration:g} s (stand, trot in place)")
    print(f"  loop worst period error: go1-low {r['worst_period_error'] * 1e6:.1f} us, baseline sim --realtime "
          f"{b['worst_period_error'] * 1e6:.1f} us (ratio {r['worst_period_error'] / b['worst_period_error']:.2f}); "
          f"overruns {r['overruns']} vs {b['overruns']}")
    print(f"  tick compute time p99: go1-low {r['compute_time_p99'] * 1e6:.1f} us, "
          f"sim {b['compute_time_p99'] * 1e6:.1f} us")
    print(f"  latency command -> next state: mean {link['latency_mean'] * 1e6:.1f} us, "
          f"max {link['latency_max'] * 1e6:.1f} us")
    print(f"  {link['sent']} commands, {link['valid']} states; {link['stale_ticks']} ticks without a new state "
          f"({100 * link['stale_ticks'] / max(1, r['ticks']):.2f} %), robot tick gaps {link['tick_gaps']} "
          f"(largest {link['max_tick_gap']} ms), old states {link['old_states']}, link lost {link['link_lost']}")
    print(f"  emulator: worst period error {m['worst_period_error'] * 1e6:.1f} us, mean "
          f"{m['mean_period_error'] * 1e6:.2f} us, missed ticks {m['missed_ticks']}")
    print(f"  final mode {r['final_mode']}, status events {r['status_events']}, allocations {r['allocations']}")
    if len(runs) == 1:
        return
    print(f"\nreal-time set-up (each a fresh pair, {args.duration:g} s; ratios to plain):")
    print(f"  {'set-up':<28} {'period error p99':>22} {'worst':>22} {'stale ticks':>18}")
    p99_0 = np.percentile(np.abs(plain[2]), 99)
    worst_0 = np.max(np.abs(plain[2]))
    stale_0 = max(1, plain[0]["link"]["stale_ticks"])
    for name, run, why in runs:
        if run is None:
            print(f"  {name:<28} refused: {why}")
            continue
        e = np.abs(run[2])
        p99, worst, stale = np.percentile(e, 99), np.max(e), run[0]["link"]["stale_ticks"]
        print(f"  {name:<28} {p99 * 1e6:9.1f} us ({p99 / p99_0:5.2f}) {worst * 1e6:9.1f} us ({worst / worst_0:5.2f}) "
              f"{stale:8d} ({stale / stale_0:5.2f})")


if __name__ == "__main__":
    main()
