#!/usr/bin/env python3
"""Benchmark of the ROS 2 bridge (python -m quadctl ros2): cmd_vel -> the controller's twist_cmd
latency, and the bridge's CPU use, at the default telemetry rate and at the full rate (every tick).

    .venv/bin/python tools/bench/bench_ros2_bridge.py [--samples N] [--rates 50,1000]

Needs the ROS 2 wheels (tools/setup.sh --ros2). Each run is a private network namespace
(quadctl.netns) with `quadctl sim --realtime` trotting in command mode, the bridge at one
--publish-rate and a probe process: it sends N twists (each a different vx, 20 a second) and
takes the time from its publish to the first controller_state_t whose twist_cmd carries it, heard
over LCM in the same process (one clock). The baseline run sends the same twists over LCM
directly, without the bridge: the difference is what ROS 2 and the bridge add. The bridge's CPU
is its user + system time over the sampling window (/proc/PID/stat), in % of one core; the probe
also counts the /odom messages it receives per second, and reads how often the bridge published
the state topics (its quadctl/status) per second of wall time.
"""
import argparse
import json
import os
import pathlib
import statistics
import subprocess
import sys
import time

REPO = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "python"))

from quadctl import netns  # noqa: E402
from quadctl.ros2 import environment  # noqa: E402

QUADCTL = str(REPO / "build" / "quadctl")
SIM = [QUADCTL, "sim", "--realtime", "--start", "passive", "--quiet", "--duration", "900",
       "--set", "controller.velocity_source=command", "--set", "safety.command_timeout=1.0"]


