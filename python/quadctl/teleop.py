"""python -m quadctl teleop: drive the robot from the keyboard over LCM (curses).

Keys (shown on screen):
    w / s, Up / Down      forward speed v_x + / -
    a / d                 left speed v_y + / -
    z / c, Left / Right   yaw rate w_z + (left) / - (right); e is also "turn right"
    space                 stop: zero velocity (the gait keeps stepping in place)
    t / k                 trot / static walk
    g / l                 stand / lie down
    x                     e-stop (damping, latched; the velocity is zeroed)
    r                     resume after an e-stop or fault
    q, ESC, Ctrl-C        quit (zero velocity is sent first)

The current velocity is sent at 20 Hz so the controller's 0.5 s watchdog stays fed; on quit, on
SIGTERM and when the terminal goes away (SIGHUP, or its input hangs up or ends) the zero velocity
is sent ZERO_REPEATS times. The screen
shows the controller's mode, its commanded twist and the measured body speed (controller_state_t).
The controller runs with --set controller.velocity_source=command.

Two controllers on one URL (docs/design.md, "Instances"): --instance ID addresses one (its
commands name it as their target, the screen shows its telemetry only); without it the commands go
to any controller and the screen warns when it hears more than one, listing their ids.
"""
import argparse
import curses
import dataclasses
import fcntl
import math
import os
import select
import signal
import struct
import sys
import termios
import time

from quadctl import arg_types, commands, lcm_names, robot_config
from quadctl import lcm_channels as ch
from quadctl.connection import Connection
from quadctl.msgs.quadctl_lcm import controller_state_t

STEP = (0.05, 0.05, 0.1)  # v_x [m/s], v_y [m/s], w_z [rad/s] per key press
SEND_RATE = 20.0
ZERO_REPEATS = 3  # zero-velocity messages on the way out (UDP may lose one)
MODE_NAMES = {**lcm_names.shown(lcm_names.MODES), controller_state_t.MODE_DAMPING: "DAMPING (e-stop/fault)"}

KEY_ESC = 27
KEY_CTRL_C = 3


@dataclasses.dataclass(frozen=True)
class TeleopState:
    vx: float = 0.0
    vy: float = 0.0
    wz: float = 0.0
    limits: tuple = dataclasses.field(default_factory=robot_config.max_velocity)
    step: tuple = STEP
    mode_request: str = None  # a commands.MODES name to send once, then cleared
    quit: bool = False
    message: str = ""


def _clamp(v, lim):
    return max(-lim, min(lim, round(v, 6)))


def handle_key(state, key):
    """The state after `key` (a curses key code or a one-character string). Pure."""
    if isinstance(key, str):
        key = ord(key) if len(key) == 1 else -1
    s = dataclasses.replace(state, mode_request=None, message="")
    lx, ly, lw = state.limits
    dx, dy, dw = state.step

    def vel(vx=s.vx, vy=s.vy, wz=s.wz):
        new = dataclasses.replace(s, vx=_clamp(vx, lx), vy=_clamp(vy, ly), wz=_clamp(wz, lw))
        at_limit = (abs(vx) > lx + 1e-9 or abs(vy) > ly + 1e-9 or abs(wz) > lw + 1e-9)
        return dataclasses.replace(new, message="at the limit" if at_limit else "")

    if key in (ord("w"), curses.KEY_UP):
        return vel(vx=s.vx + dx)
    if key in (ord("s"), curses.KEY_DOWN):
        return vel(vx=s.vx - dx)
    if key == ord("a"):
        return vel(vy=s.vy + dy)
    if key == ord("d"):
        return vel(vy=s.vy - dy)
    if key in (ord("z"), curses.KEY_LEFT):
        return vel(wz=s.wz + dw)
    if key in (ord("c"), ord("e"), curses.KEY_RIGHT):
        return vel(wz=s.wz - dw)
    if key == ord(" "):
        return dataclasses.replace(s, vx=0.0, vy=0.0, wz=0.0, message="stop")
    modes = {ord("t"): "trot", ord("k"): "walk", ord("g"): "stand", ord("l"): "lie-down",
             ord("r"): "resume"}
    if key in modes:
        return dataclasses.replace(s, mode_request=modes[key])
    if key == ord("x"):
        return dataclasses.replace(s, vx=0.0, vy=0.0, wz=0.0, mode_request="estop", message="E-STOP")
    if key in (ord("q"), KEY_ESC, KEY_CTRL_C):
        return dataclasses.replace(s, vx=0.0, vy=0.0, wz=0.0, quit=True)
    return s


