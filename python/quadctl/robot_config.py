"""The run configuration and robot limits for the Python tools, read through the same strict C++
loader the executable uses (models/go1/quadctl.yaml and its model files): one source of truth.

The file is read here with the tools' size limit (input_files.MAX_TEXT_BYTES, 1 MB: a huge or
endless file, /dev/zero, is refused naming the file and the limit), then given to the C++ loader as
text (_core.load_config_from_string, with its folder for the model files: what _core.load_config
does with a name)."""
from __future__ import annotations

import functools
import os
import pathlib

from . import _core, input_files

REPO = pathlib.Path(__file__).resolve().parents[2]
DEFAULT_CONFIG = REPO / "models" / "go1" / "quadctl.yaml"


def read(config=None, overrides=()):
    """A new validated QuadctlConfig of the file `config` (None: the default configuration; an
    empty name is refused) with `overrides` (['section.key=VALUE', ...] as by quadctl --set);
    raises ValueError with the loader's message (key or file), or input_files.InputError."""
    path = str(DEFAULT_CONFIG if config is None else config)
    text = input_files.read_text(path, "config")
    folder = os.path.dirname(path) or "."
    try:
        return _core.load_config_from_string(text, folder, path, list(overrides))
    except RuntimeError as e:
        raise ValueError(input_files.one_line(e)) from None


@functools.lru_cache(maxsize=8)
def _load(path: str):
    return read(path)


def load(config=None):
    """read(config), cached by name: for the tools that only read it (limits, the model)."""
    return _load(str(DEFAULT_CONFIG if config is None else config))


def max_velocity(config=None) -> tuple:
    """safety.max_velocity: |v_x|, |v_y| [m/s], |omega_z| [rad/s]."""
    return tuple(float(v) for v in load(config).safety.max_velocity)


def effort_limits(config=None) -> tuple:
    """Joint effort limits (hip, thigh, calf) [N m] from the config's URDF."""
    model = _core.load_model_from_config(load(config))
    return tuple(lim.effort for lim in model.legs[0].limits)
