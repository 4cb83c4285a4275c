#!/usr/bin/env python3
"""Benchmark of the log tools: time to load an LCM log (fast reader vs lcm_log's decoder) and to
write every figure of `python -m quadctl plot`.

    .venv/bin/python tools/bench/bench_plot.py [LOG] [--duration S]

Without LOG it first makes one with `build/quadctl sim --no-lcm --quiet --duration S`: by default a
60 s run logged at the full rate (every 1 kHz controller_state_t), the size of a long experiment.
Prints the log's size, the load times and the time to write every figure.
"""
import argparse
import pathlib
import subprocess
import sys
import tempfile
import time

REPO = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "python"))

from quadctl import lcm_log, plot_log  # noqa: E402


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("log", nargs="?", type=pathlib.Path)
    p.add_argument("--duration", type=float, default=60.0,
                   help="simulated seconds of the generated log (default %(default)g)")
    p.add_argument("--skip-slow", action="store_true", help="do not time lcm_log.controller_states")
    args = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        log = args.log
        if log is None:
            log = tmp / "run.lcm"
            t0 = time.perf_counter()
            subprocess.run([str(REPO / "build" / "quadctl"), "sim", "--no-lcm", "--quiet", "--duration",
                            str(args.duration), "--log", str(log)], check=True, stdout=subprocess.DEVNULL)
            print(f"generated {log.stat().st_size / 1e6:.1f} MB log ({args.duration:g} s sim) in "
                  f"{time.perf_counter() - t0:.2f} s")
        if args.log is not None:
            print(f"log {log}: {log.stat().st_size / 1e6:.1f} MB")
        t0 = time.perf_counter()
        d, events = plot_log.load_log(log)
        t_fast = time.perf_counter() - t0
        print(f"load (plot_log.load_log, controller_state_t + status only): {t_fast:.3f} s, "
              f"{len(d['t'])} states, {len(events)} events")
        if not args.skip_slow:
            t0 = time.perf_counter()
            lcm_log.controller_states(log)
            t_slow = time.perf_counter() - t0
            print(f"load (lcm_log.controller_states, lcm decoder):            {t_slow:.3f} s "
                  f"({t_slow / t_fast:.0f}x slower)")
        t0 = time.perf_counter()
        figs = plot_log.write_all(d, tmp / "fig")
        print(f"write all {len(figs)} figures (PNG, {plot_log.DPI} dpi, time series thinned to "
              f"{plot_log.MAX_POINTS} points): {time.perf_counter() - t0:.3f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
