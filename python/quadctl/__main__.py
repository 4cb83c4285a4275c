"""quadctl tools: python -m quadctl <tool> [options]; python -m quadctl <tool> --help."""
import importlib
import importlib.util
import sys

from quadctl.tool_signals import stop_on_ctrl_c

# name -> (module, one line). Only tools whose module is present are offered.
TOOLS = {
    "bezier": ("quadctl.bezier_checker", "draw and check Bezier step curves (Fig. 2, 4, 5)"),
    "plot": ("quadctl.plot_log", "the paper's figures from an LCM log of quadctl sim"),
    "report": ("quadctl.report", "one-page run report (HTML with the metrics and key figures) from a log"),
    "path": ("quadctl.path_designer", "design, preview, check and write (or send) a reference path"),
    "send": ("quadctl.commander", "send mode, velocity, path and parameter commands over LCM"),
    "teleop": ("quadctl.teleop", "keyboard driving in the terminal over LCM"),
    "monitor": ("quadctl.monitor", "live text dashboard of the controller's telemetry"),
    "sweep": ("quadctl.sweep", "parameter sweeps of quadctl sim on Ray: results table and success-rate maps"),
    "replay": ("quadctl.replay", "the Go1 in 3D from a log: an MP4 video (MuJoCo offscreen) and PNG stills"),
    "replay-estimator": ("quadctl.estimator_replay",
                         "replay a log through the state estimator and compare with the logged estimate"),
    "export": ("quadctl.mcap_export", "an LCM log as an MCAP file for Foxglove (every channel, 3D transforms, log)"),
    "ros2": ("quadctl.ros2", "ROS 2 bridge: cmd_vel, mode services and paths in; odom, joint states, IMU, status out"),
}


def available():
    return {n: t for n, t in TOOLS.items() if importlib.util.find_spec(t[0]) is not None}


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    tools = available()
    if not argv or argv[0] in ("-h", "--help") or argv[0] not in tools:
        print("usage: python -m quadctl <tool> [options]\n\ntools:")
        for name, (_, text) in tools.items():
            print(f"  {name:<18}{text}")
        if argv and argv[0] not in ("-h", "--help"):
            print(f"\nerror: unknown tool '{argv[0]}'", file=sys.stderr)
            return 2
        return 0
    # Ctrl-C stops every tool, whatever SIGINT disposition it was started with: a shell starts a
    # background job's commands with SIGINT ignored, and Python then leaves it ignored.
    stop_on_ctrl_c()
    module = importlib.import_module(tools[argv[0]][0])
    return module.run(argv[1:])


if __name__ == "__main__":
    sys.exit(main())
