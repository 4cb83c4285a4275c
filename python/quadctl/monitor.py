"""python -m quadctl monitor: a live text dashboard of the controller's telemetry over LCM.

    python -m quadctl monitor                 # redraws at ~10 Hz until Ctrl-C
    python -m quadctl monitor --duration 10   # for 10 s
    python -m quadctl monitor --once          # one snapshot after the first telemetry, exit 0
                                              # (exit 1 with "no telemetry" after --timeout)
    python -m quadctl monitor | head -40      # not a terminal: frames separated by blank lines

Shows mode, gait, body speed against the command, path error, per-leg phase / support / contact /
foot tracking error, joint torques against the effort limits of the run configuration's URDF
(--config), the pose estimate when the controller walks on the estimator (body_estimate_t: status,
uncertainty, contact probabilities, error against the ground truth), tick timing (timing_t), on
a robot the link health (link_health_t: commands sent, states received, CRC errors, stale ticks,
robot tick gaps, latency, safety-layer trips) and the last status messages. When nothing arrives
it says "no telemetry for N s". Bad options exit 2 with a one-line message; so does a closed
output.

Two controllers on one URL (docs/design.md, "Instances"): the dashboard shows one controller's
telemetry, --instance ID's or else the first heard, names it in its first line and, while more
than one is heard, says so on the second with every id and its message count.
"""
import argparse
import collections
import math
import os
import sys
import textwrap
import time

from quadctl import arg_types, lcm_names, robot_config
from quadctl import lcm_channels as ch
from quadctl.connection import Connection
from quadctl.msgs.quadctl_lcm import controller_state_t, status_t

MODE_NAMES = lcm_names.shown(lcm_names.MODES)  # {1: "STAND-UP", ...}
GAIT_NAMES = {v: n.replace("_", " ") for v, n in lcm_names.GAITS.items()}  # {0: "static walk", ...}
SOURCE_NAMES = lcm_names.VELOCITY_SOURCES
SEVERITY = {**lcm_names.shown(lcm_names.SEVERITIES), status_t.WARNING: "WARN"}  # 5 columns
ESTIMATE_STATUS = lcm_names.ESTIMATE_STATUSES
LEGS = ("FR", "FL", "RR", "RL")
WIDTH = 80  # every line fits an 80-column terminal


