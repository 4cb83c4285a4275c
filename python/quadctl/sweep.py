"""Parameter sweeps of `quadctl sim` on Ray: python -m quadctl sweep SPEC.yaml.

A sweep is a set of runs of the real executable (build/quadctl sim --no-lcm --quiet --summary),
one per point of a grid and per seeded random trial, run in parallel as Ray tasks (a local Ray by
default, ray.init(); --address for a cluster) with a progress line. Each run keeps its own folder
(runs/<id>/: summary.json, output.txt, result.json); the results table (results.csv, or
results.parquet with --format parquet) has one row per run: its parameters, its exit status and
its summary's figures. An interrupted sweep resumes: a run that completed (its result.json says
so) is not run again; one that failed or timed out is. The spec's figures (success-rate maps, a
figure against a parameter) are drawn from the table. docs/sweeps.md has the spec's format.

Spec (YAML):

    name: push_map                 # the output folder out/sweeps/NAME (--out to choose another)
    duration: 10                   # simulated seconds of every run (--duration)
    args: [--gait, trot, --velocity, "0.2", "0", "0"]   # the same for every run
    parameters:                    # a list: a grid axis; a mapping: drawn per trial
      force: [20, 40, 60]
      direction_deg: [0, 90, 180, 270]
      at: {uniform: [4.0, 4.5]}    # also {choice: [...]}, {integers: [LO, HI]} (both included)
    trials: 5                      # per grid point (default 1); `trial` is a parameter too
    seed: 1                        # the random draws: the same spec, the same runs
    command:                       # per run: each item one argument, {EXPR} replaced by its value
      - --push
      - "{at}:{force*cos(radians(direction_deg))},{force*sin(radians(direction_deg))},0:0.1"
    success: "falls == 0"          # over the summary's figures and the parameters (the default)
    figures:
      - {type: map, x: direction_deg, y: force, value: success}
      - {type: line, x: force, y: max_tilt}

Expressions know numbers, strings, the parameters, the run's summary fields (success only),
+ - * / // % **, comparisons, and/or/not, `x if c else y`, and abs min max round sqrt sin cos tan
atan2 radians degrees hypot pi e. Nothing else: a spec cannot run code.
"""
from __future__ import annotations

import argparse
import ast
import csv
import dataclasses
import hashlib
import itertools
import json
import math
import os
import pathlib
import shlex
import subprocess
import sys
import time

from .progress import Progress

REPO = pathlib.Path(__file__).resolve().parents[2]
DEFAULT_EXECUTABLE = REPO / "build" / "quadctl"

SPEC_KEYS = {"name", "duration", "args", "parameters", "trials", "seed", "command", "success", "figures",
             "timeout"}
DISTRIBUTIONS = ("uniform", "choice", "integers")
FIGURE_KEYS = {"map": {"type", "x", "y", "value", "title"}, "line": {"type", "x", "y", "group", "title"},
               "table": {"type", "x", "y", "value", "title"}}
RESULT_FILE = "result.json"


class SpecError(ValueError):
    """The sweep spec is malformed: the message names the key and what was wrong."""


# ---------------------------------------------------------------------------------------------------
# Expressions: a small, closed language over numbers (ast, evaluated node by node; no eval()).

_FUNCTIONS = {"abs": abs, "min": min, "max": max, "round": round, "sqrt": math.sqrt, "sin": math.sin,
              "cos": math.cos, "tan": math.tan, "atan2": math.atan2, "radians": math.radians,
              "degrees": math.degrees, "hypot": math.hypot}
_CONSTANTS = {"pi": math.pi, "e": math.e, "True": True, "False": False}
_BINARY = {ast.Add: lambda a, b: a + b, ast.Sub: lambda a, b: a - b, ast.Mult: lambda a, b: a * b,
           ast.Div: lambda a, b: a / b, ast.FloorDiv: lambda a, b: a // b, ast.Mod: lambda a, b: a % b,
           ast.Pow: lambda a, b: a ** b}
