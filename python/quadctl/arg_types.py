"""argparse types the tools share: finite numbers, positive numbers, instance ids, file names.

Used by `send` (commander.py), `teleop`, `monitor`, the path designer and (file_name) every tool that
takes a file name.
"""
import argparse
import math
import pathlib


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


def file_name(text: str):
    """A file or folder name (pathlib.Path); an empty one is refused: pathlib.Path('') is '.', the
    current folder, which an empty --out or LOG must not silently mean."""
    if text == "":
        raise argparse.ArgumentTypeError("an empty file name")
    return pathlib.Path(text)
