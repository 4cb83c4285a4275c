#!/usr/bin/env python3
"""Benchmark of python -m quadctl sweep: runs per minute with 1 and with 2 local Ray workers, and
the scaling between them, against the same runs one after the other without Ray (the baseline,
measured in the same invocation).

    .venv/bin/python tools/bench/bench_sweep.py [--runs N] [--duration S]

The runs: N seconds-long trots of build/quadctl sim (--velocity, k_x varied so that every run is
its own), each timed from the sweep's start to its last result (Ray's own start-up is reported
apart). Each measurement writes into a fresh folder, so nothing is resumed.
"""
import argparse
import pathlib
import subprocess
import sys
import tempfile
import time

REPO = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "python"))

from quadctl import sweep_run, sweep_spec  # noqa: E402

SPEC = """name: bench
duration: {duration}
args: [--standing, --gait, trot, --velocity, "0.2", "0", "0"]
parameters:
  k: {ks}
command: ["--set", "body_controller.k_x={{k}}"]
"""


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--runs", type=int, default=12, help="runs a measurement (default %(default)s)")
    p.add_argument("--duration", type=float, default=10.0, help="simulated seconds a run (default %(default)g)")
    a = p.parse_args()
    ks = [round(0.3 + 0.01 * i, 2) for i in range(a.runs)]
    quadctl = str(REPO / "build" / "quadctl")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        spec_path = tmp / "bench.yaml"
        spec_path.write_text(SPEC.format(duration=a.duration, ks=ks))
        runs = sweep_spec.expand(sweep_spec.load_spec(spec_path))
        t0 = time.monotonic()
        for r in runs:  # baseline: the same runs in a loop, no Ray
            res = sweep_run.run_one(quadctl, r.argv, str(tmp / "serial" / r.run_id), 600)
            assert res["status"] == "ok", res
        serial = time.monotonic() - t0
        print(f"serial loop (no Ray):   {a.runs} runs of {a.duration:g} s in {serial:6.1f} s: "
              f"{a.runs / serial * 60:5.1f} runs/min")
        rates = {}
        for workers in (1, 2):
            out = tmp / f"ray{workers}"
            t0 = time.monotonic()
            proc = subprocess.run([sys.executable, "-m", "quadctl", "sweep", str(spec_path), "--out", str(out),
                                   "--workers", str(workers), "--executable", quadctl],
                                  capture_output=True, text=True, check=True)
            total = time.monotonic() - t0
            line = next(x for x in proc.stdout.splitlines() if "runs/min" in x and "runs in" in x)
            seconds = float(line.split(" runs in ")[1].split(" s")[0])
            rates[workers] = a.runs / seconds * 60
            print(f"sweep, {workers} Ray worker{'s' if workers > 1 else ' '}: {a.runs} runs in {seconds:6.1f} s: "
                  f"{rates[workers]:5.1f} runs/min ({total:.1f} s with Ray's start and the table)")
        print(f"scaling 1 -> 2 workers: {rates[2] / rates[1]:.2f}x; 1 worker against the serial loop: "
              f"{rates[1] / (a.runs / serial * 60):.2f}x")


if __name__ == "__main__":
    main()
