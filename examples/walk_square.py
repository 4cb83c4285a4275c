"""Walk a square with quadctl.Robot: four sides of 0.5 m, a quarter turn after each.

Against `quadctl sim --realtime --start passive --set controller.velocity_source=command`
(inside a private network namespace: docs/tools.md, "The LCM tools and the network"):

    .venv/bin/python examples/walk_square.py [--side 0.5]

Prints the length of each side (ground truth: zeros on a real robot) and each turn [rad] as JSON. docs/python-api.md.
"""
import argparse
import json
import math

import quadctl


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--side", type=float, default=0.5, help="side length [m] (default 0.5)")
    ap.add_argument("--speed", type=float, default=0.2, help="forward speed [m/s] (default 0.2)")
    ap.add_argument("--instance", type=int, default=None, help="the controller's instance id")
    args = ap.parse_args()
    turn_rate = 0.5  # [rad/s]
    sides, turns = [], []
    with quadctl.Robot(instance=args.instance) as robot:
        robot.stand()
        for _ in range(4):
            start = robot.state
            end = robot.move(args.speed, 0.0, 0.0, args.side / args.speed)  # then stands
            sides.append(math.dist(start.base_position[:2], end.base_position[:2]))
            end_turn = robot.move(0.0, 0.0, turn_rate, (math.pi / 2) / turn_rate)
            turns.append(math.remainder(end_turn.pose[2] - end.pose[2], 2 * math.pi))
        robot.lie_down()
    print(json.dumps({"sides": sides, "turns": turns}))

if __name__ == "__main__":
    main()
