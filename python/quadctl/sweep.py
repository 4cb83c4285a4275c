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
import math
import os
import pathlib
import shlex
import sys

from . import input_files, safe_output
from .arg_types import file_name
from .sweep_report import draw_figures, figure_files, result_row, write_table
from .sweep_run import execute
from .sweep_spec import SpecError, expand, load_spec

REPO = pathlib.Path(__file__).resolve().parents[2]
DEFAULT_EXECUTABLE = REPO / "build" / "quadctl"


def run(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m quadctl sweep", description=__doc__.split("\n\n")[0],
                                epilog="The spec's format: docs/sweeps.md (and this module's docstring).")
    p.add_argument("spec", type=file_name, help="the sweep spec (YAML, at most 1 MB)")
    p.add_argument("--out", type=file_name, help="output folder (default out/sweeps/NAME)")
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
        print(f"error: {input_files.one_line(e)}", file=sys.stderr)
        return 2
    if a.dry_run:
        for r in runs:
            print(r.run_id, shlex.join([a.executable, "sim", *r.argv]))
        return 0
    if not (os.path.isfile(a.executable) and os.access(a.executable, os.X_OK)):
        print(f"error: the executable {a.executable} is not there (tools/setup.sh builds it)", file=sys.stderr)
        return 2
    out = a.out or REPO / "out" / "sweeps" / spec.name
    table = out / f"results.{a.format}"
    try:  # the outputs: none of them the spec or the executable, not a folder or a socket
        safe_output.check_distinct([("SPEC", a.spec), ("--executable", a.executable), ("the results table", table),
                                    *((f"the figure {f.name}", f) for f in figure_files(spec, out))])
        if out.exists() and not out.is_dir():
            raise safe_output.OutputError(f"--out {out} exists and is not a folder")
        out.mkdir(parents=True, exist_ok=True)
        for f in (table, *figure_files(spec, out)):
            safe_output.check_output(f, "an output")
    except (OSError, ValueError) as e:  # OutputError is a ValueError
        print(f"error: {input_files.one_line(getattr(e, 'strerror', None) and f'{out}: {e.strerror}' or e)}",
              file=sys.stderr)
        return 2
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
    texts = {}
    try:
        write_table(rows, table, a.format)
        figures = draw_figures(spec, rows, out, texts)
    except (OSError, ValueError) as e:  # a full disk, a FIFO whose reader went away
        print(f"error: {input_files.one_line(getattr(e, 'strerror', None) or e)}", file=sys.stderr)
        return 2
    bad = [r for r in rows if r["status"] != "ok"]
    ok = [r for r in rows if r["status"] == "ok"]
    rate = sum(bool(r["success"]) for r in ok) / len(ok) if ok else float("nan")
    print(f"[sweep] results: {table} ({len(rows)} rows); success ({spec.success_text}) {rate * 100:.1f} % "
          f"of {len(ok)} completed runs")
    for f in figures:
        print(f"[sweep] figure: {f}")
        if f in texts:
            print(texts[f])
    for r in bad[:5]:
        print(f"[sweep] run {r['run_id']} {r['status']} (exit {r['exit_code']}): "
              f"{_last_line(out / 'runs' / r['run_id'] / 'output.txt')}", file=sys.stderr)
    if bad:
        print(f"[sweep] {len(bad)} runs did not complete (their output: {out}/runs/ID/output.txt)", file=sys.stderr)
        return 1
    return 0


def _last_line(path):
    """The last line of a run's output.txt (a regular file: the sweep wrote it), else ''."""
    if not path.is_file():
        return ""
    try:
        lines = input_files.read_text(path, limit=64 << 20).strip().splitlines()
    except input_files.InputError:
        return ""
    return input_files.brief_text(lines[-1]) if lines else ""


if __name__ == "__main__":
    from quadctl.tool_signals import stop_on_ctrl_c
    stop_on_ctrl_c()  # python -m quadctl.sweep: as python -m quadctl sweep does
    sys.exit(run())
