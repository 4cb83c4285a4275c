"""Path designer: python -m quadctl path lemniscate|circle|line|waypoints [options].

Builds the reference path with quadctl's C++ core (quadctl._core, the code the controller runs),
previews it as a PNG with timing marks, checks it against the robot's limits (peak speed against
safety.max_velocity[0], peak turn rate = curvature x speed against safety.max_velocity[2] of the
run configuration for a lemniscate or circle, shown for a waypoint path, whose corners the
controller takes at its own clamped turn rate; also the limits `send path`, `quadctl sim --path`
and the controller's LCM bridge apply, by the same function, commands.check_path_limits) and writes
the path YAML file that `quadctl sim --path FILE` reads (checked by the executable's own strict
reader first; through safe_output: a device or FIFO written in place). Waypoint corners can be rounded with
arcs of a given radius (--corner-radius), giving a denser polyline. Angles and angular speeds are
given in degrees (--angular-speed-deg, the options of `send path`) or in radians (--angular-speed).
Exit status: 0 all checks pass, 1 a check fails (the file is then written only with --force),
2 bad input (a one-line message).
"""
from __future__ import annotations

import argparse
import math
import pathlib
import sys

import numpy as np

from . import commander, commands, input_files, robot_config, safe_output
from .arg_types import file_name, finite, positive
from .msgs.quadctl_lcm import path_command_t

DEFAULT_CONFIG = robot_config.DEFAULT_CONFIG
# The message's bound (lcm_types/path_command_t.lcm), which the C++ asserts equal to kMaxPathWaypoints.
MAX_WAYPOINTS = path_command_t.MAX_WAYPOINTS
SAMPLE_DT = 0.005   # [s] check sampling
MAX_PREVIEW_TIME = 3600.0  # [s] at most this much of a path is sampled, checked and drawn
FIGURE_SUFFIXES = (".png", ".svg", ".pdf")


class BadInput(ValueError):
    pass


def parse_point(text):
    parts = text.split(",")
    if len(parts) != 2:
        raise argparse.ArgumentTypeError(f"expected X,Y, got '{text}'")
    return tuple(finite(v) for v in parts)


