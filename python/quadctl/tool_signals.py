"""How a tool starts: Ctrl-C (SIGINT) stops it, whatever SIGINT disposition it inherited.

A shell without job control starts a background job's commands with SIGINT ignored (so that a
Ctrl-C at the terminal reaches only the foreground), and so may a test runner or a service manager;
Python then leaves it ignored, and a tool that stops on KeyboardInterrupt (monitor, teleop, send
velocity, sweep) would never stop on `kill -INT`. Every way a tool starts calls stop_on_ctrl_c()
first: `python -m quadctl TOOL` (quadctl/__main__.py) and `python -m quadctl.MODULE` for the tools
that run until stopped. Tested in tests/python/test_tools_sigint.py.
"""
import signal

__all__ = ["stop_on_ctrl_c"]


def stop_on_ctrl_c():
    """SIGINT raises KeyboardInterrupt in the main thread (Python's own default), even if it was
    ignored when the process started."""
    signal.signal(signal.SIGINT, signal.default_int_handler)
