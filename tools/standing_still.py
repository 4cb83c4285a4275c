"""Standing still in a gait: how far the trunk wanders at a zero twist command (issue 29).

  .venv/bin/python tools/standing_still.py [--gaits trot walk] [--laws ours ...] [--seeds 1 2 3]
      [--quadctl build/quadctl] [--out out/standing_still] [--json FILE]

Each run is `quadctl sim --velocity 0 0 0` (stand-up, then the gait from START s) for --hold
seconds of gait, on ground truth (ideal sensors, deterministic: one run) and on the estimator with
the go1 sensor model (one run per --seeds value, sensors.seed). Measured on the simulator's ground
truth (robot_state_t) over the --hold s from the gait's start, against the pose at that start:
the trunk origin's largest horizontal distance from where it stood, and the heading's largest
deviation. The goal (docs/terrain-and-pushes.md, "Standing still"): within 2 cm and 1 deg over 30 s.

The laws (what each switch adds; docs/terrain-and-pushes.md has the table):
  ours          the defaults
  no-hold       velocity_loop.position_gain=0: no place hold (Eq. V3b)
  late          recovery.placement_decided_at=1: the landing point follows the error until touchdown
                (Eq. R2a off)
  no-placement  recovery.step_placement=false
  paper         velocity_loop.enabled=false, recovery.enabled=false: the paper's chain
Logs are kept under --out and reused when present.
"""
import argparse
import json
import math
import pathlib
import subprocess
import sys

import numpy as np

REPO = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "python"))
sys.path.insert(0, str(REPO / "tools"))
from quadctl import lcm_log  # noqa: E402
from velocity_tracking import yaw_of  # noqa: E402  (the Z-Y-X yaw of the log's quaternions)

START = 3.0  # [s] stand-up (2 s) and auto_walk_delay (1 s) of the default configuration
LAWS = {
    "ours": [],
    "no-hold": ["velocity_loop.position_gain=0"],
    "late": ["recovery.placement_decided_at=1"],
    "no-placement": ["recovery.step_placement=false"],
    "paper": ["velocity_loop.enabled=false", "recovery.enabled=false"],
}


def wander(log, start=START, hold=30.0):
    """(largest distance [m] of the trunk origin from its place at `start`, largest |heading change|
    [rad], the distance at the end [m]) over [start, start + hold] of the log's ground truth."""
    d = lcm_log.robot_states(log)
    t = d["t"]
    keep = (t >= start - 1e-9) & (t <= start + hold + 1e-9)
    if not keep.any() or t[keep][-1] < start + hold - 0.05:
        raise RuntimeError(f"{log}: the run ends at {t[-1]:.2f} s, before {start + hold:g} s")
    p = d["base_position"][keep, :2]
    yaw = np.unwrap(yaw_of(d["base_orientation"][keep]))
    dist = np.linalg.norm(p - p[0], axis=1)
    return float(dist.max()), float(np.abs(yaw - yaw[0]).max()), float(dist[-1])


def sim_args(gait, law, seed, hold):
    """The quadctl sim arguments of one run (seed None: ground truth with ideal sensors)."""
    args = ["--gait", gait, "--velocity", "0", "0", "0", "--duration", f"{START + hold:g}"]
    if seed is not None:
        args += ["--set", "sensors.model=go1", "--set", f"sensors.seed={seed}",
                 "--set", "controller.pose_source=estimator"]
    for s in LAWS[law]:
        args += ["--set", s]
    return args


def run(quadctl, out, gait, law, seed, hold):
    name = f"{gait}_{law}_{'truth' if seed is None else f'seed{seed}'}_{hold:g}"
    log, summary = out / f"{name}.lcm", out / f"{name}.json"
    if not (log.exists() and summary.exists()):
        cmd = [str(quadctl), "sim", "--no-lcm", "--quiet", *sim_args(gait, law, seed, hold), "--log", str(log),
               "--log-rate", "robot_state=50", "--log-rate", "controller_state=1", "--summary", str(summary)]
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return log, json.loads(summary.read_text())


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--quadctl", type=pathlib.Path, default=REPO / "build" / "quadctl")
    p.add_argument("--out", type=pathlib.Path, default=REPO / "out" / "standing_still")
    p.add_argument("--gaits", nargs="+", default=["trot", "walk"], choices=["trot", "walk"])
    p.add_argument("--laws", nargs="+", default=list(LAWS), choices=list(LAWS))
    p.add_argument("--seeds", type=int, nargs="*", default=[1, 2, 3],
                   help="sensors.seed of the estimator runs (none: ground truth only)")
    p.add_argument("--hold", type=float, default=30.0, help="seconds of gait measured")
    p.add_argument("--json", type=pathlib.Path, help="write the results here too")
    args = p.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    results = []
    print(f"zero twist, {args.hold:g} s of gait from {START:g} s; ground truth measured against the pose at "
          "the gait's start (goal: 2 cm, 1 deg)")
    print(f"{'gait':<5} {'law':<13} {'pose':<16} {'position':>9} {'heading':>9} {'at the end':>10} "
          f"{'max roll':>9}  fell")
    for gait in args.gaits:
        for law in args.laws:
            for seed in [None, *args.seeds]:
                log, s = run(args.quadctl, args.out, gait, law, seed, args.hold)
                fell = bool(s["fell"])
                dist, yaw, end = (math.nan,) * 3 if fell else wander(log, START, args.hold)
                pose = "ground truth" if seed is None else f"estimator s{seed}"
                results.append(dict(gait=gait, law=law, seed=seed, position=dist, heading=yaw, end=end,
                                    max_roll=s["max_roll"], fell=fell, fall_time=s["fall_time"]))
                fall = f"at {s['fall_time']:.1f} s" if fell else "no"
                print(f"{gait:<5} {law:<13} {pose:<16} {dist * 100:7.2f}cm {math.degrees(yaw):7.2f}° "
                      f"{end * 100:8.2f}cm {s['max_roll']:8.3f}  {fall}", flush=True)
    if args.json:
        args.json.write_text(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()
