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
            "path command: peak speed 0.523599 m/s exceeds the limit 0.5 m/s",
        "type: circle\nfrom_start: true\nradius: 1e-9\nspeed: 0.2\nstart_angle: 0\n":
            "path command: peak turn rate 2e+08 rad/s exceeds the limit 1 rad/s",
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
    assert r.returncode == 2 and "bytes, more than 1048576 (a path has at most 64 waypoints)" in r.stderr, r.stderr
    assert time.time() - t0 < 20
