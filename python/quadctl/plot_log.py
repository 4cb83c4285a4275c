"""Figures from a quadctl LCM log: python -m quadctl plot LOG [--out DIR] [--format png|svg|pdf].

Writes, one file per figure (Pedro et al., Sensors 2024): the foot trajectory against the Bezier
reference in the leg's x-z and y-z planes (Fig. 8, meant for a suspended run), the body position
over time (Fig. 9/13), the foot trajectories against their references (Fig. 10/14), the joint
torques with their effort limits (Fig. 11/15), the foot position errors (Fig. 12/16), the body path
against its reference with time marks (Fig. 17/25), the gait diagram from the foot contacts, the
controller mode and the tick timing histogram against the 1 ms budget (a note instead when the log
carries no timing: runs without --realtime or --log-timing); and, when the controller walked on the
estimator (the log has QUADCTL_ESTIMATE), the estimate against the ground truth: the trunk's x-y
path, its velocity, the yaw and position error, the feet's contact probabilities. Bad input exits 2
with a one-line message.

Every plot function saves its figure and returns the matplotlib Figure (closed for pyplot, its
data still readable), so tests can check what was drawn.
"""
from __future__ import annotations

import argparse
import pathlib
import sys

import numpy as np

from . import arg_types, input_files, lcm_log, lcm_names, robot_config, safe_output

LEGS = ("FR", "FL", "RR", "RL")
JOINTS = ("hip", "thigh", "calf")
TORQUE_LIMITS = robot_config.effort_limits()  # hip, thigh, calf [N m], from the URDF
MAX_POINTS = 20000  # time-series plots are thinned to about this many samples per line
DPI = 110


# ---- the log --------------------------------------------------------------------------------------
def load_log(path, instance=None):
    """(controller states {field: array, 't': s, 'has_ground_truth'}, status events [status_t]) in
    one pass (lcm_log's reader).

    Decodes only the controller_state_t and status_t channels (and body_estimate_t, into
    d["estimate"] with 't' = utime in seconds, when the log has it; the first robot_state_t for
    'has_ground_truth'); the fixed-size streams all at once (lcm_log.decode_fixed). A log with
    the telemetry of several controllers (instance ids) raises lcm_log.MixedInstancesError unless
    `instance` picks one (docs/design.md, "Instances").
    """
    from . import lcm_channels as ch
    from .msgs import quadctl_lcm
    msgs = lcm_log.scan(path, (ch.CONTROLLER_STATE, ch.STATUS, ch.ROBOT_STATE, ch.ESTIMATE))
    status = [quadctl_lcm.status_t.decode(m) for m in msgs[ch.STATUS]]
    raw = msgs[ch.CONTROLLER_STATE]
    d = lcm_log.decode_fixed(raw, quadctl_lcm.controller_state_t) if raw else {}
    keep = lcm_log.pick_instance(lcm_log.count_ids(d.get("instance", ()), [e.instance for e in status]),
                                 instance, f"LCM log '{path}'")
    if not d:
        return {}, status
    # A robot run (quadctl go1-low) has no ground truth: its trunk position is unknown, not zero.
    robot = (quadctl_lcm.robot_state_t.decode(m) for m in msgs[ch.ROBOT_STATE])
    if keep is not None:  # one controller's messages of a mixed log
        d = lcm_log.select(d, keep)
        status = [e for e in status if e.instance == keep]
        robot = (m for m in robot if m.instance == keep)
    first = next(robot, None)
    d["t"] = d["utime"] * 1e-6
    d["has_ground_truth"] = bool(first.has_ground_truth) if first is not None else True
    if msgs[ch.ESTIMATE]:  # the controller walked on the estimator
        est = lcm_log.select(lcm_log.decode_fixed(msgs[ch.ESTIMATE], quadctl_lcm.body_estimate_t), keep)
        est["t"] = est["utime"] * 1e-6
        if len(est["t"]):
            d["estimate"] = est
    return d, status


def load(path, instance=None):
    """The controller_state_t stream as arrays (like lcm_log.controller_states, faster)."""
    return load_log(path, instance)[0]