def parse_args(argv):
    p = argparse.ArgumentParser(prog="python -m quadctl path", description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    sub = p.add_subparsers(dest="type", required=True)

    def common(sp):
        sp.add_argument("--out", type=file_name, default=pathlib.Path("path.yaml"), help="path YAML file to write")
        sp.add_argument("--png", type=file_name, default=None,
                        help="preview figure, .png, .svg or .pdf (default: OUT with .png)")
        sp.add_argument("--no-png", action="store_true", help="no preview figure")
        sp.add_argument("--marks", type=positive, default=1.0, help="a timing dot every this many seconds")
        sp.add_argument("--preview-time", type=positive, default=None,
                        help="time span shown and checked [s] (default: the path's duration, at most "
                             f"{MAX_PREVIEW_TIME:g} s; 10 s for a line)")
        sp.add_argument("--config", type=file_name, default=DEFAULT_CONFIG, help="run configuration (limits)")
        sp.add_argument("--no-from-start", dest="from_start", action="store_false",
                        help="use the path's own coordinates instead of placing it at the robot")
        sp.add_argument("--force", action="store_true", help="write the file even when a check fails")
        sp.add_argument("--send", action="store_true",
                        help="also send the path live over LCM (as `send path --file OUT`) when it passes")
        sp.add_argument("--lcm-url", default=None, help="LCM URL for --send (default: host-only udpm)")
        return sp

    def angle(sp, name, deg_default, what, rate=False):
        """--NAME-deg (as in `send path`) and --NAME in radians, one of them."""
        unit = "deg/s" if rate else "deg"
        g = sp.add_mutually_exclusive_group()
        g.add_argument(f"--{name}-deg", dest=f"{name.replace('-', '_')}_deg", type=finite, default=None,
                       metavar=unit.upper(), help=f"{what} [{unit}] (default {deg_default:g})")
        g.add_argument(f"--{name}", dest=name.replace("-", "_"), type=finite, default=None,
                       metavar="RAD/S" if rate else "RAD", help=f"the same in {'rad/s' if rate else 'rad'}")
        sp.set_defaults(**{f"{name.replace('-', '_')}_default_deg": deg_default})

    s = common(sub.add_parser("lemniscate", help="Bernoulli lemniscate (the paper's path)"))
    s.add_argument("--length", type=positive, default=2.0, help="tip-to-tip length [m]")
    angle(s, "angular-speed", 15.0, "rate of the angle parameter", rate=True)
    angle(s, "start-phase", 90.0, "angle at t = 0 (90: the centre crossing)")
    s = common(sub.add_parser("circle", help="circle"))
    s.add_argument("--radius", type=positive, default=1.0, help="[m]")
    s.add_argument("--speed", type=finite, default=0.2, help="[m/s], negative = clockwise")
    angle(s, "start-angle", 0.0, "angle of the start point on the circle")
    s = common(sub.add_parser("line", help="straight line"))
    s.add_argument("--speed", type=finite, default=0.2, help="[m/s]")
    s = common(sub.add_parser("waypoints", help="polyline through waypoints at a constant speed"))
    s.add_argument("--speed", type=finite, default=0.2, help="[m/s]")
    s.add_argument("--points", type=parse_point, nargs="+", required=True, metavar="X,Y", help="waypoints [m]")
    s.add_argument("--corner-radius", type=finite, default=0.0, help="round corners with arcs of this radius [m]")
    s.add_argument("--arc-step-deg", type=positive, default=15.0, help="arc sampling of the rounded corners [deg]")
    args = p.parse_args(argv)
    for name in ("angular_speed", "start_phase", "start_angle"):  # radians from either option
        if hasattr(args, name):
            deg = getattr(args, name + "_deg")
            if getattr(args, name) is None:
                setattr(args, name, math.radians(getattr(args, name + "_default_deg") if deg is None else deg))
    return args


def load_limits(config):
    """Peak speed and turn rate allowed: safety.max_velocity of the run configuration."""
    try:
        mv = robot_config.max_velocity(config)
    except ValueError as e:
        raise BadInput(str(e)) from None
    return {"max_speed": mv[0], "max_turn_rate": mv[2], "max_velocity": mv}


def round_corners(points, radius, arc_step_deg=15.0):
    """The polyline with each interior corner replaced by an arc of the given radius (sampled
    every arc_step_deg). The radius shrinks where the segments are too short for it."""
    pts = np.asarray(points, dtype=float)
    if radius <= 0 or len(pts) < 3:
        return pts
    out = [pts[0]]
    for i in range(1, len(pts) - 1):
        a, b, c = out[-1], pts[i], pts[i + 1]
        u1, u2 = b - a, c - b
        l1, l2 = np.linalg.norm(u1), np.linalg.norm(u2)
        if l1 < 1e-9 or l2 < 1e-9:
            raise BadInput(f"waypoints {i - 1}..{i + 1}: coinciding points")
        u1, u2 = u1 / l1, u2 / l2
        turn = math.atan2(u1[0] * u2[1] - u1[1] * u2[0], float(u1 @ u2))  # signed turning angle
        if abs(turn) < 1e-6:
            out.append(b)
            continue
        if abs(abs(turn) - math.pi) < 1e-6:
            raise BadInput(f"waypoint {i}: the path turns back on itself")
        r = radius
        tan_len = r * math.tan(abs(turn) / 2)
        max_len = min(l1, 0.5 * l2 if i + 1 < len(pts) - 1 else l2)
        if tan_len > max_len:
            tan_len = max_len
            r = tan_len / math.tan(abs(turn) / 2)
        start = b - u1 * tan_len
        normal = np.array([-u1[1], u1[0]]) * math.copysign(1.0, turn)
        centre = start + normal * r
        n = max(2, int(math.ceil(abs(math.degrees(turn)) / arc_step_deg)))
        a0 = math.atan2(start[1] - centre[1], start[0] - centre[0])
        for k in range(n + 1):
            ang = a0 + turn * k / n
            q = centre + r * np.array([math.cos(ang), math.sin(ang)])
            if np.linalg.norm(q - out[-1]) > 1e-6:
                out.append(q)
    out.append(pts[-1])
    return np.array(out)


def build(args):
    """(core path, spec dict for the YAML, preview time span, reader's path dict).

    The spec is read by the executable's own strict path reader (commands.parse_path_spec): what
    it rejects is bad input here too."""
    from . import _core
    if args.type == "lemniscate":
        if args.angular_speed == 0:
            raise BadInput("lemniscate: --angular-speed-deg must be non-zero")
        spec = {"length": args.length, "angular_speed": args.angular_speed, "start_phase": args.start_phase}
    elif args.type == "circle":
        if args.speed == 0:
            raise BadInput("circle: --speed must be non-zero")
        spec = {"radius": args.radius, "speed": args.speed, "start_angle": args.start_angle}
    elif args.type == "line":
        if not args.speed > 0:
            raise BadInput("line: --speed must be > 0")
        spec = {"speed": args.speed}
    else:
        if not args.speed > 0:
            raise BadInput("waypoints: --speed must be > 0")
        if len(args.points) < 2:
            raise BadInput("waypoints: at least 2 points")
        if not (args.corner_radius >= 0 and math.isfinite(args.corner_radius)) or not args.arc_step_deg > 0:
            raise BadInput("waypoints: --corner-radius must be >= 0 and --arc-step-deg > 0")
        pts = round_corners(args.points, args.corner_radius, args.arc_step_deg)
        if len(pts) > MAX_WAYPOINTS:
            raise BadInput(f"waypoints: {len(pts)} points after corner rounding, at most {MAX_WAYPOINTS} "
                           "(raise --arc-step-deg)")
        spec = {"speed": args.speed, "points": [[float(x), float(y)] for x, y in pts]}
    for k, v in spec.items():
        if not np.all(np.isfinite(v)):
            raise BadInput(f"{args.type}: {k} is not finite")
    try:
        parsed = commands.parse_path_spec({"type": args.type, "from_start": args.from_start, **spec})
    except commands.UsageError as e:
        raise BadInput(str(e)) from None
    try:
        if args.type == "lemniscate":
            path = _core.LemniscatePath(args.length, args.angular_speed, args.start_phase)
        elif args.type == "circle":
            path = _core.CirclePath(args.radius, args.speed, args.start_angle)
        elif args.type == "line":
            path = _core.LinePath(args.speed)
        else:
            path = _core.WaypointPath(np.asarray(spec["points"]), args.speed)
    except (ValueError, RuntimeError) as e:
        raise BadInput(f"{args.type}: {e}") from None
    span = args.preview_time
    if span is None:
        span = path.duration if math.isfinite(path.duration) else 10.0
        span = min(span, MAX_PREVIEW_TIME)
    if not (0 < span <= MAX_PREVIEW_TIME):
        raise BadInput(f"--preview-time must be in (0, {MAX_PREVIEW_TIME:g}] s")
    return path, spec, span, parsed


def analyse(path, span, dt=SAMPLE_DT):
    """Samples and the peak speed and turn rate over [0, span]."""
    t = np.arange(0.0, span + 0.5 * dt, dt)
    pos, vel = path.sample_many(t)
    speed = np.linalg.norm(vel, axis=1)
    moving = speed > 1e-9
    heading = np.unwrap(np.arctan2(vel[:, 1], vel[:, 0]))
    # turn rate = d heading / dt = curvature x speed, between consecutive moving samples
    both = moving[1:] & moving[:-1]
    rate = np.abs(np.diff(heading)) / dt
    rate = rate[both] if both.any() else np.zeros(1)
    return {"t": t, "pos": pos, "vel": vel, "speed": speed, "peak_speed": float(speed.max()),
            "peak_turn_rate": float(rate.max()), "length": float(np.linalg.norm(np.diff(pos, axis=0), axis=1).sum()),
            "sharp_corners": []}


def polyline_turn_rate(points, speed, sharp_deg):
    """(peak turn rate, [sharp corner indices]) of a polyline's tangent, followed at a constant
    speed (shown, not a limit: see checks()).

    A vertex turning by dtheta between chords l1 and l2 is taken as an arc of length
    (l1 + l2) / 2: rate = dtheta * speed / ((l1 + l2) / 2), which is speed / r on a sampled arc
    of radius r. A vertex turning more than sharp_deg is a sharp corner: the tangent turns at an
    infinite rate there (the robot does not: checks())."""
    pts = np.asarray(points, dtype=float)
    seg = np.diff(pts, axis=0)
    lengths = np.linalg.norm(seg, axis=1)
    peak, sharp = 0.0, []
    for i in range(1, len(pts) - 1):
        u1, u2 = seg[i - 1], seg[i]
        turn = abs(math.atan2(u1[0] * u2[1] - u1[1] * u2[0], float(u1 @ u2)))
        if turn > 1.01 * math.radians(sharp_deg) + 1e-6:  # 1 %: points written with 6 decimals
            sharp.append(i)
            peak = math.inf
        else:
            peak = max(peak, turn * speed / (0.5 * (lengths[i - 1] + lengths[i])))
    return peak, sharp


def checks(a, limits, path_type):
    """[(name, value, limit, unit, key, decides)]: the rows of the check table; a row that does not
    decide is shown as info.

    The turn rate is the executable's rule (control/command_checks.cpp, check_path_command, which
    `quadctl sim --path`, `send path` and the LCM bridge apply): a smooth path (lemniscate, circle)
    is refused when its tangent turns faster than |omega_z| = safety.max_velocity[2]; a waypoint
    path is not, whatever its corners: at a corner the body controller (Eq. 44-46) follows the new
    segment at once with its lateral velocity and turns the heading with k_theta e_theta, clamped
    to |omega_z| like every twist (body_motion.cpp), so the robot never turns faster than the limit
    and only a transient path error remains. The designer shows the polyline's turn rate (infinite
    at a sharp corner) as information, not as a limit."""
    return [("peak speed", a["peak_speed"], limits["max_speed"], "m/s", "safety.max_velocity[0]", True),
            ("peak turn rate", a["peak_turn_rate"], limits["max_turn_rate"], "rad/s", "safety.max_velocity[2]",
             path_type != "waypoints")]


def command_check(parsed, limits):
    """'' when the path passes the limits `send path` and the LCM bridge apply (the same function,
    commands.check_path_limits: peak speed, distance of the waypoints), else the reason."""
    try:
        commands.check_path_limits(parsed, limits["max_velocity"])
    except commands.UsageError as e:
        return str(e)
    return ""


def write_yaml(path, ptype, spec, from_start):
    lines = [f"# written by python -m quadctl path {ptype}", f"type: {ptype}",
             f"from_start: {'true' if from_start else 'false'}"]
    for k, v in spec.items():
        if k == "points":
            lines.append("points:")
            lines += [f"  - [{x:.6f}, {y:.6f}]" for x, y in v]
        else:
            lines.append(f"{k}: {float(v)!r}")
    safe_output.write_text(path, "\n".join(lines) + "\n", "--out")


def plot(a, marks, title, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 6))
    ax.plot(a["pos"][:, 0], a["pos"][:, 1], color="tab:green", lw=2, label="reference path")
    step = max(1, int(round(min(marks, a["t"][-1] + SAMPLE_DT) / SAMPLE_DT)))
    idx = np.arange(0, len(a["t"]), step)
    ax.plot(a["pos"][idx, 0], a["pos"][idx, 1], "o", color="k", ms=3, label=f"every {marks:g} s")
    ax.plot(*a["pos"][0], "s", color="tab:blue", label="start")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]"), ax.set_ylabel("y [m]")
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    try:
        with safe_output.writing(out, "--png") as tmp:
            fig.savefig(tmp, dpi=110)
    finally:
        plt.close(fig)
    return fig


