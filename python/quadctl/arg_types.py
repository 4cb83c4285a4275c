"""argparse types the operator tools share: finite numbers, positive numbers, instance ids.

Used by `send` (commander.py), `teleop`, `monitor` and the path designer.
"""
import argparse
import math


def finite(text: str) -> float:
    """A finite number ('nan' and 'inf' refused)."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a number") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"'{text}' is not a finite number")
    return v


def positive(text: str) -> float:
    """A finite number > 0."""
    v = finite(text)
    if v <= 0:
        raise argparse.ArgumentTypeError(f"{text} must be > 0")
    return v


def instance_id(text: str) -> int:
    """--instance: a whole number >= 0 (0 = any controller)."""
    try:
        v = int(text, 10)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a whole number (an instance id, 0 = any)") from None
    if v < 0 or v >= 2 ** 63:
        raise argparse.ArgumentTypeError(f"{text} is not an instance id (0 to 2^63-1)")
    return v
