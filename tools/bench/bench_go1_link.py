#!/usr/bin/env python3
"""Benchmark of the Go1 link: quadctl go1-low against the real-time emulator (emulate-go1 --realtime)
on loopback, beside the same loop pacing itself alone (quadctl sim --realtime), in one run.

    .venv/bin/python tools/bench/bench_go1_link.py [--duration S] [--rate 1000|500]

Everything runs inside a private network namespace (quadctl.netns), against 127.0.0.1 only.
The robot stands up and trots in place for S seconds (default 20). Prints the loop's period error
(worst, and the ticks it missed), the command -> state latency (kernel receive time stamps), the
stale ticks and robot tick gaps of go1-low, the emulator's own period error, and the ratio of
go1-low's worst period error to the baseline's (the same loop with MuJoCo in-process): what the
UDP link adds to the loop's timing on this machine.
"""
import argparse
import json
import pathlib
import signal
import subprocess
import sys
import tempfile
import time

REPO = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "python"))

from quadctl import netns  # noqa: E402

QUADCTL = str(REPO / "build" / "quadctl")
SCENARIO = ["--at", "3:trot", "--velocity", "0", "0", "0"]


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--duration", type=float, default=20.0, help="seconds of each run (default %(default)g)")
    p.add_argument("--rate", type=int, default=1000, choices=(1000, 500), help="go1-low's rate [Hz]")
    args = p.parse_args()
    env = {"QUADCTL_TEST": "1", "PATH": "/usr/bin:/bin:/usr/sbin:/sbin"}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        base = tmp / "sim.json"
        subprocess.run([QUADCTL, "sim", "--realtime", "--no-lcm", "--quiet", "--start", "stand", *SCENARIO,
                        "--duration", str(args.duration), "--summary", str(base)], env=env, check=True,
                       stdout=subprocess.DEVNULL)
        robot, emu = tmp / "go1.json", tmp / "emu.json"
        with netns.Namespace() as ns:
            e = ns.popen([QUADCTL, "emulate-go1", "--realtime", "--no-lcm", "--quiet", "--summary", str(emu)],
                         env=env, stdout=subprocess.DEVNULL)
            time.sleep(0.5)
            ns.run([QUADCTL, "go1-low", "--robot-ip", "127.0.0.1", "--no-lcm", "--quiet", "--rate", str(args.rate),
                    "--start", "stand", *SCENARIO, "--duration", str(args.duration), "--summary", str(robot)],
                   env=env, check=True, stdout=subprocess.DEVNULL)
            e.send_signal(signal.SIGINT)
            e.wait(30)
        b, r, m = (json.loads(f.read_text()) for f in (base, robot, emu))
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


if __name__ == "__main__":
    main()
