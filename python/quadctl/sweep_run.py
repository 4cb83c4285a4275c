"""The runs of a sweep: one run of the executable (a Ray task's body, also callable directly), and
all of a sweep's runs on Ray, resuming what completed before.
"""
from __future__ import annotations

import json
import os
import pathlib
import subprocess
import time

from . import input_files, safe_output
from .progress import Progress
from .sweep_spec import Run, Spec, SpecError

RESULT_FILE = "result.json"


def run_one(executable: str, argv: list, run_dir: str, timeout: float) -> dict:
    """Runs `executable sim --no-lcm --quiet --summary run_dir/summary.json *argv`; writes
    run_dir/output.txt (its stdout and stderr) and run_dir/result.json (written last: a run is done
    when it is there), both through safe_output (renamed into place). Returns the result. A stale
    summary.json is removed first only when it is a regular file: anything else there (a device, a
    FIFO) fails the run, saying so, and stays; a summary that does not read as JSON fails it too."""
    d = pathlib.Path(run_dir)
    d.mkdir(parents=True, exist_ok=True)
    summary = d / "summary.json"
    t0 = time.monotonic()
    code, summary_data = None, None
    try:
        safe_output.remove_regular(summary, "the run's summary")
    except safe_output.OutputError as e:
        out, status = f"[sweep] {e}", "failed"
    else:
        cmd = [executable, "sim", "--no-lcm", "--quiet", "--summary", str(summary), *argv]
        try:
            p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
            code, out, status = p.returncode, p.stdout + p.stderr, "ok" if p.returncode == 0 else "failed"
        except subprocess.TimeoutExpired as e:
            status = "timeout"
            out = f"{_text(e.stdout)}{_text(e.stderr)}\n[sweep] killed after {timeout} s"
        except OSError as e:
            out, status = f"[sweep] cannot start {executable}: {e.strerror}", "failed"
        if status == "ok" and os.path.lexists(summary):
            try:
                summary_data = input_files.load_json(summary, "the run's summary")
            except input_files.InputError as e:
                out = f"{out}\n[sweep] {e}"
    wall = time.monotonic() - t0
    safe_output.write_text(d / "output.txt", out, "the run's output")
    result = {"argv": argv, "exit_code": code, "status": status, "wall_time": wall,
              "summary": summary_data if isinstance(summary_data, dict) else None,
              "host": os.uname().nodename}
    if status == "ok" and result["summary"] is None:
        result["status"] = "failed"
    safe_output.write_text(d / RESULT_FILE, json.dumps(result), "the run's result")
    return result


def _text(out):
    return "" if out is None else out if isinstance(out, str) else out.decode(errors="replace")


def load_result(run_dir: pathlib.Path, argv) -> dict | None:
    """The result of a run done before (a regular result.json naming the same argv), else None."""
    path = run_dir / RESULT_FILE
    if not path.is_file():
        return None
    try:
        r = input_files.load_json(path, "a run's result")
    except input_files.InputError:
        return None
    return r if isinstance(r, dict) and r.get("argv") == argv and isinstance(r.get("status"), str) else None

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

