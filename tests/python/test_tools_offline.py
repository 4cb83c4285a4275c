"""The offline tools against real logs of build/quadctl: plot (the paper's figures), report (one
page HTML) and the path designer (its file must load in the executable, and `send path` must
accept what it passes)."""
import base64
import json
import math
import re
import subprocess
import sys

import numpy as np
import pytest

from conftest import REPO, tool_env
from quadctl import commander, commands, discovery, lcm_log, lcm_names, path_designer, plot_log, report

LIMITS = plot_log.TORQUE_LIMITS


@pytest.fixture(scope="module")
def exe(repo):
    e = repo / "build" / "quadctl"
    assert e.is_file(), "build/quadctl missing: run tools/setup.sh"
    return e


def _sim(exe, out, *args):
    out.mkdir(parents=True, exist_ok=True)
    cmd = [str(exe), "sim", "--no-lcm", "--quiet", "--log", str(out / "run.lcm"),
           "--summary", str(out / "summary.json"), *args]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    return out / "run.lcm", json.loads((out / "summary.json").read_text())


@pytest.fixture(scope="module")
def trot(exe, tmp_path_factory):
    # the path on its own clock (Eq. P1 off): the lemniscate's lobes are then beyond the step
    # envelope, which the report's capped time is tested on
    log, summary = _sim(exe, tmp_path_factory.mktemp("trot"), "--duration", "9",
                        "--set", "body_controller.path_time_scaling=false")
    d, events = plot_log.load_log(log)
    return log, summary, d, events


@pytest.fixture(scope="module")
def suspended(exe, tmp_path_factory):
    log, summary = _sim(exe, tmp_path_factory.mktemp("suspended"), "--suspended", "--fixed-step", "0.1", "0", "1",
                        "--set", "gait.step_height=0.06", "--duration", "5")
    d, events = plot_log.load_log(log)
    return log, summary, d, events


def _data_lines(ax):
    """The plotted data lines (not the axhline limit lines, whose x data is [0, 1])."""
    return [ln for ln in ax.get_lines() if len(ln.get_xdata()) > 2]


# ---- log reading ------------------------------------------------------------------------------
def test_fast_reader_matches_lcm_decoder(suspended):
    log, summary, d, events = suspended
    ref = lcm_log.controller_states(log)
    # the fast reader adds one flag of its own, from the log's robot_state_t: a sim run has ground truth
    assert set(ref) == set(d) - {"has_ground_truth"} and d["has_ground_truth"] is True
    for k, v in ref.items():
        if k in ("support", "contact"):  # lcm's decoder leaves these as map objects
            v = np.array([list(x) for x in v], dtype=bool)
        assert np.array_equal(np.asarray(v), d[k]), k
    assert d["contact"].shape == (len(d["t"]), 4) and d["contact"].dtype == bool
    assert len(events) == summary["status_events"]
    assert [e.code for e in events] == [e.code for e in lcm_log.status_events(log)]


# ---- plots --------------------------------------------------------------------------------------
def test_robot_states_are_the_logs_ground_truth_and_a_log_without_them_is_refused(suspended, tmp_path):
    import lcm

    from quadctl import lcm_channels as ch
    log, _, d, _ = suspended
    rs = lcm_log.robot_states(log)
    assert np.array_equal(rs["utime"], d["utime"]) and np.array_equal(rs["t"], rs["utime"] * 1e-6)
    assert np.array_equal(rs["base_position"], d["base_position"])  # the controller logs the same truth
    telemetry_only = tmp_path / "telemetry.lcm"
    out = lcm.EventLog(str(telemetry_only), "w", overwrite=True)
    for ev in lcm_log.events(log, {ch.CONTROLLER_STATE}):
        out.write_event(ev.timestamp, ev.channel, ev.data)
    out.close()
    with pytest.raises(lcm_log.LogError, match="no robot states"):
        lcm_log.robot_states(telemetry_only)


