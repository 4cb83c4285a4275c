"""Read the state estimate against the simulator's ground truth with quadctl.Robot.

Trots a straight line at 0.2 m/s for --duration seconds and prints, once a second, the
estimator's position and its error against ground truth (body_estimate_t's position_error), then
the largest error, as JSON. Against `quadctl sim --realtime --start passive --set
controller.velocity_source=command --set controller.pose_source=estimator` inside a private
network namespace (docs/python-api.md, docs/estimation.md):

    .venv/bin/python examples/estimate_vs_truth.py [--duration 6]
"""
import argparse
import json
import math
import threading

import quadctl


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=6.0, help="seconds of trot (default 6)")
    ap.add_argument("--instance", type=int, default=None, help="the controller's instance id")
    args = ap.parse_args()
    rows = []
    with quadctl.Robot(instance=args.instance) as robot:
        robot.stand()
        done = threading.Event()

        def report() -> None:
            while not done.wait(1.0):
                e = robot.state.estimate
                if e is not None and e.position_error is not None:
                    rows.append({"t": e.time, "valid": e.valid, "position": e.position,
                                 "error": math.hypot(*e.position_error[:2])})

        t = threading.Thread(target=report)
        t.start()
        try:
            robot.move(0.2, 0.0, 0.0, args.duration, gait="trot")
        finally:
            done.set()
            t.join()
    print(json.dumps({"samples": rows, "max_error": max((r["error"] for r in rows), default=None)}))


if __name__ == "__main__":
    main()
