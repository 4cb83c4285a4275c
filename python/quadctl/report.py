"""One-page run report: python -m quadctl report LOG [--summary summary.json] [--out report.html].

A single HTML file with the run's metrics (from the summary JSON of `quadctl sim --summary` when
given, otherwise computed from the log): duration, distance, mean speed, RMS path error, falls and
faults, peak torque per joint against its limit, tick timing, and when the controller walked on the
estimator its error against the ground truth; the key figures embedded as base64 PNGs; and the list
of status events.
"""
from __future__ import annotations

import argparse
import base64
import html
import io
import json
import math
import sys

import numpy as np

from . import arg_types, input_files, lcm_names, plot_log, safe_output
from .msgs.quadctl_lcm import controller_state_t, status_t

SEVERITY = lcm_names.shown(lcm_names.SEVERITIES)  # {0: "INFO", 1: "WARNING", 2: "FAULT"}
KEY_FIGURES = ("path.png", "estimate.png", "body.png", "feet.png", "torques.png", "foot_errors.png", "gait.png",
               "timing.png")  # estimate.png only for logs with QUADCTL_ESTIMATE
ESTIMATOR_KEYS = ("final_drift", "final_drift_percent", "final_yaw_error_deg", "rms_velocity_error",
                  "max_position_error", "invalid_time")  # the summary's "estimator" block


def estimator_metrics(d, walking, distance):
    """The summary's estimator block from the log's body_estimate_t (every tick with ground
    truth; the velocity error over walking ticks), or None without estimate or ground truth."""
    e = d.get("estimate")
    if e is None or not np.any(e["has_ground_truth"]):
        return None
    gt = e["has_ground_truth"].astype(bool)
    pe, ve = e["position_error"][gt], e["velocity_error"][gt]
    walking_ticks = d["tick"][walking]
    w = np.isin(e["tick"][gt], walking_ticks)
    drift = float(np.hypot(pe[-1, 0], pe[-1, 1]))
    dt = float(np.median(np.diff(e["t"]))) if len(e["t"]) > 1 else 0.001
    return {
        "final_drift": drift,
        "final_drift_percent": 100.0 * drift / distance if distance else None,
        "final_yaw_error_deg": float(np.degrees(e["yaw_error"][gt][-1])),
        "rms_velocity_error": float(np.sqrt(np.mean(np.sum(ve[w, :2] ** 2, axis=1)))) if w.any() else None,
        "max_position_error": float(np.linalg.norm(pe, axis=1).max()),
        "invalid_time": float(np.sum(~e["valid"][gt].astype(bool)) * dt),
    }