_COMPARE = {ast.Eq: lambda a, b: a == b, ast.NotEq: lambda a, b: a != b, ast.Lt: lambda a, b: a < b,
            ast.LtE: lambda a, b: a <= b, ast.Gt: lambda a, b: a > b, ast.GtE: lambda a, b: a >= b}


def parse_expression(text: str, where: str) -> ast.Expression:
    """The parsed expression, every node checked against the language above (SpecError if not)."""
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as e:
        raise SpecError(f"{where}: '{text}' is not an expression ({e.msg})") from None
    allowed = (ast.Expression, ast.Constant, ast.Name, ast.Load, ast.BinOp, ast.UnaryOp, ast.USub, ast.UAdd,
               ast.Not, ast.BoolOp, ast.And, ast.Or, ast.Compare, ast.IfExp, ast.Call, *_BINARY, *_COMPARE)
    for node in ast.walk(tree):
        if not isinstance(node, allowed):
            raise SpecError(f"{where}: '{text}': {type(node).__name__} is not allowed in a sweep expression")
        if isinstance(node, ast.Call) and not (isinstance(node.func, ast.Name) and node.func.id in _FUNCTIONS
                                               and not node.keywords):
            raise SpecError(f"{where}: '{text}': only the functions {', '.join(_FUNCTIONS)} can be called")
        if isinstance(node, ast.Constant) and not isinstance(node.value, (int, float, str)):
            raise SpecError(f"{where}: '{text}': constant {node.value!r} is not a number or a string")
    return tree


def evaluate(tree: ast.Expression, names: dict, where: str):
    def ev(n):
        if isinstance(n, ast.Expression):
            return ev(n.body)
        if isinstance(n, ast.Constant):
            return n.value
        if isinstance(n, ast.Name):
            if n.id in names:
                return names[n.id]
            if n.id in _CONSTANTS:
                return _CONSTANTS[n.id]
            raise SpecError(f"{where}: unknown name '{n.id}' (known: {', '.join(sorted(names))})")
        if isinstance(n, ast.BinOp):
            return _BINARY[type(n.op)](ev(n.left), ev(n.right))
        if isinstance(n, ast.UnaryOp):
            v = ev(n.operand)
            return -v if isinstance(n.op, ast.USub) else (+v if isinstance(n.op, ast.UAdd) else not v)
        if isinstance(n, ast.BoolOp):
            values = (ev(v) for v in n.values)
            return all(values) if isinstance(n.op, ast.And) else any(values)
        if isinstance(n, ast.Compare):
            left = ev(n.left)
            for op, right in zip(n.ops, n.comparators):
                r = ev(right)
                if not _COMPARE[type(op)](left, r):
                    return False
                left = r
            return True
        if isinstance(n, ast.IfExp):
            return ev(n.body) if ev(n.test) else ev(n.orelse)
        return _FUNCTIONS[n.func.id](*(ev(a) for a in n.args))  # ast.Call, checked by parse_expression
    try:
        return ev(tree)
    except SpecError:
        raise
    except (TypeError, ValueError, ZeroDivisionError, OverflowError) as e:
        raise SpecError(f"{where}: {e}") from None


