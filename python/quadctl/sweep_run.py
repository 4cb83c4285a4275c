"""The runs of a sweep: one run of the executable (a Ray task's body, also callable directly), and
all of a sweep's runs on Ray, resuming what completed before.
"""
from __future__ import annotations

import json
import os
import pathlib
import subprocess
import time

from .progress import Progress
from .sweep_spec import Run, Spec, SpecError

RESULT_FILE = "result.json"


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