class Telemetry:
    """The latest controller_state_t (decoded lazily: it arrives at 1 kHz) and status texts."""

    def __init__(self, conn):
        self.conn = conn          # a Connection: its instance, the one shown (None: any)
        self.state = None
        self.status = []
        self._yaw_hist = []   # (utime, yaw) for a measured yaw rate
        conn.keep_latest(ch.CONTROLLER_STATE)
        conn.on_decoded(ch.STATUS, self._on_status)

    @property
    def instance(self):
        return self.conn.instance

    @property
    def received(self):  # time.monotonic() of the last controller_state_t
        return self.conn.received.get(ch.CONTROLLER_STATE)

    @property
    def bad_messages(self):  # telemetry that did not decode
        return self.conn.bad_messages

    def others(self, within=1.0):
        """The instance ids heard within the last `within` s, when more than one."""
        ids = list(self.conn.heard(within))
        return ids if len(ids) > 1 else []

    def _on_status(self, s):
        self.status.append(f"{s.code}: {s.text}")
        del self.status[:-3]

    def update(self):
        m = self.conn.latest(ch.CONTROLLER_STATE)
        if m is None or m is self.state:
            return
        self.state = m
        self._yaw_hist.append((self.state.utime, self.state.yaw))
        while len(self._yaw_hist) > 2 and self._yaw_hist[-1][0] - self._yaw_hist[0][0] > 500_000:
            self._yaw_hist.pop(0)

    def measured(self):
        """Body-frame (v_x, v_y, w_z) measured (ground truth), or None."""
        m = self.state
        if m is None:
            return None
        c, s = math.cos(m.yaw), math.sin(m.yaw)
        vw = m.base_velocity
        wz = 0.0
        if len(self._yaw_hist) >= 2:
            (t0, y0), (t1, y1) = self._yaw_hist[0], self._yaw_hist[-1]
            if t1 > t0:
                dy = math.atan2(math.sin(y1 - y0), math.cos(y1 - y0))
                wz = dy / ((t1 - t0) * 1e-6)
        return (c * vw[0] + s * vw[1], -s * vw[0] + c * vw[1], wz)


HELP = ["w/s Up/Down: v_x   a/d: v_y   z/c Left/Right (e): w_z   space: stop",
        "t: trot  k: walk  g: stand  l: lie down  x: E-STOP  r: resume  q/ESC: quit"]


def draw(scr, state, tel, url, sent):
    scr.erase()
    rows, cols = scr.getmaxyx()
    lines = [f"quadctl teleop  {url}" + (f"  instance {tel.instance}" if tel.instance is not None else ""), ""]
    ids = tel.others()
    if ids:
        names = ", ".join("?" if i is None else str(i) for i in ids)
        lines[1] = (f"!! {len(ids)} controllers on this URL (instances {names}): "
                    + ("showing and driving only the one of --instance" if tel.instance is not None
                       else "commands drive ALL; quit and use --instance ID"))
    lines.append(f"command   v_x {state.vx:+.2f} m/s   v_y {state.vy:+.2f} m/s   "
                 f"w_z {state.wz:+.2f} rad/s   sent {sent}")
    lines.append(f"limits    |v_x| {state.limits[0]:g} m/s   |v_y| {state.limits[1]:g} m/s   "
                 f"|w_z| {state.limits[2]:g} rad/s")
    age = None if tel.received is None else time.monotonic() - tel.received
    if tel.state is None or age > 1.0:
        lines.append("robot     no telemetry" + ("" if age is None else f" for {age:.1f} s"))
    else:
        m = tel.state
        meas = tel.measured()
        source = "command" if m.velocity_source == controller_state_t.SOURCE_COMMAND else "PATH (velocity ignored)"
        lines.append(f"robot     mode {MODE_NAMES.get(m.mode, m.mode)}   source {source}")
        lines.append(f"twist     v_x {m.twist_cmd[0]:+.2f}   v_y {m.twist_cmd[1]:+.2f}   "
                     f"w_z {m.twist_cmd[2]:+.2f}   (controller)")
        lines.append(f"measured  v_x {meas[0]:+.2f}   v_y {meas[1]:+.2f}   w_z {meas[2]:+.2f}")
    lines.append("")
    lines += [f"status    {t}" for t in tel.status] or ["status    -"]
    lines.append("")
    lines += HELP
    if state.message:
        lines.append(f">> {state.message}")
    for i, line in enumerate(lines[:rows - 1]):
        try:
            scr.addstr(i, 0, line[:cols - 1])
        except curses.error:
            pass
    scr.refresh()


class _HangUp(Exception):
    pass


class _TerminalLost(Exception):
    """stdin hung up (POLLHUP/POLLERR) or reached its end: the terminal is gone."""


def _ignore_stop_signals():
    """A second SIGHUP/SIGTERM/Ctrl-C (a hang-up may signal twice) must not cut stopping short."""
    for sig in (signal.SIGHUP, signal.SIGTERM, signal.SIGINT):
        signal.signal(sig, signal.SIG_IGN)


def _hang_up(signum, frame):
    _ignore_stop_signals()
    raise _HangUp()


def _check_terminal(poller, fd=0):
    """Raises _TerminalLost when stdin has hung up or is at its end (checked between keys:
    curses' getch says -1 both for "no key" and for a dead terminal). Reads nothing."""
    for _, ev in poller.poll(0):
        if ev & (select.POLLHUP | select.POLLERR | select.POLLNVAL):
            raise _TerminalLost("the terminal hung up")
        if ev & select.POLLIN:  # readable with nothing to read: end of input
            try:
                waiting = struct.unpack("i", fcntl.ioctl(fd, termios.FIONREAD, b"\0\0\0\0"))[0]
            except OSError as e:
                raise _TerminalLost(f"terminal error ({e.strerror})") from None
            if waiting == 0:
                raise _TerminalLost("end of input")


