"""Reproduce the paper's simulated scenarios with build/quadctl and print their figures.

  .venv/bin/python tools/paper_scenarios.py [--out out/scenarios]

1. suspended leg following the Bezier step at 1 Hz, frontal and lateral (Fig. 8): foot error;
2. on the ground, 30 s straight ahead at 0.2 m/s, trot and static walk: falls, achieved speed;
3. the lemniscate (2 m, 15 deg/s), trot and static walk, one loop (Fig. 17): RMS path error;
with the loop's compute time, real-time factor and allocations from each run's summary.
"""
import argparse
import json
import pathlib
import subprocess
import sys

import numpy as np

REPO = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "python"))
from quadctl import lcm_log  # noqa: E402


def run(out, name, *args):
    d = out / name
    d.mkdir(parents=True, exist_ok=True)
    cmd = [str(REPO / "build" / "quadctl"), "sim", "--no-lcm", "--quiet", "--log", str(d / "run.lcm"),
           "--summary", str(d / "summary.json"), *args]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return json.loads((d / "summary.json").read_text()), d / "run.lcm"


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", type=pathlib.Path, default=REPO / "out" / "scenarios")
    args = p.parse_args()
    rows = []
    for name, deg in (("frontal", 0), ("lateral", 90)):
        s, log = run(args.out, f"suspended_{name}", "--suspended", "--fixed-step", "0.1", str(deg), "1",
                     "--set", "gait.step_height=0.1", "--duration", "9")
        d = lcm_log.controller_states(log)
        walking = d["mode"] == 4
        w = walking & (d["t"] >= d["t"][np.argmax(walking)] + 1.0)
        e = np.linalg.norm(d["foot_error"][w], axis=2)
        rows.append((f"1 suspended {name} (d 0.1 m, h 0.1 m, 1 Hz)",
                     f"foot error RMS {np.sqrt((e**2).mean()) * 1e3:.2f} mm, max {e.max() * 1e3:.2f} mm", s))
    for gait in ("trot", "walk"):
        s, _ = run(args.out, f"straight_{gait}", "--gait", gait, "--velocity", "0.2", "0", "0", "--duration", "33.5")
        v = s["displacement"] / s["walk_time"]
        rows.append((f"2 straight 30 s {gait}, 0.2 m/s", f"falls {s['falls']}, achieved {v:.3f} m/s "
                     f"({v / 0.2:.2f}x commanded)", s))
    for gait in ("trot", "walk"):
        s, _ = run(args.out, f"lemniscate_{gait}", "--gait", gait, "--duration", "28")
        rows.append((f"3 lemniscate 2 m, 15 deg/s, {gait}", f"falls {s['falls']}, RMS path error after 5 s "
                     f"{s['rms_path_error'] * 100:.1f} cm", s))
    for name, result, s in rows:
        print(f"{name:<46} {result}")
        print(f"{'':<46} tick compute median {s['compute_time_median'] * 1e6:.1f} us, p99 "
              f"{s['compute_time_p99'] * 1e6:.1f} us, max {s['compute_time_max'] * 1e6:.0f} us; "
              f"{s['real_time_factor']:.1f}x real time; allocations {s['allocations']}/{s['allocation_ticks']} ticks")


if __name__ == "__main__":
    main()
