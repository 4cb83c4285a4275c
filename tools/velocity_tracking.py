"""Velocity tracking in command mode: achieved against commanded body twist, per axis.

  .venv/bin/python tools/velocity_tracking.py [--gaits trot walk] [--poses ground_truth estimator]
      [--loop on off] [--quadctl build/quadctl] [--out out/velocity_tracking]

Each run is `quadctl sim --velocity VX VY WZ` (stand-up, then the gait) for --walk seconds of gait.
The achieved twist is measured on the simulator's ground truth (the robot_state_t log, whatever the
controller's pose source), at the robot frame's point (body_controller.frame: the front shoulders
by default, where the commanded twist is defined) in the heading frame (the trunk's yaw only), as
the mean over the last --window seconds: v = sum_k Rz(-yaw_k) (p_r[k+1] - p_r[k]) / T (yaw_k the
midpoint of the two samples), omega = the least-squares slope of the unwrapped yaw over the window
(not (yaw(end) - yaw(start)) / T: the static walk's yaw sways 0.12 rad peak to peak at the step
frequency, and an end-to-end difference read that sway's phase as up to 7 deg per 10 s of drift
with the heading still). The error of a
commanded axis is in % of the command; of an axis commanded zero, the achieved value itself
(m/s; the heading drift in deg per 10 s). + = faster than commanded. Logs are kept under --out and reused when present.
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
from quadctl import lcm_log  # noqa: E402

COMMANDS = [(0.2, 0, 0), (-0.2, 0, 0), (0.3, 0, 0), (-0.3, 0, 0), (0, 0.15, 0), (0, -0.15, 0), (0, 0.25, 0),
            (0, -0.25, 0), (0, 0, 0.5), (0, 0, -0.5), (0.2, 0.1, 0.3), (-0.2, -0.1, -0.3), (0.36, 0, 0)]
START = 3.0  # [s] stand-up (2 s) and auto_walk_delay (1 s) of the default configuration


def frame_point(config_path):
    """The robot frame's point in the trunk frame, as the controller computes it (robot_frame_point)."""
    from quadctl import _core
    config = _core.load_config(str(config_path))
    model = _core.load_model_from_config(config)
    feet = np.array([model.nominal_foot_position(i, config.gait.base_height) for i in range(4)])
    point = feet[:2].mean(axis=0) if config.body_frame == _core.BodyFrame.FRONT_SHOULDERS else feet.mean(axis=0)
    point[2] = 0.0
    return point


def rotate(q, v):
    """v (n x 3) rotated by the unit quaternions q (n x 4, [w, x, y, z])."""
    w, u = q[:, :1], q[:, 1:]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def yaw_of(q):
    w, x, y, z = q.T
    return np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def achieved(log, r, window):
    """Mean [v_x, v_y, omega_z] over the last `window` s at the point r, in the heading frame."""
    d = lcm_log.robot_states(log)
    t = d["t"]
    keep = t >= t[-1] - window - 1e-9
    q = d["base_orientation"][keep]
    p = d["base_position"][keep] + rotate(q, np.tile(r, (keep.sum(), 1)))
    yaw = np.unwrap(yaw_of(q))
    mid = 0.5 * (yaw[1:] + yaw[:-1])
    dp = np.diff(p[:, :2], axis=0)
    c, s = np.cos(mid), np.sin(mid)
    local = np.stack([c * dp[:, 0] + s * dp[:, 1], -s * dp[:, 0] + c * dp[:, 1]], axis=1)
    T = t[keep][-1] - t[keep][0]
    return np.array([local[:, 0].sum() / T, local[:, 1].sum() / T, np.polyfit(t[keep], yaw, 1)[0]])


def run(quadctl, out, gait, pose, loop, cmd, walk):
    name = f"{gait}_{pose}_{loop}_{cmd[0]:+.2f}_{cmd[1]:+.2f}_{cmd[2]:+.2f}"
    log, summary = out / f"{name}.lcm", out / f"{name}.json"
    if not (log.exists() and summary.exists()):
        args = [str(quadctl), "sim", "--no-lcm", "--quiet", "--gait", gait, "--duration", str(START + walk),
                "--velocity", *map(str, cmd), "--set", f"controller.pose_source={pose}", "--log", str(log),
                "--log-rate", "robot_state=50", "--log-rate", "controller_state=1", "--summary", str(summary)]
        if loop == "on":  # in either gait (velocity_loop.static_walk too), recovery as configured
            args += ["--set", "velocity_loop.enabled=true", "--set", "velocity_loop.static_walk=true"]
        elif loop == "off":  # the paper's open-loop chain: recovery's step placement (Eq. R2) feeds back too
            args += ["--set", "velocity_loop.enabled=false", "--set", "recovery.enabled=false"]
        subprocess.run(args, check=True, stdout=subprocess.DEVNULL)
    return log, json.loads(summary.read_text())


def error_text(cmd, got, axis):
    if cmd[axis] != 0:
        return f"{(got[axis] / cmd[axis] - 1) * 100:+6.1f} %"  # + = faster than commanded
    if axis == 2:
        return f"{math.degrees(got[2]) * 10:+5.1f} d/10s"
    return f"{got[axis]:+.3f} m/s"


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--quadctl", type=pathlib.Path, default=REPO / "build" / "quadctl")
    p.add_argument("--config", type=pathlib.Path, default=REPO / "models" / "go1" / "quadctl.yaml")
    p.add_argument("--out", type=pathlib.Path, default=REPO / "out" / "velocity_tracking")
    p.add_argument("--gaits", nargs="+", default=["trot", "walk"])
    p.add_argument("--poses", nargs="+", default=["ground_truth", "estimator"])
    p.add_argument("--loop", nargs="+", default=["off", "on"],
                   help="on: velocity_loop.enabled and .static_walk; off: the paper's chain (no velocity "
                        "loop, no recovery); default: as configured")
    p.add_argument("--walk", type=float, default=20.0, help="seconds of gait per run")
    p.add_argument("--window", type=float, default=10.0, help="the last seconds measured")
    p.add_argument("--commands", type=float, nargs="+", help="VX VY WZ triples (default: the built-in set)")
    p.add_argument("--json", type=pathlib.Path, help="write the results here too")
    args = p.parse_args()
    commands = COMMANDS if not args.commands else [tuple(args.commands[i:i + 3])
                                                   for i in range(0, len(args.commands), 3)]
    args.out.mkdir(parents=True, exist_ok=True)
    r = frame_point(args.config)
    results = []
    print(f"achieved twist at the robot frame point {np.round(r, 4).tolist()} (trunk frame), heading frame, "
          f"mean of the last {args.window:g} s of {args.walk:g} s of gait; ground truth")
    print(f"{'gait':<5} {'pose':<12} {'loop':<4} {'command':<20} {'achieved':<24} "
          f"{'v_x':>12} {'v_y':>12} {'omega_z':>12}  falls")
    for gait in args.gaits:
        for pose in args.poses:
            for cmd in commands:
                for loop in args.loop:
                    log, s = run(args.quadctl, args.out, gait, pose, loop, cmd, args.walk)
                    got = achieved(log, r, args.window)
                    results.append(dict(gait=gait, pose=pose, loop=loop, command=list(cmd),
                                        achieved=got.tolist(), falls=s["falls"]))
                    errors = " ".join(f"{error_text(cmd, got, i):>12}" for i in range(3))
                    print(f"{gait:<5} {pose:<12} {loop:<4} {str(list(cmd)):<20} "
                          f"{str(np.round(got, 3).tolist()):<24} {errors}  {s['falls']}", flush=True)
    if args.json:
        args.json.write_text(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()
