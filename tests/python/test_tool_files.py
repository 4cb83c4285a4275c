"""The Python tools' files (issue 30, "Reliability II"): every output is written safely (a device
node or a FIFO in place, never renamed over or unlinked; a regular file atomically), two options
naming one file are refused by meaning, not by spelling, an empty name is refused, and every tool
answers a malformed input file (garbage, empty, a folder, endless, too big, a huge value, a log cut
short) with one line and exit 2.

The tables: OUTPUTS (tool x kind of output file), SAME_FILE and EMPTY_NAMES (tool x option), SLOTS x
BAD_INPUTS (every input file of every tool x every kind of bad file). A new tool gets its rows.
Device nodes are private: os.mknod in tmp_path (root only; the tests skip otherwise).
"""
from __future__ import annotations

import json
import os
import shutil
import stat
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from conftest import REPO, tool_env
from quadctl import input_files, safe_output, sweep_report, sweep_run, sweep_spec

PY = sys.executable
QUADCTL = REPO / "build" / "quadctl"
ROOT = os.geteuid() == 0
needs_root = pytest.mark.skipif(not ROOT, reason="a private device node needs root (os.mknod)")
NULL, ZERO, FULL = 3, 5, 7  # minor numbers of /dev/null, /dev/zero, /dev/full (major 1)


def mknod(path, minor=NULL):
    """A private copy of /dev/null (or /dev/zero, /dev/full) at path."""
    os.mknod(path, stat.S_IFCHR | 0o666, os.makedev(1, minor))
    return path


def is_char_device(path, minor=NULL):
    st = os.lstat(path)
    return stat.S_ISCHR(st.st_mode) and os.minor(st.st_rdev) == minor


def tool(*args, cwd=None, timeout=300):
    return subprocess.run([PY, "-m", "quadctl", *map(str, args)], capture_output=True, text=True,
                          timeout=timeout, cwd=cwd or REPO, env=tool_env())


def one_line_error(r, text=""):
    """Exit 2 with one line on stderr naming the problem; no traceback."""
    assert r.returncode == 2, f"exit {r.returncode}\n{r.stdout}\n{r.stderr}"
    lines = r.stderr.strip().splitlines()
    assert "Traceback" not in r.stderr and lines, r.stderr
    assert text in lines[-1], r.stderr