class Dashboard:
    """Collects telemetry; controller_state_t is decoded only when drawn (it arrives at 1 kHz).

    torque_limits: hip, thigh, calf effort limits [N m] (default: the default configuration's URDF)."""

    def __init__(self, conn, torque_limits=None):
        self.conn = conn  # a Connection; its instance: the one shown (None: the first heard)
        self.torque_limits = tuple(torque_limits or robot_config.effort_limits())
        self.picked = conn.instance is not None  # --instance given
        conn.first_heard = True
        self.state = None
        self.timing = collections.deque()  # (monotonic, compute_time, period_error, overruns)
        self.status = collections.deque(maxlen=6)
        self.started = time.monotonic()
        conn.keep_latest(ch.CONTROLLER_STATE)
        conn.keep_latest(ch.ESTIMATE)   # pose_source = estimator only
        conn.keep_latest(ch.LINK)       # robot backends only
        conn.on_decoded(ch.TIMING, self._on_timing)
        conn.on_decoded(ch.STATUS, self._on_status)

    @property
    def shown(self):
        return self.conn.instance

    @property
    def state_count(self):
        return self.conn.counts.get(ch.CONTROLLER_STATE, 0)

    @property
    def bad_messages(self):
        return self.conn.bad_messages

    def _on_timing(self, t):
        now = time.monotonic()
        self.timing.append((now, t.compute_time, t.period_error, t.overruns))
        while self.timing and now - self.timing[0][0] > 1.0:
            self.timing.popleft()

    def _on_status(self, s):
        self.status.append((s.utime, SEVERITY.get(s.severity, str(s.severity)), s.code, s.text))

    def decode(self):
        self.estimate = self.conn.latest(ch.ESTIMATE)
        self.link = self.conn.latest(ch.LINK)
        self.link_time = self.conn.received.get(ch.LINK)
        self.state_time = self.conn.received.get(ch.CONTROLLER_STATE)
        m = self.conn.latest(ch.CONTROLLER_STATE)
        if m is not None and m is not self.state:
            m.support, m.contact = list(m.support), list(m.contact)  # lcm-gen: map objects
            self.state = m

    def render(self, url=""):
        """The dashboard as a list of lines."""
        self.decode()
        now = time.monotonic()
        out = [f"quadctl monitor  {url}"]
        heard = self.conn.heard()
        if len(heard) > 1:
            out.append(f"!! {len(heard)} controllers on this URL"
                       + (" (showing --instance's)" if self.picked else "; --instance ID to pick one"))
            out += textwrap.wrap("   instances: " + ", ".join(
                f"{'?' if i is None else i} ({n} msgs{', shown' if i == self.shown else ''})"
                for i, n in heard.items()), WIDTH, subsequent_indent=" " * 3)
        m = self.state
        if m is None:
            out.append(f"no telemetry for {now - self.started:.1f} s "
                       "(is quadctl sim running, with LCM on the URL above?)")
            return out + self._status_lines()
        age = now - self.state_time
        stale = age > 0.5
        out[0] += f"   t = {m.utime * 1e-6:.3f} s   tick {m.tick}"
        out.insert(1, f"instance {m.instance}" + ("   (--instance)" if self.picked else ""))
        if stale:
            out.append(f"!! no telemetry for {age:.1f} s (showing the last)")
        out.append(f"mode {MODE_NAMES.get(m.mode, m.mode):<9} gait {GAIT_NAMES.get(m.gait, m.gait):<12}"
                   f" velocity source {SOURCE_NAMES.get(m.velocity_source, m.velocity_source)}")
        c, s = math.cos(m.yaw), math.sin(m.yaw)
        vw = m.base_velocity
        bvx, bvy = c * vw[0] + s * vw[1], -s * vw[0] + c * vw[1]
        out.append(f"body  x {m.x:+7.3f} m  y {m.y:+7.3f} m  yaw {math.degrees(m.yaw):+7.1f} deg"
                   f"   roll {math.degrees(m.roll):+5.1f}  pitch {math.degrees(m.pitch):+5.1f} deg")
        out.append(f"speed measured v_x {bvx:+.3f}  v_y {bvy:+.3f} m/s   |v| {math.hypot(bvx, bvy):.3f} m/s")
        out.append(f"      command  v_x {m.twist_cmd[0]:+.3f}  v_y {m.twist_cmd[1]:+.3f} m/s"
                   f"   w_z {m.twist_cmd[2]:+.3f} rad/s")
        if tuple(m.twist_planned) != tuple(m.twist_cmd):  # scaled into the step envelope
            out.append(f"      planned  v_x {m.twist_planned[0]:+.3f}  v_y {m.twist_planned[1]:+.3f} m/s"
                       f"   w_z {m.twist_planned[2]:+.3f} rad/s  (envelope, loop)")
        if m.velocity_source == controller_state_t.SOURCE_PATH:
            err = math.hypot(m.ref_position[0] - m.x, m.ref_position[1] - m.y)
            out.append(f"path  error {err * 100:6.1f} cm   ref ({m.ref_position[0]:+.3f}, "
                       f"{m.ref_position[1]:+.3f}) m   step frequency {m.step_frequency:.2f} Hz")
        else:
            out.append(f"path  - (velocity commands)   step frequency {m.step_frequency:.2f} Hz")
        out += self._estimate_lines()
        out.append("leg  phase  sup cont  step d   foot error [mm] x / y / z   |e|")
        for i, name in enumerate(LEGS):
            e = m.foot_error[i]
            out.append(f"{name}   {m.phase[i]:5.2f}   {'S' if m.support[i] else '-'}   "
                       f"{'C' if m.contact[i] else '-'}   {m.step_length[i] * 100:5.1f} cm  "
                       f"{e[0] * 1e3:+7.1f} {e[1] * 1e3:+7.1f} {e[2] * 1e3:+7.1f}  "
                       f"{math.sqrt(sum(v * v for v in e)) * 1e3:6.1f}")
        out.append("torque |tau_cmd| / limit [N m] (! = 90 % or more)")
        worst = 0.0
        for i, name in enumerate(LEGS):
            cells = []
            for j in range(3):
                tau = abs(m.tau_cmd[3 * i + j])
                lim = self.torque_limits[j]
                frac = tau / lim
                worst = max(worst, frac)
                cells.append(f"{('hip', 'thigh', 'calf')[j]:>5} {tau:5.1f}/{lim:<5g}"
                             f"{'!' if frac >= 0.9 else ' '}")
            out.append(f"  {name}  " + "  ".join(cells))
        out.append(f"       peak {worst * 100:.0f} % of the limit")
        if self.timing:
            comp = [t[1] for t in self.timing]
            per = [t[2] for t in self.timing]
            span = self.timing[-1][0] - self.timing[0][0]
            rate = f"{(len(self.timing) - 1) / span:.0f}" if span > 0.05 else "-"
            out.append(f"timing compute mean {sum(comp) / len(comp) * 1e6:5.0f} us   max "
                       f"{max(comp) * 1e6:5.0f} us   period error max {max(per) * 1e3:+6.2f} ms")
            out.append(f"       overruns {self.timing[-1][3]}   timing_t received at {rate} Hz "
                       f"(last {len(self.timing)}, {span:.1f} s)")
        else:
            out.append(f"timing (no timing_t; controller step {m.compute_time * 1e6:.0f} us,"
                       f" overruns {m.overruns})")
        return out + self._link_lines(now) + self._status_lines()

    def _estimate_lines(self):
        """The pose estimate (nothing unless the controller walks on the estimator)."""
        e = self.estimate
        if e is None:
            return []
        status = ESTIMATE_STATUS.get(e.status, str(e.status)).upper().replace("_", " ")
        out = [f"est   {status if e.valid else '!! ' + status:<14} std pos {max(e.position_std) * 100:5.1f} cm"
               f"  vel {max(e.velocity_std) * 100:5.1f} cm/s  contact "
               + " ".join(f"{p:.2f}" for p in e.contact_probability)]
        if e.has_ground_truth:
            pe, ve = e.position_error, e.velocity_error
            out.append(f"      vs ground truth: position {math.hypot(pe[0], pe[1]) * 100:6.1f} cm  velocity "
                       f"{math.hypot(ve[0], ve[1]) * 100:5.1f} cm/s  yaw {math.degrees(e.yaw_error):+6.2f} deg")
        return out

    def _link_lines(self, now):
        """The robot link's health (nothing in simulation: no link_health_t arrives)."""
        k = self.link
        if k is None:
            return []
        age = now - self.link_time
        out = [f"link  {k.backend}: sent {k.sent} ({k.send_errors} errors)  received {k.valid} valid of "
               f"{k.datagrams}" + (f"   !! no report for {age:.1f} s" if age > 1.0 else "")]
        bad = k.crc_errors + k.short_packets + k.bad_packets
        out.append(f"      CRC errors {k.crc_errors}  short {k.short_packets}  bad {k.bad_packets}  old "
                   f"{k.old_states}  stale ticks {k.stale_ticks}  tick gaps {k.tick_gaps} (max {k.max_tick_gap} ms)")
        out.append(f"      latency mean {k.latency_mean * 1e6:.0f} us max {k.latency_max * 1e6:.0f} us  last state "
                   f"{k.last_state_age * 1e3:.1f} ms ago  link lost {k.link_lost}x"
                   + ("  !!" if bad or k.link_lost else ""))
        out.append(f"      safety: PowerProtect {k.power_trips}  PositionProtect {k.position_trips}  damping forced "
                   f"{k.damping_forced}  clamped {k.clamped}")
        return out

    def _status_lines(self):
        bad = [f"!! {self.bad_messages} telemetry messages did not decode (skipped)"] if self.bad_messages else []
        if not self.status:
            return bad + ["status -"]
        out = bad
        for u, sev, code, text in self.status:  # wrapped to 80 columns
            out += textwrap.wrap(f"status {u * 1e-6:8.3f} s  {sev:<5} {code}: {text}", WIDTH,
                                 subsequent_indent=" " * 7) or ["status"]
        return out


