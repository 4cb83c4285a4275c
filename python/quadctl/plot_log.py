"""Figures from a quadctl LCM log: python -m quadctl plot LOG [--out DIR].

Writes, one PNG per figure: the body path against its reference (paper Fig. 17), the foot
position errors (Fig. 12/16), the joint torques with their limits (Fig. 11/15) and the mode over
time. (More figures and a run report come with the tools issue.)
"""
from __future__ import annotations

import argparse
import pathlib
import sys

import numpy as np

from . import lcm_log

LEGS = ("FR", "FL", "RR", "RL")
JOINTS = ("hip", "thigh", "calf")
MODES = ("passive", "stand_up", "stand", "walk", "trot", "lie_down", "damping")


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def plot_path(d, path):
    plt = _plt()
    walking = (d["mode"] == 3) | (d["mode"] == 4)
    fig, ax = plt.subplots(figsize=(7, 6))
    if walking.any():
        ref = d["ref_position"][walking]
        if np.abs(ref).sum() > 0:
            ax.plot(ref[:, 0], ref[:, 1], color="tab:green", lw=2, label="reference p_d")
        ax.plot(d["x"][walking], d["y"][walking], color="tab:red", lw=1.2, label="robot frame (ground truth)")
    ax.plot(d["x"], d["y"], color="0.7", lw=0.8, zorder=0, label="whole run")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]"), ax.set_ylabel("y [m]")
    ax.set_title("Body path and reference (paper Fig. 17)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_foot_errors(d, path):
    plt = _plt()
    fig, axes = plt.subplots(4, 1, figsize=(9, 8), sharex=True)
    for leg, ax in enumerate(axes):
        for k, comp in enumerate("xyz"):
            ax.plot(d["t"], d["foot_error"][:, leg, k] * 1000, lw=0.8, label=f"e_{comp}")
        ax.set_ylabel(f"{LEGS[leg]} [mm]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, ncol=3, loc="upper right")
    axes[-1].set_xlabel("time [s]")
    fig.suptitle("Foot position error x_d - x (trunk frame; paper Fig. 12/16)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_torques(d, path, limits=(23.7, 23.7, 35.55)):
    plt = _plt()
    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
    for j, ax in enumerate(axes):
        for leg in range(4):
            ax.plot(d["t"], d["tau"][:, 3 * leg + j], lw=0.7, label=LEGS[leg])
        for s in (-1, 1):
            ax.axhline(s * limits[j], color="k", ls="--", lw=0.8)
        ax.set_ylabel(f"{JOINTS[j]} [N m]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, ncol=4, loc="upper right")
    axes[-1].set_xlabel("time [s]")
    fig.suptitle("Joint torques applied, with the effort limits (paper Fig. 11/15)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_modes(d, path):
    plt = _plt()
    fig, ax = plt.subplots(figsize=(9, 2.8))
    ax.step(d["t"], d["mode"], where="post")
    ax.set_yticks(range(len(MODES)), MODES)
    ax.set_xlabel("time [s]")
    ax.set_title("Controller mode")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def run(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m quadctl plot", description=__doc__.split("\n\n")[0])
    p.add_argument("log", type=pathlib.Path, help="LCM log written by quadctl sim --log")
    p.add_argument("--out", type=pathlib.Path, default=None, help="figure folder (default: next to the log)")
    args = p.parse_args(argv)
    try:
        d = lcm_log.controller_states(args.log)
    except (FileNotFoundError, OSError, ValueError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    if not d:
        print(f"error: {args.log} has no controller_state_t messages", file=sys.stderr)
        return 2
    out = args.out or args.log.parent
    out.mkdir(parents=True, exist_ok=True)
    files = {"path.png": plot_path, "foot_errors.png": plot_foot_errors, "torques.png": plot_torques,
             "modes.png": plot_modes}
    for name, fn in files.items():
        fn(d, out / name)
    print("figures: " + ", ".join(str(out / n) for n in files))
    return 0