def probe(via: str, samples: int) -> None:
    """The probe (in the namespace): stand, trot, then `samples` twists; prints one JSON line."""
    import select
    import threading

    from quadctl import commands
    from quadctl import lcm_channels as ch
    from quadctl.connection import Connection
    conn = Connection(ch.DEFAULT_URL)
    seen = {}          # vx -> monotonic arrival of the first controller_state_t with it
    state = {"mode": None}

    def on_state(m):
        state["mode"], state["utime"] = m.mode, m.utime
        v = round(m.twist_cmd[0], 6)
        seen.setdefault(v, time.monotonic())
    conn.on_decoded(ch.CONTROLLER_STATE, on_state)
    stop = threading.Event()

    def lcm_loop():
        while not stop.is_set():
            if select.select([conn.fileno()], [], [], 0.05)[0]:
                conn.lc.handle()
    threading.Thread(target=lcm_loop, daemon=True).start()
    odom = [0]
    published = [0, 0.0]   # the bridge's telemetry count (quadctl/status) and when heard
    if via == "ros":
        import rclpy
        from geometry_msgs.msg import Twist
        from nav_msgs.msg import Odometry
        from std_srvs.srv import Trigger
        rclpy.init()
        node = rclpy.create_node("quadctl_bench_probe")
        from diagnostic_msgs.msg import DiagnosticArray

        def on_status(m):
            for st in m.status:
                for kv in st.values:
                    if kv.key == "telemetry_published":
                        published[:] = [int(kv.value), time.monotonic()]
        node.create_subscription(DiagnosticArray, "quadctl/status", on_status, 10)
        node.create_subscription(Odometry, "odom", lambda m: odom.__setitem__(0, odom[0] + 1), 100)
        pub = node.create_publisher(Twist, "cmd_vel", 10)
        stand = node.create_client(Trigger, "quadctl/stand")
        while not stand.service_is_ready():
            rclpy.spin_once(node, timeout_sec=0.1)
        f = stand.call_async(Trigger.Request())
        rclpy.spin_until_future_complete(node, f, timeout_sec=60)
        while pub.get_subscription_count() == 0:
            rclpy.spin_once(node, timeout_sec=0.1)

        def send(vx):
            t = Twist()
            t.linear.x = vx
            pub.publish(t)

        def spin(seconds):
            end = time.monotonic() + seconds
            while (left := end - time.monotonic()) > 0:
                rclpy.spin_once(node, timeout_sec=left)
    else:
        while state["mode"] is None:
            time.sleep(0.05)
        conn.instance = next(iter(conn.heard()))
        conn.publish(ch.CMD_MODE, commands.mode_message("stand"))
        while state["mode"] != 2:  # MODE_STAND
            time.sleep(0.05)
        conn.publish(ch.CMD_MODE, commands.mode_message("trot"))

        def send(vx):
            conn.publish(ch.CMD_VEL, commands.velocity_message(vx, 0.0, 0.0))

        def spin(seconds):
            time.sleep(seconds)
    for _ in range(40):  # 2 s at 0.05 m/s: the trot runs (started by cmd_vel itself through the bridge)
        send(0.05)
        spin(0.05)
    print("WINDOW", flush=True)
    sent = []
    odom0, t0 = odom[0], time.monotonic()
    p0 = list(published)
    u0 = state["utime"]
    for k in range(samples):
        vx = round(0.1 + 0.001 * (k % 100) + 1e-6 * (k // 100), 6)
        sent.append((vx, time.monotonic()))
        send(vx)
        spin(0.05)
    spin(0.5)
    wall = time.monotonic() - t0
    ticks = (state["utime"] - u0) * 1e-3 / wall   # controller ticks (1 ms) per wall second
    stop.set()
    lat = [seen[v] - t for v, t in sent if v in seen]
    rate = (published[0] - p0[0]) / (published[1] - p0[1]) if published[1] > p0[1] else 0.0
    print(json.dumps({"latencies": lat, "missing": samples - len(lat), "odom_rate": (odom[0] - odom0) / wall,
                      "published_rate": rate, "mode": state["mode"], "ticks": ticks}), flush=True)


def cpu_seconds(pid: int) -> float:
    fields = pathlib.Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def one_run(via: str, rate: float, samples: int) -> dict:
    """One namespace: the sim, the bridge (via ros) at `rate`, the probe."""
    py = str(REPO / ".venv" / "bin" / "python")
    env = environment.ros_env({"PATH": os.environ.get("PATH", "/usr/bin:/bin"), "LANG": "C.UTF-8",
                               "HOME": os.environ.get("HOME", "/root"), "PYTHONPATH": str(REPO / "python")}, py)
    with netns.Namespace() as ns:
        sim = ns.popen(SIM, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        bridge = None
        if via == "ros":
            bridge = ns.popen([py, "-m", "quadctl", "ros2", "--publish-rate", str(rate)], env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        p = ns.popen([py, __file__, "--probe", via, "--samples", str(samples)], env=env, stdout=subprocess.PIPE,
                     text=True)
        try:
            line = p.stdout.readline()
            if line.strip() != "WINDOW":
                raise SystemExit(f"probe failed before sampling: {line!r}")
            c0, w0 = (cpu_seconds(bridge.pid) if bridge else 0.0), time.monotonic()
            result = json.loads(p.stdout.readline())
            c1, w1 = (cpu_seconds(bridge.pid) if bridge else 0.0), time.monotonic()
            p.wait(30)
        finally:
            for q in (p, bridge, sim):
                if q is not None and q.poll() is None:
                    q.send_signal(2)
                    try:
                        q.wait(30)
                    except subprocess.TimeoutExpired:
                        q.kill()
    result["cpu"] = 100.0 * (c1 - c0) / (w1 - w0) if bridge else None
    return result


def summary(name: str, r: dict) -> str:
    lat = sorted(r["latencies"])
    if not lat:
        return f"  {name}: no twist reached twist_cmd ({r['missing']} missing; the controller's mode {r['mode']})"
    p99 = lat[min(len(lat) - 1, int(round(0.99 * (len(lat) - 1))))]
    cpu = (f"; bridge CPU {r['cpu']:.1f} % of a core, state topics published {r['published_rate']:.0f} /s "
           f"(wall), /odom received {r['odom_rate']:.0f} /s" if r["cpu"] is not None else "")
    cpu += f"; the sim ran {r['ticks']:.0f} ticks /s"
    return (f"  {name}: cmd -> twist_cmd median {statistics.median(lat) * 1e3:.2f} ms, p99 {p99 * 1e3:.2f} ms, "
            f"max {lat[-1] * 1e3:.2f} ms ({len(lat)} twists, {r['missing']} missing){cpu}")


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--samples", type=int, default=200, help="twists per run, 20 a second (default %(default)s)")
    p.add_argument("--rates", default="50,1000", help="the bridge's --publish-rate of each run (default %(default)s)")
    p.add_argument("--probe", choices=("ros", "lcm"), help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.probe:
        probe(args.probe, args.samples)
        return 0
    ok, why = environment.available()
    if not ok:
        print(f"error: {why}", file=sys.stderr)
        return 2
    try:
        rates = [float(r) for r in args.rates.split(",")]
    except ValueError:
        print(f"error: --rates {args.rates!r}: numbers separated by commas", file=sys.stderr)
        return 2
    print(f"ROS 2 bridge beside quadctl sim --realtime (trot in command mode), {args.samples} twists a run, "
          f"{time.strftime('%Y-%m-%d')}")
    print(summary("LCM directly (baseline, no bridge)", one_run("lcm", 0, args.samples)))
    for rate in rates:
        print(summary(f"through the bridge, telemetry at {rate:g} Hz", one_run("ros", rate, args.samples)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
