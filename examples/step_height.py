"""Change the step height between two walks with quadctl.Robot and see the feet follow.

Trots at 0.15 m/s for 4 s with the configured step height, sets the step height to --height with
set_params (it applies at the next stand, which move() ends in), trots again, and prints each
walk's measured swing height (the highest reference foot height of each leg above its height in
support, averaged over the legs) as JSON. Against `quadctl sim --realtime --start passive --set
controller.velocity_source=command` inside a private network namespace (docs/python-api.md):

    .venv/bin/python examples/step_height.py [--height 0.09]
"""
import argparse
import json
import threading
import time

import quadctl


def swing_height_while(robot: quadctl.Robot, action) -> float:
    """Runs action() while sampling the feet's reference heights every 5 ms; their mean swing."""
    support = [[] for _ in range(4)]
    hi = [-1e9] * 4
    done = threading.Event()

    def sample() -> None:
        while not done.is_set():
            s = robot.state
            if s.mode_name in ("walk", "trot"):
                for leg, f in enumerate(s.foot_des):
                    hi[leg] = max(hi[leg], f[2])
                    if s.support[leg]:
                        support[leg].append(f[2])
            time.sleep(0.005)

    t = threading.Thread(target=sample)
    t.start()
    try:
        action()
    finally:
        done.set()
        t.join()
    return sum(h - sorted(z)[len(z) // 2] for h, z in zip(hi, support)) / 4


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--height", type=float, default=0.09, help="the new step height [m] (default 0.09)")
    ap.add_argument("--instance", type=int, default=None, help="the controller's instance id")
    args = ap.parse_args()
    with quadctl.Robot(instance=args.instance) as robot:
        robot.stand()
        before = swing_height_while(robot, lambda: robot.move(0.15, 0.0, 0.0, 4.0, gait="trot"))
        reply = robot.set_params(step_height=args.height)
        robot.stand()  # the new height applies from the next stand on
        after = swing_height_while(robot, lambda: robot.move(0.15, 0.0, 0.0, 4.0, gait="trot"))
    print(json.dumps({"before": before, "after": after, "reply": reply}))


if __name__ == "__main__":
    main()
