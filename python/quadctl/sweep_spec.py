"""The sweep spec of python -m quadctl sweep: its expressions, loading and checking it, and the runs
it expands to. The spec's format: sweep.py's docstring and docs/sweeps.md.
"""
from __future__ import annotations

import ast
import dataclasses
import hashlib
import itertools
import json
import math
import pathlib
import shlex

from .input_files import InputError, brief, brief_text, load_yaml

SPEC_KEYS = {"name", "duration", "args", "parameters", "trials", "seed", "command", "success", "figures",
             "timeout"}
DISTRIBUTIONS = ("uniform", "choice", "integers")
FIGURE_KEYS = {"map": {"type", "x", "y", "value", "title"}, "line": {"type", "x", "y", "group", "title"},
               "table": {"type", "x", "y", "value", "title"}}


class SpecError(ValueError):
    """The sweep spec is malformed: the message names the key and what was wrong."""


# ---------------------------------------------------------------------------------------------------
# Expressions: a small, closed language over numbers (ast, evaluated node by node; no eval()).

_FUNCTIONS = {"abs": abs, "min": min, "max": max, "round": round, "sqrt": math.sqrt, "sin": math.sin,
              "cos": math.cos, "tan": math.tan, "atan2": math.atan2, "radians": math.radians,
              "degrees": math.degrees, "hypot": math.hypot}
_CONSTANTS = {"pi": math.pi, "e": math.e, "True": True, "False": False}
MAX_RESULT = 10_000  # [digits or characters] of a value an expression makes (no 9 ** 9 ** 9)


def _mul(a, b):
    if isinstance(a, str) or isinstance(b, str):  # 'x' * 10 ** 9
        n, text = (b, a) if isinstance(a, str) else (a, b)
        if isinstance(n, int) and len(text) * n > MAX_RESULT:
            raise ValueError(f"a string of more than {MAX_RESULT} characters")
    return a * b


def _pow(a, b):
    if isinstance(a, int) and isinstance(b, int) and abs(a) > 1 and b * math.log10(abs(a)) > MAX_RESULT:
        raise ValueError(f"a number of more than {MAX_RESULT} digits")
    return a ** b


_BINARY = {ast.Add: lambda a, b: a + b, ast.Sub: lambda a, b: a - b, ast.Mult: _mul,
           ast.Div: lambda a, b: a / b, ast.FloorDiv: lambda a, b: a // b, ast.Mod: lambda a, b: a % b,
           ast.Pow: _pow}
_COMPARE = {ast.Eq: lambda a, b: a == b, ast.NotEq: lambda a, b: a != b, ast.Lt: lambda a, b: a < b,
            ast.LtE: lambda a, b: a <= b, ast.Gt: lambda a, b: a > b, ast.GtE: lambda a, b: a >= b}


def parse_expression(text: str, where: str) -> ast.Expression:
    """The parsed expression, every node checked against the language above (SpecError if not)."""
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as e:
        raise SpecError(f"{where}: {brief(text)} is not an expression ({e.msg})") from None
    except (RecursionError, MemoryError, ValueError):  # nested too deeply; a NUL character
        raise SpecError(f"{where}: {brief(text)} is not an expression that can be read") from None
    allowed = (ast.Expression, ast.Constant, ast.Name, ast.Load, ast.BinOp, ast.UnaryOp, ast.USub, ast.UAdd,
               ast.Not, ast.BoolOp, ast.And, ast.Or, ast.Compare, ast.IfExp, ast.Call, *_BINARY, *_COMPARE)
    for node in ast.walk(tree):
        if not isinstance(node, allowed):
            raise SpecError(f"{where}: {brief(text)}: {type(node).__name__} is not allowed in a sweep expression")
        if isinstance(node, ast.Call) and not (isinstance(node.func, ast.Name) and node.func.id in _FUNCTIONS
                                               and not node.keywords):
            raise SpecError(f"{where}: {brief(text)}: only the functions {', '.join(_FUNCTIONS)} can be called")
        if isinstance(node, ast.Constant) and not isinstance(node.value, (int, float, str)):
            raise SpecError(f"{where}: {brief(text)}: constant {brief(node.value)} is not a number or a string")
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
    except (TypeError, ValueError, ZeroDivisionError, OverflowError, RecursionError, MemoryError) as e:
        raise SpecError(f"{where}: {brief(str(e))[1:-1]}") from None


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
                raise SpecError(f"{where}: {brief(text)} has a '{{' without its '}}'")
            parts += [literal, parse_expression(text[i + 1:j], where)]
            literal, i = "", j + 1
        elif c == "}":
            raise SpecError(f"{where}: {brief(text)} has a '}}' without its '{{'")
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
        raise SpecError(f"{where}: expected {'a whole number' if integer else 'a number'}, got {brief(v)}")
    if not math.isfinite(v):
        raise SpecError(f"{where}: expected a finite number, got {brief(v)}")
    return v


def load_spec(path: pathlib.Path) -> Spec:
    """The spec of the file `path` (at most input_files.MAX_TEXT_BYTES, 1 MB), checked; SpecError
    naming the key (or the file: not there, not text, not YAML, too big) otherwise."""
    try:
        raw = load_yaml(path, "the sweep spec")
    except InputError as e:
        raise SpecError(str(e)) from None
    if not isinstance(raw, dict):
        raise SpecError(f"{path}: expected a mapping of {', '.join(sorted(SPEC_KEYS))}")
    unknown = set(raw) - SPEC_KEYS
    if unknown:
        raise SpecError(f"{path}: unknown key(s) {brief_text(', '.join(sorted(map(str, unknown))))} "
                        f"(known: {', '.join(sorted(SPEC_KEYS))})")
    for key in ("name", "duration", "parameters"):
        if key not in raw:
            raise SpecError(f"{path}: '{key}' is required")
    name = raw["name"]
    if not isinstance(name, str) or not name or any(c in name for c in "/\\") or name.startswith("."):
        raise SpecError(f"name: expected a folder name (no '/'), got {brief(name)}")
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
        where = f"parameters.{brief_text(pname)}"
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
                    raise SpecError(f"{where}: {brief(v)} is not a number, a string or a bool")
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
                            f"{{uniform: [LO, HI]}}, {{choice: [...]}}, {{integers: [LO, HI]}}; got {brief(values)}")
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
        raise SpecError(f"success: expected an expression, got {brief(success_text)}")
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
        if not isinstance(f, dict) or not isinstance(f.get("type"), str) or f["type"] not in FIGURE_KEYS:
            raise SpecError(f"{where}: expected a mapping with type: {' or '.join(FIGURE_KEYS)}")
        bad = set(f) - FIGURE_KEYS[f["type"]]
        if bad:
            raise SpecError(f"{where}: unknown key(s) {brief_text(', '.join(sorted(map(str, bad))))}")
        for k in ("y", "value", "title"):
            if k in f and not isinstance(f[k], str):
                raise SpecError(f"{where}.{k}: expected a name, got {brief(f[k])}")
        for axis in ("x", "y") if f["type"] in ("map", "table") else ("x",):
            if not isinstance(f.get(axis), str) or f[axis] not in grid:
                raise SpecError(f"{where}.{axis}: expected a grid parameter ({', '.join(grid) or 'none'}), "
                                f"got {brief(f.get(axis))}")
        if f["type"] == "line" and "y" not in f:
            raise SpecError(f"{where}.y: the figure to draw against {f['x']} (a summary field or success)")
        if "group" in f and (not isinstance(f["group"], str) or f["group"] not in grid):
            raise SpecError(f"{where}.group: expected a grid parameter, got {brief(f['group'])}")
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

