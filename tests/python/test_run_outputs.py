"""What a run leaves behind (issue 13, items 2-4): the summary is written at the end, to a
temporary file renamed into place (an abnormal end never truncates an earlier one); SIGHUP stops
a run as SIGINT/SIGTERM do; the log and the summary may not be one file."""
import json
import os
import signal
import subprocess
import time

from conftest import REPO, tool_env

QUADCTL = str(REPO / "build" / "quadctl")


def _start_realtime(tmp_path, *args):
    log = tmp_path / "run.lcm"
    p = subprocess.Popen([QUADCTL, "sim", "--no-lcm", "--quiet", "--duration", "0", "--realtime",
                          "--log", str(log), *args], env=tool_env(),
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    end = time.time() + 60  # running and logging (however long start-up takes on a loaded machine)
    while not (log.exists() and log.stat().st_size > 1_000_000):
        assert p.poll() is None and time.time() < end, p.communicate()[1] if p.poll() is not None else "no log"
        time.sleep(0.05)
    return p


def test_sighup_stops_the_run_like_sigterm(tmp_path):
    summary = tmp_path / "s.json"
    p = _start_realtime(tmp_path, "--summary", str(summary))
    p.send_signal(signal.SIGHUP)
    out, err = p.communicate(timeout=30)
    assert p.returncode == 0, err  # not 129 (killed by the signal)
    assert "quadctl sim summary" in out
    s = json.loads(summary.read_text())
    assert s["ticks"] > 100 and s["backend_status"] == "ok"


def test_an_earlier_summary_survives_a_killed_run(tmp_path):
    summary = tmp_path / "s.json"
    earlier = '{"earlier": true}\n'
    summary.write_text(earlier)
    p = _start_realtime(tmp_path, "--summary", str(summary))
    assert summary.read_text() == earlier  # not truncated at start-up
    p.send_signal(signal.SIGKILL)
    p.communicate(timeout=30)
    assert summary.read_text() == earlier
    # and a run that ends normally replaces it whole
    r = subprocess.run([QUADCTL, "sim", "--no-lcm", "--quiet", "--duration", "0.5", "--summary", str(summary)],
                       env=tool_env(), capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert json.loads(summary.read_text())["ticks"] == 500
    assert not (tmp_path / "s.json.tmp").exists()


def test_log_and_summary_may_not_be_one_file(tmp_path):
    same = tmp_path / "x"
    r = subprocess.run([QUADCTL, "sim", "--no-lcm", "--quiet", "--duration", "0.1", "--log", str(same),
                        "--summary", str(same)], env=tool_env(), capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "--log and --summary name the same file" in r.stderr, r.stderr
    assert not same.exists()
    # the same file through a symbolic link, and through another spelling of the path
    target = tmp_path / "run.lcm"
    target.write_bytes(b"")
    link = tmp_path / "link.json"
    os.symlink(target, link)
    for log, summ in ((target, link), (target, tmp_path / "." / "run.lcm")):
        r = subprocess.run([QUADCTL, "sim", "--no-lcm", "--quiet", "--duration", "0.1", "--log", str(log),
                            "--summary", str(summ)], env=tool_env(), capture_output=True, text=True, timeout=60)
        assert r.returncode == 2 and "name the same file" in r.stderr, (log, summ, r.stderr)


def test_a_log_that_cannot_be_written_is_no_success(tmp_path):
    """Issue 13 item 1: --log /dev/full exited 0 and claimed 7503 messages logged."""
    summary = tmp_path / "s.json"
    r = subprocess.run([QUADCTL, "sim", "--no-lcm", "--quiet", "--duration", "2", "--log", "/dev/full",
                        "--summary", str(summary)], env=tool_env(), capture_output=True, text=True, timeout=120)
    assert r.returncode == 1, r.stderr
    assert "log '/dev/full': No space left on device" in r.stderr, r.stderr
    s = json.loads(summary.read_text())
    # nothing written, and every message counted lost: a robot state and a telemetry a tick, the events
    assert s["logged"] == 0 and s["log_errors"] == 2 * s["ticks"] + s["status_events"], s


def test_a_summary_that_cannot_be_written_is_no_success(tmp_path):
    r = subprocess.run([QUADCTL, "sim", "--no-lcm", "--quiet", "--duration", "0.2", "--summary", "/dev/full"],
                       env=tool_env(), capture_output=True, text=True, timeout=120)
    assert r.returncode == 1 and "cannot write the summary '/dev/full': No space left on device" in r.stderr
    assert __import__("stat").S_ISCHR(os.stat("/dev/full").st_mode)  # written in place, never replaced


def test_every_path_source_is_checked_like_a_path_command(tmp_path):
    """Issue 13 item 8: the config's path and --path files go through the bridge's path check."""
    def sim(*args):
        return subprocess.run([QUADCTL, "sim", "--no-lcm", "--quiet", "--duration", "0.1", *args], env=tool_env(),
                              capture_output=True, text=True, timeout=120)
    cases = {  # path file text -> the bridge's words
        "type: lemniscate\nfrom_start: true\nlength: 4.0\nangular_speed: 0.2617993878\nstart_phase: 0\n":
            "path command: peak speed 0.523599 m/s exceeds the limit 0.36 m/s",  # v_x of max_velocity
        "type: circle\nfrom_start: true\nradius: 1e-9\nspeed: 0.2\nstart_angle: 0\n":
            "path command: peak turn rate 2e+08 rad/s exceeds the limit 0.9 rad/s",
        "type: waypoints\nfrom_start: true\nspeed: 0.2\npoints: [[0, 0], [5000, 0]]\n":
            "path command: waypoint 1 is 5000 m from the origin, more than the limit 100 m",
    }
    for i, (text, words) in enumerate(cases.items()):
        f = tmp_path / f"p{i}.yaml"
        f.write_text(text)
        r = sim("--path", str(f))
        assert r.returncode == 2 and f"--path '{f}': {words}" in r.stderr, r.stderr
    r = sim("--set", "path.length=4.0")  # the config's own path section
    assert r.returncode == 2 and "path: path command: peak speed 0.523599 m/s exceeds" in r.stderr, r.stderr
    # a huge file is refused before it is parsed (10^6 waypoints took 21 s and 1.7 GB before)
    huge = tmp_path / "huge.yaml"
    huge.write_text("type: waypoints\nfrom_start: true\nspeed: 0.2\npoints: [" +
                    ", ".join(f"[{i % 90}, 0]" for i in range(200_000)) + "]\n")
    t0 = time.time()
    r = sim("--path", str(huge))
    assert r.returncode == 2 and "more than 1048576 bytes (the limit of a path file)" in r.stderr, r.stderr
    assert time.time() - t0 < 20


# ---- issue 13, item 7: the log's size is bounded and its rate chosen per channel ----------------------

def _log_channels(path):
    import lcm

    from quadctl.msgs.quadctl_lcm import status_t
    counts, statuses = {}, []
    for ev in lcm.EventLog(str(path), "r"):
        counts[ev.channel] = counts.get(ev.channel, 0) + 1
        if ev.channel == "QUADCTL_STATUS":
            statuses.append(status_t.decode(ev.data))
    return counts, statuses


def test_log_max_size_stops_logging_and_the_run_goes_on(tmp_path):
    log, summary = tmp_path / "run.lcm", tmp_path / "s.json"
    r = subprocess.run([QUADCTL, "sim", "--no-lcm", "--quiet", "--duration", "10", "--log", str(log),
                        "--log-max-size", "5M", "--summary", str(summary)], env=tool_env(), capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stderr  # a chosen limit, not a failure
    assert "reached --log-max-size (5000000 bytes)" in r.stderr
    s = json.loads(summary.read_text())
    assert s["ticks"] == 10000 and s["log_size_limited"] is True and s["log_skipped"] > 10000, s
    size = log.stat().st_size
    assert size == s["log_bytes"] and 4_900_000 < size <= 5_000_000, size
    counts, statuses = _log_channels(log)  # readable to the end, the limit said as the last event
    assert statuses[-1].code == "log_size_limit", statuses[-1].code
    assert s["logged"] == sum(counts.values())


def test_log_rate_decimates_the_1khz_channels_only(tmp_path):
    log = tmp_path / "run.lcm"
    r = subprocess.run([QUADCTL, "sim", "--no-lcm", "--quiet", "--duration", "4", "--log", str(log),
                        "--log-rate", "controller_state=100", "--log-rate", "robot_state=50"], env=tool_env(),
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    counts, statuses = _log_channels(log)
    assert counts["QUADCTL_CONTROLLER_STATE"] == 400 and counts["QUADCTL_ROBOT_STATE"] == 200, counts
    assert len(statuses) >= 2  # every status event (mode changes) still logged
    p = subprocess.run([str(REPO / ".venv" / "bin" / "python"), "-m", "quadctl", "plot", str(log), "--out",
                        str(tmp_path / "fig")], env=tool_env(), capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr


def test_bad_log_limits_are_refused(tmp_path):
    for args, text in [(["--log-max-size", "10"], "must be in [1M"), (["--log-max-size", "5X"], "expected a size"),
                       (["--log-rate", "status=10"], "always logged in full"),
                       (["--log-rate", "controller_state=300"], "must divide the 1000 Hz"),
                       (["--log-rate", "controller_state"], "expected CHANNEL=HZ")]:
        r = subprocess.run([QUADCTL, "sim", "--no-lcm", "--quiet", "--duration", "1", "--log",
                            str(tmp_path / "x.lcm"), *args], env=tool_env(), capture_output=True, text=True,
                           timeout=60)
        assert r.returncode == 2 and text in r.stderr, (args, r.stderr)
