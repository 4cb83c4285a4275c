"""The executable against a hostile user (issue 30, the executable's part): outputs that are device
nodes or FIFOs, a log whose reader goes away (SIGPIPE), a full disk and the counters after it,
one file named two ways, empty names, signals from the first milliseconds and during go1-low's
wait for the robot, input files without end, and the summary's path error on the estimate and
against ground truth. Network runs in a private namespace, on loopback only."""
import json
import os
import signal
import stat
import subprocess
import threading
import time

import lcm
import pytest

from conftest import REPO, tool_env

QUADCTL = str(REPO / "build" / "quadctl")
ENV = tool_env(QUADCTL_TEST=1)
SIM = [QUADCTL, "sim", "--no-lcm", "--quiet"]


def run(argv, timeout=120, **kw):
    return subprocess.run(argv, env=ENV, capture_output=True, text=True, timeout=timeout, **kw)


@pytest.fixture
def device(tmp_path):
    """A private copy of /dev/null (a character device) in tmp_path."""
    if os.geteuid() != 0:
        pytest.skip("mknod needs root")
    path = tmp_path / "null"
    os.mknod(path, stat.S_IFCHR | 0o666, os.makedev(1, 3))
    return path


def is_char_device(path):
    return stat.S_ISCHR(os.lstat(path).st_mode)


# ---- outputs that are not regular files ---------------------------------------------------------------

def test_outputs_on_a_device_are_written_in_place(device, tmp_path):
    r = run([*SIM, "--duration", "0.5", "--summary", str(device), "--log", str(device)])
    assert r.returncode == 0, r.stderr
    assert is_char_device(device)
    from quadctl import netns
    emulator = [QUADCTL, "emulate-go1", "--realtime", "--no-lcm", "--quiet", "--duration", "0.3"]
    with netns.Namespace() as ns:
        r = ns.run([*emulator, "--summary", str(device)], env=ENV, capture_output=True, text=True, timeout=60)
        assert r.returncode == 0, r.stderr
        assert is_char_device(device)
        other = tmp_path / "null2"
        os.mknod(other, stat.S_IFCHR | 0o666, os.makedev(1, 3))
        r = ns.run([*emulator, "--record", str(other)], env=ENV, capture_output=True, text=True, timeout=60)
        assert r.returncode == 0, r.stderr
        assert is_char_device(other)


def fifo_reader(path, keep_bytes):
    """Reads `keep_bytes` from the FIFO at `path`, then closes it (the reader goes away)."""
    def read():
        with open(path, "rb") as f:
            got = 0
            while got < keep_bytes:
                chunk = f.read(min(65536, keep_bytes - got))
                if not chunk:
                    break
                got += len(chunk)
    t = threading.Thread(target=read, daemon=True)
    t.start()
    return t


def test_a_log_whose_reader_goes_away_is_a_log_failure_not_sigpipe(tmp_path):
    fifo = tmp_path / "log.fifo"
    os.mkfifo(fifo)
    reader = fifo_reader(fifo, 100_000)
    summary = tmp_path / "s.json"
    r = run([*SIM, "--duration", "3", "--log", str(fifo), "--summary", str(summary)])
    reader.join(10)
    assert r.returncode == 1, (r.returncode, r.stderr)  # before: killed by signal 13, no summary
    assert "Broken pipe" in r.stderr and "the log is incomplete" in r.stderr, r.stderr
    s = json.loads(summary.read_text())
    assert s["log_errors"] > 0 and s["falls"] == 0  # the run went on to its end


