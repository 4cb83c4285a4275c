"""Bezier step checker: draws the step curves of Pedro et al. 2024 and checks them.

For one step (d, h, theta, P3, beta_u, beta_t, f) or for a body velocity (v_rx, v_ry, omega_r)
taken through the whole chain (planar body kinematics Eq. 38/40-42 -> Algorithm 1 and Eq. 21 ->
four step curves), it writes the figures (3-D curves with their fit points as Fig. 2; position,
velocity and acceleration over a cycle; Algorithm 1 as Fig. 5; the gait diagram as Fig. 4) and
prints a table of checks. It exits with 1 when a check fails its limit, 2 on bad input.

Everything is computed by quadctl's C++ core (quadctl._core), the code the controller runs.
"""
from __future__ import annotations

import argparse
import dataclasses
import math
import pathlib
import sys

import numpy as np

from . import _core, input_files, robot_config, safe_output
from .arg_types import file_name

REPO = pathlib.Path(__file__).resolve().parents[2]
DEFAULT_CONFIG = REPO / "models" / "go1" / "quadctl.yaml"
SAMPLES = 4000  # phase samples per cycle

# Check limits: name -> (default maximum or None for "report only", unit, description).
LIMITS = {
    "fit_residual": (1e-9, "m", "max |B(u_i) - P_i| at the seven fit points (Eq. 15, 19)"),
    "closure_position_jump": (1e-9, "m", "|x(T) - x(0)| where the curve closes (P6 = P0)"),
    "closure_velocity_jump": (None, "m/s", "|x'(T) - x'(0)| where the curve closes"),
    "closure_acceleration_jump": (None, "m/s^2", "|x''(T) - x''(0)| where the curve closes"),
    "boundary_velocity_jump": (None, "m/s", "largest velocity jump at a swing/support boundary (Eq. 20)"),
    "peak_foot_speed": (None, "m/s", "max |x'| over the cycle"),
    "peak_foot_acceleration": (None, "m/s^2", "max |x''| over the cycle (inside the pieces of Eq. 20)"),
    "support_speed_error": (None, "", "| |mean support velocity| / (d f) - 1 | (Eq. 21)"),
    "leg_speed_achievable": (1.0, "", "commanded leg speed / the fastest step max_length f_max "
                                      "(Algorithm 1 caps the speed beyond 1); body velocity only"),
    "workspace_violations": (0, "samples", "curve samples out of reach or beyond the joint limits"),
    "joint_speed_ratio": (1.0, "", "max |q'| / joint velocity limit along the curve"),
}


@dataclasses.dataclass
class Step:
    """One leg's step: the curve and its timing."""
    leg: int
    p3: np.ndarray  # trunk frame
    length: float  # d (Eq. 21 for a body velocity)
    height: float
    direction: float
    frequency: float
    stroke_scale: float = 1.0  # ours (gait.support_stroke_matches_speed): beta_t / 1.4, else 1

    @property
    def curve_length(self) -> float:
        """The d the step curve gets, as in the controller (quadruped_controller.cpp, step 5)."""
        return self.length * self.stroke_scale


@dataclasses.dataclass
class CheckRow:
    leg: str
    name: str
    value: float
    limit: float | None
    unit: str

    @property
    def ok(self) -> bool:
        return self.limit is None or (math.isfinite(self.value) and self.value <= self.limit)


def finite_positive(text):
    """argparse type: a finite number > 0."""
    try:
        v = float(text)
    except ValueError:
        v = math.nan
    if not (math.isfinite(v) and v > 0):
        raise argparse.ArgumentTypeError(f"must be a finite number > 0, got {text!r}")
    return v


