"""How the tests start the operator tools (ENV, quadctl()) and drive them on a pseudo-terminal:
a pty that is the tool's controlling terminal, its output read as the screen curses draws
(test_tools_lcm.py, test_go1_low.py, test_go1_high.py).
"""
import errno
import fcntl
import os
import pty
import re
import select
import signal
import struct
import sys
import termios
import time

from conftest import tool_env

ENV = tool_env(TERM="xterm")
PY = sys.executable


def quadctl(*args):
    return [PY, "-m", "quadctl", *args]



def _spawn_in_pty(ns, argv, ignore_sigint=False):
    """(pid, master fd) of argv inside the namespace on a new pseudo-terminal (80x24) that is its
    controlling terminal (closing the master sends it SIGHUP); `ignore_sigint`: started with SIGINT
    ignored, as a shell starts a background job."""
    pid, fd = pty.fork()
    if pid == 0:  # child: the pty is its controlling terminal
        try:
            if ignore_sigint:
                signal.signal(signal.SIGINT, signal.SIG_IGN)
            fcntl.ioctl(0, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 80, 0, 0))
            cmd = ns.wrap(argv)
            os.execvpe(cmd[0], cmd, ENV)
        finally:
            os._exit(127)
    return pid, fd


def _read_for(fd, seconds):
    out = b""
    end = time.time() + seconds
    while time.time() < end:
        r, _, _ = select.select([fd], [], [], 0.05)
        if r:
            try:
                chunk = os.read(fd, 65536)
            except OSError as e:
                if e.errno == errno.EIO:
                    break
                raise
            if not chunk:
                break
            out += chunk
    return out.decode(errors="replace")


class Terminal:
    """The master side of a pseudo-terminal and everything read from it. until() waits on what
    the screen shows, not for a fixed time, which keeps the tests right on a loaded machine."""

    def __init__(self, fd):
        self.fd, self.raw = fd, ""

    def read_for(self, seconds):
        self.raw += _read_for(self.fd, seconds)

    def screen(self):
        screen = Screen()  # the whole output again: curses only redraws what changed
        screen.feed(self.raw)
        return screen

    def until(self, pred, timeout, what):
        """The screen once pred(its text) holds; an AssertionError showing it after timeout s."""
        end = time.time() + timeout
        while True:
            self.read_for(0.1)
            screen = self.screen()
            text = "\n".join(screen.lines())
            if pred(text):
                return screen
            if time.time() > end:
                raise AssertionError(f"not shown within {timeout} s: {what}\n{text}")

    def until_teleop_up(self):
        return self.until(lambda text: text.startswith("quadctl teleop"), 30, "teleop's first screen")

    def until_robot_seen(self):
        """Teleop shows the controller's telemetry: the controller is up and listening (a key typed
        before it would be sent to nobody)."""
        return self.until(lambda text: "robot     mode" in text, 60, "the robot's telemetry in teleop")

    def drive(self, keys, vx):
        """Types keys at teleop, waits until it shows v_x commanded, then lets it send a few times."""
        os.write(self.fd, keys)
        self.until(lambda text: f"command   v_x {vx:+.2f}" in text, 30, f"v_x {vx:.2f} commanded")
        self.read_for(0.3)


def _wait(pid, timeout):
    end = time.time() + timeout
    while time.time() < end:
        done, status = os.waitpid(pid, os.WNOHANG)
        if done:
            return os.waitstatus_to_exitcode(status)
        time.sleep(0.05)
    os.kill(pid, signal.SIGKILL)
    os.waitpid(pid, 0)
    raise AssertionError(f"pid {pid} did not exit within {timeout} s")


class Screen:
    """What a terminal shows after the given output: enough of VT100/xterm for curses (cursor
    addressing and moves, erase in line / display, erase / repeat / insert / delete characters);
    attributes, modes and character sets are ignored."""

    CSI = re.compile(r"\x1b\[([?>=]?)([\d;]*)([ -/]*)([@-~])")

    def __init__(self, rows=24, cols=80):
        self.rows, self.cols = rows, cols
        self.grid = [[" "] * cols for _ in range(rows)]
        self.y = self.x = 0
        self.last = " "

    def _put(self, ch):
        if self.x >= self.cols:
            self.x, self.y = 0, min(self.y + 1, self.rows - 1)
        self.grid[self.y][self.x] = ch
        self.last = ch
        self.x += 1

    def feed(self, text):
        i = 0
        while i < len(text):
            c = text[i]
            if c == "\x1b":
                m = self.CSI.match(text, i)
                if m:
                    self._csi(m.group(1), [int(v) if v else None for v in m.group(2).split(";")], m.group(4))
                    i = m.end()
                    continue
                nxt = text[i + 1:i + 2]
                i += 3 if nxt in ("(", ")", "*", "+", "#") else 2  # charset designations and the like
                if nxt == "M":
                    self.y = max(0, self.y - 1)
                continue
            if c == "\r":
                self.x = 0
            elif c == "\n":
                self.y = min(self.y + 1, self.rows - 1)
            elif c == "\b":
                self.x = max(0, self.x - 1)
            elif c == "\t":
                self.x = min(self.cols - 1, (self.x // 8 + 1) * 8)
            elif c >= " ":
                self._put(c)
            i += 1

    def _csi(self, private, args, final):
        n = args[0] if args and args[0] is not None else None
        one = n or 1
        row = self.grid[self.y]
        if private:
            return  # modes (?1049h, ?25l, ...)
        if final in "Hf":
            self.y = min(self.rows - 1, (n or 1) - 1)
            self.x = min(self.cols - 1, ((args[1] if len(args) > 1 and args[1] else 1) - 1))
        elif final == "A":
            self.y = max(0, self.y - one)
        elif final == "B":
            self.y = min(self.rows - 1, self.y + one)
        elif final == "C":
            self.x = min(self.cols - 1, self.x + one)
        elif final == "D":
            self.x = max(0, self.x - one)
        elif final == "G":
            self.x = min(self.cols - 1, one - 1)
        elif final == "d":
            self.y = min(self.rows - 1, one - 1)
        elif final == "K":
            lo, hi = {0: (self.x, self.cols), 1: (0, self.x + 1), 2: (0, self.cols)}[n or 0]
            row[lo:hi] = [" "] * (hi - lo)
        elif final == "J":
            if (n or 0) == 0:
                row[self.x:] = [" "] * (self.cols - self.x)
                rows = range(self.y + 1, self.rows)
            else:
                rows = range(self.rows) if n == 2 else range(self.y)
            for r in rows:
                self.grid[r] = [" "] * self.cols
        elif final == "X":
            end = min(self.cols, self.x + one)
            row[self.x:end] = [" "] * (end - self.x)
        elif final == "b":
            for _ in range(one):
                self._put(self.last)
        elif final == "@":
            row[self.x:self.x] = [" "] * one
            del row[self.cols:]
        elif final == "P":
            del row[self.x:self.x + one]
            row += [" "] * (self.cols - len(row))

    def lines(self):
        return ["".join(r).rstrip() for r in self.grid]