def metrics_from_log(d, events) -> dict:
    """The summary metrics computed from the controller states and the status events."""
    t = d["t"]
    walking = plot_log._walking(d)
    xy = np.column_stack((d["x"], d["y"]))
    base = d["base_position"][:, :2]  # the trunk's path, as quadctl sim's summary
    both = walking[1:] & walking[:-1]
    step = np.linalg.norm(np.diff(base, axis=0), axis=1)
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 0.001
    walk_time = float(walking.sum() * dt)
    distance = float(step[both].sum()) if len(step) else 0.0
    iw = np.flatnonzero(walking)
    displacement = float(np.linalg.norm(base[iw[-1]] - base[iw[0]])) if iw.size else 0.0
    # RMS path error as the summary: path following, from 5 s after the gait started
    sel = walking & (d["velocity_source"] == controller_state_t.SOURCE_PATH)
    if iw.size:
        sel &= t - t[iw[0]] > 5.0
    err = np.linalg.norm(d["ref_position"][sel] - xy[sel], axis=1)
    # walking with the twist scaled into the step envelope (twist_planned short of twist_cmd). In
    # command mode the velocity loop adds its correction to the capped twist, so a capped tick is
    # only seen when the loop is off (docs/design.md, "The velocity loop")
    capped = walking & np.any(d["twist_planned"] != d["twist_cmd"], axis=1) if "twist_planned" in d else None
    if capped is not None:
        closed = np.isin(d["velocity_source"], (controller_state_t.SOURCE_COMMAND, controller_state_t.SOURCE_CONSTANT))
        cmd, plan = d["twist_cmd"], d["twist_planned"]
        scale = np.einsum("ij,ij->i", plan, cmd) / np.maximum(np.einsum("ij,ij->i", cmd, cmd), 1e-300)
        parallel = np.all(np.abs(plan - scale[:, None] * cmd) <= 1e-9, axis=1) & (scale < 1.0)
        capped &= ~closed | parallel
    tau_limit = [plot_log.TORQUE_LIMITS[j % 3] for j in range(12)]
    if not d.get("has_ground_truth", True):  # a robot run: the trunk's path is not known
        distance = displacement = None
    m = {
        "sim_time": float(t[-1] - t[0] + dt) if len(t) else 0.0,
        "ticks": int(len(t)),
        "final_mode": lcm_names.name_of(lcm_names.MODES, int(d["mode"][-1])),
        "falls": sum(1 for e in events if e.code == "fall"),
        "faults": sum(1 for e in events if e.severity == status_t.FAULT),
        "status_events": len(events),
        "distance": distance,
        "displacement": displacement,
        "walk_time": walk_time,
        "mean_speed": None if distance is None else distance / walk_time if walk_time > 0 else 0.0,
        "rms_path_error": float(np.sqrt(np.mean(err ** 2))) if err.size else float("nan"),
        "velocity_capped_time": None if capped is None else float(capped.sum() * dt),
        "peak_torque": np.abs(d["tau"]).max(axis=0).tolist(),
        "torque_limit": tau_limit,
        "overruns": int(d["overruns"].max()) if len(t) else 0,
    }
    est = estimator_metrics(d, walking, distance)
    if est is not None:
        m["estimator"] = est
    if plot_log.timing_logged(d):
        ct = d["compute_time"]
        m.update(compute_time_median=float(np.median(ct)), compute_time_p99=float(np.percentile(ct, 99)),
                 compute_time_max=float(ct.max()))
    return m


def _fmt(v, unit=""):
    if isinstance(v, float):
        if not math.isfinite(v):
            return "n/a"
        return f"{v:.4g}{(' ' + unit) if unit else ''}"
    return f"{v}{(' ' + unit) if unit else ''}"


ROWS = (  # key, label, unit, scale
    ("sim_time", "duration", "s", 1), ("ticks", "ticks", "", 1), ("final_mode", "final mode", "", 1),
    ("walk_time", "walking time", "s", 1), ("distance", "distance travelled", "m", 1),
    ("displacement", "displacement", "m", 1), ("mean_speed", "mean speed (walking)", "m/s", 1),
    ("rms_path_error", "RMS path error", "m", 1), ("falls", "falls", "", 1), ("faults", "faults", "", 1),
    ("status_events", "status events", "", 1),
    ("velocity_capped_time", "walking with the twist capped to the step envelope", "s", 1),
    ("compute_time_median", "tick compute time, median", "us", 1e6),
    ("compute_time_p99", "tick compute time, p99", "us", 1e6),
    ("compute_time_max", "tick compute time, max", "us", 1e6),
    ("overruns", "overruns", "", 1), ("real_time_factor", "real-time factor", "", 1),
    ("estimator_final_drift", "estimator: final drift (planar)", "m", 1),
    ("estimator_final_drift_percent", "estimator: final drift, of the distance", "%", 1),
    ("estimator_final_yaw_error_deg", "estimator: final yaw error", "deg", 1),
    ("estimator_rms_velocity_error", "estimator: RMS planar velocity error (walking)", "m/s", 1),
    ("estimator_max_position_error", "estimator: max position error", "m", 1),
    ("estimator_invalid_time", "estimator: time not valid", "s", 1),
)


