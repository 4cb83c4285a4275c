"""python -m quadctl send: send mode, velocity, path, parameter and push commands over LCM.

    python -m quadctl send mode trot
    python -m quadctl send velocity 0.2 0 0 --duration 3        # re-sent at 20 Hz, then zero
    python -m quadctl send path lemniscate --length 2 --angular-speed-deg 15
    python -m quadctl send path --file my_path.yaml              # the format of quadctl sim --path
    python -m quadctl send params --step-height 0.08 --occupancy 0.75
    python -m quadctl send push 0 60 0 --duration 0.1            # the simulated trunk, world frame

Every argument is checked before anything is sent, by the checks the controller's LCM bridge
applies (quadctl._core.check_*, with the limits quadctl sim derives from the run configuration's
safety.max_velocity): a bad one is reported and the tool exits 2 with nothing on the wire. The controller runs with
--set controller.velocity_source=command to take velocity commands.

Two controllers on one URL (docs/design.md, "Instances"): every command names the controller meant
in its `target` (--instance ID; 0 = any). Without --instance, send first listens LISTEN_SECONDS
for the controllers' telemetry and refuses (exit 2, the ids listed) when it hears more than one.
"""
import argparse
import math
import signal
import sys
import time

from quadctl import _core, lcm_names
from quadctl import lcm_channels as ch
from quadctl.arg_types import file_name, finite, instance_id, positive
from quadctl.commands import (
    MODES,
    PARAMETER_FIELDS,
    UsageError,
    check_velocity,
    checked_mode_message,
    load_max_velocity,
    load_path_file,
    parameter_message,
    path_from_spec,
    path_message,
    push_message,
    velocity_message,
)
from quadctl.connection import Connection
from quadctl.discovery import describe_instances

# What a parameter command may set, {"occupancy": "(0, 1)", ...} (the bridge's ranges).
PARAMETER_RANGES = _core.parameter_ranges()


def choose_target(conn, instance):
    """Aim `conn` at `instance` when given; else at any (0) after listening that at most one
    controller publishes on the URL; UsageError listing them when there are more."""
    if instance is not None:
        conn.instance = instance or None  # 0: any
        return
    seen = conn.controllers()
    if len(seen) > 1:
        raise UsageError(f"{len(seen)} controllers publish on this URL ({describe_instances(seen)}): "
                         "--instance ID to address one (--instance 0: all of them)")


# ---- argument types ------------------------------------------------------------------------------

def parse_points(text):
    """'0,0 1,0 1,1' -> [[0, 0], [1, 0], [1, 1]]."""
    pts = []
    for item in text.replace(";", " ").split():
        parts = item.split(",")
        if len(parts) != 2:
            raise UsageError(f"--points: '{item}' is not X,Y")
        try:
            pts.append([float(parts[0]), float(parts[1])])
        except ValueError:
            raise UsageError(f"--points: '{item}' is not X,Y") from None
    return pts


# ---- the parser ----------------------------------------------------------------------------------

