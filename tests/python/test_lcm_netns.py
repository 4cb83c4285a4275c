"""LCM over udpm:// inside a private network namespace (docs/design.md §8).

Proves the build-time generated Python types (quadctl.msgs.quadctl_lcm), the host-only multicast
URL and quadctl.netns work together: two Python processes in one namespace exchange messages,
and lcm-logplayer replays a log the C++ LcmBridge wrote to a Python subscriber. No packet leaves
the namespace, whose only interface is loopback.
"""
import shutil
import subprocess
import sys
import textwrap

import pytest

from conftest import REPO, tool_env

pytestmark = pytest.mark.skipif(shutil.which("unshare") is None, reason="unshare not available")

PYTHON = sys.executable
ENV = tool_env()


@pytest.fixture(scope="module", autouse=True)
def generated_types():
    r = subprocess.run([PYTHON, "-c", "from quadctl.msgs.quadctl_lcm import velocity_command_t"],
                       env=ENV, capture_output=True, text=True)
    assert r.returncode == 0, (
        "the generated LCM types are missing: build first "
        "(cmake --build build --target quadctl_lcm_gen)\n" + r.stderr)


def py(code):
    return [PYTHON, "-c", textwrap.dedent(code)]


def test_namespace_has_only_loopback_with_a_multicast_route(netns):
    r = netns.run(["ip", "-o", "link"], capture_output=True, text=True, check=True)
    links = [line.split(":")[1].strip() for line in r.stdout.splitlines()]
    assert links == ["lo"]
    assert "UP" in r.stdout and "MULTICAST" in r.stdout
    r = netns.run(["ip", "route"], capture_output=True, text=True, check=True)
    assert "224.0.0.0/4 dev lo" in r.stdout