def metric_rows(m: dict, timing_logged: bool):
    """[(label, value text)] for the table."""
    m = {**m, **{f"estimator_{k}": v for k, v in (m.get("estimator") or {}).items()}}
    rows = []
    for key, label, unit, scale in ROWS:
        if key not in m:
            if key.startswith("compute_time") and key.endswith("median"):
                rows.append(("tick compute time", "not logged (run with --realtime or --log-timing)"))
            continue
        v = m[key]
        if v is None:
            rows.append((label, "n/a (not measured in this run)"))
            continue
        if isinstance(v, (int, float)) and not isinstance(v, bool) and scale != 1:
            v = float(v) * scale
        if key.startswith("compute_time") and not timing_logged:
            label += " (summary; not in the log)"
        rows.append((label, _fmt(v, unit)))
    return rows


def torque_rows(m: dict):
    rows = []
    for j, (peak, lim) in enumerate(zip(m.get("peak_torque", []), m.get("torque_limit", []))):
        leg, joint = plot_log.LEGS[j // 3], plot_log.JOINTS[j % 3]
        rows.append((f"{leg} {joint}", peak, lim, peak / lim if lim else float("nan")))
    return rows


def build_html(log, d, events, summary=None, figures=KEY_FIGURES) -> str:
    computed = metrics_from_log(d, events)
    m = dict(computed)
    source = "computed from the log"
    if summary:
        m.update(summary)
        m.setdefault("faults", computed["faults"])
        source = "from the summary JSON (faults and anything missing computed from the log)"
    e = html.escape
    parts = ["<!DOCTYPE html><html><head><meta charset='utf-8'>",
             f"<title>quadctl run report: {e(str(log))}</title>",
             "<style>body{font-family:sans-serif;max-width:1100px;margin:auto}"
             "table{border-collapse:collapse;margin:8px 0}td,th{border:1px solid #bbb;padding:3px 8px}"
             "th{background:#eee}.bad{color:#b00;font-weight:bold}img{max-width:100%}</style></head><body>",
             f"<h1>quadctl run report</h1><p>log: <code>{e(str(log))}</code></p>",
             f"<h2>Metrics</h2><p>{e(source)}</p><table id='metrics'><tr><th>metric</th><th>value</th></tr>"]
    for label, value in metric_rows(m, plot_log.timing_logged(d)):
        parts.append(f"<tr><td>{e(label)}</td><td>{e(value)}</td></tr>")
    parts.append("</table><h2>Peak torque per joint</h2><table id='torques'>"
                 "<tr><th>joint</th><th>peak |tau| [N m]</th><th>limit [N m]</th><th>peak / limit</th></tr>")
    for name, peak, lim, ratio in torque_rows(m):
        cls = " class='bad'" if ratio >= 0.999 else ""
        parts.append(f"<tr><td>{e(name)}</td><td>{peak:.2f}</td><td>{lim:.2f}</td><td{cls}>{ratio:.0%}</td></tr>")
    parts.append("</table><h2>Status events</h2><table id='events'>"
                 "<tr><th>time [s]</th><th>severity</th><th>mode after</th><th>code</th><th>text</th></tr>")
    for ev in events:
        sev = lcm_names.name_of(SEVERITY, ev.severity)
        mode = lcm_names.name_of(lcm_names.MODES, ev.mode)
        cls = " class='bad'" if ev.severity == status_t.FAULT else ""
        parts.append(f"<tr{cls}><td>{ev.utime * 1e-6:.3f}</td><td>{sev}</td><td>{e(mode)}</td>"
                     f"<td>{e(ev.code)}</td><td>{e(ev.text)}</td></tr>")
    parts.append("</table><h2>Figures</h2>")
    for name in plot_log.figures_for(d, figures):
        fn, title = plot_log.FIGURES[name]
        buf = io.BytesIO()
        fn(d, buf)  # savefig to the buffer: PNG (the default format)
        b64 = base64.b64encode(buf.getvalue()).decode("ascii")
        parts.append(f"<h3>{e(title)}</h3><img alt='{e(name)}' src='data:image/png;base64,{b64}'>")
    parts.append("</body></html>")
    return "\n".join(parts)


NUMBER_KEYS = tuple(k for k, *_ in ROWS if k != "final_mode" and not k.startswith("estimator_"))
PER_JOINT_KEYS = ("peak_torque", "torque_limit")


def _quoted(value):
    """A bad value of the summary in a message: as JSON, at most about 100 characters."""
    text = json.dumps(value)
    return text if len(text) <= input_files.QUOTE_CHARS else f"{text[:input_files.QUOTE_CHARS]}... " \
                                                              f"({len(text)} characters)"


def check_summary(summary):
    """Raises ValueError naming the key unless the summary JSON is an object whose metrics are
    numbers (and peak_torque / torque_limit lists of 12 numbers)."""
    if not isinstance(summary, dict):
        raise ValueError("is not a JSON object")

    def number(v):
        return isinstance(v, (int, float)) and not isinstance(v, bool)
    for k in NUMBER_KEYS:  # null: not measured in this run (e.g. no path error without a path)
        if k in summary and summary[k] is not None and not number(summary[k]):
            raise ValueError(f"'{k}' is {_quoted(summary[k])}, not a number")
    for k in PER_JOINT_KEYS:
        v = summary.get(k)
        if v is not None and not (isinstance(v, list) and len(v) == 12 and all(map(number, v))):
            raise ValueError(f"'{k}' is not a list of 12 numbers (one per joint)")
    if "final_mode" in summary and not isinstance(summary["final_mode"], str):
        raise ValueError("'final_mode' is not a string")
    est = summary.get("estimator")
    if est is not None:
        if not isinstance(est, dict):
            raise ValueError("'estimator' is not a JSON object")
        for k in ESTIMATOR_KEYS:
            if k in est and est[k] is not None and not number(est[k]):
                raise ValueError(f"'estimator.{k}' is {_quoted(est[k])}, not a number")


def run(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m quadctl report", description=__doc__.split("\n\n")[0])
    p.add_argument("log", type=arg_types.file_name, help="LCM log written by quadctl sim --log")
    p.add_argument("--summary", type=arg_types.file_name, default=None,
                   help="summary JSON of quadctl sim --summary (at most 1 MB)")
    p.add_argument("--out", type=arg_types.file_name, default=None,
                   help="HTML file (default: report.html next to the log; a device or FIFO is written in place)")
    p.add_argument("--instance", type=int, default=None, metavar="ID",
                   help="the controller to report on, when the log holds several (recorded off the "
                        "network with two running; without it such a log is refused)")
    try:
        args = p.parse_args(argv)
    except SystemExit as e:
        return e.code if isinstance(e.code, int) else 2
    out = args.out or args.log.parent / "report.html"
    if out.is_dir():
        print(f"error: --out {out} is a folder: give the HTML file's name", file=sys.stderr)
        return 2
    try:
        safe_output.check_distinct([("LOG", args.log), ("--summary", args.summary), ("--out", out)])
        if out.parent.is_dir():  # (a missing folder is made below)
            safe_output.check_output(out, "--out")
        summary = None
        if args.summary:
            summary = input_files.load_json(args.summary, "--summary")  # at most 1 MB
            try:
                check_summary(summary)
            except ValueError as exc:
                raise ValueError(f"--summary {args.summary}: {exc}") from None
        d, events = plot_log.load_log(args.log, args.instance)
    except (OSError, ValueError) as exc:
        print(f"error: {input_files.one_line(exc)}", file=sys.stderr)
        return 2
    if not d:
        print(f"error: {args.log} has no controller_state_t messages", file=sys.stderr)
        return 2
    page = build_html(args.log, d, events, summary)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        safe_output.write_text(out, page, "--out")  # renamed over a file, in place into a device or FIFO
    except OSError as exc:
        print(f"error: cannot write {out}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    except ValueError as exc:  # safe_output.OutputError
        print(f"error: {input_files.one_line(exc)}", file=sys.stderr)
        return 2
    print(f"report: {out}")
    return 0
