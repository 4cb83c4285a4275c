"""quadctl: quadruped locomotion control after Pedro et al., Sensors 2024.

The compiled core (`quadctl._core`) is the same C++ code the 1 kHz controller runs.
"""
from . import _core  # noqa: F401

__all__ = ["_core"]