def format_value(v) -> str:
    """A parameter's value as a command-line word: floats with 12 significant digits (cos(pi/2)
    prints 6.12323399574e-17, not 6.123233995736766e-17), bools as true/false (the config's)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return f"{v:.12g}"
    return str(v)


def split_template(text: str, where: str):
    """'a{x}b' -> ['a', tree(x), 'b']; '{{' and '}}' are literal braces."""
    parts, i, literal = [], 0, ""
    while i < len(text):
        c = text[i]
        if text.startswith("{{", i) or text.startswith("}}", i):
            literal += c
            i += 2
        elif c == "{":
            j = text.find("}", i)
            if j < 0:
                raise SpecError(f"{where}: '{text}' has a '{{' without its '}}'")
            parts += [literal, parse_expression(text[i + 1:j], where)]
            literal, i = "", j + 1
        elif c == "}":
            raise SpecError(f"{where}: '{text}' has a '}}' without its '{{'")
        else:
            literal += c
            i += 1
    return parts + [literal]


def render_template(parts, names, where) -> str:
    return "".join(p if isinstance(p, str) else format_value(evaluate(p, names, where)) for p in parts)


# ---------------------------------------------------------------------------------------------------
# The spec and its runs.

@dataclasses.dataclass
class Spec:
    name: str
    duration: float
    args: list
    grid: dict      # name -> list of values
    random: dict    # name -> (distribution, values)
    trials: int
    seed: int
    command: list   # of split templates
    success: ast.Expression
    success_text: str
    figures: list
    timeout: float
    path: pathlib.Path


@dataclasses.dataclass
class Run:
    run_id: str
    index: int
    parameters: dict
    argv: list  # after `quadctl sim`


def _number(v, where, integer=False):
    if isinstance(v, bool) or not isinstance(v, (int, float)) or (integer and not isinstance(v, int)):
        raise SpecError(f"{where}: expected {'a whole number' if integer else 'a number'}, got {v!r}")
    if not math.isfinite(v):
        raise SpecError(f"{where}: expected a finite number, got {v!r}")
    return v


def load_spec(path: pathlib.Path) -> Spec:
    import yaml
    try:
        raw = yaml.safe_load(path.read_text())
    except OSError as e:
        raise SpecError(f"cannot read the sweep spec {path}: {e.strerror}") from None
    except yaml.YAMLError as e:
        raise SpecError(f"{path} is not valid YAML: {e}") from None
    if not isinstance(raw, dict):
        raise SpecError(f"{path}: expected a mapping of {', '.join(sorted(SPEC_KEYS))}")
    unknown = set(raw) - SPEC_KEYS
    if unknown:
        raise SpecError(f"{path}: unknown key(s) {', '.join(sorted(map(str, unknown)))} "
                        f"(known: {', '.join(sorted(SPEC_KEYS))})")
    for key in ("name", "duration", "parameters"):
        if key not in raw:
            raise SpecError(f"{path}: '{key}' is required")
    name = raw["name"]
    if not isinstance(name, str) or not name or any(c in name for c in "/\\") or name.startswith("."):
        raise SpecError(f"name: expected a folder name (no '/'), got {name!r}")
    duration = _number(raw["duration"], "duration")
    if not 0 < duration <= 3600:
        raise SpecError(f"duration: expected 0 < seconds <= 3600, got {duration}")
    args = raw.get("args", [])
    if not isinstance(args, list) or not all(isinstance(a, (str, int, float)) for a in args):
        raise SpecError("args: expected a list of words, e.g. [--gait, trot]")
    args = [format_value(a) for a in args]
    for fixed in ("--duration", "--summary", "--log", "--lcm-url", "--realtime"):
        if fixed in args:
            raise SpecError(f"args: {fixed} is the sweep's (duration: key; runs are headless and not realtime)")
    params = raw["parameters"]
    if not isinstance(params, dict) or not params:
        raise SpecError("parameters: expected a mapping of at least one name to its values")
    grid, random = {}, {}
    for pname, values in params.items():
        where = f"parameters.{pname}"
        if not isinstance(pname, str) or not pname.isidentifier() or pname in _FUNCTIONS or pname in _CONSTANTS:
            raise SpecError(f"{where}: a parameter's name must be an identifier that is not a function "
                            "or constant of the expressions")
        if pname in ("trial", "run_id", "exit_code", "status", "wall_time", "success", "command"):
            raise SpecError(f"{where}: '{pname}' is a column of the results table; choose another name")
        if isinstance(values, list):
            if not values:
                raise SpecError(f"{where}: an empty list (a grid axis needs at least one value)")
            for v in values:
                if not isinstance(v, (int, float, str, bool)) or (isinstance(v, float) and not math.isfinite(v)):
                    raise SpecError(f"{where}: {v!r} is not a number, a string or a bool")
            grid[pname] = values
        elif isinstance(values, dict) and len(values) == 1 and next(iter(values)) in DISTRIBUTIONS:
            kind, vals = next(iter(values.items()))
            if kind == "choice":
                if not isinstance(vals, list) or not vals:
                    raise SpecError(f"{where}.choice: expected a non-empty list")
            else:
                if not isinstance(vals, list) or len(vals) != 2:
                    raise SpecError(f"{where}.{kind}: expected [LOW, HIGH]")
                lo, hi = (_number(v, f"{where}.{kind}", integer=kind == "integers") for v in vals)
                if lo > hi:
                    raise SpecError(f"{where}.{kind}: LOW {lo} > HIGH {hi}")
            random[pname] = (kind, vals)
        else:
            raise SpecError(f"{where}: expected a list (a grid axis) or one of "
                            f"{{uniform: [LO, HI]}}, {{choice: [...]}}, {{integers: [LO, HI]}}; got {values!r}")
    trials = raw.get("trials", 1)
    _number(trials, "trials", integer=True)
    if not 1 <= trials <= 100000:
        raise SpecError(f"trials: expected 1 to 100000, got {trials}")
    seed = raw.get("seed", 0)
    _number(seed, "seed", integer=True)
    if seed < 0:
        raise SpecError(f"seed: expected a whole number >= 0, got {seed}")
    command = raw.get("command", [])
    if not isinstance(command, list) or not all(isinstance(a, (str, int, float)) for a in command):
        raise SpecError("command: expected a list of words, each may hold {EXPR}")
    command = [split_template(format_value(a), f"command[{i}]") for i, a in enumerate(command)]
    success_text = raw.get("success", "falls == 0")
    if not isinstance(success_text, str):
        raise SpecError(f"success: expected an expression, got {success_text!r}")
    success = parse_expression(success_text, "success")
    timeout = _number(raw.get("timeout", max(120.0, 20 * duration)), "timeout")
    names = set(grid) | set(random) | {"trial"}
    for tmpl_i, parts in enumerate(command):
        for p in parts:
            if not isinstance(p, str):
                for n in ast.walk(p):
                    if isinstance(n, ast.Name) and n.id not in names and n.id not in _CONSTANTS \
                            and n.id not in _FUNCTIONS:
                        raise SpecError(f"command[{tmpl_i}]: unknown parameter '{n.id}' "
                                        f"(parameters: {', '.join(sorted(names))})")
    figures = raw.get("figures", [])
    if not isinstance(figures, list):
        raise SpecError("figures: expected a list")
    for i, f in enumerate(figures):
        where = f"figures[{i}]"
        if not isinstance(f, dict) or f.get("type") not in FIGURE_KEYS:
            raise SpecError(f"{where}: expected a mapping with type: {' or '.join(FIGURE_KEYS)}")
        bad = set(f) - FIGURE_KEYS[f["type"]]
        if bad:
            raise SpecError(f"{where}: unknown key(s) {', '.join(sorted(bad))}")
        for axis in ("x", "y") if f["type"] in ("map", "table") else ("x",):
            if f.get(axis) not in grid:
                raise SpecError(f"{where}.{axis}: expected a grid parameter ({', '.join(grid) or 'none'}), "
                                f"got {f.get(axis)!r}")
        if f["type"] == "line" and "y" not in f:
            raise SpecError(f"{where}.y: the figure to draw against {f['x']} (a summary field or success)")
        if "group" in f and f["group"] not in grid:
            raise SpecError(f"{where}.group: expected a grid parameter, got {f['group']!r}")
    return Spec(name, duration, args, grid, random, trials, seed, command, success, success_text, figures,
                timeout, path)


def draw(kind, vals, rng):
    if kind == "uniform":
        return float(rng.uniform(vals[0], vals[1]))
    if kind == "integers":
        return int(rng.integers(vals[0], vals[1], endpoint=True))
    return vals[int(rng.integers(len(vals)))]


def expand(spec: Spec) -> list[Run]:
    """Every run of the spec, in a fixed order: grid points (the parameters' order, the last one
    fastest) × trials. Trial k of grid point g draws from numpy's generator seeded with
    (seed, g, k): the same spec gives the same runs, whatever runs first or was done already."""
    import numpy as np
    runs = []
    points = list(itertools.product(*spec.grid.values())) if spec.grid else [()]
    for g, point in enumerate(points):
        for trial in range(spec.trials):
            rng = np.random.default_rng([spec.seed, g, trial])
            params = dict(zip(spec.grid, point))
            params.update({n: draw(kind, vals, rng) for n, (kind, vals) in spec.random.items()})
            params["trial"] = trial
            argv = [*spec.args, "--duration", format_value(spec.duration)]
            argv += [render_template(parts, params, f"command[{i}]") for i, parts in enumerate(spec.command)]
            run_id = hashlib.sha256(json.dumps(argv).encode()).hexdigest()[:12]
            runs.append(Run(run_id, len(runs), params, argv))
    ids = [r.run_id for r in runs]
    if len(set(ids)) != len(ids):
        twins = [r for r in runs if ids.count(r.run_id) > 1][:2]
        raise SpecError(f"runs {twins[0].parameters} and {twins[1].parameters} have the same command "
                        f"({shlex.join(twins[0].argv)}): a parameter does not reach the command")
    return runs


# ---------------------------------------------------------------------------------------------------
# One run (a Ray task's body; also callable directly).

def run_one(executable: str, argv: list, run_dir: str, timeout: float) -> dict:
    """Runs `executable sim --no-lcm --quiet --summary run_dir/summary.json *argv`; writes
    run_dir/output.txt (its stdout and stderr) and run_dir/result.json (written last: a run is done
    when it is there). Returns the result."""
    d = pathlib.Path(run_dir)
    d.mkdir(parents=True, exist_ok=True)
    summary = d / "summary.json"
    summary.unlink(missing_ok=True)
    cmd = [executable, "sim", "--no-lcm", "--quiet", "--summary", str(summary), *argv]
    t0 = time.monotonic()
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
        code, out, status = p.returncode, p.stdout + p.stderr, "ok" if p.returncode == 0 else "failed"
    except subprocess.TimeoutExpired as e:
        code, status = None, "timeout"
        out = f"{e.stdout or ''}{e.stderr or ''}\n[sweep] killed after {timeout} s"
    except OSError as e:
        code, out, status = None, f"[sweep] cannot start {executable}: {e.strerror}", "failed"
    wall = time.monotonic() - t0
    (d / "output.txt").write_text(out if isinstance(out, str) else out.decode(errors="replace"))
    result = {"argv": argv, "exit_code": code, "status": status, "wall_time": wall,
              "summary": json.loads(summary.read_text()) if status == "ok" and summary.exists() else None,
              "host": os.uname().nodename}
    if status == "ok" and result["summary"] is None:
        result["status"] = "failed"
    tmp = d / (RESULT_FILE + ".tmp")
    tmp.write_text(json.dumps(result))
    tmp.replace(d / RESULT_FILE)
    return result


def load_result(run_dir: pathlib.Path, argv) -> dict | None:
    try:
        r = json.loads((run_dir / RESULT_FILE).read_text())
    except (OSError, ValueError):
        return None
    return r if r.get("argv") == argv else None


# ---------------------------------------------------------------------------------------------------
# The results table.

def summary_columns(summary: dict) -> dict:
    """The summary's scalar figures, and for its per-joint lists their total (saturated_ticks) or
    largest value (peak_torque): one flat row."""
    row = {}
    for k, v in (summary or {}).items():
        if v is None or isinstance(v, (bool, int, float, str)):  # None: a figure this run has not
            row[k] = v
        elif isinstance(v, list) and v and all(isinstance(x, (int, float)) for x in v):
            if k.endswith("_ticks") or k.endswith("_count"):
                row[f"{k}_total"] = sum(v)
            else:
                row[f"{k}_max"] = max(v)
    return row


def result_row(spec: Spec, run: Run, result: dict) -> dict:
    row = {"run_id": run.run_id, **run.parameters, "status": result["status"],
           "exit_code": result["exit_code"], "wall_time": round(result["wall_time"], 3)}
    figures = summary_columns(result.get("summary"))
    if result["status"] == "ok":
        names = {**figures, **run.parameters}
        row["success"] = bool(evaluate(spec.success, names, "success"))
    else:
        row["success"] = None
    row.update({k: v for k, v in figures.items() if k not in row})
    row["command"] = shlex.join(run.argv)
    return row


def write_table(rows: list[dict], path: pathlib.Path, fmt: str):
    columns = list(dict.fromkeys(k for r in rows for k in r))
    if fmt == "parquet":
        import pyarrow as pa
        import pyarrow.parquet as pq
        pq.write_table(pa.Table.from_pylist([{c: r.get(c) for c in columns} for r in rows]), path)
        return
    with path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=columns)
        w.writeheader()
        w.writerows({c: ("" if r.get(c) is None else r.get(c)) for c in columns} for r in rows)


def read_table(path: pathlib.Path) -> list[dict]:
    """The results table back as rows (numbers as numbers), from CSV or Parquet."""
    if path.suffix == ".parquet":
        import pyarrow.parquet as pq
        return pq.read_table(path).to_pylist()

    def value(s):
        if s == "":
            return None
        if s in ("True", "False"):
            return s == "True"
        for t in (int, float):
            try:
                return t(s)
            except ValueError:
                pass
        return s
    with path.open(newline="") as f:
        return [{k: value(v) for k, v in r.items()} for r in csv.DictReader(f)]


# ---------------------------------------------------------------------------------------------------
# Figures.

def _figure_value(row, key):
    v = row.get(key)
    return None if v is None or v == "" else float(v)


def markdown_table(spec: Spec, rows: list[dict], f: dict) -> str:
    """A Markdown table: a row per value of f["y"], a column per value of f["x"]; a cell is the success
    count of its runs ("19/20 (95 %)") or a figure's mean over them ("-" when none completed)."""
    key = f.get("value", "success")
    xs, ys = spec.grid[f["x"]], spec.grid[f["y"]]
    lines = [f"| {f['y']} | " + " | ".join(format_value(x) for x in xs) + " |", "|---" * (len(xs) + 1) + "|"]
    for yv in ys:
        cells = []
        for xv in xs:
            vals = [_figure_value(r, key) for r in rows if r.get(f["x"]) == xv and r.get(f["y"]) == yv]
            vals = [v for v in vals if v is not None]
            if not vals:
                cells.append("-")
            elif key == "success":
                k = int(sum(vals))
                cells.append(f"{k}/{len(vals)} ({100 * k / len(vals):.0f} %)")
            else:
                cells.append(f"{sum(vals) / len(vals):.3g}")
        lines.append(f"| {format_value(yv)} | " + " | ".join(cells) + " |")
    title = f.get("title", f"{'success' if key == 'success' else key}: {f['y']} x {f['x']}")
    return f"{title}\n\n" + "\n".join(lines) + "\n"