def test_one_process_round_trip(netns):
    # A process hears its own multicast on loopback.
    r = netns.run(py("""
        import lcm
        from quadctl.lcm_channels import CMD_VEL, default_url
        from quadctl.msgs.quadctl_lcm import velocity_command_t
        lc = lcm.LCM(default_url())
        got = []
        lc.subscribe(CMD_VEL, lambda ch, data: got.append(velocity_command_t.decode(data)))
        m = velocity_command_t()
        m.utime, m.vx, m.vy, m.wz = 1, 0.25, -0.5, 1.5
        for _ in range(50):
            lc.publish(CMD_VEL, m.encode())
            lc.handle_timeout(100)
            if got:
                break
        print(got[0].vx, got[0].vy, got[0].wz)
    """), env=ENV, capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["0.25", "-0.5", "1.5"]


ECHO = """
    import sys, time, lcm
    from quadctl.lcm_channels import CMD_MODE, CMD_VEL, STATUS, default_url
    from quadctl.msgs.quadctl_lcm import controller_state_t, mode_command_t, status_t, velocity_command_t
    lc = lcm.LCM(default_url())
    state = {"echoed": 0, "stop": False}
    def on_vel(channel, data):
        m = velocity_command_t.decode(data)
        r = status_t()
        r.utime, r.severity, r.mode = m.utime, status_t.INFO, controller_state_t.MODE_PASSIVE
        r.code, r.text = "echo", f"{m.vx} {m.vy} {m.wz}"
        lc.publish(STATUS, r.encode())
        state["echoed"] += 1
    def on_mode(channel, data):
        state["stop"] = mode_command_t.decode(data).mode == mode_command_t.ESTOP
    lc.subscribe(CMD_VEL, on_vel)
    lc.subscribe(CMD_MODE, on_mode)
    print("ready", flush=True)
    deadline = time.monotonic() + 30
    while not state["stop"] and time.monotonic() < deadline:
        lc.handle_timeout(50)
    print("echoed", state["echoed"], flush=True)
    sys.exit(0 if state["stop"] else 1)
"""

COMMANDER = """
    import time, lcm
    from quadctl.lcm_channels import CMD_MODE, CMD_VEL, STATUS, default_url
    from quadctl.msgs.quadctl_lcm import mode_command_t, status_t, velocity_command_t
    lc = lcm.LCM(default_url())
    replies = []
    lc.subscribe(STATUS, lambda ch, data: replies.append(status_t.decode(data)))
    v = velocity_command_t()
    v.utime, v.vx, v.vy, v.wz = 7, 0.3, 0.1, -0.2
    deadline = time.monotonic() + 20
    while not replies and time.monotonic() < deadline:
        lc.publish(CMD_VEL, v.encode())
        lc.handle_timeout(100)
    stop = mode_command_t()
    stop.utime, stop.mode = 8, mode_command_t.ESTOP
    for _ in range(5):
        lc.publish(CMD_MODE, stop.encode())
        time.sleep(0.05)
    r = replies[0]
    print(r.code, r.utime, r.text)
"""


def test_two_processes_exchange_generated_types_over_udpm(netns):
    with netns.Namespace() as ns:
        echo = ns.popen(py(ECHO), env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                        text=True)
        try:
            assert echo.stdout.readline().strip() == "ready", echo.stderr.read()
            cmd = ns.run(py(COMMANDER), env=ENV, capture_output=True, text=True, timeout=60)
            out, err = echo.communicate(timeout=30)
        finally:
            if echo.poll() is None:
                echo.kill()
                echo.communicate()
    assert cmd.returncode == 0, cmd.stderr
    assert cmd.stdout.split() == ["echo", "7", "0.3", "0.1", "-0.2"]
    assert echo.returncode == 0, err
    assert int(out.split()[-1]) >= 1


def test_logplayer_replays_a_bridge_log_to_python(netns, tmp_path):
    """The C++ LcmBridge's log (tests/cpp/test_comm_log.cpp) is a standard LCM log: Python's
    EventLog reads it and lcm-logplayer replays it over udpm://."""
    test_comm_log = REPO / "build" / "test_comm_log"
    if not test_comm_log.exists():
        pytest.skip("build/test_comm_log not built (cmake --build build --target test_comm_log)")
    if shutil.which("lcm-logplayer") is None:
        pytest.skip("lcm-logplayer not installed (Debian: liblcm-bin)")
    log = tmp_path / "bridge.lcmlog"
    r = subprocess.run([str(test_comm_log), "--gtest_filter=LcmBridge.LogFileHasEveryMessageAtFullRate"],
                       env=tool_env(QUADCTL_TEST_LOG=log), capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    import lcm

    from quadctl.msgs.quadctl_lcm import controller_state_t
    events = [(e.channel, e.data) for e in lcm.EventLog(str(log), "r")]
    ticks = [controller_state_t.decode(d).tick for c, d in events if c == "QUADCTL_CONTROLLER_STATE"]
    assert ticks == list(range(len(ticks))) and len(ticks) == 300

    listener = py("""
        import time, lcm
        from quadctl.lcm_channels import CONTROLLER_STATE, default_url
        from quadctl.msgs.quadctl_lcm import controller_state_t
        lc = lcm.LCM(default_url() + "&recv_buf_size=8388608")  # a bigger socket buffer for the burst
        ticks = []
        sub = lc.subscribe(CONTROLLER_STATE,
                           lambda ch, d: ticks.append(controller_state_t.decode(d).tick))
        sub.set_queue_capacity(10000)  # the log is a burst; LCM's default queue is 30
        print("ready", flush=True)
        deadline = time.monotonic() + 20
        while len(ticks) < 300 and time.monotonic() < deadline:
            lc.handle_timeout(50)
        print(len(ticks), ticks == sorted(set(ticks)))
    """)
    with netns.Namespace() as ns:
        sub = ns.popen(listener, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            assert sub.stdout.readline().strip() == "ready", sub.stderr.read()
            from quadctl.lcm_channels import default_url
            # The test wrote its 300 ticks in a few ms: replay 200x slower so Python keeps up even
            # on a loaded machine (UDP drops what the receiver cannot take; at 50x a loaded CI
            # machine lost 23 of 300).
            play = ns.run(["lcm-logplayer", "-s", "0.005", "-l", default_url(), str(log)],
                          capture_output=True, text=True, timeout=60)
            out, err = sub.communicate(timeout=30)
        finally:
            if sub.poll() is None:
                sub.kill()
                sub.communicate()
    assert play.returncode == 0, play.stderr
    # in order and (nearly) all: UDP may drop a datagram a starved receiver could not take; the
    # EventLog check above proves the log itself holds every tick
    n, in_order = out.split()
    assert in_order == "True" and 290 <= int(n) <= 300, (out, err)
