"""python -m quadctl sweep: the spec's checks, the runs it expands to, and a real sweep of
build/quadctl sim on a local Ray (results table equal to each run's summary, resume, figures)."""
import json
import math
import pathlib
import subprocess
import sys

import pytest

from conftest import REPO, tool_env
from quadctl import sweep_report, sweep_spec

QUADCTL = REPO / "build" / "quadctl"


def write_spec(tmp_path, text, name="spec.yaml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def spec_error(tmp_path, text):
    with pytest.raises(sweep_spec.SpecError) as e:
        sweep_spec.expand(sweep_spec.load_spec(write_spec(tmp_path, text)))
    return str(e.value)


BASE = "name: t\nduration: 2\n"


@pytest.mark.parametrize("text, words", [
    (BASE + "parameters: {a: [1]}\ncolour: red\n", ["unknown key", "colour"]),
    ("duration: 2\nparameters: {a: [1]}\n", ["'name' is required"]),
    ("name: ../x\nduration: 2\nparameters: {a: [1]}\n", ["name", "folder"]),
    (BASE.replace("2", "-1") + "parameters: {a: [1]}\n", ["duration"]),
    (BASE + "parameters: {a: []}\n", ["parameters.a", "empty"]),
    (BASE + "parameters: {a: {uniform: [3, 1]}}\n", ["parameters.a.uniform", "LOW 3 > HIGH 1"]),
    (BASE + "parameters: {a: {gauss: [0, 1]}}\n", ["parameters.a", "uniform"]),
    (BASE + "parameters: {a: {integers: [0.5, 2]}}\n", ["integers", "whole number"]),
    (BASE + "parameters: {cos: [1]}\n", ["parameters.cos", "identifier"]),
    (BASE + "parameters: {success: [1]}\n", ["column"]),
    (BASE + "parameters: {a: [1]}\ntrials: 0\n", ["trials"]),
    (BASE + "parameters: {a: [1]}\nargs: [--duration, '5']\n", ["--duration"]),
    (BASE + "parameters: {a: [1]}\ncommand: ['{b}']\n", ["command[0]", "unknown parameter 'b'"]),
    (BASE + "parameters: {a: [1]}\ncommand: ['{a'] \n", ["command[0]", "without"]),
    (BASE + "parameters: {a: [1]}\ncommand: [\"{__import__('os')}\"]\n", ["command[0]", "only the functions"]),
    (BASE + "parameters: {a: [1]}\ncommand: ['{a.real}']\n", ["Attribute", "not allowed"]),
    (BASE + "parameters: {a: [1]}\nsuccess: 'falls ='\n", ["success", "not an expression"]),
    (BASE + "parameters: {a: [1, 2]}\n", ["same command"]),  # a parameter that reaches no argument
    (BASE + "parameters: {a: [1]}\ncommand: ['{a}']\nfigures: [{type: map, x: a, y: b}]\n",
     ["figures[0].y", "grid parameter"]),
    (BASE + "parameters: {a: [1]}\ncommand: ['{a}']\nfigures: [{type: pie}]\n", ["figures[0]", "type"]),
])
def test_a_bad_spec_is_refused_naming_the_key(tmp_path, text, words):
    message = spec_error(tmp_path, text)
    for w in words:
        assert w in message, message


def test_the_cli_exits_2_with_the_message_and_no_traceback(tmp_path):
    spec = write_spec(tmp_path, BASE + "parameters: {a: []}\n")
    p = subprocess.run([sys.executable, "-m", "quadctl", "sweep", str(spec)], capture_output=True, text=True,
                       env=tool_env(), timeout=60)
    assert p.returncode == 2
    assert "parameters.a" in p.stderr and "Traceback" not in p.stderr
    p = subprocess.run([sys.executable, "-m", "quadctl", "sweep", str(tmp_path / "missing.yaml")],
                       capture_output=True, text=True, env=tool_env(), timeout=60)
    assert p.returncode == 2 and "cannot open the file: No such file" in p.stderr and "Traceback" not in p.stderr


def test_expansion_is_the_grid_times_the_trials_and_its_draws_are_seeded(tmp_path):
    text = BASE + """parameters:
  force: [20, 60]
  direction: [0, 90, 180]
  at: {uniform: [4.0, 4.5]}
  side: {choice: [left, right]}
  n: {integers: [1, 3]}
trials: 4
seed: 7
command:
  - --push
  - "{at}:{force*cos(radians(direction))},{force*sin(radians(direction))},0:0.1"
  - "{side}{n}"
"""
    runs = sweep_spec.expand(sweep_spec.load_spec(write_spec(tmp_path, text)))
    assert len(runs) == 2 * 3 * 4
    assert [r.parameters["trial"] for r in runs[:5]] == [0, 1, 2, 3, 0]
    assert runs[4].parameters["direction"] == 90 and runs[0].parameters["force"] == 20
    for r in runs:
        p = r.parameters
        assert 4.0 <= p["at"] <= 4.5 and p["side"] in ("left", "right") and p["n"] in (1, 2, 3)
        t, forces, duration = r.argv[r.argv.index("--push") + 1].split(":")
        assert float(t) == pytest.approx(p["at"], abs=1e-11) and duration == "0.1"
        fx, fy, fz = (float(v) for v in forces.split(","))
        assert fz == 0
        assert fx == pytest.approx(p["force"] * math.cos(math.radians(p["direction"])), abs=1e-9)
        assert fy == pytest.approx(p["force"] * math.sin(math.radians(p["direction"])), abs=1e-9)
        assert r.argv[-1] == f"{p['side']}{p['n']}"
        assert r.argv[:2] == ["--duration", "2"]
    assert len({r.run_id for r in runs}) == len(runs)
    again = sweep_spec.expand(sweep_spec.load_spec(write_spec(tmp_path, text)))
    assert [r.argv for r in again] == [r.argv for r in runs]
    other = sweep_spec.expand(sweep_spec.load_spec(write_spec(tmp_path, text.replace("seed: 7", "seed: 8"))))
    assert [r.parameters["at"] for r in other] != [r.parameters["at"] for r in runs]
    draws = [r.parameters["at"] for r in runs]
    assert max(draws) - min(draws) > 0.2  # spread over the range, not one value


# ---- limits: each at the value itself (accepted) and one step past it (refused) ------------------

def spec_with(**keys):
    """A spec that draws or sweeps `x` into the command, with `keys` (YAML text) over the base."""
    text = {"name": "t", "duration": "2", "parameters": "{x: [1]}", "command": "['{x}', '{trial}']", **keys}
    return "".join(f"{k}: {v}\n" for k, v in text.items())


def yaml_float(v):
    """v as YAML 1.1 (PyYAML) reads a float back exactly: with a point, and a signed exponent."""
    text = repr(float(v))
    return text if "e" not in text else f"{v:.17e}"


# (key, value, accepted): the spec's own limits (sweep_spec.load_spec, docs/sweeps.md)
SPEC_LIMITS = [
    ("duration", "3600", True), ("duration", yaml_float(math.nextafter(3600, math.inf)), False),
    ("duration", yaml_float(math.nextafter(0, 1)), True), ("duration", "0", False),
    ("trials", "1", True), ("trials", "0", False), ("trials", "100000", True), ("trials", "100001", False),
    ("seed", "0", True), ("seed", "-1", False),
    ("parameters", "{x: {uniform: [2.5, 2.5]}}", True),  # LOW == HIGH: one value
    ("parameters", f"{{x: {{uniform: [{yaml_float(math.nextafter(2.5, math.inf))}, 2.5]}}}}", False),
    ("parameters", "{x: {integers: [3, 3]}}", True), ("parameters", "{x: {integers: [4, 3]}}", False),
    ("parameters", "{x: {choice: [a]}}", True), ("parameters", "{x: {choice: []}}", False),
    ("parameters", "{x: [a]}", True), ("parameters", "{x: []}", False),
]


@pytest.mark.parametrize("key, value, accepted", SPEC_LIMITS, ids=[f"{k}={v}" for k, v, _ in SPEC_LIMITS])
def test_each_spec_limit_at_the_value_and_one_step_past(tmp_path, key, value, accepted):
    path = write_spec(tmp_path, spec_with(**{key: value}))
    if accepted:
        assert sweep_spec.load_spec(path)  # (the limits are load_spec's; expand() makes the runs)
    else:
        with pytest.raises(sweep_spec.SpecError, match=key):
            sweep_spec.load_spec(path)


# (distribution, the values it may give): over enough seeded draws every one of them comes out
# (both ends of an integer range: docs/sweeps.md says both are included) and nothing else does;
# a uniform range's draws stay within it and spread to both ends.
DRAWS = [
    ("{integers: [1, 3]}", {1, 2, 3}),
    ("{integers: [-2, 0]}", {-2, -1, 0}),
    ("{integers: [0, 1]}", {0, 1}),
    ("{integers: [7, 7]}", {7}),
    ("{choice: [a, b, c]}", {"a", "b", "c"}),
    ("{choice: [only]}", {"only"}),
    ("{uniform: [4.0, 4.5]}", (4.0, 4.5)),
    ("{uniform: [-1, 1]}", (-1.0, 1.0)),
]


@pytest.mark.parametrize("dist, values", DRAWS, ids=[d for d, _ in DRAWS])
def test_every_value_of_a_distribution_is_drawn_and_nothing_else(tmp_path, dist, values):
    trials = 400  # P(one of three values never drawn in 400) < 1e-69; and the draws are seeded
    path = write_spec(tmp_path, spec_with(parameters=f"{{x: {dist}}}", trials=str(trials), seed="11"))
    runs = sweep_spec.expand(sweep_spec.load_spec(path))
    drawn = [r.parameters["x"] for r in runs]
    assert len(drawn) == trials
    if isinstance(values, set):
        assert set(drawn) == values, sorted(set(drawn), key=str)
        assert all(type(v) is type(next(iter(values))) for v in drawn)
    else:
        lo, hi = values
        assert all(lo <= v <= hi for v in drawn), (min(drawn), max(drawn))
        assert min(drawn) < lo + 0.02 * (hi - lo) and max(drawn) > hi - 0.02 * (hi - lo), (min(drawn), max(drawn))
    assert [r.argv[-2] for r in runs] == [sweep_spec.format_value(v) for v in drawn]


def test_expressions_compute_and_refuse():
    names = {"falls": 0, "max_tilt": 0.3, "a": 2}
    ev = sweep_spec.evaluate

    def e(text):
        return ev(sweep_spec.parse_expression(text, "x"), names, "x")
    assert e("falls == 0 and max_tilt < 0.5") is True
    assert e("not (falls == 0) or a > 3") is False
    assert e("a ** 3 - 1 if a > 1 else 0") == 7
    assert e("hypot(3, 4) + abs(-1) + min(a, 5)") == 8
    assert e("0 < max_tilt <= 0.3") is True
    with pytest.raises(sweep_spec.SpecError, match="unknown name 'tilt'"):
        e("tilt > 0")
    with pytest.raises(sweep_spec.SpecError, match="division by zero"):
        e("a / 0")
    assert sweep_spec.format_value(60 * math.cos(math.radians(90))) == "3.67394039744e-15"
    assert sweep_spec.format_value(True) == "true" and sweep_spec.format_value(0.1) == "0.1"


@pytest.fixture(scope="module")
def real_sweep(tmp_path_factory):
    """A 2 x 2 sweep of the real executable on a local Ray with 2 workers: two gaits x two
    occupancies, one of which (1.5) the config loader refuses: two runs complete, two fail."""
    if not QUADCTL.exists():
        pytest.skip("build/quadctl is not built")
    d = tmp_path_factory.mktemp("sweep")
    spec = write_spec(d, """name: small
duration: 5
args: [--standing, --velocity, "0.15", "0", "0"]
parameters:
  gait: [walk, trot]
  occupancy: [0.8, 1.5]
command: ["--set", "gait.type={gait}", "--set", "gait.occupancy={occupancy}"]
success: "falls == 0 and distance > 0.05"
figures:
  - {type: map, x: gait, y: occupancy, value: success}
  - {type: line, x: occupancy, y: distance, group: gait}
  - {type: table, x: gait, y: occupancy, value: success}
  - {type: table, x: gait, y: occupancy, value: distance}
""")
    out = d / "out"

    def sweep_cli(*extra):
        return subprocess.run([sys.executable, "-m", "quadctl", "sweep", str(spec), "--out", str(out),
                               "--executable", str(QUADCTL), *extra], capture_output=True, text=True,
                              env=tool_env(), timeout=600)
    first = sweep_cli("--workers", "2")
    return spec, out, first, sweep_cli


def test_a_real_sweep_tables_every_run_with_its_summary(real_sweep):
    spec, out, first, _ = real_sweep
    assert first.returncode == 1, first.stdout + first.stderr  # two runs failed on purpose
    assert "4 runs on a local Ray (2 CPUs" in first.stdout, first.stdout
    assert "2 runs did not complete" in first.stderr
    assert "gait.occupancy" in first.stderr  # the refused run's own message is shown
    rows = sweep_report.read_table(out / "results.csv")
    assert len(rows) == 4
    assert [(r["gait"], r["occupancy"]) for r in rows] == [("walk", 0.8), ("walk", 1.5), ("trot", 0.8),
                                                           ("trot", 1.5)]
    for r in rows:
        run_dir = out / "runs" / r["run_id"]
        result = json.loads((run_dir / "result.json").read_text())
        if r["occupancy"] == 1.5:
            assert r["status"] == "failed" and r["exit_code"] == 2 and r["success"] is None
            assert "occupancy" in (run_dir / "output.txt").read_text()
            continue
        assert r["status"] == "ok" and r["exit_code"] == 0
        summary = json.loads((run_dir / "summary.json").read_text())
        assert result["summary"] == summary
        for k in ("distance", "falls", "rms_path_error", "sim_time", "final_mode", "allocations"):
            assert r[k] == summary[k], k
        assert r["saturated_ticks_total"] == sum(summary["saturated_ticks"])
        assert r["peak_torque_max"] == max(summary["peak_torque"])
        assert r["success"] == (summary["falls"] == 0 and summary["distance"] > 0.05)
        assert r["sim_time"] == 5
        assert f"gait.type={r['gait']}" in r["command"]
    assert sum(r["success"] is True for r in rows) == 2  # both gaits walked at 0.15 m/s
    for name in ("map_occupancy_gait_success.png", "line_distance_occupancy.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # the tables: a row per occupancy, a column per gait; the failed runs are "-"
    by = {(r["gait"], r["occupancy"]): r for r in rows}
    success = (out / "table_occupancy_gait_success.md").read_text().splitlines()
    assert success[2:] == ["| occupancy | walk | trot |", "|---|---|---|", "| 0.8 | 1/1 (100 %) | 1/1 (100 %) |",
                           "| 1.5 | - | - |"], success
    distance = (out / "table_occupancy_gait_distance.md").read_text().splitlines()
    assert distance[4] == f"| 0.8 | {by['walk', 0.8]['distance']:.3g} | {by['trot', 0.8]['distance']:.3g} |"
    assert "| 0.8 | 1/1 (100 %) | 1/1 (100 %) |" in first.stdout  # printed at the end


def test_a_rerun_resumes_only_what_did_not_complete(real_sweep):
    spec, out, _, sweep_cli = real_sweep
    rows = sweep_report.read_table(out / "results.csv")
    ok = [r for r in rows if r["status"] == "ok"]
    before = {r["run_id"]: (out / "runs" / r["run_id"] / "result.json").stat().st_mtime_ns for r in ok}
    (out / "runs" / ok[0]["run_id"] / "result.json").unlink()  # as if interrupted during that run
    again = sweep_cli("--workers", "1", "--format", "parquet")
    assert "1 of 4 runs done already (resumed): 3 to run" in again.stdout, again.stdout
    assert "(1 CPUs" in again.stdout
    assert (out / "runs" / ok[1]["run_id"] / "result.json").stat().st_mtime_ns == before[ok[1]["run_id"]]
    table = sweep_report.read_table(out / "results.parquet")
    assert [r["run_id"] for r in table] == [r["run_id"] for r in rows]
    for a, b in zip(table, rows):
        assert a["distance"] == b["distance"] and a["status"] == b["status"]  # deterministic runs


def test_dry_run_prints_the_commands(tmp_path):
    spec = write_spec(tmp_path, BASE + "parameters: {k: [0.3, 0.5]}\ncommand: ['--set', 'body_controller.k_x={k}']\n")
    p = subprocess.run([sys.executable, "-m", "quadctl", "sweep", str(spec), "--dry-run"], capture_output=True,
                       text=True, env=tool_env(), timeout=60)
    assert p.returncode == 0
    lines = p.stdout.splitlines()
    assert len(lines) == 2 and lines[0].endswith("sim --duration 2 --set body_controller.k_x=0.3")


def test_the_shipped_specs_load():
    for path in sorted(pathlib.Path(REPO / "tools" / "sweeps").glob("*.yaml")):
        assert sweep_spec.expand(sweep_spec.load_spec(path)), path