def test_plot_all_figures_of_a_trot_run(trot, tmp_path):
    log, summary, d, events = trot
    assert plot_log.run([str(log), "--out", str(tmp_path)]) == 0
    assert not (tmp_path / "estimate.png").exists()  # no QUADCTL_ESTIMATE in a default run
    for name in plot_log.figures_for(d):
        data = (tmp_path / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000, name
    figs = plot_log.write_all(d, tmp_path / "again")
    t_end = d["t"][-1]

    # torques (Fig. 11/15): 3 joints x 4 legs, the +-limit lines, data within the limits
    axes = figs["torques.png"].axes
    assert len(axes) == 3
    for j, ax in enumerate(axes):
        lines = _data_lines(ax)
        assert len(lines) == 4
        limits = sorted(ln.get_ydata()[0] for ln in ax.get_lines() if len(ln.get_xdata()) == 2)
        assert limits == pytest.approx([-LIMITS[j], LIMITS[j]])
        peak = max(np.abs(ln.get_ydata()).max() for ln in lines)
        assert 1.0 < peak <= LIMITS[j] + 1e-9
        # the log has the torque of each tick; the summary's peak is over every physics step
        summary_peak = max(summary["peak_torque"][3 * leg + j] for leg in range(4))
        assert 0.8 * summary_peak < peak <= summary_peak + 1e-6
        assert ax.get_ylabel().endswith("[N m]")
        legend = [t.get_text() for t in ax.get_legend().get_texts()]
        assert legend == [*plot_log.LEGS, f"effort limit ±{LIMITS[j]:g} N m"]

    # body (Fig. 9/13): x, y, z over the whole run; the base stands up to about 0.3 m
    axes = figs["body.png"].axes
    assert [ax.get_ylabel() for ax in axes] == ["x [m]", "y [m]", "z [m]"]
    z = _data_lines(axes[2])[0]
    assert z.get_xdata()[0] == pytest.approx(0.0) and z.get_xdata()[-1] == pytest.approx(t_end)
    zt = np.asarray(z.get_ydata())
    assert zt[: 100].max() < 0.2 and 0.22 < np.median(zt[len(zt) // 2:]) < 0.4
    x = np.asarray(_data_lines(axes[0])[0].get_ydata())
    assert np.ptp(x) > 0.3  # it walked
    lines = _data_lines(axes[0])
    assert len(lines) == 3  # trunk origin, robot frame, reference p_d
    frame, ref = (np.asarray(ln.get_ydata(), float) for ln in lines[1:])
    both = np.isfinite(frame) & np.isfinite(ref)
    assert both.sum() > 100 and np.median(np.abs(frame[both] - ref[both])) < 0.15  # same frame as p_d
    first = np.flatnonzero(both)[0]  # p_d starts where the frame is (not at an unplaced (0, 0))
    assert abs(frame[first] - ref[first]) < 0.01 and abs(ref[first]) > 0.1

    # feet (Fig. 10/14): 4 legs x 3 axes, reference and measured; the foot tracks its reference
    axes = figs["feet.png"].axes
    assert len(axes) == 12
    for i, ax in enumerate(axes):
        ref, foot = _data_lines(ax)
        assert ref.get_label() == "reference x_d" and len(ref.get_xdata()) == len(d["t"])
        err = np.asarray(ref.get_ydata()) - np.asarray(foot.get_ydata())
        assert np.allclose(err, d["foot_error"][:, i // 3, i % 3], atol=1e-12)  # the logged x_d - x
        assert np.median(np.abs(err)) < 0.05
    fz = np.asarray(_data_lines(axes[2])[1].get_ydata())  # FR z
    assert -0.4 < np.median(fz) < -0.2

    # foot errors (Fig. 12/16): 4 legs x 3 components, in mm
    axes = figs["foot_errors.png"].axes
    assert len(axes) == 4 and all(len(_data_lines(ax)) == 3 for ax in axes)
    assert all(ax.get_ylabel().endswith("[mm]") for ax in axes)

    # path (Fig. 17/25): reference and robot; the robot stays near the reference
    fig = figs["path.png"]
    ax = fig.axes[0]
    assert "Fig. 17/25" in ax.get_title()
    lines = {ln.get_label(): ln for ln in ax.get_lines()}
    ref = lines["reference p_d"]
    assert "robot frame (ground truth)" in lines
    assert np.all(np.hypot(ref.get_xdata(), ref.get_ydata()) > 0)  # no unplaced (0, 0) sample
    walking = plot_log._walking(d)
    placed = plot_log._placed(d)
    assert len(ref.get_xdata()) == placed.sum() >= walking.sum() - 1
    gap = np.hypot(np.asarray(ref.get_xdata()) - d["x"][placed], np.asarray(ref.get_ydata()) - d["y"][placed])
    assert np.median(gap) < 0.15
    # time marks: p_d at every 1 s (a 6 s gait), labelled with the time, the robot at the same ticks
    marks, robot_marks = lines["p_d every 1 s"], lines["robot at the same times"]
    t_marks = [float(a.get_text().removesuffix(" s")) for a in ax.texts]
    assert len(t_marks) == len(marks.get_xdata()) >= 5 and np.allclose(np.diff(t_marks), 1.0)
    for t, x, y, rx in zip(t_marks, marks.get_xdata(), marks.get_ydata(), robot_marks.get_xdata()):
        k = np.searchsorted(d["t"], t - 1e-9)
        assert (x, y, rx) == (d["ref_position"][k, 0], d["ref_position"][k, 1], d["x"][k])
    # the start offset: the path starts at the robot frame (front shoulders), not the trunk centre
    i0 = np.argmax(walking)
    trunk, frame = lines["trunk centre at the gait start"], lines["robot frame at the gait start"]
    offset = math.hypot(frame.get_xdata()[0] - trunk.get_xdata()[0], frame.get_ydata()[0] - trunk.get_ydata()[0])
    assert 0.15 < offset < 0.25  # half the Go1's shoulder-to-shoulder length
    assert math.hypot(ref.get_xdata()[0] - d["x"][i0], ref.get_ydata()[0] - d["y"][i0]) < 0.01
    assert f"{offset:.2f} m from the trunk centre" in " ".join(t.get_text() for t in fig.texts)

    # gait diagram: per leg the contact bars; all four feet down while standing, a trot after
    ax = figs["gait.png"].axes[0]
    assert len(ax.collections) == 8
    t_gait = d["t"][np.argmax(np.isin(d["mode"], lcm_names.GAIT_MODES))]
    for leg in range(4):
        bars = plot_log.contact_intervals(d["t"], d["contact"][:, leg])
        first_start, first_width = bars[0]
        assert first_start <= 2.0 and first_start + first_width > t_gait - 0.01  # stood on it
        assert len([b for b in bars if b[0] > t_gait]) >= 8  # about one stance per step (1 Hz+)
        paths = ax.collections[2 * leg].get_paths()
        assert len(paths) == len(bars)

    # timing: a non-realtime run logs no compute time: a text panel says so, no histogram of zeros
    ax = figs["timing.png"].axes[0]
    assert not plot_log.timing_logged(d) and "NOT LOGGED" in ax.get_title()
    assert not ax.patches
    assert "timing not logged: run with --realtime or --log-timing" in [t.get_text() for t in ax.texts]


def test_plot_timing_histogram_of_a_timed_run(exe, tmp_path):
    """--log-timing: the histogram counts every tick once, with the 1 ms tick budget drawn."""
    log, summary = _sim(exe, tmp_path, "--duration", "2", "--log-timing")
    d = plot_log.load(log)
    assert plot_log.timing_logged(d) and len(d["t"]) == summary["ticks"] == 2000
    fig = plot_log.plot_timing(d, tmp_path / "timing.png")
    ax = fig.axes[0]
    counts = [p.get_height() for p in ax.patches]
    assert sum(counts) == len(d["t"])
    assert ax.get_xscale() == "log" and ax.get_xlabel() == "compute time [us]" and ax.get_ylabel() == "ticks"
    budget = [ln for ln in ax.get_lines() if ln.get_label().startswith("tick budget")]
    assert len(budget) == 1 and budget[0].get_xdata()[0] == 1000.0
    assert max(p.get_x() + p.get_width() for p in ax.patches) > 1000.0  # the budget is on the axis
    assert f"({len(d['t'])} ticks" in ax.get_title()
    # the same log as SVG and PDF figures
    for fmt, magic in (("svg", b"<?xml"), ("pdf", b"%PDF")):
        assert plot_log.run([str(log), "--out", str(tmp_path / fmt), "--format", fmt]) == 0
        files = sorted(f.name for f in (tmp_path / fmt).iterdir())
        assert files == sorted(n.replace(".png", "." + fmt) for n in plot_log.figures_for(d))
        assert all((tmp_path / fmt / f).read_bytes().startswith(magic) for f in files)


def test_plot_fig8_of_a_suspended_run(suspended, tmp_path):
    log, summary, d, events = suspended
    fig = plot_log.plot_foot_bezier(d, tmp_path / "foot_bezier.png")
    assert (tmp_path / "foot_bezier.png").stat().st_size > 10_000
    assert len(fig.axes) == 8
    for leg in range(4):
        xz, yz = fig.axes[leg], fig.axes[4 + leg]
        assert xz.get_xlabel() == "x [m]" and yz.get_xlabel() == "y [m]" and xz.get_ylabel() == "z [m]"
        ref, foot = _data_lines(xz)
        rx, rz = np.asarray(ref.get_xdata()), np.asarray(ref.get_ydata())
        assert 0.1 <= np.ptp(rx) < 0.17  # step length d = 0.1 m (the swing bulges a little beyond it)
        assert np.ptp(rz) == pytest.approx(0.06, abs=0.015)  # the step height h = 0.06 m
        ex = np.abs(rx - foot.get_xdata()).max()
        ez = np.abs(rz - foot.get_ydata()).max()
        assert ex < 0.02 and ez < 0.02  # the suspended foot follows the Bezier step
        ry = np.asarray(_data_lines(yz)[0].get_xdata())
        assert np.ptp(ry) < 1e-3  # frontal step: no sideways motion in the reference


def _one_line_error(r, text):
    """The tool exited 2 with a message (its last line) naming the problem, and no traceback."""
    assert r.returncode == 2, r.stdout + r.stderr
    assert "Traceback" not in r.stderr and text in r.stderr.strip().splitlines()[-1], r.stderr


def _tool(*args):
    return subprocess.run([sys.executable, "-m", "quadctl", *map(str, args)], capture_output=True, text=True,
                          timeout=120, cwd=REPO, env=tool_env())


def test_plot_bad_input(trot, tmp_path):
    log = trot[0]
    assert plot_log.run([str(tmp_path / "missing.lcm")]) == 2
    (tmp_path / "junk.lcm").write_bytes(b"not an lcm log at all" * 10)
    assert plot_log.run([str(tmp_path / "junk.lcm"), "--out", str(tmp_path)]) == 2
    (tmp_path / "a_file").write_text("x")
    _one_line_error(_tool("plot", log, "--out", tmp_path / "a_file"), "exists and is not a folder")
    _one_line_error(_tool("plot", log, "--out", "/proc/nope/figs"), "No such file or directory")
    _one_line_error(_tool("plot", log, "--format", "jpg"), "invalid choice: 'jpg'")


def test_a_log_cut_short_loads_fast_without_its_last_event(trot, tmp_path, capsys):
    """A killed run leaves a partial last event: the fast reader drops it (no fallback, no note)."""
    log, summary, d, events = trot
    raw = log.read_bytes()
    cut = tmp_path / "cut.lcm"
    cut.write_bytes(raw[:-100])
    d2, _ = plot_log.load_log(cut)
    assert "mismatch" not in capsys.readouterr().err
    n = len(d2["t"])
    assert len(d["t"]) - 2 <= n < len(d["t"])
    np.testing.assert_array_equal(d2["foot"], d["foot"][:n])


def _event_starts(raw):
    """Byte offsets of the events of an LCM log, walked here from the format (not lcm_log)."""
    starts, pos = [], 0
    while pos + 28 <= len(raw):
        assert raw[pos:pos + 4] == b"\xed\xa1\xda\x01"
        starts.append(pos)
        pos += 28 + int.from_bytes(raw[pos + 20:pos + 24], "big") + int.from_bytes(raw[pos + 24:pos + 28], "big")
    return starts


@pytest.mark.parametrize("damage", ["header", "channel_length", "garbage_at_the_end"])
def test_a_corrupt_log_is_an_error_naming_the_byte_for_every_reader(damage, trot, tmp_path):
    """lcm's EventLog stops (or skips bytes) at a damaged event; lcm_log's reader says where."""
    from quadctl import estimator_replay, replay
    raw = bytearray(trot[0].read_bytes())
    at = _event_starts(raw)[len(_event_starts(raw)) // 2]
    if damage == "header":
        raw[at:at + 4] = bytes(4)
    elif damage == "channel_length":
        raw[at + 20:at + 24] = (5000).to_bytes(4, "big")
    else:
        at = len(raw)
        raw += b"not an event" * 4
    bad = tmp_path / "bad.lcm"
    bad.write_bytes(bytes(raw))
    readers = (plot_log.load_log, lcm_log.read_messages, replay.load, lambda p: list(estimator_replay.ticks(p)))
    for read in readers:
        with pytest.raises(lcm_log.LogError, match=f"is corrupt: no .* at byte {at}$"):
            read(bad)
    _one_line_error(_tool("plot", bad, "--out", tmp_path), f"at byte {at}")


# ---- report -------------------------------------------------------------------------------------
def _images(html):
    imgs = re.findall(r"src='data:image/png;base64,([A-Za-z0-9+/=]+)'", html)
    return [base64.b64decode(b) for b in imgs]


def test_report_with_summary(trot, tmp_path):
    log, summary, d, events = trot
    out = tmp_path / "report.html"
    assert report.run([str(log), "--summary", str(log.parent / "summary.json"), "--out", str(out)]) == 0
    html = out.read_text()
    imgs = _images(html)
    assert len(imgs) == len(plot_log.figures_for(d, report.KEY_FIGURES)) == 7  # no estimate.png here
    assert all(i[:8] == b"\x89PNG\r\n\x1a\n" and len(i) > 10_000 for i in imgs)
    for label in ("duration", "distance travelled", "mean speed", "RMS path error", "falls", "faults",
                  "tick compute time, median"):
        assert f"<td>{label}" in html, label
    assert f"<td>{summary['rms_path_error']:.4g} m</td>" in html
    assert f"<td>{summary['distance']:.4g} m</td>" in html
    assert html.count("<tr><td>FR hip</td>") == 1 and "23.70" in html and "35.55" in html
    events_table = html.split("id='events'")[1].split("</table>")[0]
    assert events_table.count("<tr") == 1 + len(events) == 1 + summary["status_events"]
    assert "gait started" in events_table


def test_report_of_a_run_without_a_path(suspended, tmp_path):
    """A suspended (or command-mode) run has no path error: quadctl writes null, the report says n/a."""
    log, summary, d, events = suspended
    assert summary["rms_path_error"] is None
    out = tmp_path / "report.html"
    assert report.run([str(log), "--summary", str(log.parent / "summary.json"), "--out", str(out)]) == 0
    assert "<td>RMS path error</td><td>n/a" in out.read_text()


def test_report_metrics_from_log_match_the_summary(trot, tmp_path):
    log, summary, d, events = trot
    m = report.metrics_from_log(d, events)
    for k in ("distance", "displacement", "walk_time", "mean_speed", "rms_path_error"):
        assert m[k] == pytest.approx(summary[k], rel=1e-3, abs=1e-6), k
    assert m["falls"] == summary["falls"] == 0 and m["faults"] == 0
    # the log has each tick's torque, the summary the peak over every physics step
    assert np.all(np.asarray(m["peak_torque"]) <= np.asarray(summary["peak_torque"]) + 1e-6)
    assert np.all(np.asarray(m["peak_torque"]) > 0.8 * np.asarray(summary["peak_torque"]))
    assert m["ticks"] == summary["ticks"]
    # the lemniscate's lobes are beyond the step envelope (issue 16 item 9; without Eq. P1): the time capped, from
    # twist_planned, is at least what the velocity_capped events have counted so far
    counted = sum(int(e.text.split()[0]) for e in events if e.code == "velocity_capped")
    assert 0 < counted * 0.001 <= m["velocity_capped_time"] + 1e-9
    out = tmp_path / "r.html"
    assert report.run([str(log), "--out", str(out)]) == 0
    html = out.read_text()
    assert len(_images(html)) == 7
    assert "computed from the log" in html and "not logged" in html
    assert f"<td>{m['rms_path_error']:.4g} m</td>" in html
    assert f"<td>walking with the twist capped to the step envelope</td><td>{m['velocity_capped_time']:.4g} s" in html
    assert report.run([str(tmp_path / "missing.lcm")]) == 2


def test_report_bad_input(trot, tmp_path):
    log = trot[0]
    _one_line_error(_tool("report", log, "--out", tmp_path), "is a folder")
    _one_line_error(_tool("report", log, "--out", "/proc/nope/r.html"), "No such file or directory")
    cases = {'{"peak_torque": "abc"}': "'peak_torque' is not a list of 12 numbers",
             '{"peak_torque": [1, 2]}': "'peak_torque' is not a list of 12 numbers",
             '{"distance": "far"}': "'distance' is \"far\", not a number",
             '[1, 2]': "is not a JSON object",
             '{"ticks": 3': "Expecting ',' delimiter"}
    for i, (text, want) in enumerate(cases.items()):
        f = tmp_path / f"s{i}.json"
        f.write_text(text)
        _one_line_error(_tool("report", log, "--summary", f, "--out", tmp_path / "r.html"), want)
        assert not (tmp_path / "r.html").exists()
    _one_line_error(_tool("report", log, "--summary", tmp_path / "none.json"), "No such file or directory")


# ---- path designer ------------------------------------------------------------------------------
def _accepts(exe, path_file):
    r = subprocess.run([str(exe), "sim", "--no-lcm", "--quiet", "--duration", "4", "--path", str(path_file)],
                       capture_output=True, text=True, timeout=60)
    return r.returncode, r.stdout + r.stderr


def test_path_designer_lemniscate_loads_in_the_executable(exe, tmp_path, capsys):
    out = tmp_path / "lem.yaml"
    assert path_designer.run(["lemniscate", "--length", "1.5", "--angular-speed", "0.2", "--out", str(out)]) == 0
    text = out.read_text()
    assert "type: lemniscate" in text and "length: 1.5" in text and "from_start: true" in text
    assert "angular_speed: 0.2\n" in text  # --angular-speed is in rad/s
    assert (tmp_path / "lem.png").stat().st_size > 10_000
    rc, log = _accepts(exe, out)
    assert rc == 0, log


def test_path_designer_angles_in_degrees_as_send(tmp_path, monkeypatch):
    """--angular-speed-deg / --start-phase-deg / --start-angle-deg: the options of `send path`, the
    same numbers in the file as in the message send builds."""
    import yaml
    out = tmp_path / "lem.yaml"
    assert path_designer.run(["lemniscate", "--angular-speed-deg", "12", "--start-phase-deg", "45",
                              "--out", str(out), "--no-png"]) == 0
    spec = yaml.safe_load(out.read_text())
    assert spec["angular_speed"] == math.radians(12) and spec["start_phase"] == math.radians(45)
    t, p0, p1, p2, _ = commands.path_from_spec(
        {"type": "lemniscate", "from_start": True, "length": 2.0, "angular_speed": math.radians(12),
         "start_phase": math.radians(45)}, commands.load_max_velocity())
    assert (p1, p2) == (spec["angular_speed"], spec["start_phase"])
    args = commander.build_parser().parse_args(["path", "lemniscate", "--angular-speed-deg", "12",
                                                "--start-phase-deg", "45"])
    assert (args.angular_speed_deg, args.start_phase_deg) == (12.0, 45.0)
    # the defaults are those of send path: 15 deg/s from the centre crossing (90 deg)
    assert path_designer.run(["lemniscate", "--out", str(out), "--no-png"]) == 0
    spec = yaml.safe_load(out.read_text())
    assert spec["angular_speed"] == math.radians(15) and spec["start_phase"] == math.radians(90)
    assert path_designer.run(["circle", "--start-angle-deg", "90", "--out", str(out), "--no-png"]) == 0
    assert yaml.safe_load(out.read_text())["start_angle"] == math.radians(90)


def test_path_designer_rounded_waypoints(exe, tmp_path, capsys):
    out = tmp_path / "wp.yaml"
    pts = ["0,0", "1,0", "1,1", "0,1"]
    # sharp corners: the tangent turns at an infinite rate, shown, not a limit (the executable's rule)
    assert path_designer.run(["waypoints", "--points", *pts, "--out", str(out), "--no-png"]) == 0
    printed = capsys.readouterr().out
    assert "sharp corners at waypoints [1, 2]" in printed and "at most at 0.9 rad/s" in printed
    assert re.search(r"peak turn rate\s+inf\s+0.9000\s+rad/s\s+info", printed), printed
    out.unlink()
    # rounded with 0.3 m arcs at 0.2 m/s: turn rate 0.67 rad/s < 1 rad/s
    assert path_designer.run(["waypoints", "--points", *pts, "--speed", "0.2", "--corner-radius", "0.3",
                              "--out", str(out)]) == 0
    import yaml
    spec = yaml.safe_load(out.read_text())
    assert spec["type"] == "waypoints" and spec["speed"] == 0.2
    p = np.array(spec["points"])
    assert 10 < len(p) <= path_designer.MAX_WAYPOINTS
    # the arc of the first corner: points at 0.3 m from its centre (0.7, 0.3)
    arc = p[(p[:, 0] > 0.7 + 1e-9) & (p[:, 1] < 0.3 - 1e-9)]
    assert len(arc) >= 3 and np.allclose(np.hypot(arc[:, 0] - 0.7, arc[:, 1] - 0.3), 0.3, atol=1e-6)
    rate, sharp = path_designer.polyline_turn_rate(p, 0.2, 15.0)
    assert not sharp and rate == pytest.approx(0.2 / 0.3, rel=0.05)
    rc, log = _accepts(exe, out)
    assert rc == 0, log


# (designer arguments, the designer's exit status = the executable's with --path, 0 or 2 as 1)
AGREEMENT = {
    "square, sharp corners": (["waypoints", "--points", "0,0", "1,0", "1,1", "0,1", "0,0"], 0),
    "zigzag, 160 deg corners at 0.3 m/s": (["waypoints", "--speed", "0.3", "--points", "0,0", "1,0", "0.2,0.3",
                                            "1.2,0.6", "0,0.9"], 0),
    "a reversal": (["waypoints", "--points", "0,0", "1,0", "0,0"], 0),
    "rounded corners": (["waypoints", "--points", "0,0", "1,0", "1,1", "--corner-radius", "0.3"], 0),
    "circle turning too fast": (["circle", "--radius", "0.2", "--speed", "0.3"], 1),
    "circle within the limits": (["circle", "--radius", "0.5", "--speed", "0.3"], 0),
    "lemniscate, the paper's": (["lemniscate"], 0),
    "lemniscate turning too fast": (["lemniscate", "--length", "1", "--angular-speed-deg", "45"], 1),
    "waypoints too far": (["waypoints", "--points", "0,0", "200,0"], 1),
    "line too fast for either": (["line", "--speed", "0.6"], 1),
    # the robot faces the way it walks (Eq. 46): a path is walked at v_x, so the peak speed limit
    # is max_velocity[0] for both (the executable took hypot(vx, vy) = 0.47 m/s and trailed a 0.45
    # m/s line by 0.78 m RMS)
    "line between vx and hypot(vx, vy)": (["line", "--speed", "0.45"], 1),
}


@pytest.mark.parametrize("argv,designer", AGREEMENT.values(), ids=AGREEMENT.keys())
def test_the_designer_and_the_executable_agree(argv, designer, exe, tmp_path):
    """One check, one answer: a path the designer passes, `quadctl sim --path` accepts (and follows:
    the sharp corners too, with a small path error), one it fails, the executable refuses."""
    out = tmp_path / "p.yaml"
    assert path_designer.run([*argv, "--out", str(out), "--no-png", "--force"]) == designer
    rc, log = _accepts(exe, out)
    assert {0: 0, 2: 1}.get(rc) == designer, log


def test_a_path_with_sharp_corners_is_followed(exe, tmp_path):
    """What the executable does at a corner (body_motion.cpp, body_controller.cpp): the position
    follows the next segment at once, the heading turns at k_theta e_theta clamped to |omega_z|;
    the robot stays on its feet and close to the polyline."""
    out = tmp_path / "zigzag.yaml"
    assert path_designer.run(["waypoints", "--speed", "0.3", "--points", "0,0", "1,0", "0.2,0.3", "1.2,0.6",
                              "--out", str(out), "--no-png"]) == 0
    log, summary = _sim(exe, tmp_path / "run", "--gait", "trot", "--path", str(out), "--duration", "14")
    assert summary["falls"] == 0 and summary["rms_path_error"] < 0.08, summary
    d = plot_log.load(log)
    walking = np.isin(d["mode"], lcm_names.GAIT_MODES)
    assert np.abs(d["twist_cmd"][walking, 2]).max() <= 0.9 + 1e-9  # never faster than |omega_z|


def test_path_designer_fails_a_too_fast_path(exe, tmp_path):
    out = tmp_path / "fast.yaml"
    assert path_designer.run(["line", "--speed", "0.6", "--out", str(out), "--no-png"]) == 1  # > 0.36 m/s
    assert not out.exists()
    assert path_designer.run(["circle", "--radius", "0.2", "--speed", "0.3", "--out", str(out), "--no-png"]) == 1
    # --force writes it anyway (a valid path file), and the executable refuses it with the bridge's words:
    # every path source goes through the same check (turning at 1.5 rad/s, beyond |omega_z| 0.9 rad/s)
    assert path_designer.run(["circle", "--radius", "0.2", "--speed", "0.3", "--out", str(out), "--no-png",
                              "--force"]) == 1
    assert "radius: 0.2" in out.read_text()
    rc, log = _accepts(exe, out)
    assert rc == 2 and "path command: peak turn rate 1.5 rad/s exceeds the limit 0.9 rad/s" in log, log


@pytest.mark.parametrize("argv", [
    ["circle", "--radius", "-1"],
    ["circle", "--speed", "0"],
    ["lemniscate", "--angular-speed", "0"],
    ["line", "--speed", "nan"],
    ["waypoints", "--points", "0,0"],
    ["waypoints", "--points", "0,0", "a,b"],
    ["waypoints", "--points", "0,0", "0,0"],
    ["waypoints", "--points", "0,0", "1,0", "0,0", "--corner-radius", "0.2"],
    ["spiral"],
    [],
])
def test_path_designer_bad_input(tmp_path, argv, capsys):
    assert path_designer.run(argv + ["--out", str(tmp_path / "p.yaml"), "--no-png"] if argv and argv[0] != "spiral"
                             else argv) == 2
    assert not (tmp_path / "p.yaml").exists()


def test_path_designer_limits_come_from_the_config(tmp_path, repo):
    lim = path_designer.load_limits(repo / "models" / "go1" / "quadctl.yaml")
    assert lim == {"max_speed": 0.36, "max_turn_rate": 0.9, "max_velocity": (0.36, 0.3, 0.9)}
    bad = tmp_path / "c.yaml"
    bad.write_text("safety: {}\n")
    assert path_designer.run(["line", "--config", str(bad), "--out", str(tmp_path / "p.yaml")]) == 2
    assert math.isfinite(path_designer.analyse(__import__("quadctl")._core.LinePath(0.2), 2.0)["peak_speed"])


@pytest.mark.parametrize("argv,text", [
    (["lemniscate", "--marks", "inf"], "'inf' is not a finite number"),
    (["lemniscate", "--length", "inf"], "'inf' is not a finite number"),
    (["lemniscate", "--angular-speed-deg", "nan"], "'nan' is not a finite number"),
    (["circle", "--radius", "inf"], "'inf' is not a finite number"),
    (["circle", "--radius", "1e9"], "path.radius: value 1000000000.0 is out of range (0, 100]"),
    (["line", "--preview-time", "1e9"], "--preview-time must be in (0, 3600] s"),
    (["lemniscate", "--png", "{tmp}/x.txt"], "the preview must be a .png, .svg or .pdf file"),
    (["line", "--out", "/proc/nope/p.yaml", "--no-png"], "cannot write /proc/nope: No such file or directory"),
    (["line", "--png", "/proc/nope/p.png"], "cannot write /proc/nope: No such file or directory"),
    (["waypoints", "--points", "0,0", "1e9,0"], "path.points[1]"),
    (["waypoints", "--points", "0,0", "1,0", "1,1", "--corner-radius", "nan"], "'nan' is not a finite number"),
    (["waypoints", "--points", "0,0", "inf,1"], "'inf' is not a finite number"),
    (["lemniscate", "--angular-speed-deg", "15", "--angular-speed", "0.2"], "not allowed with"),
], ids=lambda v: " ".join(v) if isinstance(v, list) else None)
def test_path_designer_bad_values_exit_2_in_one_line(tmp_path, argv, text):
    argv = [a.format(tmp=tmp_path) for a in argv]
    if "--out" not in argv:
        argv += ["--out", str(tmp_path / "p.yaml")]
    _one_line_error(_tool("path", *argv), text)
    assert not (tmp_path / "p.yaml").exists() and not (tmp_path / "x.txt").exists()


def test_path_designer_caps_the_time_it_samples(tmp_path, capsys):
    """A nearly still path is checked over its first hour, not over 1e9 s."""
    out = tmp_path / "slow.yaml"
    assert path_designer.run(["waypoints", "--points", "0,0", "1,0", "--speed", "1e-9", "--out", str(out),
                              "--no-png"]) == 0
    assert f"in {path_designer.MAX_PREVIEW_TIME:.2f} s (shown and checked) (the first 3600 s of" \
        in capsys.readouterr().out
    # a timing dot every 1e300 s: one dot, at the start
    assert path_designer.run(["circle", "--marks", "1e300", "--out", str(out)]) == 0
    assert out.with_suffix(".png").stat().st_size > 10_000


def test_path_designer_applies_the_limits_of_send(exe, tmp_path, capsys, monkeypatch):
    """One check function: a path the designer passes, `send path --file` accepts; one it refuses
    (200 m away, more than the controller's 100 m), send refuses with the same message."""
    monkeypatch.setattr(discovery, "open_lcm", lambda url: pytest.fail("LCM opened"))
    out = tmp_path / "far.yaml"
    assert path_designer.run(["waypoints", "--points", "0,0", "200,0", "--out", str(out), "--no-png"]) == 1
    printed = capsys.readouterr()
    assert not out.exists() and "not written" in printed.err
    refusal = "path command: waypoint 1 is 200 m from the origin, more than the limit 100 m"
    assert re.search(r"send limits\s+FAIL .*: " + re.escape(refusal), printed.out), printed.out
    assert path_designer.run(["waypoints", "--points", "0,0", "200,0", "--out", str(out), "--no-png",
                              "--force"]) == 1
    capsys.readouterr()
    assert commander.run(["path", "--file", str(out)]) == 2
    assert refusal in capsys.readouterr().err
    # 99 m passes both
    assert path_designer.run(["waypoints", "--points", "0,0", "99,0", "--out", str(out), "--no-png"]) == 0
    assert re.search(r"send limits\s+ok", capsys.readouterr().out)
    t, p0, *_ = commands.load_path_file(out, commands.load_max_velocity())
    assert (t, p0) == (4, 0.2)
    # the check is the very function send uses
    calls = []
    real = commands.check_path_limits
    monkeypatch.setattr(commands, "check_path_limits", lambda p, lim: calls.append(lim) or real(p, lim))
    assert path_designer.run(["line", "--out", str(out), "--no-png"]) == 0
    assert calls == [(0.36, 0.3, 0.9)]