def draw_figures(spec: Spec, rows: list[dict], out: pathlib.Path) -> list[pathlib.Path]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    written = []
    for f in spec.figures:
        if f["type"] == "table":
            path = out / f"table_{f['y']}_{f['x']}_{f.get('value', 'success')}.md"
            path.write_text(markdown_table(spec, rows, f))
            written.append(path)
            continue
        fig, ax = plt.subplots(figsize=(6.4, 4.8))
        if f["type"] == "map":
            xs, ys, key = spec.grid[f["x"]], spec.grid[f["y"]], f.get("value", "success")
            grid = np.full((len(ys), len(xs)), np.nan)
            counts = np.zeros_like(grid, dtype=int)
            for yi, yv in enumerate(ys):
                for xi, xv in enumerate(xs):
                    vals = [_figure_value(r, key) for r in rows if r.get(f["x"]) == xv and r.get(f["y"]) == yv]
                    vals = [v for v in vals if v is not None]
                    counts[yi, xi] = len(vals)
                    if vals:
                        grid[yi, xi] = float(np.mean(vals))
            rate = key == "success"
            im = ax.imshow(grid, origin="lower", aspect="auto", cmap="RdYlGn" if rate else "viridis",
                           vmin=0 if rate else None, vmax=1 if rate else None)
            for yi in range(len(ys)):
                for xi in range(len(xs)):
                    text = "-" if counts[yi, xi] == 0 else (
                        f"{grid[yi, xi] * 100:.0f}%" if rate else f"{grid[yi, xi]:.3g}")
                    shade = im.cmap(im.norm(grid[yi, xi])) if counts[yi, xi] else (1, 1, 1, 1)
                    dark = 0.299 * shade[0] + 0.587 * shade[1] + 0.114 * shade[2] < 0.5
                    ax.text(xi, yi, text, ha="center", va="center", fontsize=8, color="white" if dark else "black")
            ax.set_xticks(range(len(xs)), [format_value(v) for v in xs])
            ax.set_yticks(range(len(ys)), [format_value(v) for v in ys])
            ax.set_xlabel(f["x"])
            ax.set_ylabel(f["y"])
            fig.colorbar(im, ax=ax, label="success rate" if rate else key)
            title = f.get("title", f"{'success rate' if rate else key}: {f['y']} x {f['x']} "
                                   f"({spec.trials} trial{'s' if spec.trials > 1 else ''} a cell)")
            name = f"map_{f['y']}_{f['x']}_{key}.png"
        else:
            groups = spec.grid[f["group"]] if "group" in f else [None]
            for gv in groups:
                xs, means, stds = [], [], []
                for xv in spec.grid[f["x"]]:
                    vals = [_figure_value(r, f["y"]) for r in rows
                            if r.get(f["x"]) == xv and (gv is None or r.get(f["group"]) == gv)]
                    vals = [v for v in vals if v is not None]
                    if vals and not isinstance(xv, str):
                        xs.append(xv)
                        means.append(np.mean(vals))
                        stds.append(np.std(vals))
                label = None if gv is None else f"{f['group']} = {format_value(gv)}"
                ax.errorbar(xs, means, yerr=stds, marker="o", capsize=3, label=label)
            if "group" in f:
                ax.legend()
            ax.set_xlabel(f["x"])
            ax.set_ylabel(f["y"])
            ax.grid(True, alpha=0.3)
            title = f.get("title", f"{f['y']} against {f['x']} (mean and std over the runs)")
            name = f"line_{f['y']}_{f['x']}.png"
        ax.set_title(title, fontsize=10)
        fig.tight_layout()
        path = out / name
        fig.savefig(path, dpi=100)
        plt.close(fig)
        written.append(path)
    return written