def run(argv) -> int:
    p = argparse.ArgumentParser(
        prog="python -m quadctl monitor",
        description="Live text dashboard of the controller's telemetry (controller_state_t, "
                    "timing_t, status_t) at ~10 Hz.")
    p.add_argument("--lcm-url", default=ch.default_url(), help="LCM provider (default %(default)s)")
    p.add_argument("--config", default=None,
                   help="run configuration whose URDF gives the torque limits shown "
                        "(default models/go1/quadctl.yaml)")
    p.add_argument("--once", action="store_true",
                   help="print one snapshot after the first telemetry and exit 0 (1: none arrived)")
    p.add_argument("--timeout", type=float, default=5.0, metavar="S",
                   help="with --once: how long to wait for telemetry (default %(default)s s)")
    p.add_argument("--duration", type=float, default=0.0, metavar="S",
                   help="stop after S seconds (default 0: until Ctrl-C)")
    p.add_argument("--rate", type=float, default=10.0, metavar="HZ", help="redraw rate (default %(default)s)")
    p.add_argument("--instance", type=arg_types.instance_id, default=None, metavar="ID",
                   help="show the controller with this instance id (quadctl prints it at start-up; "
                        "default: the first heard)")
    try:
        args = p.parse_args(argv)
    except SystemExit as e:
        return e.code if isinstance(e.code, int) else 2
    for name in ("timeout", "duration", "rate"):
        v = getattr(args, name)
        if not math.isfinite(v) or v < 0 or (name == "rate" and not 0.1 <= v <= 100):
            print(f"{p.prog}: error: --{name} {v} is out of range", file=sys.stderr)
            return 2
    try:
        limits = robot_config.effort_limits(args.config)
    except ValueError as e:
        print(f"{p.prog}: error: --config: {e}", file=sys.stderr)
        return 2
    try:
        conn = Connection(args.lcm_url, args.instance)
    except RuntimeError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    dash = Dashboard(conn, limits)
    try:
        return _show(args, conn, dash)
    except BrokenPipeError:
        # the reader went away (monitor | head): stop quietly on stdout, say so on stderr
        try:
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        except OSError:
            pass
        print(f"{p.prog}: error: output closed (broken pipe), stopped", file=sys.stderr)
        return 2