def parse_args(argv):
    p = one_line_errors(argparse.ArgumentParser(
        prog="python -m quadctl bezier",
        description=__doc__.split("\n\n")[0] + " Figures go to --out; the check table to stdout.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    ))
    g = p.add_argument_group("one step (default)")
    g.add_argument("--length", "-d", type=float, default=0.10, help="step length d [m]")
    g.add_argument("--height", type=float, default=None, help="step height h [m] (default: config gait.step_height)")
    g.add_argument("--direction-deg", type=float, default=0.0, help="step direction theta [deg], 0 = forward")
    g.add_argument("--frequency", "-f", type=finite_positive, default=1.0, help="step frequency [Hz]")
    g.add_argument("--p3", type=float, nargs=3, metavar=("X", "Y", "Z"), default=None,
                   help="P3 relative to the leg's hip joint [m]; default: the nominal foot "
                        "(straight below the thigh joint) at the base height")
    g.add_argument("--leg", choices=list(_core.LEG_NAMES), default="FR", help="leg for the workspace check")
    b = p.add_argument_group("body velocity through the whole chain")
    b.add_argument("--body-velocity", type=float, nargs=3, metavar=("VX", "VY", "WZ"), default=None,
                   help="body twist v_rx [m/s], v_ry [m/s], omega_r [rad/s]; replaces the one-step options")
    b.add_argument("--frame", choices=["front_shoulders", "body_centre"], default=None,
                   help="frame of the planar body model, Eq. 38 or Eq. 40 (default: config)")
    b.add_argument("--max-step-length", type=float, default=None, help="Algorithm 1 cp_max [m] (default: config)")
    b.add_argument("--min-frequency", type=float, default=None, help="Algorithm 1 [Hz] (default: config)")
    b.add_argument("--max-frequency", type=float, default=None, help="Algorithm 1 [Hz] (default: config)")
    b.add_argument("--support-stroke-matches-speed", action=argparse.BooleanOptionalAction, default=None,
                   help="ours: the curve gets Eq. 21's d beta_t / 1.4 as the controller does (default: "
                        "config gait.support_stroke_matches_speed); the one-step options are the "
                        "controller's --fixed-step, where d is the curve's own")
    c = p.add_argument_group("common (defaults from the config file)")
    c.add_argument("--config", type=file_name, default=DEFAULT_CONFIG,
                   help="quadctl YAML config: gait parameters and the robot model")
    c.add_argument("--beta-u", type=float, default=None, help="support share of the curve parameter u")
    c.add_argument("--beta-t", type=float, default=None, help="duty factor (occupancy) of the step in time")
    c.add_argument("--base-height", type=float, default=None, help="trunk height above the feet [m]")
    c.add_argument("--limits", type=file_name, default=None,
                   help="YAML file of check limits (keys as in the table; null = report only; at most 1 MB)")
    c.add_argument("--limit", action="append", default=[], metavar="NAME=VALUE",
                   help="set one check limit (repeatable); VALUE 'none' = report only")
    c.add_argument("--out", type=file_name, default=pathlib.Path("out/bezier"), help="figure folder")
    c.add_argument("--no-plots", action="store_true", help="only print the checks")
    return p.parse_args(argv)


def one_line_errors(parser):
    """argparse errors as one line on stderr (exit 2), like the checker's other input errors."""
    def error(message):
        parser.exit(2, f"error: {message} (see {parser.prog} --help)\n")
    parser.error = error
    return parser


def resolve_limits(args) -> dict:
    limits = {k: v[0] for k, v in LIMITS.items()}
    def set_limit(key, value, where):
        if key not in LIMITS:
            raise ValueError(f"{where}: unknown check {input_files.brief(key)} (known: {', '.join(LIMITS)})")
        if value is None or (isinstance(value, str) and value.lower() == "none"):
            limits[key] = None
            return
        try:
            v = float(value)
        except (TypeError, ValueError):
            raise ValueError(f"{where}: limit for '{key}' must be a number or none, got {input_files.brief(value)}") \
                from None
        if not math.isfinite(v) or v < 0:
            raise ValueError(f"{where}: limit for '{key}' must be finite and >= 0, got {input_files.brief(value)}")
        limits[key] = v
    if args.limits is not None:
        data = input_files.load_yaml(args.limits, "limits file")  # at most 1 MB
        if not isinstance(data, dict):
            raise ValueError(f"limits file {args.limits}: expected a mapping of check names to limits")
        for k, v in data.items():
            set_limit(k, v, f"limits file {args.limits}")
    for item in args.limit:
        if "=" not in item:
            raise ValueError(f"--limit {input_files.brief(item)}: expected NAME=VALUE")
        k, v = item.split("=", 1)
        set_limit(k.strip(), v.strip(), "--limit")
    return limits


def apply_config(args, config):
    """Fill the options not given on the command line from the config."""
    g = config.gait
    defaults = dict(height=g.step_height, beta_u=g.curve_support_share, beta_t=g.occupancy,
                    base_height=g.base_height, max_step_length=g.step_limits.max_length,
                    min_frequency=g.step_limits.min_frequency, max_frequency=g.step_limits.max_frequency,
                    frame="front_shoulders" if config.body_frame == _core.BodyFrame.FRONT_SHOULDERS
                    else "body_centre", support_stroke_matches_speed=g.support_stroke_matches_speed)
    for key, value in defaults.items():
        if getattr(args, key) is None:
            setattr(args, key, value)
    args.urdf = pathlib.Path(config.urdf_path)


def plan(args, model):
    """The steps to check: one given step, or four legs from a body velocity."""
    feet = [np.asarray(model.nominal_foot_position(i, args.base_height)) for i in range(4)]
    if args.body_velocity is None:
        leg = list(_core.LEG_NAMES).index(args.leg)
        hip = np.asarray(model.legs[leg].hip_origin)
        p3 = hip + np.asarray(args.p3) if args.p3 is not None else feet[leg]
        step = Step(leg, p3, args.length, args.height, math.radians(args.direction_deg), args.frequency)
        return [step], None
    geometry = _core.body_geometry_from_feet(feet)
    frame = _core.body_frame_from_name(args.frame)
    sides = _core.body_inverse_kinematics(frame, geometry, np.asarray(args.body_velocity))  # Eq. 38 / 40
    speeds, directions = _core.leg_velocities(sides)  # Eq. 41, 42
    limits = _core.StepLimits(args.max_step_length, args.min_frequency, args.max_frequency)
    f, lengths = _core.plan_steps(speeds, limits)  # Algorithm 1 + Eq. 21
    scale = args.beta_t / _core.STEP_SUPPORT_STROKE if args.support_stroke_matches_speed else 1.0
    steps = [Step(i, feet[i], lengths[i], args.height, directions[i], f, scale) for i in range(4)]
    info = dict(geometry=geometry, sides=sides, speeds=speeds, directions=directions, frequency=f,
                lengths=lengths, limits=limits)
    return steps, info


def sample_step(step: Step, beta_u, beta_t):
    curve = _core.StepCurve(beta_u)
    curve.set_shape(step.p3, step.curve_length, step.height, step.direction)
    s = np.linspace(0.0, 1.0, SAMPLES + 1)
    x, v, a, u, support = curve.evaluate_many(s, step.frequency, beta_t)
    return curve, s, x, v, a, u, support


def check_step(step: Step, args, model, limits, info=None) -> list[CheckRow]:
    bu, bt, f = args.beta_u, args.beta_t, step.frequency
    curve, s, x, v, a, u, support = sample_step(step, bu, bt)
    leg = _core.LEG_NAMES[step.leg]
    rows = []
    def row(name, value):
        rows.append(CheckRow(leg, name, float(value), limits[name], LIMITS[name][1]))

    P = curve.points
    fit = max(np.linalg.norm(curve.position_at(ui) - Pi) for ui, Pi in zip(curve.fit_parameters, P))
    row("fit_residual", fit)
    first, last = curve.evaluate(0.0, f, bt), curve.evaluate(1.0, f, bt)
    row("closure_position_jump", np.linalg.norm(last.position - first.position))
    row("closure_velocity_jump", np.linalg.norm(last.velocity - first.velocity))
    row("closure_acceleration_jump", np.linalg.norm(last.acceleration - first.acceleration))
    eps = 1e-9
    jumps = []
    for sb in ((1 - bt) / 2, (1 + bt) / 2):
        before, after = curve.evaluate(sb - eps, f, bt), curve.evaluate(sb + eps, f, bt)
        jumps.append(np.linalg.norm(after.velocity - before.velocity))
    row("boundary_velocity_jump", max(jumps))
    row("peak_foot_speed", np.linalg.norm(v, axis=1).max())
    row("peak_foot_acceleration", np.linalg.norm(a, axis=1).max())
    # The speed the step really produces: the mean horizontal foot velocity over the support window
    # (the body moves at minus that), against v = d f of Eq. 21.
    s0, s1 = (1 - bt) / 2, (1 + bt) / 2
    x0, x1 = curve.evaluate(s0, f, bt).position, curve.evaluate(s1, f, bt).position
    support_time = bt / f if f > 0 else math.inf
    mean_support_velocity = (x1 - x0)[:2] / support_time
    eq21 = step.length * f
    rows_info = dict(support_length=np.linalg.norm((x1 - x0)[:2]),
                     support_speed=np.linalg.norm(mean_support_velocity),
                     mid_support_speed=np.linalg.norm(curve.evaluate(0.5, f, bt).velocity[:2]),
                     eq21_speed=eq21)
    if eq21 > 0:
        row("support_speed_error", abs(rows_info["support_speed"] / eq21 - 1.0))
    if info is not None:  # the commanded leg speed (Eq. 41) against what Algorithm 1 can give
        lim = info["limits"]
        row("leg_speed_achievable", info["speeds"][step.leg] / (lim.max_length * lim.max_frequency))
    # Workspace and joint limits along the curve, and the joint speed q' = J^-1 x'.
    violations, joint_ratio, margin = 0, 0.0, math.inf
    lims = model.legs[step.leg].limits
    for k in range(0, len(s), 10):
        status, ok, q, _ = model.inverse_kinematics_status(step.leg, x[k])
        if not ok:
            violations += 1
            continue
        J = model.jacobian(step.leg, q)
        Ji, _ = _core.damped_inverse(J)
        qd = Ji @ v[k]
        joint_ratio = max(joint_ratio, max(abs(qd[j]) / lims[j].velocity for j in range(3)))
        margin = min(margin, min(min(q[j] - lims[j].lower, lims[j].upper - q[j]) for j in range(3)))
    row("workspace_violations", violations)
    row("joint_speed_ratio", joint_ratio)
    rows_info["joint_limit_margin"] = margin
    return rows, rows_info


# ---- figures -----------------------------------------------------------------------------------
def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _save(fig, path):
    """Saves and closes a figure: through safe_output (renamed over a file, copied into a device
    or FIFO)."""
    import matplotlib.pyplot as plt
    try:
        with safe_output.writing(path, "--out") as tmp:
            fig.savefig(tmp, dpi=110)
    finally:
        plt.close(fig)


def plot_curves_3d(steps, args, path):
    plt = _plt()
    fig = plt.figure(figsize=(8, 6.5))
    ax = fig.add_subplot(projection="3d")
    family = []
    if len(steps) == 1:  # as Fig. 2: the same step in several directions, and d = 0
        st = steps[0]
        for deg in (45, 90, 135):
            family.append(dataclasses.replace(st, direction=st.direction + math.radians(deg)))
        family.append(dataclasses.replace(st, length=0.0))
    for st in family:
        curve, s, x, *_ = sample_step(st, args.beta_u, args.beta_t)
        ax.plot(x[:, 0], x[:, 1], x[:, 2], color="0.7", lw=1)
    for st in steps:
        curve, s, x, v, a, u, support = sample_step(st, args.beta_u, args.beta_t)
        leg = _core.LEG_NAMES[st.leg]
        curve_d = f" (curve {st.curve_length*1000:.0f} mm)" if st.stroke_scale != 1.0 else ""
        ax.plot(x[:, 0], x[:, 1], x[:, 2], lw=2, label=f"{leg}: d={st.length*1000:.0f} mm{curve_d}, "
                f"θ={math.degrees(st.direction):.0f}°")
        xs = np.where(support, x[:, 2], np.nan)
        ax.plot(x[:, 0], x[:, 1], xs, lw=4, alpha=0.4, color="k")
        P = curve.points
        ax.scatter(P[:, 0], P[:, 1], P[:, 2], s=25, color="tab:red", depthshade=False)
        for i, Pi in enumerate(P[:6]):
            ax.text(Pi[0], Pi[1], Pi[2], f" P{i}", fontsize=7)
    ax.set_xlabel("x [m]"), ax.set_ylabel("y [m]"), ax.set_zlabel("z [m]")
    ax.set_title("Step curves (trunk frame) with the fit points of Eq. 19\n"
                 "(thick: support; grey: other directions and d = 0)")
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    _save(fig, path)


def plot_foot_motion(steps, args, path):
    plt = _plt()
    fig, axes = plt.subplots(3, 3, figsize=(11, 8), sharex=True)
    for st in steps:
        curve, s, x, v, a, u, support = sample_step(st, args.beta_u, args.beta_t)
        t = s / st.frequency
        for col, (data, unit) in enumerate(((x, "m"), (v, "m/s"), (a, "m/s²"))):
            for r, comp in enumerate("xyz"):
                axes[r, col].plot(t, data[:, r], lw=1.2, label=_core.LEG_NAMES[st.leg])
                axes[r, col].set_ylabel(f"{comp} [{unit}]")
    st = steps[0]
    s0, s1 = (1 - args.beta_t) / 2 / st.frequency, (1 + args.beta_t) / 2 / st.frequency
    for axr in axes.flat:
        axr.axvspan(s0, s1, color="tab:green", alpha=0.08)
        axr.grid(alpha=0.3)
        axr.ticklabel_format(axis="y", useOffset=False)
        lo, hi = axr.get_ylim()
        if hi - lo < 1e-6:  # a constant component (e.g. y of a forward step): show it as flat
            mid = 0.5 * (lo + hi)
            axr.set_ylim(mid - 0.01, mid + 0.01)
    for col, title in enumerate(("position x_d", "velocity x'_d", "acceleration x''_d")):
        axes[0, col].set_title(title)
        axes[2, col].set_xlabel("time in the cycle [s]")
    axes[0, 0].legend(fontsize=7)
    fig.suptitle(f"Foot reference over one cycle (f = {st.frequency:.3f} Hz, β_t = {args.beta_t}, "
                 f"β_u = {args.beta_u}; green: support)")
    fig.tight_layout()
    _save(fig, path)


def plot_algorithm1(args, info, path):
    plt = _plt()
    lim = _core.StepLimits(args.max_step_length, args.min_frequency, args.max_frequency)
    v = np.linspace(0, 1.1 * lim.max_length * lim.max_frequency, 400)
    lit = np.array([_core.step_length_frequency_algorithm1(x, lim) for x in v])
    cf = np.array([_core.step_length_frequency(x, lim) for x in v])
    fig, ax1 = plt.subplots(figsize=(7, 4.5))
    ax2 = ax1.twinx()
    ax1.plot(v, lit[:, 1], color="tab:blue", lw=3, alpha=0.4, label="FreqP, Algorithm 1 as printed")
    ax1.plot(v, cf[:, 1], color="tab:blue", lw=1, label="FreqP, closed form")
    ax2.plot(v, lit[:, 0], color="tab:orange", lw=3, alpha=0.4, label="Cp, Algorithm 1 as printed")
    ax2.plot(v, cf[:, 0], color="tab:orange", lw=1, label="Cp, closed form")
    if info is not None:
        fastest = max(info["speeds"])
        ax1.axvline(fastest, color="k", ls=":", lw=1)
        ax1.text(fastest, lim.min_frequency + 0.9 * (lim.max_frequency - lim.min_frequency),
                 " fastest leg", fontsize=8)
    ax1.set_xlabel("leg speed [m/s]"), ax1.set_ylabel("step frequency [Hz]"), ax2.set_ylabel("step length [m]")
    ax1.set_title("Algorithm 1: step frequency and length from the leg speed (Fig. 5)")
    h1, l1 = ax1.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax1.legend(h1 + h2, l1 + l2, fontsize=7, loc="center right")
    ax1.grid(alpha=0.3)
    fig.tight_layout()
    _save(fig, path)


def plot_gait_diagram(args, path):
    plt = _plt()
    fig, axes = plt.subplots(2, 1, figsize=(8, 4.5), sharex=True)
    clock = np.linspace(0, 2, 2001)
    for ax, gait in zip(axes, (_core.Gait.STATIC_WALK, _core.Gait.TROT)):
        offsets = _core.gait_phase_offsets(gait)
        for leg in range(4):
            s = np.array([_core.leg_phase(c, offsets[leg]) for c in clock])
            stance = np.abs(s - 0.5) <= args.beta_t / 2
            # bars where the foot is in support
            edges = np.flatnonzero(np.diff(np.r_[0, stance.astype(int), 0]))
            for a, b in zip(edges[::2], edges[1::2]):
                ax.barh(leg, clock[min(b, len(clock) - 1)] - clock[a], left=clock[a], height=0.6, color="0.25")
        ax.set_yticks(range(4), _core.LEG_NAMES)
        ax.invert_yaxis()
        ax.set_title(f"{'static walk' if gait == _core.Gait.STATIC_WALK else 'trot'} "
                     f"(occupancy {args.beta_t}; bars: support)", fontsize=10)
    axes[1].set_xlabel("gait cycles")
    fig.suptitle("Gait diagram (Hildebrand, Fig. 4)")
    fig.tight_layout()
    _save(fig, path)


# ---- main ----------------------------------------------------------------------------------------
FIGURE_FILES = ("step_curves_3d.png", "foot_motion.png", "algorithm1.png", "gait_diagram.png")

def run(argv=None) -> int:
    args = parse_args(argv)
    try:
        figures = {name: args.out / name for name in FIGURE_FILES}
        if not args.no_plots:  # the figures: not the inputs, not a folder or a socket
            safe_output.check_distinct([("--config", args.config), ("--limits", args.limits),
                                        *((f"the figure {n}", f) for n, f in figures.items())])
            if args.out.exists() and not args.out.is_dir():
                raise ValueError(f"--out {args.out} exists and is not a folder")
            if args.out.is_dir():
                for f in figures.values():
                    safe_output.check_output(f, "--out")
        limits = resolve_limits(args)
        config = robot_config.read(args.config)  # the C++ loader, after input_files' 1 MB limit
        apply_config(args, config)
        model = _core.load_model_from_config(config)
        steps, info = plan(args, model)
        all_rows, infos = [], []
        for st in steps:
            rows, extra = check_step(st, args, model, limits, info)
            all_rows += rows
            infos.append((st, extra))
    except (ValueError, RuntimeError) as e:
        print(f"error: {input_files.one_line(e)}", file=sys.stderr)
        return 2

    if info is not None:
        g = info["geometry"]
        print(f"body twist (v_rx, v_ry, omega_r) = {tuple(args.body_velocity)} in the {args.frame} frame; "
              f"L = {g.width:.4f} m, C = {g.length:.4f} m (nominal feet from {args.urdf.name})")
        print("side velocities v_d, v_e, v_f, v_t = " + ", ".join(f"{x:+.4f}" for x in info["sides"]) + " m/s")
        print(f"shared step frequency {info['frequency']:.4f} Hz (Algorithm 1 on the fastest leg, "
              f"{max(info['speeds']):.4f} m/s)")
        print("step curve d = Eq. 21's d · β_t / 1.4 (ours, gait.support_stroke_matches_speed)"
              if args.support_stroke_matches_speed else "step curve d = Eq. 21's d (the paper)")
    print(f"{'leg':<4}{'d [m]':>8}{'curve d':>9}{'θ [deg]':>9}{'f [Hz]':>8}{'support length':>16}{'v=d·f':>8}"
          f"{'mean support v':>16}{'v at P3':>9}{'joint margin':>14}")
    for st, x in infos:
        print(f"{_core.LEG_NAMES[st.leg]:<4}{st.length:8.4f}{st.curve_length:9.4f}"
              f"{math.degrees(st.direction):9.1f}{st.frequency:8.3f}"
              f"{x['support_length']:14.4f} m{x['eq21_speed']:8.4f}{x['support_speed']:14.4f}  "
              f"{x['mid_support_speed']:9.4f}{x['joint_limit_margin']:12.3f} rad")
    print()
    print(f"{'leg':<4}{'check':<28}{'value':>14}  {'limit':>10}  {'unit':<8}result")
    for r in all_rows:
        lim = "-" if r.limit is None else f"{r.limit:.3g}"
        res = "PASS" if r.ok else "FAIL"
        if r.limit is None:
            res = "info"
        print(f"{r.leg:<4}{r.name:<28}{r.value:14.6g}  {lim:>10}  {r.unit:<8}{res}")
    failed = [r for r in all_rows if not r.ok]

    if not args.no_plots:
        args.out.mkdir(parents=True, exist_ok=True)
        files = {
            "step_curves_3d.png": lambda p: plot_curves_3d(steps, args, p),
            "foot_motion.png": lambda p: plot_foot_motion(steps, args, p),
            "algorithm1.png": lambda p: plot_algorithm1(args, info, p),
            "gait_diagram.png": lambda p: plot_gait_diagram(args, p),
        }
        try:
            for name, fn in files.items():
                fn(figures[name])
        except (OSError, ValueError) as e:  # safe_output.OutputError: /dev/full, a FIFO's reader gone
            print(f"error: {input_files.one_line(getattr(e, 'strerror', None) or e)}", file=sys.stderr)
            return 2
        print("\nfigures: " + ", ".join(str(args.out / n) for n in files))
    if failed:
        print(f"\n{len(failed)} check(s) FAILED: " + ", ".join(sorted({f'{r.leg} {r.name}' for r in failed})))
        return 1
    print("\nall checks with a limit passed")
    return 0