# ---------------------------------------------------------------------------------------------------
# Ray.

def start_ray(address, workers):
    """ray.init(): a local Ray of `workers` CPUs on 127.0.0.1 (no dashboard), or the cluster at
    `address`. Returns the number of CPUs the runs can use."""
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")  # no usage report to the network
    import ray
    if address:
        ray.init(address=address, log_to_driver=False)
    else:
        ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False, _node_ip_address="127.0.0.1")
    return int(ray.cluster_resources().get("CPU", 0))


def execute(spec: Spec, runs: list[Run], out: pathlib.Path, executable: str, address, workers) -> dict:
    """Runs what is not done yet on Ray; returns {run_id: result} for every run."""
    results, pending = {}, []
    for r in runs:
        res = load_result(out / "runs" / r.run_id, r.argv)
        if res is not None and res["status"] == "ok":
            results[r.run_id] = res
        else:
            pending.append(r)
    skipped = len(results)
    if skipped:
        print(f"[sweep] {skipped} of {len(runs)} runs done already (resumed): {len(pending)} to run")
    failed = 0
    t0 = time.monotonic()
    if pending:
        try:
            import ray
        except ModuleNotFoundError:
            raise SpecError("the sweep runs on Ray, which is not installed here: bash tools/setup.sh --sweep") from None
        cpus = start_ray(address, workers)
        print(f"[sweep] {len(pending)} runs on {address or 'a local Ray'} ({cpus} CPUs, one a run; "
              f"Ray started in {time.monotonic() - t0:.1f} s)")
        t0 = time.monotonic()
        task = ray.remote(num_cpus=1)(run_one)
        futures = {task.remote(executable, r.argv, str(out / "runs" / r.run_id), spec.timeout): r for r in pending}
        bar = Progress(len(runs), "[sweep] runs", start=skipped)
        bar.update(len(results), f"{failed} failed")
        try:
            remaining = list(futures)
            while remaining:
                ready, remaining = ray.wait(remaining, num_returns=1)
                for fut in ready:
                    res = ray.get(fut)
                    results[futures[fut].run_id] = res
                    failed += res["status"] != "ok"
                bar.update(len(results), f"{failed} failed")
        finally:
            bar.close()
            ray.shutdown()
    elapsed = time.monotonic() - t0
    ran = len(runs) - skipped
    if ran:
        print(f"[sweep] {ran} runs in {elapsed:.1f} s: {ran / elapsed * 60:.1f} runs/min")
    return results