def _show(args, conn, dash):
    if args.once:
        end = time.monotonic() + args.timeout
        while dash.state_count == 0 and time.monotonic() < end:
            conn.spin(min(0.05, max(0.0, end - time.monotonic())))
        if dash.state_count == 0:
            print(f"no telemetry on {ch.CONTROLLER_STATE} for {args.timeout:g} s (url {args.lcm_url})")
            return 1
        conn.spin(0.3)  # timing and status too
        print("\n".join(dash.render(args.lcm_url)))
        sys.stdout.flush()
        return 0

    tty = sys.stdout.isatty()
    start = time.monotonic()
    period = 1.0 / args.rate
    try:
        if tty:
            sys.stdout.write("\x1b[?25l\x1b[2J")  # hide the cursor, clear
        while not args.duration or time.monotonic() - start < args.duration:
            conn.spin(period)
            lines = dash.render(args.lcm_url)
            if tty:
                sys.stdout.write("\x1b[H" + "".join(line + "\x1b[K\n" for line in lines) + "\x1b[J")
            else:
                sys.stdout.write("\n".join(lines) + "\n\n")
            sys.stdout.flush()
    except KeyboardInterrupt:
        pass
    finally:
        if tty:
            sys.stdout.write("\x1b[?25h")
            sys.stdout.flush()
    return 0


if __name__ == "__main__":
    from quadctl.tool_signals import stop_on_ctrl_c
    stop_on_ctrl_c()  # python -m quadctl.monitor: as python -m quadctl monitor does
    sys.exit(run(sys.argv[1:]))