def run(argv=None) -> int:
    try:
        args = parse_args(argv)
    except SystemExit as e:
        return e.code if isinstance(e.code, int) else 2
    try:
        limits = load_limits(args.config)
        path, spec, span, parsed = build(args)
        png = None if args.no_png else (args.png or args.out.with_suffix(".png"))
        if png is not None and png.suffix.lower() not in FIGURE_SUFFIXES:
            raise BadInput(f"--png {png}: the preview must be a .png, .svg or .pdf file")
        # the outputs: not the configuration nor each other (by meaning), not a folder or a socket
        safe_output.check_distinct([("--config", args.config), ("--out", args.out), ("--png", png)])
        for what, f in (("--out", args.out), ("--png", png)):
            if f is not None and f.parent.is_dir():  # (a missing folder is made when writing)
                safe_output.check_output(f, what)
    except (BadInput, safe_output.OutputError) as e:
        print(f"error: {input_files.one_line(e)}", file=sys.stderr)
        return 2
    a = analyse(path, span)
    if args.type == "waypoints":  # piecewise straight: the sampled heading jumps at every vertex
        a["peak_turn_rate"], a["sharp_corners"] = polyline_turn_rate(
            spec["points"], args.speed, max(args.arc_step_deg, 1.0) if args.corner_radius > 0 else 1.0)
    rows = checks(a, limits, args.type)
    ok = True
    note = (f" (the first {span:g} s of {path.duration:.0f} s)"
            if args.preview_time is None and math.isfinite(path.duration) and path.duration > span else "")
    print(f"{args.type}: {a['length']:.3f} m in {span:.2f} s (shown and checked){note}")
    print(f"{'check':<16}{'value':>10}{'limit':>10}  unit   result")
    for name, value, limit, unit, key, decides in rows:
        good = math.isfinite(value) and value <= limit + 1e-9
        if decides:
            ok &= good
            result = f"{'ok' if good else 'FAIL'} ({key})"
        else:  # a waypoint path's tangent: the robot turns at most at the limit (checks())
            result = f"info (not a limit of a waypoint path: the robot turns at most at {key})"
        print(f"{name:<16}{value:>10.4f}{limit:>10.4f}  {unit:<6} {result}")
    refused = command_check(parsed, limits)
    ok &= not refused
    print(f"{'send limits':<16}{'':>28} {'FAIL' if refused else 'ok'} (what `send path` and the "
          f"controller accept){': ' + refused if refused else ''}")
    if a["sharp_corners"]:
        print(f"sharp corners at waypoints {a['sharp_corners']}: the robot turns there at most at "
              f"{limits['max_turn_rate']:g} rad/s while it follows the next segment (a transient path error); "
              f"--corner-radius R rounds them (turn rate speed / R)")
    try:
        if png is not None:
            png.parent.mkdir(parents=True, exist_ok=True)
            plot(a, args.marks, f"{args.type} path: peak speed {a['peak_speed']:.3f} m/s, "
                 f"peak turn rate {a['peak_turn_rate']:.3f} rad/s ({'ok' if ok else 'FAILS the limits'})", png)
            print(f"preview: {png}")
        if ok or args.force:
            args.out.parent.mkdir(parents=True, exist_ok=True)
            write_yaml(args.out, args.type, spec, args.from_start)
            print(f"path file: {args.out}  (build/quadctl sim --path {args.out})")
        else:
            print("not written: a check failed (use --force to write it anyway)", file=sys.stderr)
    except safe_output.OutputError as e:
        print(f"error: {input_files.one_line(e)}", file=sys.stderr)
        return 2
    except (OSError, ValueError) as e:
        print(f"error: cannot write {getattr(e, 'filename', None) or 'the output'}: "
              f"{input_files.one_line(getattr(e, 'strerror', None) or e)}", file=sys.stderr)
        return 2
    if args.send:
        if not ok:
            print("not sent: a check failed", file=sys.stderr)
            return 1
        from . import lcm_channels
        send = ["path", "--file", str(args.out), "--config", str(args.config),
                "--lcm-url", args.lcm_url or lcm_channels.default_url()]
        rc = commander.run(send)
        if rc != 0:
            return rc
    return 0 if ok else 1