# ---- helpers ------------------------------------------------------------------------------------
def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _stride(d):
    return max(1, len(d["t"]) // MAX_POINTS)


def _walking(d):
    return np.isin(d["mode"], lcm_names.GAIT_MODES)


def _placed(d):
    """Walking with the reference p_d placed (it is (0, 0) on the gait's first tick, before)."""
    return _walking(d) & np.any(d["ref_position"] != 0.0, axis=1)


def _save(fig, path, layout=True):
    """Saves the figure to `path` (a file object, or a name written through safe_output: renamed
    over a file, copied into a device or FIFO) and closes it."""
    plt = _plt()
    if layout:
        fig.tight_layout()
    try:
        if hasattr(path, "write"):
            fig.savefig(path, dpi=DPI)
        else:
            with safe_output.writing(path, "a figure") as tmp:
                fig.savefig(tmp, dpi=DPI)
    finally:
        plt.close(fig)
    return fig


# ---- figures --------------------------------------------------------------------------------------
def _time_marks(t, every):
    """Indices of the first samples at or after each multiple of `every` seconds within t."""
    if len(t) == 0:
        return np.array([], dtype=int)
    ticks = np.arange(np.ceil(t[0] / every) * every, t[-1] + 1e-9, every)
    return np.unique(np.searchsorted(t, ticks - 1e-9))


def plot_path(d, path):
    """Fig. 17/25: the robot frame's path against p_d, both with time marks, seen from above."""
    plt = _plt()
    walking = _walking(d)
    placed = _placed(d)
    fig, ax = plt.subplots(figsize=(7, 6.4))
    ax.plot(d["x"], d["y"], color="0.7", lw=0.8, zorder=0, label="robot frame, whole run")
    note = []
    if walking.any():
        i0 = int(np.argmax(walking))
        t = d["t"]
        if placed.any():
            ref = d["ref_position"][placed]
            ax.plot(ref[:, 0], ref[:, 1], color="tab:green", lw=2, label="reference p_d")
        ax.plot(d["x"][walking], d["y"][walking], color="tab:red", lw=1.2, label=f"robot frame ({pose_label(d)})")
        span = t[walking][-1] - t[i0]
        every = next(e for e in (1, 2, 5, 10, 20, 30, 60, 120, 300, 600, 1e9) if span / e <= 12)
        idx = np.flatnonzero(placed)[_time_marks(t[placed], every)] if placed.any() else []
        if len(idx):
            ax.plot(d["ref_position"][idx, 0], d["ref_position"][idx, 1], "o", color="tab:green", ms=5,
                    mec="k", mew=0.6, label=f"p_d every {every:g} s")
            ax.plot(d["x"][idx], d["y"][idx], "o", color="tab:red", ms=3.5, label="robot at the same times")
            for k in idx:
                ax.annotate(f"{t[k]:.0f} s", d["ref_position"][k], textcoords="offset points", xytext=(4, 4),
                            fontsize=7, color="tab:green")
        trunk, frame = d["base_position"][i0, :2], np.array([d["x"][i0], d["y"][i0]])
        ax.plot(*trunk, "x", color="tab:blue", ms=8, mew=2, label="trunk centre at the gait start")
        ax.plot(*frame, "s", color="tab:red", ms=6, mfc="none", mew=1.5, label="robot frame at the gait start")
        offset = float(np.linalg.norm(frame - trunk))
        note.append(f"The robot frame is the planar model's point (body_controller.frame), {offset:.2f} m from "
                    "the trunk centre;\nthe path is placed to start there at the gait start "
                    f"(t = {t[i0]:.1f} s), not at the trunk centre.")
    if not d.get("has_ground_truth", True):
        note.insert(0, "No ground truth in this log (a robot run): the pose shown is the controller's "
                       "estimate.")
    elif "estimate" in d:
        note.insert(0, "The controller walked on its state estimate (controller.pose_source = estimator): the "
                       "robot frame shown is the estimated one;\nthe estimate against the ground truth is in "
                       "estimate.png.")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]"), ax.set_ylabel("y [m]")
    ax.set_title("Body path and reference, world frame (paper Fig. 17/25)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    if note:
        fig.text(0.01, 0.005, note[0], fontsize=7, va="bottom", ha="left", color="0.25")
        fig.tight_layout(rect=(0, 0.05, 1, 1))
    return _save(fig, path, layout=not note)


def pose_label(d):
    """Where the controller's pose (controller_state_t x, y, yaw) came from."""
    if "estimate" in d:
        return "estimate, the controller's pose"
    return "ground truth" if d.get("has_ground_truth", True) else "estimate"


def plot_estimate(d, path):
    """The state estimate (body_estimate_t) against the ground truth: the trunk's path seen from
    above, its planar velocity, the yaw and planar position error, the contact probabilities."""
    plt = _plt()
    e = d["estimate"]
    t = e["t"]
    s = max(1, len(t) // MAX_POINTS)
    truth = bool(np.any(e["has_ground_truth"]))
    gt = e["has_ground_truth"].astype(bool)
    fig, axes = plt.subplots(2, 2, figsize=(13, 9.5))
    ax = axes[0, 0]
    ax.plot(e["position"][:, 0], e["position"][:, 1], color="tab:red", lw=1.2, label="estimate")
    if truth:
        true_xy = e["position"][gt, :2] - e["position_error"][gt, :2]
        ax.plot(true_xy[:, 0], true_xy[:, 1], color="tab:blue", lw=1.0, label="ground truth")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]"), ax.set_ylabel("y [m]")
    ax.set_title("Trunk origin, world frame", fontsize=10)
    ax.legend(fontsize=7)
    ax = axes[0, 1]
    for k, (name, colour) in enumerate((("v_x", "tab:red"), ("v_y", "tab:orange"))):
        ax.plot(t[::s], e["velocity"][::s, k], color=colour, lw=0.8, label=f"{name} estimate")
        if truth:
            v_true = np.where(gt, e["velocity"][:, k] - e["velocity_error"][:, k], np.nan)
            ax.plot(t[::s], v_true[::s], color=colour, lw=0.8, ls="--", alpha=0.7, label=f"{name} ground truth")
    ax.set_xlabel("time [s]"), ax.set_ylabel("[m/s]")
    ax.set_title("Trunk velocity, world frame", fontsize=10)
    ax.legend(fontsize=7, ncol=2)
    ax = axes[1, 0]
    if truth:
        ax.plot(t[::s], np.degrees(np.where(gt, e["yaw_error"], np.nan))[::s], color="tab:purple", lw=0.9,
                label="yaw error [deg]")
        ax.plot(t[::s], (100 * np.hypot(e["position_error"][:, 0], e["position_error"][:, 1])
                         * np.where(gt, 1.0, np.nan))[::s], color="tab:brown", lw=0.9,
                label="planar position error [cm]")
        ax.set_title("Estimate - ground truth", fontsize=10)
        ax.legend(fontsize=7)
    else:
        ax.text(0.5, 0.5, "no ground truth in this log (a robot run)", transform=ax.transAxes, ha="center",
                va="center", fontsize=9, color="tab:red")
        ax.set_title("Estimate - ground truth: not known", fontsize=10)
    invalid = ~e["valid"].astype(bool)
    if invalid.any():
        for a, w in contact_intervals(t, invalid):
            ax.axvspan(a, a + w, color="tab:red", alpha=0.15, lw=0)
        ax.plot([], [], color="tab:red", alpha=0.3, lw=6, label="estimate not valid")
        ax.legend(fontsize=7)
    ax.set_xlabel("time [s]")
    ax = axes[1, 1]
    for leg in range(4):
        ax.plot(t[::s], e["contact_probability"][::s, leg] + 1.1 * (3 - leg), lw=0.7, label=LEGS[leg])
        ax.axhline(1.1 * (3 - leg) + 0.5, color="0.8", lw=0.5)
    ax.set_yticks([1.1 * (3 - leg) + 0.5 for leg in range(4)], list(LEGS))
    ax.set_xlabel("time [s]")
    ax.set_title("Contact probability per leg (0 to 1 in each band)", fontsize=10)
    fig.suptitle("State estimate (LegInertialOdometry) vs ground truth")
    return _save(fig, path)


def plot_foot_errors(d, path):
    plt = _plt()
    s = _stride(d)
    fig, axes = plt.subplots(4, 1, figsize=(9, 8), sharex=True)
    for leg, ax in enumerate(axes):
        for k, comp in enumerate("xyz"):
            ax.plot(d["t"][::s], d["foot_error"][::s, leg, k] * 1000, lw=0.8, label=f"e_{comp}")
        ax.set_ylabel(f"{LEGS[leg]} [mm]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, ncol=3, loc="upper right")
    axes[-1].set_xlabel("time [s]")
    fig.suptitle("Foot position error x_d - x (trunk frame; paper Fig. 12/16)")
    return _save(fig, path)


def plot_torques(d, path, limits=TORQUE_LIMITS):
    plt = _plt()
    s = _stride(d)
    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    for j, ax in enumerate(axes):
        for leg in range(4):
            ax.plot(d["t"][::s], d["tau"][::s, 3 * leg + j], lw=0.7, label=LEGS[leg])
        for sign in (-1, 1):
            ax.axhline(sign * limits[j], color="k", ls="--", lw=0.8,
                       label=f"effort limit ±{limits[j]:g} N m" if sign > 0 else None)
        ax.set_ylabel(f"{JOINTS[j]} [N m]")
        ax.set_ylim(-1.15 * limits[j], 1.35 * limits[j])  # room for the legend above the limit
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, ncol=5, loc="upper right")
    axes[-1].set_xlabel("time [s]")
    fig.suptitle("Joint torques applied, with the effort limits (paper Fig. 11/15)")
    return _save(fig, path)


def plot_modes(d, path):
    plt = _plt()
    fig, ax = plt.subplots(figsize=(9, 2.8))
    ax.step(d["t"], d["mode"], where="post")
    ax.set_yticks(list(lcm_names.MODES), list(lcm_names.MODES.values()))
    ax.set_xlabel("time [s]")
    ax.set_title("Controller mode")
    ax.grid(alpha=0.3)
    return _save(fig, path)


def plot_foot_bezier(d, path, after=1.0):
    """Fig. 8: foot x vs x_d in the x-z and y-z planes (trunk frame), while the gait runs."""
    plt = _plt()
    w = _walking(d)
    note = ""
    if w.any():
        w &= d["t"] >= d["t"][np.argmax(w)] + after  # skip the fade-in of the step curves
    if not w.any():
        w = np.ones_like(d["t"], dtype=bool)
        note = " (no gait in this log: whole run)"
    fig, axes = plt.subplots(2, 4, figsize=(13, 6.5))
    for leg in range(4):
        for row, (k, name) in enumerate(((0, "x"), (1, "y"))):
            ax = axes[row, leg]
            ax.plot(d["foot_des"][w, leg, k], d["foot_des"][w, leg, 2], color="tab:green", lw=2,
                    label="Bezier reference x_d")
            ax.plot(d["foot"][w, leg, k], d["foot"][w, leg, 2], color="tab:red", lw=0.8, label="foot x")
            ax.set_xlabel(f"{name} [m]"), ax.set_ylabel("z [m]")
            vals = np.concatenate((d["foot_des"][w, leg, k], d["foot"][w, leg, k]))
            if vals.size:  # a common scale for both planes: a sideways error of 0.1 mm stays small
                span = max(np.ptp(d["foot_des"][w, leg, :2], axis=0).max(), np.ptp(vals), 0.02)
                mid = 0.5 * (vals.min() + vals.max())
                ax.set_xlim(mid - 0.6 * span, mid + 0.6 * span)
            ax.set_title(f"{LEGS[leg]}: {name}-z plane", fontsize=9)
            ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    fig.suptitle("Foot trajectory vs Bezier reference, trunk frame (paper Fig. 8, suspended run)" + note)
    return _save(fig, path)


def plot_body(d, path):
    """Fig. 9/13: base position x, y, z over time (ground truth)."""
    plt = _plt()
    s = _stride(d)
    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    if not d.get("has_ground_truth", True):
        axes[0].text(0.5, 0.5, "no ground truth in this log (a robot run): the trunk's position is not known",
                     transform=axes[0].transAxes, ha="center", va="center", fontsize=9, color="tab:red")
    for k, ax in enumerate(axes):
        if d.get("has_ground_truth", True):
            ax.plot(d["t"][::s], d["base_position"][::s, k], lw=1.0, color="tab:blue",
                    label="trunk origin (ground truth)")
        if k < 2 and np.abs(d["ref_position"]).sum() > 0:
            # p_d is for the robot frame of the planar model (front shoulders by default), so it is
            # compared with that frame's position, not with the trunk origin
            w = _placed(d)[::s]
            ref = np.where(w, d["ref_position"][::s, k], np.nan)
            frame = np.where(w, (d["x"], d["y"])[k][::s], np.nan)
            ax.plot(d["t"][::s], frame, lw=1.0, color="tab:red", label="robot frame (planar model)")
            ax.plot(d["t"][::s], ref, lw=1.0, ls="--", color="tab:green", label="reference p_d")
        ax.set_ylabel(f"{'xyz'[k]} [m]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, loc="upper right")
    axes[-1].set_xlabel("time [s]")
    fig.suptitle("Body (base) position over time (paper Fig. 9/13)")
    return _save(fig, path)


def plot_feet(d, path):
    """Fig. 10/14: per leg, foot x, y, z against the reference over time (trunk frame)."""
    plt = _plt()
    s = _stride(d)
    fig, axes = plt.subplots(4, 3, figsize=(13, 9), sharex=True)
    t = d["t"][::s]
    for leg in range(4):
        for k in range(3):
            ax = axes[leg, k]
            ax.plot(t, d["foot_des"][::s, leg, k], color="tab:green", lw=1.5, label="reference x_d")
            ax.plot(t, d["foot"][::s, leg, k], color="tab:red", lw=0.7, label="foot x")
            ax.set_ylabel(f"{LEGS[leg]} {'xyz'[k]} [m]", fontsize=8)
            ax.grid(alpha=0.3)
    for k in range(3):
        axes[-1, k].set_xlabel("time [s]")
    axes[0, 0].legend(fontsize=7)
    fig.suptitle("Foot trajectories vs reference, trunk frame (paper Fig. 10/14)")
    return _save(fig, path)


def contact_intervals(t, c):
    """[(start, width), ...] of the runs where the boolean array c is True."""
    c = np.asarray(c, dtype=bool)
    if not c.any():
        return []
    edges = np.diff(np.concatenate(([0], c.astype(np.int8), [0])))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 0.001
    return [(float(t[a]), float(t[b] - t[a] + dt)) for a, b in zip(starts, ends)]


def plot_gait(d, path):
    """Gait diagram: the measured foot contacts (bars) and the planned support phases per leg."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(10, 3.2))
    for leg in range(4):
        y = 3 - leg
        ax.broken_barh(contact_intervals(d["t"], d["contact"][:, leg]), (y - 0.35, 0.5),
                       facecolors="tab:blue", label="contact" if leg == 0 else None)
        ax.broken_barh(contact_intervals(d["t"], d["support"][:, leg]), (y + 0.2, 0.15),
                       facecolors="tab:orange", label="planned support" if leg == 0 else None)
    ax.set_yticks([3, 2, 1, 0], list(LEGS))
    ax.set_ylim(-0.6, 4.2)  # the top band holds the legend, clear of the bars
    ax.set_xlim(d["t"][0], d["t"][-1])
    ax.set_xlabel("time [s]")
    ax.set_title("Gait diagram: foot contacts (blue) and planned support (orange)")
    ax.legend(fontsize=7, loc="upper right", ncol=2)
    ax.grid(alpha=0.3, axis="x")
    return _save(fig, path)


def timing_logged(d):
    return bool(np.any(d["compute_time"] > 0))


TICK_BUDGET = 1e-3  # [s] the 1 kHz tick period


def plot_timing(d, path):
    """Histogram of the controller step's compute time per tick against the 1 ms tick budget
    (logarithmic bins: every tick counted); a text panel when the log has no timing."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(8, 4))
    ct = d["compute_time"] * 1e6
    if timing_logged(d):
        ax.set_xlabel("compute time [us]")
        ax.set_ylabel("ticks")
        p50, p99, mx = np.percentile(ct, 50), np.percentile(ct, 99), ct.max()
        budget = TICK_BUDGET * 1e6
        lo = max(0.1, ct[ct > 0].min() / 1.1)
        bins = np.geomspace(lo, max(mx * 1.1, budget * 1.3), 120)
        ax.hist(np.clip(ct, lo, None), bins=bins, color="tab:blue", label="ticks")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.axvline(p99, color="tab:red", ls="--", lw=0.8, label=f"p99 {p99:.1f} us")
        ax.axvline(budget, color="k", lw=1.2, label=f"tick budget {budget:.0f} us (1 kHz)")
        ax.legend(fontsize=8)
        over = int(np.sum(ct > budget))
        ax.set_title(f"Tick compute time: median {p50:.1f} us, p99 {p99:.1f} us, max {mx:.1f} us "
                     f"({len(ct)} ticks, {over} over budget)", fontsize=10)
        ax.grid(alpha=0.3)
    else:
        ax.set_xticks([]), ax.set_yticks([])
        ax.text(0.5, 0.55, "timing not logged: run with --realtime or --log-timing", ha="center",
                va="center", fontsize=13, transform=ax.transAxes)
        ax.text(0.5, 0.35, f"(this log's {len(ct)} ticks carry compute time 0: the deterministic log of a "
                "run as fast as possible)", ha="center", va="center", fontsize=8, color="0.35",
                transform=ax.transAxes)
        ax.set_title("Tick compute time: NOT LOGGED")
    return _save(fig, path)


# file name -> (function, short title); the order of the report
FIGURES = {
    "foot_bezier.png": (plot_foot_bezier, "Foot vs Bezier reference (Fig. 8)"),
    "body.png": (plot_body, "Body position (Fig. 9/13)"),
    "feet.png": (plot_feet, "Foot trajectories (Fig. 10/14)"),
    "torques.png": (plot_torques, "Joint torques (Fig. 11/15)"),
    "foot_errors.png": (plot_foot_errors, "Foot position errors (Fig. 12/16)"),
    "path.png": (plot_path, "Path vs reference (Fig. 17/25)"),
    "gait.png": (plot_gait, "Gait diagram"),
    "modes.png": (plot_modes, "Controller mode"),
    "timing.png": (plot_timing, "Tick timing"),
    "estimate.png": (plot_estimate, "State estimate vs ground truth"),
}
NEEDS_ESTIMATE = ("estimate.png",)  # drawn only for logs with QUADCTL_ESTIMATE


def figures_for(d, names=None):
    """The figure names (of FIGURES, or of `names`) the log `d` can draw."""
    return [n for n in (names or FIGURES) if n not in NEEDS_ESTIMATE or "estimate" in d]


FORMATS = ("png", "svg", "pdf")


def write_all(d, out, fmt="png", inputs=()):
    """Writes every figure into the folder out (as PNG, SVG or PDF); {file name: Figure}.
    Raises OSError when the folder cannot be made or written, safe_output.OutputError when a
    figure's file is one of `inputs` ((option, path) pairs: the log) or cannot be written."""
    if fmt not in FORMATS:
        raise ValueError(f"format '{fmt}': one of {', '.join(FORMATS)}")
    out = pathlib.Path(out)
    if out.exists() and not out.is_dir():
        raise NotADirectoryError(f"--out {out}: exists and is not a folder")
    files = {name: out / pathlib.Path(name).with_suffix("." + fmt).name for name in figures_for(d)}
    safe_output.check_distinct([*inputs, *((f"the figure {f.name}", f) for f in files.values())])
    out.mkdir(parents=True, exist_ok=True)
    for f in files.values():
        safe_output.check_output(f, "the figure")
    figs = {}
    for name, file in files.items():
        figs[file.name] = FIGURES[name][0](d, file)
    return figs


def run(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m quadctl plot", description=__doc__.split("\n\n")[0])
    p.add_argument("log", type=arg_types.file_name, help="LCM log written by quadctl sim --log")
    p.add_argument("--out", type=arg_types.file_name, default=None, help="figure folder (default: next to the log)")
    p.add_argument("--format", choices=FORMATS, default="png", help="figure file format (default png)")
    p.add_argument("--instance", type=int, default=None, metavar="ID",
                   help="the controller whose telemetry to plot, when the log holds several "
                        "(recorded off the network with two running; without it such a log is refused)")
    try:
        args = p.parse_args(argv)
    except SystemExit as e:
        return e.code if isinstance(e.code, int) else 2
    try:
        d = load(args.log, args.instance)
    except (OSError, ValueError) as e:
        print(f"error: {input_files.one_line(e)}", file=sys.stderr)
        return 2
    if not d:
        print(f"error: {args.log} has no controller_state_t messages", file=sys.stderr)
        return 2
    out = args.out or args.log.parent
    try:
        figs = write_all(d, out, args.format, inputs=[("LOG", args.log)])
    except safe_output.OutputError as e:
        print(f"error: {input_files.one_line(e)}", file=sys.stderr)
        return 2
    except OSError as e:
        print(f"error: {e if isinstance(e, NotADirectoryError) else f'cannot write into {out}: {e.strerror}'}",
              file=sys.stderr)
        return 2
    print("figures: " + ", ".join(str(out / n) for n in figs))
    return 0