def test_go1_low_keeps_its_damping_promise_when_the_log_reader_goes_away(tmp_path):
    from quadctl import netns
    fifo = tmp_path / "log.fifo"
    os.mkfifo(fifo)
    record = tmp_path / "emu.jsonl"
    with netns.Namespace() as ns:
        emu = ns.popen([QUADCTL, "emulate-go1", "--lockstep", "--no-lcm", "--quiet", "--record", str(record)],
                       env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            time.sleep(0.5)
            reader = fifo_reader(fifo, 200_000)
            g = ns.run([QUADCTL, "go1-low", "--robot-ip", "127.0.0.1", "--no-lcm", "--quiet", "--start", "stand",
                        "--duration", "4", "--link-timeout", "0.1", "--set", "safety.max_stale_ticks=150",
                        "--log", str(fifo)], env=ENV, capture_output=True, text=True, timeout=120)
            reader.join(10)
        finally:
            emu.send_signal(signal.SIGTERM)
            emu.communicate(timeout=30)
    assert g.returncode == 1 and "Broken pipe" in g.stderr, (g.returncode, g.stderr)
    commands = [json.loads(line) for line in record.read_text().splitlines() if '"command"' in line]
    commands = [c for c in commands if c["type"] == "command"]
    tail = 0
    for c in reversed(commands):
        if not all(m["mode"] == 0 for m in c["motors"]):
            break
        tail += 1
    assert tail >= 500, f"{tail} damping commands at the end"  # 0.5 s of damping at 1 kHz


def test_the_counters_match_the_file_after_a_full_disk(tmp_path):
    """--log into a 2 MB tmpfs (a private mount namespace): `logged` is the number of complete events
    the lcm package reads back, `log_bytes` the file's size."""
    mnt = tmp_path / "small"
    mnt.mkdir()
    summary = tmp_path / "s.json"
    copy = tmp_path / "copy.lcm"
    script = (f"mount -t tmpfs -o size=2m none {mnt} && {QUADCTL} sim --no-lcm --quiet --duration 5 "
              f"--log {mnt}/a.lcm --summary {summary}; rc=$?; cp {mnt}/a.lcm {copy}; exit $rc")
    r = subprocess.run(["unshare", "-m", "sh", "-c", script], env=ENV, capture_output=True, text=True, timeout=120)
    if "mount" in r.stderr and not summary.exists():
        pytest.skip(f"cannot mount a tmpfs here: {r.stderr.strip()}")
    assert r.returncode == 1 and "No space left on device" in r.stderr, r.stderr
    s = json.loads(summary.read_text())
    events = sum(1 for _ in lcm.EventLog(str(copy), "r"))
    assert s["logged"] == events > 1000, (s["logged"], events)
    assert s["log_bytes"] == copy.stat().st_size
    assert s["log_errors"] > 0


# ---- names --------------------------------------------------------------------------------------------

def spellings(tmp_path):
    """Pairs of names of one file: (log, summary), and whether the file exists first."""
    (tmp_path / "exists").write_text("{}")
    os.symlink("target", tmp_path / "dangling")
    os.symlink("exists", tmp_path / "link")
    os.link(tmp_path / "exists", tmp_path / "hard")
    return [("./y", "y"), ("z", str(tmp_path / "z")), ("sub/../w", "w"), ("dangling", "target"),
            ("link", "exists"), ("hard", "exists"), ("./exists", str(tmp_path / "exists"))]


def test_one_file_named_two_ways_is_refused(tmp_path):
    for log, summary in spellings(tmp_path):
        (tmp_path / "sub").mkdir(exist_ok=True)
        r = run([*SIM, "--duration", "0.2", "--log", log, "--summary", summary], cwd=tmp_path)
        assert r.returncode == 2 and "name the same file" in r.stderr, (log, summary, r.stderr)
    from quadctl import netns
    with netns.Namespace() as ns:
        r = ns.run([QUADCTL, "emulate-go1", "--realtime", "--no-lcm", "--quiet", "--duration", "0.2", "--record", "./e",
                    "--summary", "e"], env=ENV, capture_output=True, text=True, timeout=60, cwd=tmp_path)
    assert r.returncode == 2 and "name the same file" in r.stderr, r.stderr
    assert not (tmp_path / "y").exists() and not (tmp_path / "e").exists()


@pytest.mark.parametrize("option", ["--log", "--summary", "--config", "--path", "--lcm-url"])
def test_an_empty_name_is_refused(option):
    r = run([*SIM, "--duration", "0.2", option, ""])
    assert r.returncode == 2 and f"{option}: an empty" in r.stderr, r.stderr


# ---- signals ------------------------------------------------------------------------------------------

@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM, signal.SIGHUP], ids=lambda s: s.name)
def test_a_signal_in_the_first_milliseconds_is_a_clean_stop(sig, tmp_path):
    """With LCM on, start-up includes the 0.3 s listen for other instances. Before: the handlers came
    after it (0.15-0.7 s after exec): death by the signal, no summary."""
    from quadctl import netns
    summary = tmp_path / "s.json"
    with netns.Namespace() as ns:
        p = ns.popen([QUADCTL, "sim", "--realtime", "--duration", "30", "--summary", str(summary)],
                     env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        time.sleep(0.05)
        p.send_signal(sig)
        _, err = p.communicate(timeout=60)
    assert p.returncode in (0, 128 + sig), (p.returncode, err)  # not -sig: it handled it
    if p.returncode == 128 + sig:
        assert f"stopped by signal {int(sig)} during start-up" in err, err
    assert summary.exists()


def test_a_signal_ends_go1_lows_wait_for_the_robot_at_once(tmp_path):
    """No robot answers: go1-low waits up to 5 s for its first states; SIGINT ends the wait at once."""
    from quadctl import netns
    with netns.Namespace() as ns:
        g = ns.popen([QUADCTL, "go1-low", "--robot-ip", "127.0.0.1", "--no-lcm", "--quiet"], env=ENV,
                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        time.sleep(0.8)
        t0 = time.monotonic()
        g.send_signal(signal.SIGINT)
        _, err = g.communicate(timeout=30)
        waited = time.monotonic() - t0
    assert g.returncode == 130, (g.returncode, err)
    assert "interrupted by a signal while waiting for the robot's first states" in err, err
    assert waited < 3.0, waited  # the start-up timeout is 5 s


# ---- input files --------------------------------------------------------------------------------------

def test_input_files_have_a_size_limit(tmp_path):
    big = tmp_path / "big.yaml"
    big.write_text("# a comment\n" * 200_000)  # 2.4 MB
    for argv, text in [(["--config", "/dev/zero"], "config '/dev/zero': more than 1048576 bytes"),
                       (["--config", str(big)], "more than 1048576 bytes"),
                       (["--config", str(tmp_path)], "is a directory"),
                       (["--path", "/dev/zero"], "path file '/dev/zero': more than 1048576 bytes"),
                       (["--path", str(big)], "more than 1048576 bytes")]:
        r = run([*SIM, "--duration", "0.1", *argv], timeout=60)
        assert r.returncode == 2 and text in r.stderr, (argv, r.stderr)


def test_error_messages_quote_at_most_about_100_characters():
    long = "9" * 5000
    for argv in (["--duration", long + "x"], ["--set", f"gait.step_height={long}x"]):
        r = run([*SIM, *argv], timeout=60)
        assert r.returncode == 2, r.stderr
        assert len(r.stderr) < 400 and "characters)" in r.stderr, r.stderr[:500]


# ---- honest summaries ---------------------------------------------------------------------------------

def test_the_path_error_on_the_estimate_and_against_ground_truth(tmp_path):
    summary = tmp_path / "s.json"
    r = run([*SIM, "--duration", "15", "--set", "controller.pose_source=estimator", "--summary", str(summary)])
    assert r.returncode == 0, r.stderr
    s = json.loads(summary.read_text())
    on_estimate, truth = s["rms_path_error"], s["rms_path_error_ground_truth"]
    assert 0 < on_estimate < 0.08 and 0 < truth < 0.1 and on_estimate != truth, s
    assert f"{on_estimate:.4f} m on the estimator, {truth:.4f} m against ground truth" in \
        subprocess.run([*SIM, "--duration", "15", "--set", "controller.pose_source=estimator"], env=ENV,
                       capture_output=True, text=True, timeout=120).stdout
    r = run([*SIM, "--duration", "3", "--set", "controller.velocity_source=command", "--summary", str(summary)])
    assert "RMS path error: no path followed" in r.stdout and "nan" not in r.stdout, r.stdout
    assert json.loads(summary.read_text())["rms_path_error"] is None
