"""The operator tools in a private network namespace without a controller: `monitor` with no
telemetry and with garbage on its channels, and `python -m quadctl path --send`.
"""
import re
import subprocess
import sys
import textwrap

from quadctl.msgs.quadctl_lcm import path_command_t
from tool_terminal import ENV, quadctl

# ---- monitor without a controller -----------------------------------------------------------------

def test_monitor_without_a_sim():
    """No controller: `monitor --once` says so and exits 1; the live loop says "no telemetry for
    N s" in every frame; `monitor | head` stops with a one-line message (exit 2), no traceback."""
    from quadctl import netns
    ok, why = netns.available()
    assert ok, why
    with netns.Namespace() as ns:
        once = ns.run(quadctl("monitor", "--once", "--timeout", "1"), env=ENV, capture_output=True,
                      text=True, timeout=30)
        loop = ns.run(quadctl("monitor", "--duration", "1"), env=ENV, capture_output=True, text=True,
                      timeout=30)
        head = ns.popen(quadctl("monitor", "--rate", "20"), env=ENV, stdout=subprocess.PIPE,
                        stderr=subprocess.PIPE, text=True)
        first = [head.stdout.readline() for _ in range(3)]
        head.stdout.close()  # as `head -3` does
        head.wait(timeout=10)
        head_err = head.stderr.read()
    assert once.returncode == 1, once.stderr
    assert once.stdout.strip() == "no telemetry on QUADCTL_CONTROLLER_STATE for 1 s (url udpm://239.255.76.67:7667?ttl=0)"
    assert loop.returncode == 0, loop.stderr
    frames = [f.splitlines() for f in loop.stdout.split("\n\n") if f.strip()]
    assert 3 <= len(frames) <= 11  # 10 Hz for 1 s (fewer on a loaded machine)
    ages = []
    for f in frames:
        assert f[0] == "quadctl monitor  udpm://239.255.76.67:7667?ttl=0" and f[2] == "status -", f
        m = re.fullmatch(r"no telemetry for (\d+\.\d) s \(is quadctl sim running, with LCM on the URL above\?\)",
                         f[1])
        assert m, f
        ages.append(float(m[1]))
    assert ages == sorted(ages) and ages[-1] >= 0.8
    assert max(len(line) for f in frames for line in f) <= 80
    assert first[0].startswith("quadctl monitor") and "no telemetry" in first[1]
    assert head.returncode == 2, head_err
    assert head_err.strip() == "python -m quadctl monitor: error: output closed (broken pipe), stopped", head_err


def test_monitor_survives_malformed_telemetry():
    """Garbage on the telemetry channels is counted and shown, never a traceback."""
    from quadctl import netns
    ok, why = netns.available()
    assert ok, why
    spam = ("import lcm, time\n"
            "from quadctl import lcm_channels as ch\n"
            "lc = lcm.LCM(ch.default_url())\n"
            "while True:  # until stopped\n"
            "    for c in (ch.STATUS, ch.CONTROLLER_STATE, ch.TIMING):\n"
            "        lc.publish(c, b'not an lcm message')\n"
            "    print('sending', flush=True)\n"
            "    time.sleep(0.02)\n")
    with netns.Namespace() as ns:
        junk = ns.popen([sys.executable, "-c", spam], env=ENV, stdout=subprocess.PIPE, text=True)
        try:
            assert junk.stdout.readline() == "sending\n"
            mon = ns.run(quadctl("monitor", "--duration", "1"), env=ENV, capture_output=True, text=True,
                         timeout=30)
        finally:
            junk.kill()
            junk.wait(timeout=10)
    assert mon.returncode == 0, mon.stderr
    assert "Traceback" not in mon.stderr
    assert re.search(r"!! \d+ telemetry messages did not decode \(skipped\)", mon.stdout), mon.stdout[-800:]



def test_path_designer_sends_the_path_live(tmp_path):
    """python -m quadctl path ... --send: the checked path arrives as a path_command_t."""
    from quadctl import netns
    ok, why = netns.available()
    assert ok, why
    listener = textwrap.dedent("""
        import select, sys, time
        import lcm
        from quadctl import lcm_channels as ch
        from quadctl.msgs.quadctl_lcm import path_command_t
        lc = lcm.LCM(ch.default_url())
        got = []
        lc.subscribe(ch.CMD_PATH, lambda c, d: got.append(path_command_t.decode(d)))
        print("ready", flush=True)
        end = time.time() + 20
        while time.time() < end and not got:
            if select.select([lc.fileno()], [], [], 0.05)[0]:
                lc.handle()
        m = got[0]
        print(m.type, m.p0, m.p1)
    """)
    with netns.Namespace() as ns:
        sub = ns.popen([sys.executable, "-c", listener], env=ENV, stdout=subprocess.PIPE, text=True)
        assert sub.stdout.readline().strip() == "ready"
        r = ns.run([sys.executable, "-m", "quadctl", "path", "circle", "--radius", "1.0", "--speed", "0.2",
                    "--out", str(tmp_path / "c.yaml"), "--no-png", "--send"],
                   env=ENV, capture_output=True, text=True, timeout=60)
        out, _ = sub.communicate(timeout=30)
    assert r.returncode == 0, r.stdout + r.stderr
    t, p0, p1 = out.split()
    assert int(t) == path_command_t.CIRCLE and float(p0) == 1.0 and float(p1) == 0.2  # radius, speed
