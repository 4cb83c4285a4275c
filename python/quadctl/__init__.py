"""quadctl: quadruped locomotion control after Pedro et al., Sensors 2024.

The compiled core (`quadctl._core`) is the same C++ code the 1 kHz controller runs;
`quadctl.Robot` drives a running controller over LCM (docs/python-api.md).
"""
from . import _core  # noqa: F401


def __getattr__(name):
    # quadctl.Robot and its exceptions, imported on first use (they need the LCM types)
    import importlib
    client = importlib.import_module("quadctl.client")
    if name in client.__all__:
        return getattr(client, name)
    raise AttributeError(f"module 'quadctl' has no attribute {name!r}")


__all__ = ["_core", "Robot", "RobotError", "CommandIgnored", "CommandRefused", "CommandTimeout"]
