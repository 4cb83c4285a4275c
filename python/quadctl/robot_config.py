"""The run configuration and robot limits for the Python tools, read through the same strict C++
loader the executable uses (models/go1/quadctl.yaml and its model files): one source of truth."""
from __future__ import annotations

import functools
import pathlib

from . import _core

REPO = pathlib.Path(__file__).resolve().parents[2]
DEFAULT_CONFIG = REPO / "models" / "go1" / "quadctl.yaml"


@functools.lru_cache(maxsize=8)
def _load(path: str):
    return _core.load_config(path)


def load(config=None):
    """The validated QuadctlConfig; raises ValueError with the loader's message (key or file)."""
    path = str(pathlib.Path(config) if config else DEFAULT_CONFIG)
    try:
        return _load(path)
    except RuntimeError as e:
        raise ValueError(str(e)) from None


def max_velocity(config=None) -> tuple:
    """safety.max_velocity: |v_x|, |v_y| [m/s], |omega_z| [rad/s]."""
    return tuple(float(v) for v in load(config).safety.max_velocity)


def effort_limits(config=None) -> tuple:
    """Joint effort limits (hip, thigh, calf) [N m] from the config's URDF."""
    model = _core.load_model_from_config(load(config))
    return tuple(lim.effort for lim in model.legs[0].limits)
