"""A plain progress bar on stderr, for the tools that run long (replay, sweep).

On a terminal it is redrawn in place at most twice a second; elsewhere (a log file, CI) it writes
one line each tenth of the way, so a captured output stays short.
"""
from __future__ import annotations

import sys
import time


class Progress:
    def __init__(self, total: int, what: str, enabled: bool = True, start: int = 0, stream=None):
        """`total` items, `start` of them done before (a resumed sweep: not counted in the rate)."""
        self.total, self.what, self.enabled, self.start_done = total, what, enabled, start
        self.stream = stream or sys.stderr
        self.tty = self.stream.isatty()
        self.t0 = time.monotonic()
        self.last_draw = -1.0
        self.last_tenth = -1
        self.done = start

    def update(self, done: int, note: str = ""):
        """`done` items of `total`; `note` is added to the line (e.g. "2 failed")."""
        self.done = done
        if not self.enabled:
            return
        now = time.monotonic()
        tenth = 10 * done // max(self.total, 1)
        if self.tty:
            if done < self.total and now - self.last_draw < 0.5:
                return
        elif tenth == self.last_tenth:
            return
        self.last_draw, self.last_tenth = now, tenth
        width = 30
        filled = int(width * done / max(self.total, 1))
        elapsed = now - self.t0
        new = done - self.start_done
        eta = elapsed / new * (self.total - done) if new > 0 else 0.0
        line = (f"{self.what} [{'#' * filled}{'.' * (width - filled)}] {done}/{self.total}"
                f"{', ' + note if note else ''}, {elapsed:.1f} s, {eta:.1f} s left")
        self.stream.write(("\r" + line + " ") if self.tty else line + "\n")
        self.stream.flush()

    def close(self):
        if self.enabled and self.tty:
            self.stream.write("\n")
            self.stream.flush()