class FifoReader:
    """A FIFO at path with a reader thread that keeps what it reads (opened non-blocking, so a
    tool that never opens it does not hang the test)."""

    def __init__(self, path):
        self.path = path
        os.mkfifo(path)
        self.data = bytearray()
        self._stop = threading.Event()
        self._fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
        self._thread = threading.Thread(target=self._read, daemon=True)
        self._thread.start()

    def _read(self):
        started = False
        while True:
            try:
                chunk = os.read(self._fd, 1 << 16)
            except BlockingIOError:  # a writer, no data yet
                started = True
                time.sleep(0.005)
                continue
            if chunk:
                started = True
                self.data += chunk
            elif started or self._stop.is_set():  # the writer closed it (or the tool is done)
                if self._stop.is_set():
                    return
                started = False
                time.sleep(0.005)
            else:
                time.sleep(0.005)

    def close(self):
        self._stop.set()
        self._thread.join(5)
        os.close(self._fd)
        return bytes(self.data)


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """A 2 s trot run of build/quadctl sim: its log and summary."""
    assert QUADCTL.is_file(), "build/quadctl missing: run tools/setup.sh"
    d = tmp_path_factory.mktemp("run")
    r = subprocess.run([str(QUADCTL), "sim", "--no-lcm", "--quiet", "--gait", "trot", "--duration", "2",
                        "--log", str(d / "run.lcm"), "--summary", str(d / "summary.json")],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    return d / "run.lcm", d / "summary.json"


# ---- the helper itself -------------------------------------------------------------------------------
def test_a_new_file_gets_the_usual_mode_and_no_temporary_file_stays(tmp_path):
    out = tmp_path / "new.txt"
    mask = os.umask(0o022)
    try:
        safe_output.write_text(out, "hello")
    finally:
        os.umask(mask)
    assert out.read_text() == "hello" and stat.S_IMODE(out.stat().st_mode) == 0o644
    assert sorted(p.name for p in tmp_path.iterdir()) == ["new.txt"]


def test_a_regular_file_is_replaced_whole_keeping_its_mode_and_its_symlink(tmp_path):
    out = tmp_path / "out.txt"
    out.write_text("old")
    out.chmod(0o600)
    link = tmp_path / "link.txt"
    link.symlink_to(out)
    safe_output.write_text(link, "new")
    assert link.is_symlink() and out.read_text() == "new" and stat.S_IMODE(out.stat().st_mode) == 0o600
    # an error while writing leaves the old file whole, and no temporary file
    with pytest.raises(RuntimeError):
        with safe_output.writing(out) as tmp:
            tmp.write_text("half")
            raise RuntimeError("the writer failed")
    assert out.read_text() == "new"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link.txt", "out.txt"]


def test_folders_sockets_empty_names_and_missing_folders_are_refused(tmp_path):
    import socket
    sock = tmp_path / "s"
    with socket.socket(socket.AF_UNIX) as s:
        s.bind(str(sock))
        for path, text in ((tmp_path, "is a folder"), (sock, "is a socket"), ("", "an empty file name"),
                           (tmp_path / "no" / "x", "does not exist")):
            with pytest.raises(safe_output.OutputError, match=text):
                safe_output.write_text(path, "x", "--out")
        assert stat.S_ISSOCK(os.lstat(sock).st_mode)


@needs_root
def test_a_node_is_written_in_place_and_a_failure_leaves_it(tmp_path):
    node = mknod(tmp_path / "null")
    safe_output.write_bytes(node, b"x" * 100_000)
    assert is_char_device(node)
    full = mknod(tmp_path / "full", FULL)
    with pytest.raises(safe_output.OutputError, match="full'?: cannot write: No space left on device"):
        safe_output.write_bytes(full, b"x" * 100)
    assert is_char_device(full, FULL)
    with pytest.raises(safe_output.OutputError, match="not a regular file"):
        safe_output.remove_regular(node)
    assert is_char_device(node)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["full", "null"]


def test_a_fifo_is_written_in_place(tmp_path):
    fifo = FifoReader(tmp_path / "fifo")
    safe_output.write_bytes(fifo.path, b"y" * 300_000)
    assert fifo.close() == b"y" * 300_000
    assert stat.S_ISFIFO(os.lstat(fifo.path).st_mode)


def test_one_file_by_meaning(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "a").write_text("x")
    os.link(tmp_path / "a", tmp_path / "hard")
    (tmp_path / "sym").symlink_to("a")
    (tmp_path / "dir").symlink_to(tmp_path)
    for other in ("./a", tmp_path / "a", "hard", "sym", "dir/a", "dir/./sym"):
        assert safe_output.same_file("a", other), other
    for other in ("./new", tmp_path / "new", "dir/new"):  # not there yet
        assert safe_output.same_file("new", other), other
    assert not safe_output.same_file("a", "new") and not safe_output.same_file("new", "new2")
    with pytest.raises(safe_output.OutputError, match="--log a and --out ./hard name the same file"):
        safe_output.check_distinct([("--log", "a"), ("--x", None), ("--out", "./hard")])


# ---- every tool's outputs on a device node, a FIFO, /dev/full -----------------------------------
def _sweep_table(out):
    sweep_report.write_table([{"run_id": "r1", "a": 1, "success": True}], out, "csv")


def _sweep_figure(out):
    spec_file = out.parent / "spec.yaml"
    spec_file.write_text("name: t\nduration: 1\nparameters: {a: [1, 2]}\ncommand: ['--x={a}']\n"
                         "figures: [{type: line, x: a, y: distance}]\n")
    spec = sweep_spec.load_spec(spec_file)
    rows = [{"run_id": f"r{a}", "a": a, "status": "ok", "success": True, "distance": 0.5 * a} for a in (1, 2)]
    assert sweep_report.draw_figures(spec, rows, out.parent) == [out]


def _sweep_result(out):
    fake = out.parent.parent / "fake_quadctl"
    fake.write_text("#!/bin/sh\nwhile [ $# -gt 0 ]; do [ \"$1\" = --summary ] && echo '{\"falls\": 0}' > \"$2\";"
                    " shift; done\n")
    fake.chmod(0o755)
    r = sweep_run.run_one(str(fake), [], str(out.parent), 30)
    assert r["status"] == "ok" and r["summary"] == {"falls": 0}, r


# id -> (argv with {out} for the output, {dir} for its folder and {log} for the run's log, the output's
# name (a file the tool names in the folder it is given, or the name given), what the output starts
# with). Python-level rows (the sweep's files) are functions of the output path.
OUTPUTS = {
    "export --mcap": (["export", "{log}", "--mcap", "{out}"], "out.mcap", b"\x89MCAP0\r\n"),
    "report --out": (["report", "{log}", "--out", "{out}"], "out.html", b"<!DOCTYPE html>"),
    "plot --out DIR": (["plot", "{log}", "--out", "{dir}"], "path.png", b"\x89PNG"),
    "path --out": (["path", "line", "--out", "{out}", "--no-png"], "out.yaml", b"# written by"),
    "path --png": (["path", "line", "--out", "{dir}/p.yaml", "--png", "{out}"], "out.png", b"\x89PNG"),
    "bezier --out DIR": (["bezier", "--out", "{dir}"], "foot_motion.png", b"\x89PNG"),
    "replay --video": (["replay", "{log}", "--video", "{out}", "--start", "0.5", "--end", "0.6", "--size", "64x48",
                        "--workers", "1", "--quiet"], "out.mp4", b"\x00\x00\x00"),
    "replay --png-dir": (["replay", "{log}", "--png-every", "0.5", "--start", "0.5", "--end", "0.6", "--size",
                          "64x48", "--png-dir", "{dir}"], "replay_0000.500.png", b"\x89PNG"),
    "sweep results table": (_sweep_table, "results.csv", b"run_id,"),
    "sweep figure": (_sweep_figure, "line_distance_a.png", b"\x89PNG"),
    "sweep run result": (_sweep_result, "result.json", b"{"),
}


def _write_output(case, tmp_path, run, make):
    """Runs the OUTPUTS row `case` with its output made by make(path); returns (exit status,
    stderr, the output's path, what make returned)."""
    argv, name, head = OUTPUTS[case]
    folder = tmp_path / "out"
    folder.mkdir()
    out = folder / name
    made = make(out)
    if callable(argv):
        try:
            argv(out)
            return 0, "", out, made
        except (OSError, ValueError) as e:
            return 2, f"error: {e}", out, made
    args = [a.format(log=run[0], out=out, dir=folder) for a in argv]
    r = tool(*args, cwd=tmp_path)
    return r.returncode, r.stderr, out, made


@needs_root
@pytest.mark.parametrize("case", OUTPUTS)
def test_an_output_on_a_device_node_is_written_in_place(case, tmp_path, run):
    rc, err, out, _ = _write_output(case, tmp_path, run, mknod)
    assert rc == 0, err
    assert is_char_device(out), f"{out} is no longer a character device: {os.lstat(out)}"
    assert not [p for p in out.parent.iterdir() if ".tmp" in p.name]


@pytest.mark.parametrize("case", OUTPUTS)
def test_an_output_on_a_fifo_is_written_in_place(case, tmp_path, run):
    rc, err, out, fifo = _write_output(case, tmp_path, run, FifoReader)
    data = fifo.close()
    assert rc == 0, err
    assert stat.S_ISFIFO(os.lstat(out).st_mode), f"{out} is no longer a FIFO"
    assert data.startswith(OUTPUTS[case][2]) or OUTPUTS[case][2] in data[:16], data[:40]


@needs_root
@pytest.mark.parametrize("case", OUTPUTS)
def test_an_output_on_dev_full_fails_in_one_line_and_keeps_the_node(case, tmp_path, run):
    rc, err, out, _ = _write_output(case, tmp_path, run, lambda p: mknod(p, FULL))
    assert rc == 2, err
    assert "Traceback" not in err and "No space left on device" in err.strip().splitlines()[-1], err
    assert is_char_device(out, FULL)


def test_a_sweep_run_leaves_a_summary_that_is_not_a_regular_file(tmp_path):
    """A run folder's stale summary.json is unlinked only when it is a regular file."""
    d = tmp_path / "runs" / "r1"
    d.mkdir(parents=True)
    fifo = FifoReader(d / "summary.json")
    r = sweep_run.run_one("/bin/true", [], str(d), 30)
    fifo.close()
    assert r["status"] == "failed" and "not a regular file" in (d / "output.txt").read_text()
    assert stat.S_ISFIFO(os.lstat(d / "summary.json").st_mode)


# ---- one file by meaning, an empty name ----------------------------------------------------------
def _same_file_cases():
    """id -> function(tmp_path, run) -> argv: two of a tool's options naming one file."""
    def copy_log(tmp, run, name="run.lcm"):
        shutil.copy(run[0], tmp / name)
        return tmp / name
    return {
        "export log = --mcap via ./": lambda t, r: ["export", copy_log(t, r), "--mcap", "./run.lcm"],
        "export log = --mcap via a hard link": lambda t, r: (
            os.link(copy_log(t, r), t / "x.mcap"), ["export", "run.lcm", "--mcap", "x.mcap"])[1],
        "report log = --out via a symlink": lambda t, r: (
            copy_log(t, r), (t / "r.html").symlink_to("run.lcm"), ["report", "run.lcm", "--out", "r.html"])[2],
        "report --summary = --out via an absolute path": lambda t, r: (
            shutil.copy(r[1], t / "s.json"), ["report", r[0], "--summary", "s.json", "--out", t / "s.json"])[1],
        "path --out = --png, new, via ./": lambda t, r: ["path", "line", "--out", "p.png", "--png", "./p.png"],
        "path --out = --png, new, via an absolute path": lambda t, r: [
            "path", "line", "--out", "p.png", "--png", t / "p.png"],
        "path --out = --config via a symlinked folder": lambda t, r: (
            shutil.copytree(REPO / "models/go1", t / "go1"), (t / "d").symlink_to(t),
            ["path", "line", "--config", "go1/quadctl.yaml", "--out", "d/go1/quadctl.yaml", "--no-png"])[2],
        "replay log = --video via a symlink": lambda t, r: (
            copy_log(t, r), (t / "v.mp4").symlink_to("run.lcm"),
            ["replay", "run.lcm", "--video", "v.mp4", "--start", "0.5", "--end", "0.6", "--size", "64x48"])[2],
        "plot log = a figure": lambda t, r: (copy_log(t, r, "path.png"), ["plot", "path.png", "--out", "."])[1],
        "bezier --limits = a figure": lambda t, r: (
            (t / "foot_motion.png").write_text("peak_foot_speed: 5\n"),
            ["bezier", "--limits", "foot_motion.png", "--out", "."])[1],
        "sweep spec = the results table": lambda t, r: (
            (t / "results.csv").write_text("name: s\nduration: 0.2\nparameters: {a: [1]}\n"
                                          "command: ['--set=gait.step_height={0.05 + a * 0.0}']\n"),
            ["sweep", "results.csv", "--out", ".", "--workers", "1"])[1],
    }


SAME_FILE = _same_file_cases()


@pytest.mark.parametrize("case", SAME_FILE)
def test_two_options_naming_one_file_are_refused(case, tmp_path, run):
    argv = SAME_FILE[case](tmp_path, run)
    def files():
        return {str(p.relative_to(tmp_path)): p.read_bytes() if p.is_file() else None
                for p in tmp_path.rglob("*") if "/d/" not in str(p)}
    before = files()
    one_line_error(tool(*argv, cwd=tmp_path), "name the same file")
    after = files()
    assert after == before  # nothing written, nothing overwritten


EMPTY_NAMES = {
    "export LOG": ["export", "", "--mcap", "x.mcap"],
    "export --mcap": ["export", "{log}", "--mcap", ""],
    "export --urdf": ["export", "{log}", "--mcap", "x.mcap", "--urdf", ""],
    "report LOG": ["report", "", "--out", "r.html"],
    "report --out": ["report", "{log}", "--out", ""],
    "report --summary": ["report", "{log}", "--summary", "", "--out", "r.html"],
    "plot LOG": ["plot", ""],
    "plot --out": ["plot", "{log}", "--out", ""],
    "replay LOG": ["replay", "", "--video", "v.mp4"],
    "replay --video": ["replay", "{log}", "--video", ""],
    "replay --png-dir": ["replay", "{log}", "--png-every", "1", "--png-dir", ""],
    "replay --config": ["replay", "{log}", "--png-every", "1", "--config", ""],
    "replay-estimator LOG": ["replay-estimator", ""],
    "replay-estimator --config": ["replay-estimator", "{log}", "--config", ""],
    "path --out": ["path", "line", "--out", ""],
    "path --png": ["path", "line", "--png", ""],
    "path --config": ["path", "line", "--config", ""],
    "bezier --out": ["bezier", "--out", ""],
    "bezier --limits": ["bezier", "--limits", ""],
    "bezier --config": ["bezier", "--config", ""],
    "sweep SPEC": ["sweep", "", "--dry-run"],
    "sweep --out": ["sweep", "{spec}", "--out", ""],
    "send --file": ["send", "path", "--file", "", "--lcm-url", "memq://"],
    "send --config": ["send", "path", "--file", "{path}", "--config", "", "--lcm-url", "memq://"],
}


@pytest.mark.parametrize("case", EMPTY_NAMES)
def test_an_empty_file_name_is_refused(case, tmp_path, run):
    spec = tmp_path / "spec.yaml"
    spec.write_text("name: s\nduration: 0.2\nparameters: {a: [1]}\n"
                    "command: ['--set=gait.step_height={0.05 + a * 0.0}']\n")
    _good_files(tmp_path)
    argv = [a.format(log=run[0], spec=spec, path=tmp_path / "good_path.yaml") for a in EMPTY_NAMES[case]]
    r = tool(*argv, cwd=tmp_path)
    assert r.returncode == 2 and "empty" in r.stderr and "Traceback" not in r.stderr, r.stdout + r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["good_path.yaml", "spec.yaml"]


# ---- every input file of every tool x every kind of bad file --------------------------------------
HUGE = "x" * 200_000  # a value no message should quote whole


def _good_files(tmp):
    """Good inputs the rows need besides the bad one (a path file)."""
    (tmp / "good_path.yaml").write_text("type: line\nfrom_start: true\nspeed: 0.1\n")


# slot id -> (argv with {bad} for the bad file and {log}, {tmp}, what the slot reads: the kind of
# its file, for the bad files that depend on it)
SLOTS = {
    "sweep SPEC": (["sweep", "{bad}", "--dry-run"], "yaml"),
    "path --config": (["path", "line", "--no-png", "--out", "{tmp}/p.yaml", "--config", "{bad}"], "config"),
    "bezier --config": (["bezier", "--no-plots", "--config", "{bad}"], "config"),
    "bezier --limits": (["bezier", "--no-plots", "--limits", "{bad}"], "yaml"),
    "plot LOG": (["plot", "{bad}", "--out", "{tmp}/figs"], "log"),
    "report LOG": (["report", "{bad}", "--out", "{tmp}/r.html"], "log"),
    "report --summary": (["report", "{log}", "--summary", "{bad}", "--out", "{tmp}/r.html"], "json"),
    "export LOG": (["export", "{bad}", "--mcap", "{tmp}/x.mcap"], "log"),
    "export --urdf": (["export", "{log}", "--urdf", "{bad}", "--mcap", "{tmp}/x.mcap"], "urdf"),
    "replay LOG": (["replay", "{bad}", "--video", "{tmp}/v.mp4"], "log"),
    "replay --config": (["replay", "{log}", "--pose", "controller", "--config", "{bad}", "--video",
                         "{tmp}/v.mp4"], "config"),
    "replay-estimator LOG": (["replay-estimator", "{bad}"], "log"),
    "replay-estimator --config": (["replay-estimator", "{log}", "--config", "{bad}"], "config"),
    "send path --file": (["send", "path", "--file", "{bad}", "--lcm-url", "memq://"], "path"),
    "send --config": (["send", "path", "--file", "{tmp}/good_path.yaml", "--config", "{bad}", "--lcm-url",
                       "memq://"], "config"),
    "monitor --config": (["monitor", "--once", "--config", "{bad}", "--lcm-url", "memq://"], "config"),
    "teleop --config": (["teleop", "--config", "{bad}", "--lcm-url", "memq://"], "config"),
}

HUGE_VALUE = {  # a file of the slot's format whose one value is HUGE
    "yaml": f"name: {HUGE}\nduration: 1\nparameters: {{a: [1]}}\npeak_foot_speed: {HUGE}\n",
    "config": "the default configuration with safety.max_velocity[0] HUGE (_make_bad)",
    "json": json.dumps({"distance": HUGE}),
    "urdf": f"<robot name='{HUGE}'><joint name='j' type='{HUGE}'/></robot>",
    "path": f"type: {HUGE}\nspeed: 0.1\n",
    "log": None,
}


def _make_bad(kind, slot_kind, tmp, run):
    """The bad input file of `kind` for a slot reading `slot_kind`; None when it does not apply."""
    p = tmp / f"bad_{kind}"
    if kind == "garbage":
        p.write_bytes(np.random.default_rng(30).integers(0, 256, 4096, dtype=np.uint8).tobytes())
    elif kind == "empty":
        p.write_bytes(b"")
    elif kind == "folder":
        p.mkdir()
    elif kind == "endless":
        return "/dev/zero"
    elif kind == "missing":
        pass
    elif kind == "too_big":  # text (valid YAML/JSON) past the limit; logs are streamed, no limit
        if slot_kind == "log":
            return None
        p.write_text("[" + "1, " * (input_files.MAX_TEXT_BYTES // 2) + "1]\n" if slot_kind != "urdf" else
                     "<robot>" + " " * input_files.MAX_MODEL_BYTES + "</robot>")
    elif kind == "huge_value":
        if HUGE_VALUE[slot_kind] is None:
            return None
        if slot_kind == "config":  # the default configuration, one value of it HUGE, beside its model files
            folder = tmp / "go1"
            if not folder.exists():
                shutil.copytree(REPO / "models" / "go1", folder)
            p = folder / p.name
            text = (folder / "quadctl.yaml").read_text()
            assert "max_velocity: [0.36, 0.3, 0.9]" in text
            p.write_text(text.replace("max_velocity: [0.36, 0.3, 0.9]", f"max_velocity: [{HUGE}, 0.3, 0.9]"))
        else:
            p.write_text(HUGE_VALUE[slot_kind])
    elif kind == "deep":  # nested past the parsers' recursion
        if slot_kind == "log":
            return None
        p.write_text("<a>" * 100_000 if slot_kind == "urdf" else "[" * 200_000)
    elif kind == "log_cut_in_its_first_event":
        if slot_kind != "log":
            return None
        p.write_bytes(run[0].read_bytes()[:100])
    elif kind == "log_header_then_garbage":
        if slot_kind != "log":
            return None
        raw = run[0].read_bytes()
        p.write_bytes(raw[:28] + np.random.default_rng(1).integers(0, 256, 5000, dtype=np.uint8).tobytes())
    return p


BAD_INPUTS = ("garbage", "empty", "folder", "endless", "missing", "too_big", "huge_value", "deep",
              "log_cut_in_its_first_event", "log_header_then_garbage")

# In one process per slot: every bad input of the slot through quadctl.__main__.main, stderr
# captured at the file descriptor (lcm and the C++ write there too), memory capped at 1.5 GB
# (an unbounded read of /dev/zero ends there, in MemoryError, rather than filling the machine).
DRIVER = r"""
import contextlib, io, json, os, resource, sys, tempfile, traceback
resource.setrlimit(resource.RLIMIT_AS, (1536 << 20, 1536 << 20))
from quadctl.__main__ import main
results = {}
for name, argv in json.loads(sys.argv[1]).items():
    with tempfile.TemporaryFile("w+") as err:
        saved = os.dup(2)
        os.dup2(err.fileno(), 2)
        sys.stderr = io.TextIOWrapper(os.fdopen(os.dup(2), "wb"), write_through=True)
        try:
            with contextlib.redirect_stdout(io.StringIO()):
                rc = main(argv)
        except SystemExit as e:
            rc = e.code if isinstance(e.code, int) else 2
        except BaseException:
            traceback.print_exc()
            rc = "traceback"
        finally:
            sys.stderr.flush()
            sys.stderr = sys.__stderr__
            os.dup2(saved, 2)
            os.close(saved)
        err.seek(0)
        results[name] = [rc, err.read()]
print(json.dumps(results))
"""


@pytest.fixture(scope="module")
def bad_input_results(run, tmp_path_factory):
    cache = {}

    def results(slot):
        if slot not in cache:
            tmp = tmp_path_factory.mktemp("bad_" + slot.replace(" ", "_").replace("-", ""))
            _good_files(tmp)
            argv, slot_kind = SLOTS[slot]
            cases = {}
            for kind in BAD_INPUTS:
                bad = _make_bad(kind, slot_kind, tmp, run)
                if bad is not None:
                    cases[kind] = [a.format(bad=bad, log=run[0], tmp=tmp) for a in argv]
            r = subprocess.run([PY, "-c", DRIVER, json.dumps(cases)], capture_output=True, text=True, timeout=600,
                               cwd=tmp, env=tool_env(), stdin=subprocess.DEVNULL)
            assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
            cache[slot] = json.loads(r.stdout.strip().splitlines()[-1])
        return cache[slot]
    return results


def applies(kind, slot_kind):
    """Whether a kind of bad file is one for a slot (_make_bad makes it): the log kinds only for
    logs; a size limit, a huge value and deep nesting only for what is read whole."""
    if kind.startswith("log_"):
        return slot_kind == "log"
    if kind in ("too_big", "deep"):
        return slot_kind != "log"
    if kind == "huge_value":
        return HUGE_VALUE[slot_kind] is not None
    return True


@pytest.mark.parametrize("slot, kind", [(s, k) for s in SLOTS for k in BAD_INPUTS if applies(k, SLOTS[s][1])])
def test_a_bad_input_file_is_one_line_and_exit_2(slot, kind, bad_input_results):
    res = bad_input_results(slot)
    assert kind in res, f"{kind} was not made for a {SLOTS[slot][1]} file"
    rc, err = res[kind]
    lines = err.strip().splitlines()
    assert rc == 2 and len(lines) == 1 and "Traceback" not in err, f"exit {rc}:\n{err[-3000:]}"
    assert len(lines[0]) <= 500 and "x" * 120 not in lines[0], lines[0][:600]


# ---- a sweep spec of the right shape with odd values: SpecError, never another exception ----------
ODD = [None, True, -1, 1e308, float("nan"), "x" * 5000, [], [1], [[1]], {}, {"a": 1}, {"uniform": [1]},
       "{", "}", "{9 ** 9 ** 9}", "{'x' * 10 ** 9}", "{(((((((((1)))))))))}", "(" * 10_000]
GOOD_SPEC = {"name": "s", "duration": 1, "args": ["--gait", "trot"],
             "parameters": {"a": [1, 2], "b": {"uniform": [0, 1]}}, "trials": 2, "seed": 1,
             "command": ["--set=gait.step_height={0.05 + a * 0.001 + b * 0}"],
             "success": "falls == 0", "figures": [{"type": "map", "x": "a", "y": "a"}], "timeout": 30}


def _mutations():
    """(where, spec): GOOD_SPEC with one value, at the top or one level down, replaced by an odd one."""
    for key in GOOD_SPEC:
        for v in ODD:
            yield f"{key}={str(v)[:20]}", {**GOOD_SPEC, key: v}
    for v in ODD:
        yield f"parameters.a={str(v)[:20]}", {**GOOD_SPEC, "parameters": {"a": v}}
        yield f"parameters key={str(v)[:20]}", {**GOOD_SPEC, "parameters": {str(v): [1]}}
        yield f"figures[0]={str(v)[:20]}", {**GOOD_SPEC, "figures": [v]}
        for k in ("type", "x", "y", "value", "title", "group"):
            yield f"figures[0].{k}={str(v)[:20]}", {**GOOD_SPEC, "figures": [{**GOOD_SPEC["figures"][0], k: v}]}
        yield f"command[0]={str(v)[:20]}", {**GOOD_SPEC, "command": [v]}
        yield f"parameters.b.choice={str(v)[:20]}", {**GOOD_SPEC, "parameters": {"a": [1], "b": {"choice": v}}}


def test_a_spec_with_odd_values_is_a_spec_error_in_one_line(tmp_path):
    import yaml
    spec = tmp_path / "spec.yaml"
    for where, data in _mutations():
        spec.write_text(yaml.safe_dump(data))
        try:
            runs = sweep_spec.expand(sweep_spec.load_spec(spec))
            for r in runs[:3]:  # what the sweep does with a spec that passes
                sweep_report.result_row(sweep_spec.load_spec(spec), r, {"status": "ok", "exit_code": 0,
                                                                        "wall_time": 1.0, "summary": {"falls": 0}})
        except sweep_spec.SpecError as e:
            assert len(input_files.one_line(e)) <= 500 and "x" * 120 not in input_files.one_line(e), where
        except Exception as e:  # noqa: BLE001 - the point of the test
            pytest.fail(f"{where}: {type(e).__name__}: {str(e)[:300]}")
