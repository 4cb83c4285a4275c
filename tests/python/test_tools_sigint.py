"""Ctrl-C stops the tools that run until stopped even when they were started with SIGINT ignored, as
a shell without job control starts a background job's commands (and as this test runner may itself
have been started): each is started that way in a private network namespace, seen running, sent
SIGINT, and must end with its Ctrl-C exit code and words (quadctl/tool_signals.py). Both ways of
starting a tool: `python -m quadctl TOOL` and `python -m quadctl.MODULE`.
"""
import os
import signal
import subprocess
import textwrap
import threading
import time

import pytest

from tool_terminal import ENV, PY, Terminal, _spawn_in_pty, _wait


def ignoring_sigint():  # preexec_fn: the child starts with SIGINT ignored
    signal.signal(signal.SIGINT, signal.SIG_IGN)


@pytest.fixture
def ns():
    from quadctl import netns
    ok, why = netns.available()
    assert ok, f"cannot make a private network namespace: {why}"
    with netns.Namespace() as n:
        yield n


class Output:
    """Everything a process writes on its pipes, read by threads as it comes (no line needed)."""

    def __init__(self, *pipes):
        self.text, self._lock = "", threading.Lock()
        self._threads = [threading.Thread(target=self._read, args=(p,), daemon=True) for p in pipes]
        for t in self._threads:
            t.start()

    def _read(self, pipe):
        while chunk := os.read(pipe.fileno(), 65536):
            with self._lock:
                self.text += chunk.decode(errors="replace")

    def until(self, words, timeout, proc=None):
        end = time.time() + timeout
        while words not in self.text:
            assert proc is None or proc.poll() is None, f"ended ({proc.returncode}) before {words!r}:\n{self.text}"
            assert time.time() < end, f"{words!r} not within {timeout} s:\n{self.text}"
            time.sleep(0.05)

    def join(self):
        for t in self._threads:
            t.join(timeout=10)


def start(ns, argv):
    """`python -m ARGV` with SIGINT ignored, in a process group of its own (what it starts, Ray's
    processes, can then be killed with it if it does not stop)."""
    p = ns.popen([PY, "-m", *argv], env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                 preexec_fn=ignoring_sigint, start_new_session=True)
    return p, Output(p.stdout, p.stderr)


def interrupt(p, out, timeout):
    """SIGINT, then its exit code (its process group killed and the test failed if it does not end)."""
    p.send_signal(signal.SIGINT)
    try:
        rc = p.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        p.wait()
        pytest.fail(f"{p.args[-3:]} did not stop within {timeout} s of SIGINT:\n{out.text}")
    out.join()
    return rc


def test_the_start_really_ignores_sigint(ns):
    """The precondition of the rows below: a child started so has SIGINT ignored (were it not, they
    would pass without the tools resetting it)."""
    r = ns.run([PY, "-c", "import signal; print(signal.getsignal(signal.SIGINT) == signal.SIG_IGN)"], env=ENV,
               capture_output=True, text=True, timeout=60, preexec_fn=ignoring_sigint)
    assert r.stdout.strip() == "True", r.stdout + r.stderr


ENTRIES = {"tool": lambda tool, module: ["quadctl", tool], "module": lambda tool, module: [f"quadctl.{module}"]}


@pytest.mark.parametrize("entry", ENTRIES)
def test_monitor_stops_on_sigint(ns, entry):
    p, out = start(ns, ENTRIES[entry]("monitor", "monitor"))
    out.until("quadctl monitor", 60, p)  # drawing frames (no controller: "no telemetry")
    assert interrupt(p, out, 30) == 0, out.text


# Prints the vx of every velocity command on the default URL, one a line.
VELOCITY_RECORDER = textwrap.dedent("""
    import lcm
    from quadctl import lcm_channels as ch
    from quadctl.msgs.quadctl_lcm import velocity_command_t
    lc = lcm.LCM(ch.default_url())
    lc.subscribe(ch.CMD_VEL, lambda c, d: print(velocity_command_t.decode(d).vx, flush=True))
    print("ready", flush=True)
    while True:
        lc.handle()
""")


@pytest.mark.parametrize("entry", ENTRIES)
def test_send_velocity_stops_on_sigint_and_sends_zero(ns, entry):
    """`send velocity --duration 600` streams until Ctrl-C, then sends zero and exits 130."""
    rec = ns.popen([PY, "-c", VELOCITY_RECORDER], env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    seen = Output(rec.stdout, rec.stderr)
    try:
        seen.until("ready", 60, rec)
        p, out = start(ns, [*ENTRIES[entry]("send", "commander"), "velocity", "0.1", "0", "0", "--duration", "600"])
        seen.until("0.1\n", 60, p)  # streaming
        assert interrupt(p, out, 30) == 130, out.text
        assert "(interrupted)" in out.text, out.text
        seen.until("0.0\n", 30)
        assert seen.text.rstrip().endswith("0.0"), seen.text[-200:]
    finally:
        rec.kill()
        rec.wait()


@pytest.mark.parametrize("entry", ENTRIES)
def test_sweep_stops_on_sigint_keeping_what_is_done(ns, tmp_path, entry):
    """A sweep of two 600 s runs on a local Ray (in the namespace: loopback only), interrupted while
    its runs go: exit 130 with the resume hint, Ray shut down with it."""
    spec = tmp_path / "spec.yaml"
    spec.write_text("name: sigint\nduration: 600\nparameters: {k: [0.3, 0.5]}\n"
                    "command: ['--set', 'body_controller.k_x={k}']\n")
    p, out = start(ns, [*ENTRIES[entry]("sweep", "sweep"), str(spec), "--out", str(tmp_path / "out"),
                        "--workers", "1"])
    out.until("[sweep] runs", 180, p)  # Ray is up and the runs started
    assert interrupt(p, out, 120) == 130, out.text
    assert "[sweep] interrupted: the runs done are kept" in out.text, out.text


@pytest.mark.parametrize("entry", ENTRIES)
def test_teleop_stops_on_sigint_and_sends_zero(ns, entry):
    """teleop on its terminal, started with SIGINT ignored: SIGINT (what Ctrl-C at a terminal that
    is not in raw mode sends) ends it as Ctrl-C does, zero velocity sent."""
    pid, fd = _spawn_in_pty(ns, [PY, "-m", *ENTRIES[entry]("teleop", "teleop")], ignore_sigint=True)
    term = Terminal(fd)
    try:
        term.until_teleop_up()
        os.kill(pid, signal.SIGINT)
        rc = _wait(pid, 30)
        term.read_for(1.0)
    finally:
        os.close(fd)
    assert rc == 0, term.raw[-500:]
    assert "teleop: Ctrl-C; sent zero velocity" in term.raw, term.raw[-500:]
