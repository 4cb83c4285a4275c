"""quadctl tools: python -m quadctl <tool> [options]; python -m quadctl <tool> --help."""
import sys

TOOLS = {
    "bezier": ("quadctl.bezier_checker", "draw and check Bezier step curves (Fig. 2, 4, 5)"),
    "plot": ("quadctl.plot_log", "the paper's figures from an LCM log of quadctl sim"),
    "report": ("quadctl.report", "one-page run report (HTML with the metrics and key figures) from a log"),
    "path": ("quadctl.path_designer", "design, preview, check and write (or send) a reference path"),
    "send": ("quadctl.commander", "send mode, velocity, path and parameter commands over LCM"),
    "teleop": ("quadctl.teleop", "keyboard driving in the terminal over LCM"),
    "monitor": ("quadctl.monitor", "live text dashboard of the controller's telemetry"),
}


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if not argv or argv[0] in ("-h", "--help") or argv[0] not in TOOLS:
        print("usage: python -m quadctl <tool> [options]\n\ntools:")
        for name, (_, text) in TOOLS.items():
            print(f"  {name:<10}{text}")
        if argv and argv[0] not in ("-h", "--help"):
            print(f"\nerror: unknown tool '{argv[0]}'", file=sys.stderr)
            return 2
        return 0
    import importlib
    module = importlib.import_module(TOOLS[argv[0]][0])
    return module.run(argv[1:])


if __name__ == "__main__":
    sys.exit(main())