def run(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m quadctl sweep", description=__doc__.split("\n\n")[0],
                                epilog="The spec's format: docs/sweeps.md (and this module's docstring).")
    p.add_argument("spec", type=pathlib.Path, help="the sweep spec (YAML)")
    p.add_argument("--out", type=pathlib.Path, help="output folder (default out/sweeps/NAME)")
    p.add_argument("--address", help="a Ray cluster's address (default: start a local Ray); the executable "
                                     "must be at the same path on every node")
    p.add_argument("--workers", type=int, default=os.cpu_count(),
                   help="parallel runs of a local Ray (default: the CPU count, %(default)s)")
    p.add_argument("--executable", default=str(DEFAULT_EXECUTABLE), help="quadctl (default %(default)s)")
    p.add_argument("--format", choices=("csv", "parquet"), default="csv", help="the results table's format")
    p.add_argument("--dry-run", action="store_true", help="print the runs' commands and stop")
    a = p.parse_args(argv)
    if a.workers < 1:
        p.error(f"--workers: expected at least 1, got {a.workers}")
    try:
        spec = load_spec(a.spec)
        runs = expand(spec)
    except SpecError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    if a.dry_run:
        for r in runs:
            print(r.run_id, shlex.join([a.executable, "sim", *r.argv]))
        return 0
    if not (os.path.isfile(a.executable) and os.access(a.executable, os.X_OK)):
        print(f"error: the executable {a.executable} is not there (tools/setup.sh builds it)", file=sys.stderr)
        return 2
    out = a.out or REPO / "out" / "sweeps" / spec.name
    out.mkdir(parents=True, exist_ok=True)
    n_grid = math.prod(len(v) for v in spec.grid.values())
    print(f"[sweep] {spec.name}: {len(runs)} runs ({n_grid} grid points x {spec.trials} trials), "
          f"{spec.duration:g} s each, into {out}")
    try:
        results = execute(spec, runs, out, a.executable, a.address, a.workers)
    except SpecError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("\n[sweep] interrupted: the runs done are kept; run the same command again to resume",
              file=sys.stderr)
        return 130
    try:
        rows = [result_row(spec, r, results[r.run_id]) for r in runs]
    except SpecError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    table = out / f"results.{a.format}"
    write_table(rows, table, a.format)
    figures = draw_figures(spec, rows, out)
    bad = [r for r in rows if r["status"] != "ok"]
    ok = [r for r in rows if r["status"] == "ok"]
    rate = sum(bool(r["success"]) for r in ok) / len(ok) if ok else float("nan")
    print(f"[sweep] results: {table} ({len(rows)} rows); success ({spec.success_text}) {rate * 100:.1f} % "
          f"of {len(ok)} completed runs")
    for f in figures:
        print(f"[sweep] figure: {f}")
        if f.suffix == ".md":
            print(f.read_text())
    for r in bad[:5]:
        tail = (out / "runs" / r["run_id"] / "output.txt").read_text().strip().splitlines()[-1:] or [""]
        print(f"[sweep] run {r['run_id']} {r['status']} (exit {r['exit_code']}): {tail[0]}", file=sys.stderr)
    if bad:
        print(f"[sweep] {len(bad)} runs did not complete (their output: {out}/runs/ID/output.txt)", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(run())
