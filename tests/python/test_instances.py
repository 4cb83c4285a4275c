"""Two controllers on one LCM URL (docs/design.md, "Instances"; reliability issue item 11).

Every message a controller publishes carries its instance id; at start-up it listens on the URL
and refuses (exit 2) when another quadctl already publishes there, unless
--allow-second-instance; commands name their target instance (0 = any) and a controller ignores
the others'; the tools (monitor, send, plot, report) say when they hear or read two ids and take
--instance ID. Over udpm:// only inside a private network namespace.
"""
import json
import re
import shutil
import signal
import subprocess
import sys
import time

import pytest

from conftest import tool_env
from quadctl import lcm_channels as ch
from quadctl import lcm_log, plot_log, report

ENV = tool_env()
PY = sys.executable


@pytest.fixture(scope="module")
def exe(repo):
    e = repo / "build" / "quadctl"
    assert e.is_file(), "build/quadctl missing: run tools/setup.sh"
    return e


def _events(path):
    import lcm
    return [(ev.channel, ev.timestamp, ev.data) for ev in lcm.EventLog(str(path), "r")]


# ---- every published message carries the id (a log of the deterministic sim) --------------------

def test_every_published_message_type_carries_the_instance_id(exe, tmp_path):
    log = tmp_path / "run.lcm"
    r = subprocess.run([str(exe), "sim", "--no-lcm", "--quiet", "--log", str(log), "--log-timing",
                        "--instance-id", "77", "--set", "controller.pose_source=estimator",
                        "--duration", "2", "--at", "1.5:estop", "--summary", str(tmp_path / "s.json")],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    assert json.loads((tmp_path / "s.json").read_text())["instance"] == 77
    assert re.search(r"instance 77; 0 commands addressed to another instance", r.stdout), r.stdout
    msgs = lcm_log.read_messages(log)
    # link_health_t comes from the robot backends only: its id is checked in tests/cpp/test_comm.cpp
    for c in (ch.CONTROLLER_STATE, ch.ROBOT_STATE, ch.ESTIMATE, ch.TIMING, ch.STATUS):
        assert msgs.get(c), f"no {c} in the log"
        assert {m.instance for m in msgs[c]} == {77}, c
    # the tools' cheap reading of the id (the last 8 bytes) agrees with the decoder
    from quadctl import discovery
    for c, _, data in _events(log)[:200]:
        if c in ch.PUBLISHED_CHANNELS:
            assert discovery.instance_of(c, data) == 77


def test_deterministic_sims_default_to_instance_1_others_are_random(exe, tmp_path):
    ids = []
    for i, extra in enumerate(([], ["--realtime"], ["--realtime"])):
        s = tmp_path / f"s{i}.json"
        r = subprocess.run([str(exe), "sim", "--no-lcm", "--quiet", "--duration", "0.05", "--summary", str(s),
                            *extra], capture_output=True, text=True, timeout=60)
        assert r.returncode == 0, r.stderr
        ids.append(json.loads(s.read_text())["instance"])
    assert ids[0] == 1
    assert ids[1] != ids[2] and min(ids[1:]) > 0


def test_a_bad_instance_id_is_refused(exe):
    for bad in ("0", "-3", "x", "1.5"):
        r = subprocess.run([str(exe), "sim", "--no-lcm", "--instance-id", bad], capture_output=True, text=True)
        assert r.returncode == 2 and "--instance-id" in r.stderr, r.stderr


# ---- a mixed log (two controllers recorded off the network): plot and report ----------------------

@pytest.fixture(scope="module")
def mixed(exe, tmp_path_factory):
    """Two deterministic runs (instances 5 and 6, different gaits) interleaved into one log, as
    lcm-logger would record them off a shared URL."""
    import lcm
    out = tmp_path_factory.mktemp("mixed")
    logs = {}
    for iid, gait in ((5, "trot"), (6, "walk")):
        logs[iid] = out / f"i{iid}.lcm"
        r = subprocess.run([str(exe), "sim", "--no-lcm", "--quiet", "--log", str(logs[iid]),
                            "--instance-id", str(iid), "--gait", gait, "--duration", "4"],
                           capture_output=True, text=True, timeout=120)
        assert r.returncode == 0, r.stdout + r.stderr
    a, b = _events(logs[5]), _events(logs[6])
    merged = sorted([(t, 0, i, c, d) for i, (c, t, d) in enumerate(a)] +
                    [(t, 1, i, c, d) for i, (c, t, d) in enumerate(b)])
    path = out / "mixed.lcm"
    w = lcm.EventLog(str(path), "w", overwrite=True)
    for t, _, _, c, d in merged:
        w.write_event(t, c, d)
    w.close()
    return path, logs


def test_plot_refuses_a_mixed_log_and_names_the_ids(mixed, tmp_path):
    path, _ = mixed
    for tool in ("plot", "report"):
        r = subprocess.run([PY, "-m", "quadctl", tool, str(path), "--out", str(tmp_path / tool)],
                           env=ENV, capture_output=True, text=True, timeout=120)
        assert r.returncode == 2, r.stdout + r.stderr
        assert "2 controllers" in r.stderr and "--instance ID" in r.stderr, r.stderr
        assert re.search(r"instance 5: \d+ messages, instance 6: \d+ messages", r.stderr), r.stderr
    with pytest.raises(lcm_log.MixedInstancesError):
        lcm_log.read_messages(path, {ch.CONTROLLER_STATE})


def test_instance_picks_one_controller_of_a_mixed_log(mixed, tmp_path):
    path, logs = mixed
    import numpy as np
    for iid in (5, 6):
        d = plot_log.load(path, iid)
        alone = plot_log.load(logs[iid])
        assert set(d) == set(alone)
        for k in alone:
            np.testing.assert_array_equal(np.asarray(d[k]), np.asarray(alone[k]), err_msg=k)
        msgs = lcm_log.read_messages(path, {ch.CONTROLLER_STATE, ch.STATUS}, instance=iid)
        assert len(msgs[ch.CONTROLLER_STATE]) == len(alone["t"])
    with pytest.raises(ValueError, match="no telemetry of instance 9"):
        plot_log.load(path, 9)
    r = subprocess.run([PY, "-m", "quadctl", "plot", str(path), "--instance", "6", "--out", str(tmp_path / "p")],
                       env=ENV, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "p" / "path.png").is_file()
    assert report.run([str(path), "--instance", "5", "--out", str(tmp_path / "r.html")]) == 0


# ---- live: two sims on one udpm:// URL in one namespace -------------------------------------------

def _quadctl(exe, *args):
    return [str(exe), "sim", "--realtime", "--quiet", "--start", "stand", "--standing",
            "--set", "controller.velocity_source=command", *args]


def _until(take, what, timeout=60):
    end = time.time() + timeout
    while not (got := take()):
        assert time.time() < end, f"not within {timeout} s: {what}"
        time.sleep(0.1)
    return got


def _monitor(ns, *args):
    r = ns.run([PY, "-m", "quadctl", "monitor", "--once", "--timeout", "10", *args], env=ENV,
               capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stdout + r.stderr
    return r.stdout


def _stop(p):
    if p.poll() is None:
        p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=30)
    return p.returncode, out, err


@pytest.fixture(scope="module")
def ns():
    from quadctl import netns
    if shutil.which("unshare") is None:
        pytest.skip("unshare not available")
    ok, why = netns.available()
    assert ok, f"cannot make a private network namespace: {why}"
    with netns.Namespace() as n:
        yield n


def test_a_second_controller_on_the_url_is_refused_unless_allowed(exe, ns, tmp_path):
    first = ns.popen(_quadctl(exe, "--instance-id", "11", "--duration", "120",
                              "--summary", str(tmp_path / "first.json")),
                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    second = None
    try:
        assert re.search(r"^instance 11$", _monitor(ns), re.M)
        # refused: exit 2, the other's id named, within the short start-up check
        t = time.monotonic()
        r = ns.run(_quadctl(exe, "--duration", "5"), capture_output=True, text=True, timeout=60)
        took = time.monotonic() - t
        assert r.returncode == 2, r.stdout + r.stderr
        assert ("another quadctl (instance 11) already publishes on udpm://239.255.76.67:7667?ttl=0; "
                "--allow-second-instance to run anyway") in r.stderr, r.stderr
        assert took < 10, took
        # the same id is refused even when allowed
        r = ns.run(_quadctl(exe, "--instance-id", "11", "--allow-second-instance", "--duration", "5"),
                   capture_output=True, text=True, timeout=60)
        assert r.returncode == 2 and "with this instance id (11)" in r.stderr, r.stderr
        # allowed: both run
        # (its watchdog at 60 s: told to walk without velocity commands, it walks until the test has
        # seen it, however slowly a loaded machine starts the monitor; at 0.5 s it stood again first)
        second = ns.popen(_quadctl(exe, "--instance-id", "22", "--allow-second-instance", "--duration", "120",
                                   "--set", "safety.command_timeout=60",
                                   "--summary", str(tmp_path / "second.json")),
                          stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        # the monitor hears two ids and says so; --instance picks one
        both = _until(lambda: (s := _monitor(ns)) and "2 controllers on this URL" in s and s,
                      "the monitor reporting two controllers")
        # both ids on the instances line, in the order of their message counts (whichever sent more)
        line = re.search(r"^.*instances: .*$", both, re.M)
        assert line and re.search(r"\b11 \(", line[0]) and re.search(r"\b22 \(", line[0]), both
        assert "--instance ID to pick one" in both, both
        assert re.search(r"^instance 22   \(--instance\)$", _monitor(ns, "--instance", "22"), re.M)
        # send without --instance refuses, naming both
        r = ns.run([PY, "-m", "quadctl", "send", "mode", "walk"], env=ENV, capture_output=True, text=True,
                   timeout=60)
        assert r.returncode == 2, r.stderr
        assert "2 controllers publish on this URL" in r.stderr and "instance 11" in r.stderr \
            and "instance 22" in r.stderr, r.stderr
        # a command addressed to 22 moves 22 only
        _until(lambda: "mode STAND " in _monitor(ns, "--instance", "22"), "instance 22 standing")
        r = ns.run([PY, "-m", "quadctl", "send", "--instance", "22", "mode", "walk"], env=ENV,
                   capture_output=True, text=True, timeout=60)
        assert r.returncode == 0 and "to instance 22" in r.stderr, r.stderr
        _until(lambda: "mode WALK " in _monitor(ns, "--instance", "22"), "instance 22 walking")
        time.sleep(0.5)
        assert "mode STAND " in _monitor(ns, "--instance", "11")
    finally:
        results = [_stop(p) for p in (first, second) if p is not None]
    for rc, out, err in results:
        assert rc == 0, out + err
    assert "allow-second-instance" in results[1][2] and "another quadctl (instance 11)" in results[1][2]
    first_summary = json.loads((tmp_path / "first.json").read_text())
    second_summary = json.loads((tmp_path / "second.json").read_text())
    assert first_summary["instance"] == 11 and second_summary["instance"] == 22
    # (22 walked in place until it was stopped: its watchdog is 60 s)
    assert first_summary["lcm_other_instance"] >= 1 and second_summary["lcm_other_instance"] == 0