def build_parser():
    # Options given anywhere on the line; subparsers SUPPRESS their defaults so that they do not
    # overwrite a value given before the subcommand.
    def options(suppress):
        o = argparse.ArgumentParser(add_help=False)
        o.add_argument("--lcm-url", default=argparse.SUPPRESS if suppress else ch.default_url(),
                       help=f"LCM provider (default {ch.default_url()})")
        o.add_argument("--config", default=argparse.SUPPRESS if suppress else None,
                       help="run configuration whose safety.max_velocity bounds the commands "
                            "(default models/go1/quadctl.yaml)")
        o.add_argument("--instance", type=instance_id, default=argparse.SUPPRESS if suppress else None,
                       metavar="ID",
                       help="the controller meant, by its instance id (quadctl prints it at start-up); "
                            "0 = any. Default: any, after checking that only one publishes on the URL")
        return o
    common = options(suppress=True)

    p = argparse.ArgumentParser(
        prog="python -m quadctl send", parents=[options(suppress=False)],
        description="Send one command to a running quadctl controller over LCM. Every argument "
                    "is checked first; a bad one exits 2 with nothing sent.",
        epilog="examples:\n  send mode trot\n  send velocity 0.2 0 0 --duration 3\n"
               "  send path circle --radius 1 --speed 0.2\n  send path --file my_path.yaml\n"
               "  send params --step-height 0.08\n  send push 0 60 0 --duration 0.1",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", metavar="{mode,velocity,path,params}")
    sub.required = True

    m = sub.add_parser("mode", parents=[common], help="request a mode",
                       description="Request a mode: stand, walk (static walk), trot, lie-down, "
                                   "estop (damping, latched) or resume (after an e-stop or fault).")
    m.add_argument("mode", choices=list(MODES))

    v = sub.add_parser("velocity", parents=[common], help="drive at a body twist for a while",
                       description="Send a body twist [vx, vy, wz] (robot frame, x forward, y left) "
                                   "at a steady rate for DURATION seconds, so the controller's "
                                   "0.5 s watchdog stays fed, then one zero-velocity message "
                                   "(also on Ctrl-C). The controller must run with "
                                   "controller.velocity_source=command and be walking or trotting.")
    v.add_argument("vx", type=finite, metavar="VX", help="forward speed [m/s]")
    v.add_argument("vy", type=finite, metavar="VY", help="left speed [m/s]")
    v.add_argument("wz", type=finite, metavar="WZ", help="yaw rate [rad/s], positive = left")
    v.add_argument("--duration", type=finite, required=True, metavar="S", help="seconds to drive")
    v.add_argument("--rate", type=positive, default=20.0, metavar="HZ",
                   help="send rate (default %(default)s Hz; at least 4 Hz for the 0.5 s watchdog)")
    v.add_argument("--gait", choices=("trot", "walk"),
                   help="from stand, start this gait and feed it from its first tick (one process: no "
                        "watchdog gap), then zero velocity and the stand (quadctl.Robot.move)")

    pa = sub.add_parser("path", parents=[common], help="send a reference path",
                        description="Send a reference path for the built-in path follower "
                                    "(controller.velocity_source=path): a type with its "
                                    "parameters, or --file with the YAML format of "
                                    "'quadctl sim --path' (type, from_start and the type's keys).")
    pa.add_argument("--file", type=file_name, metavar="PATH.yaml", help="path file (instead of a type)")
    def placement(suppress):
        o = argparse.ArgumentParser(add_help=False)
        o.add_argument("--origin", type=finite, nargs=2, metavar=("X", "Y"),
                       default=argparse.SUPPRESS if suppress else [0.0, 0.0],
                       help="placement: world position of the path's origin [m] (default 0 0)")
        o.add_argument("--rotation-deg", type=finite, metavar="DEG",
                       default=argparse.SUPPRESS if suppress else 0.0,
                       help="placement: rotation of the path [deg] (default 0)")
        return o
    for a in placement(suppress=False)._actions:
        pa._add_action(a)
    place = placement(suppress=True)
    ptype = pa.add_subparsers(dest="path_type", metavar="{lemniscate,circle,line,waypoints}")
    le = ptype.add_parser("lemniscate", parents=[common, place], help="figure-eight (paper Fig. 17)")
    le.add_argument("--length", type=positive, default=2.0, metavar="M",
                    help="tip-to-tip length (default %(default)s m)")
    le.add_argument("--angular-speed-deg", type=finite, default=15.0, metavar="DEG/S",
                    help="rate of the angle parameter (default %(default)s deg/s)")
    le.add_argument("--start-phase-deg", type=finite, default=90.0, metavar="DEG",
                    help="angle at t = 0 (default %(default)s: the centre crossing)")
    ci = ptype.add_parser("circle", parents=[common, place], help="circle")
    ci.add_argument("--radius", type=positive, default=1.0, metavar="M", help="(default %(default)s m)")
    ci.add_argument("--speed", type=finite, default=0.2, metavar="M/S",
                    help="speed along it, negative = clockwise (default %(default)s m/s)")
    ci.add_argument("--start-angle-deg", type=finite, default=0.0, metavar="DEG",
                    help="(default %(default)s)")
    li = ptype.add_parser("line", parents=[common, place], help="straight line")
    li.add_argument("--speed", type=finite, default=0.2, metavar="M/S", help="(default %(default)s m/s)")
    wp = ptype.add_parser("waypoints", parents=[common, place], help="polyline through points (ends in stand)")
    wp.add_argument("--speed", type=positive, default=0.2, metavar="M/S", help="(default %(default)s m/s)")
    wp.add_argument("--points", required=True, metavar="'X,Y X,Y ...'",
                    help=f"2 to {_core.MAX_PATH_WAYPOINTS} world-frame points, e.g. '0,0 1,0 1,1'")

    pr = sub.add_parser("params", parents=[common], help="change gait and impedance parameters",
                        description="Change run-time parameters; fields not given stay unchanged "
                                    "(sent as NaN). Gains apply at once; step height and "
                                    "occupancy when the robot stands.")
    r = PARAMETER_RANGES
    pr.add_argument("--step-height", type=finite, metavar="M", help=f"h, in {r['step_height']} m")
    pr.add_argument("--occupancy", type=finite, metavar="B", help=f"duty factor beta_t, in {r['occupancy']}")
    pr.add_argument("--stiffness", type=finite, metavar="K", help=f"K_xd, all axes, in {r['stiffness']} N/m")
    pr.add_argument("--damping", type=finite, metavar="B", help=f"B_xd, all axes, in {r['damping']} N s/m")
    pr.add_argument("--kx", type=finite, metavar="K", help=f"body controller gain k_x of Eq. 45, in {r['k_x']} 1/s")
    pr.add_argument("--ky", type=finite, metavar="K", help=f"body controller gain k_y of Eq. 45, in {r['k_y']} 1/s")
    pr.add_argument("--ktheta", type=finite, metavar="K",
                    help=f"body controller heading gain k_theta of Eq. 45, in {r['k_theta']} 1/s")
    pu = sub.add_parser("push", parents=[common], help="push the simulated robot's trunk",
                        description="Push the trunk with a force [N] in the world frame at its centre "
                                    "of mass for DURATION seconds from when the controller receives "
                                    "it (quadctl sim only: a robot backend refuses it with a "
                                    "push_refused status event). docs/terrain-and-pushes.md")
    pu.add_argument("fx", type=finite, metavar="FX", help="force along world x [N]")
    pu.add_argument("fy", type=finite, metavar="FY", help="force along world y [N]")
    pu.add_argument("fz", type=finite, metavar="FZ", help="force along world z [N]")
    pu.add_argument("--duration", type=finite, default=0.1, metavar="S", help="(default %(default)s s)")
    return p


# ---- building messages (everything checked, nothing sent) ---------------------------------------

def plan(args):
    """[(channel, message)] for mode/path/params; raises UsageError."""
    if args.command == "mode":
        return [(ch.CMD_MODE, checked_mode_message(args.mode))]
    if args.command == "path":
        limits = load_max_velocity(args.config)
        if args.file and args.path_type:
            raise UsageError("give either a path type or --file, not both")
        place = (args.origin, math.radians(args.rotation_deg))
        if args.file:
            t, p0, p1, p2, pts = load_path_file(args.file, limits, *place)
        elif args.path_type == "lemniscate":
            spec = {"type": "lemniscate", "from_start": True, "length": args.length,
                    "angular_speed": math.radians(args.angular_speed_deg),
                    "start_phase": math.radians(args.start_phase_deg)}
            t, p0, p1, p2, pts = path_from_spec(spec, limits, *place)
        elif args.path_type == "circle":
            spec = {"type": "circle", "from_start": True, "radius": args.radius,
                    "speed": args.speed, "start_angle": math.radians(args.start_angle_deg)}
            t, p0, p1, p2, pts = path_from_spec(spec, limits, *place)
        elif args.path_type == "line":
            t, p0, p1, p2, pts = path_from_spec({"type": "line", "from_start": True,
                                                 "speed": args.speed}, limits, *place)
        elif args.path_type == "waypoints":
            spec = {"type": "waypoints", "from_start": True, "speed": args.speed,
                    "points": parse_points(args.points)}
            t, p0, p1, p2, pts = path_from_spec(spec, limits, *place)
        else:
            raise UsageError("give a path type (lemniscate, circle, line, waypoints) or --file PATH.yaml")
        return [(ch.CMD_PATH, path_message(t, p0, p1, p2, pts, *place))]
    if args.command == "params":
        given = {"step_height": args.step_height, "occupancy": args.occupancy,
                 "stiffness": args.stiffness, "damping": args.damping, "k_x": args.kx,
                 "k_y": args.ky, "k_theta": args.ktheta}
        if all(v is None for v in given.values()):
            raise UsageError("nothing to change: give at least one of --step-height, --occupancy, "
                             "--stiffness, --damping, --kx, --ky, --ktheta")
        return [(ch.CMD_PARAMS, parameter_message(**given))]  # not given: NaN, unchanged
    if args.command == "push":
        return [(ch.CMD_PUSH, push_message(args.fx, args.fy, args.fz, args.duration))]
    raise UsageError(f"unknown command {args.command}")


def describe(channel, msg):
    if channel == ch.CMD_MODE:
        name = {v: k for k, v in MODES.items()}[msg.mode]
        return f"mode {name}"
    if channel == ch.CMD_PATH:
        name = lcm_names.PATH_TYPES[msg.type]
        return (f"path {name} p = ({msg.p0:g}, {msg.p1:g}, {msg.p2:g})"
                + (f", {msg.num_waypoints} waypoints" if msg.num_waypoints else ""))
    if channel == ch.CMD_PARAMS:
        fields = [(n, getattr(msg, n)) for n in PARAMETER_FIELDS]
        return "params " + ", ".join(f"{n} = {v:g}" for n, v in fields if not math.isnan(v))
    if channel == ch.CMD_PUSH:
        return f"push ({msg.force[0]:g}, {msg.force[1]:g}, {msg.force[2]:g}) N for {msg.duration:g} s"
    return channel


class _Stop(Exception):
    pass


def _raise_stop(signum, frame):
    raise _Stop()


def drive(conn, v, duration, rate, out=sys.stderr):
    """Publish velocity v at `rate` Hz for `duration` s, then zero (also on Ctrl-C/SIGTERM).

    Returns 0 when the whole duration was sent, 130 when interrupted.
    """
    period = 1.0 / rate
    code = 0
    old_term = signal.signal(signal.SIGTERM, _raise_stop)
    old_hup = signal.signal(signal.SIGHUP, _raise_stop)
    sent = 0
    try:
        start = time.monotonic()
        nxt = start
        while True:
            t = time.monotonic()
            if t - start >= duration:
                break
            conn.publish(ch.CMD_VEL, velocity_message(*v))
            sent += 1
            nxt += period
            delay = nxt - time.monotonic()
            if delay > 0:
                time.sleep(min(delay, max(0.0, start + duration - time.monotonic())))
            else:
                nxt = time.monotonic()  # late: resynchronise rather than burst
    except (KeyboardInterrupt, _Stop):
        code = 130
    finally:
        conn.publish(ch.CMD_VEL, velocity_message(0.0, 0.0, 0.0))
        signal.signal(signal.SIGTERM, old_term)
        signal.signal(signal.SIGHUP, old_hup)
    print(f"sent velocity ({v[0]:g}, {v[1]:g}, {v[2]:g}) {sent} times at {rate:g} Hz, then zero"
          + (" (interrupted)" if code else ""), file=out)
    return code


def move(args, v) -> int:
    """send velocity --gait: quadctl.Robot.move in this process (the gait, then the twist for
    --duration seconds of controller time, zero velocity and the stand)."""
    from quadctl.client import Robot, RobotError
    try:
        with Robot(url=args.lcm_url, instance=args.instance or None, config=args.config) as robot:
            robot.move(*v, args.duration, gait=args.gait)
    except RobotError as e:
        print(f"send velocity: error: {e}", file=sys.stderr)
        return 1
    print(f"sent velocity ({v[0]:g}, {v[1]:g}, {v[2]:g}) for {args.duration:g} s in {args.gait}, then "
          "zero and the stand", file=sys.stderr)
    return 0


def run(argv) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as e:
        return e.code if isinstance(e.code, int) else 2
    try:
        if args.command == "velocity":
            limits = load_max_velocity(args.config)
            v = (args.vx, args.vy, args.wz)
            check_velocity(v, limits)
            if args.duration <= 0:
                raise UsageError(f"--duration {args.duration:g} must be > 0 s")
            if args.duration > 3600:
                raise UsageError(f"--duration {args.duration:g} is more than an hour")
            if args.rate < 4.0 or args.rate > 1000.0:
                raise UsageError(f"--rate {args.rate:g} Hz is outside [4, 1000] "
                                 "(below 4 Hz the 0.5 s watchdog stops the robot)")
            messages = None
        else:
            messages = plan(args)
    except UsageError as e:
        print(f"{parser.prog} {args.command}: error: {e}", file=sys.stderr)
        return 2
    if messages is None and args.gait:
        return move(args, v)
    try:
        conn = Connection(args.lcm_url)
    except RuntimeError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    try:
        choose_target(conn, args.instance)
    except UsageError as e:
        print(f"{parser.prog} {args.command}: error: {e}", file=sys.stderr)
        return 2
    if messages is None:
        return drive(conn, v, args.duration, args.rate)
    to = f" to instance {conn.target}" if conn.target else ""
    for channel, msg in messages:
        conn.publish(channel, msg)
        print(f"sent {describe(channel, msg)} on {channel}{to}", file=sys.stderr)
    return 0

if __name__ == "__main__":
    from quadctl.tool_signals import stop_on_ctrl_c
    stop_on_ctrl_c()
    sys.exit(run(sys.argv[1:]))