def _with_curses(fn):
    """curses.wrapper, except that restoring a terminal that is gone is no error (the reason the
    loop ended is kept)."""
    scr = curses.initscr()
    try:
        curses.noecho()
        curses.cbreak()
        return fn(scr)
    finally:
        for undo in (curses.echo, curses.nocbreak, curses.endwin):
            try:
                undo()
            except curses.error:
                pass


def loop(scr, conn, state, url):
    curses.curs_set(0) if hasattr(curses, "curs_set") else None
    scr.keypad(True)
    scr.timeout(10)
    tel = Telemetry(conn)
    poller = select.poll()
    poller.register(0, select.POLLIN)
    period = 1.0 / SEND_RATE
    next_send = time.monotonic()
    next_draw = 0.0
    sent = 0
    while not state.quit:
        key = scr.getch()
        while key != -1:
            state = handle_key(state, key)
            if state.mode_request:
                conn.publish(ch.CMD_MODE, commands.mode_message(state.mode_request))
                state = dataclasses.replace(state, message=f"sent mode {state.mode_request}",
                                            mode_request=None)
            if state.quit:
                return state
            key = scr.getch()
        _check_terminal(poller)
        now = time.monotonic()
        if now >= next_send:
            conn.publish(ch.CMD_VEL, commands.velocity_message(state.vx, state.vy, state.wz))
            sent += 1
            next_send += period
            if next_send < now:
                next_send = now + period
        conn.handle_pending()
        if now >= next_draw:
            tel.update()
            draw(scr, state, tel, url, sent)
            next_draw = now + 0.1
    return state


def run(argv) -> int:
    p = argparse.ArgumentParser(
        prog="python -m quadctl teleop",
        description="Drive the robot from the keyboard over LCM (the controller runs with "
                    "--set controller.velocity_source=command).",
        epilog="keys:\n  " + "\n  ".join(HELP) + "\nVelocity is sent at 20 Hz; zero on quit, "
               "SIGTERM or a lost terminal (SIGHUP, hang-up or end of input).",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--lcm-url", default=ch.default_url(), help="LCM provider (default %(default)s)")
    p.add_argument("--config", default=None,
                   help="run configuration whose safety.max_velocity bounds the speeds "
                        "(default models/go1/quadctl.yaml)")
    p.add_argument("--instance", type=arg_types.instance_id, default=None, metavar="ID",
                   help="drive and show only the controller with this instance id (quadctl prints it "
                        "at start-up; default: any)")
    try:
        args = p.parse_args(argv)
    except SystemExit as e:
        return e.code if isinstance(e.code, int) else 2
    try:
        limits = commands.load_max_velocity(args.config)
    except commands.UsageError as e:
        print(f"{p.prog}: error: {e}", file=sys.stderr)
        return 2
    if not sys.stdin.isatty():
        print(f"{p.prog}: error: needs a terminal (stdin is not a tty)", file=sys.stderr)
        return 2
    try:
        conn = Connection(args.lcm_url, args.instance)
    except RuntimeError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    state = TeleopState(limits=limits)
    how = "quit"
    signal.signal(signal.SIGHUP, _hang_up)
    signal.signal(signal.SIGTERM, _hang_up)
    try:
        _with_curses(lambda scr: loop(scr, conn, state, args.lcm_url))
    except KeyboardInterrupt:
        how = "Ctrl-C"
    except _HangUp:
        how = "hang-up/terminate"
    except _TerminalLost as e:
        how = f"terminal lost: {e}"
    except (curses.error, OSError) as e:
        how = f"terminal error ({e})"
    finally:
        # First thing on every way out: stop the robot (a few times: UDP may drop one).
        _ignore_stop_signals()
        stop_robot(conn)
    _last_words(f"teleop: {how}; sent zero velocity {ZERO_REPEATS} times")
    return 0


def _last_words(text):
    """Print the exit line if the terminal is still there. After a hang-up the write fails (EIO)
    and the text stays in the stream's buffer, where the interpreter's flush at exit would fail
    again and turn exit 0 into 120 (unless PYTHONUNBUFFERED is set): a terminal that is gone gets
    nothing more, so both streams are pointed at /dev/null."""
    try:
        sys.stdout.flush()
        print(text, file=sys.stderr, flush=True)
    except OSError:
        sys.stdout = sys.stderr = open(os.devnull, "w")


def stop_robot(conn, repeats=ZERO_REPEATS, gap=0.02):
    for i in range(repeats):
        if i:
            time.sleep(gap)
        conn.publish(ch.CMD_VEL, commands.velocity_message(0.0, 0.0, 0.0))


if __name__ == "__main__":
    from quadctl.tool_signals import stop_on_ctrl_c
    stop_on_ctrl_c()  # python -m quadctl.teleop: as python -m quadctl teleop does
    sys.exit(run(sys.argv[1:]))
