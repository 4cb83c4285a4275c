"""The results of a sweep: the results table (CSV or Parquet, one row per run) and the spec's
figures (success-rate maps, a figure against a parameter, Markdown tables) drawn from it.
"""
from __future__ import annotations

import csv
import pathlib
import shlex

from . import safe_output
from .sweep_spec import Run, Spec, evaluate, format_value


def summary_columns(summary: dict) -> dict:
    """The summary's scalar figures, and for its per-joint lists their total (saturated_ticks) or
    largest value (peak_torque): one flat row."""
    row = {}
    for k, v in (summary or {}).items():
        if v is None or isinstance(v, (bool, int, float, str)):  # None: a figure this run has not
            row[k] = v
        elif isinstance(v, list) and v and all(isinstance(x, (int, float)) for x in v):
            if k.endswith("_ticks") or k.endswith("_count"):
                row[f"{k}_total"] = sum(v)
            else:
                row[f"{k}_max"] = max(v)
    return row


def result_row(spec: Spec, run: Run, result: dict) -> dict:
    row = {"run_id": run.run_id, **run.parameters, "status": result["status"],
           "exit_code": result["exit_code"], "wall_time": round(result["wall_time"], 3)}
    figures = summary_columns(result.get("summary"))
    if result["status"] == "ok":
        names = {**figures, **run.parameters}
        row["success"] = bool(evaluate(spec.success, names, "success"))
    else:
        row["success"] = None
    row.update({k: v for k, v in figures.items() if k not in row})
    row["command"] = shlex.join(run.argv)
    return row


def write_table(rows: list[dict], path: pathlib.Path, fmt: str):
    """The results table (CSV or Parquet) at `path`, through safe_output (renamed over a file:
    a reader never sees half a table; a device or FIFO written in place)."""
    columns = list(dict.fromkeys(k for r in rows for k in r))
    with safe_output.writing(path, "the results table") as tmp:
        if fmt == "parquet":
            import pyarrow as pa
            import pyarrow.parquet as pq
            pq.write_table(pa.Table.from_pylist([{c: r.get(c) for c in columns} for r in rows]), str(tmp))
            return
        with tmp.open("w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=columns)
            w.writeheader()
            w.writerows({c: ("" if r.get(c) is None else r.get(c)) for c in columns} for r in rows)


def read_table(path: pathlib.Path) -> list[dict]:
    """The results table back as rows (numbers as numbers), from CSV or Parquet."""
    if path.suffix == ".parquet":
        import pyarrow.parquet as pq
        return pq.read_table(path).to_pylist()

    def value(s):
        if s == "":
            return None
        if s in ("True", "False"):
            return s == "True"
        for t in (int, float):
            try:
                return t(s)
            except ValueError:
                pass
        return s
    with path.open(newline="") as f:
        return [{k: value(v) for k, v in r.items()} for r in csv.DictReader(f)]


# ---------------------------------------------------------------------------------------------------
# Figures.

def _figure_value(row, key):
    v = row.get(key)
    return None if v is None or v == "" else float(v)


def markdown_table(spec: Spec, rows: list[dict], f: dict) -> str:
    """A Markdown table: a row per value of f["y"], a column per value of f["x"]; a cell is the success
    count of its runs ("19/20 (95 %)") or a figure's mean over them ("-" when none completed)."""
    key = f.get("value", "success")
    xs, ys = spec.grid[f["x"]], spec.grid[f["y"]]
    lines = [f"| {f['y']} | " + " | ".join(format_value(x) for x in xs) + " |", "|---" * (len(xs) + 1) + "|"]
    for yv in ys:
        cells = []
        for xv in xs:
            vals = [_figure_value(r, key) for r in rows if r.get(f["x"]) == xv and r.get(f["y"]) == yv]
            vals = [v for v in vals if v is not None]
            if not vals:
                cells.append("-")
            elif key == "success":
                k = int(sum(vals))
                cells.append(f"{k}/{len(vals)} ({100 * k / len(vals):.0f} %)")
            else:
                cells.append(f"{sum(vals) / len(vals):.3g}")
        lines.append(f"| {format_value(yv)} | " + " | ".join(cells) + " |")
    title = f.get("title", f"{'success' if key == 'success' else key}: {f['y']} x {f['x']}")
    return f"{title}\n\n" + "\n".join(lines) + "\n"


def figure_files(spec: Spec, out: pathlib.Path) -> list[pathlib.Path]:
    """The files draw_figures writes, in its order."""
    files = []
    for f in spec.figures:
        if f["type"] == "table":
            files.append(out / f"table_{f['y']}_{f['x']}_{f.get('value', 'success')}.md")
        elif f["type"] == "map":
            files.append(out / f"map_{f['y']}_{f['x']}_{f.get('value', 'success')}.png")
        else:
            files.append(out / f"line_{f['y']}_{f['x']}.png")
    return files


def draw_figures(spec: Spec, rows: list[dict], out: pathlib.Path, texts=None) -> list[pathlib.Path]:
    """Draws the spec's figures into the folder out (through safe_output); the files written. The
    Markdown tables' text also goes into the dict `texts` ({path: text}) when given."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    written = []
    for f in spec.figures:
        if f["type"] == "table":
            path = out / f"table_{f['y']}_{f['x']}_{f.get('value', 'success')}.md"
            text = markdown_table(spec, rows, f)
            safe_output.write_text(path, text, "a figure")
            if texts is not None:
                texts[path] = text
            written.append(path)
            continue
        fig, ax = plt.subplots(figsize=(6.4, 4.8))
        if f["type"] == "map":
            xs, ys, key = spec.grid[f["x"]], spec.grid[f["y"]], f.get("value", "success")
            grid = np.full((len(ys), len(xs)), np.nan)
            counts = np.zeros_like(grid, dtype=int)
            for yi, yv in enumerate(ys):
                for xi, xv in enumerate(xs):
                    vals = [_figure_value(r, key) for r in rows if r.get(f["x"]) == xv and r.get(f["y"]) == yv]
                    vals = [v for v in vals if v is not None]
                    counts[yi, xi] = len(vals)
                    if vals:
                        grid[yi, xi] = float(np.mean(vals))
            rate = key == "success"
            im = ax.imshow(grid, origin="lower", aspect="auto", cmap="RdYlGn" if rate else "viridis",
                           vmin=0 if rate else None, vmax=1 if rate else None)
            for yi in range(len(ys)):
                for xi in range(len(xs)):
                    text = "-" if counts[yi, xi] == 0 else (
                        f"{grid[yi, xi] * 100:.0f}%" if rate else f"{grid[yi, xi]:.3g}")
                    shade = im.cmap(im.norm(grid[yi, xi])) if counts[yi, xi] else (1, 1, 1, 1)
                    dark = 0.299 * shade[0] + 0.587 * shade[1] + 0.114 * shade[2] < 0.5
                    ax.text(xi, yi, text, ha="center", va="center", fontsize=8, color="white" if dark else "black")
            ax.set_xticks(range(len(xs)), [format_value(v) for v in xs])
            ax.set_yticks(range(len(ys)), [format_value(v) for v in ys])
            ax.set_xlabel(f["x"])
            ax.set_ylabel(f["y"])
            fig.colorbar(im, ax=ax, label="success rate" if rate else key)
            title = f.get("title", f"{'success rate' if rate else key}: {f['y']} x {f['x']} "
                                   f"({spec.trials} trial{'s' if spec.trials > 1 else ''} a cell)")
            name = f"map_{f['y']}_{f['x']}_{key}.png"
        else:
            groups = spec.grid[f["group"]] if "group" in f else [None]
            for gv in groups:
                xs, means, stds = [], [], []
                for xv in spec.grid[f["x"]]:
                    vals = [_figure_value(r, f["y"]) for r in rows
                            if r.get(f["x"]) == xv and (gv is None or r.get(f["group"]) == gv)]
                    vals = [v for v in vals if v is not None]
                    if vals and not isinstance(xv, str):
                        xs.append(xv)
                        means.append(np.mean(vals))
                        stds.append(np.std(vals))
                label = None if gv is None else f"{f['group']} = {format_value(gv)}"
                ax.errorbar(xs, means, yerr=stds, marker="o", capsize=3, label=label)
            if "group" in f:
                ax.legend()
            ax.set_xlabel(f["x"])
            ax.set_ylabel(f["y"])
            ax.grid(True, alpha=0.3)
            title = f.get("title", f"{f['y']} against {f['x']} (mean and std over the runs)")
            name = f"line_{f['y']}_{f['x']}.png"
        ax.set_title(title, fontsize=10)
        fig.tight_layout()
        path = out / name
        try:
            with safe_output.writing(path, "a figure") as tmp:
                fig.savefig(tmp, dpi=100)
        finally:
            plt.close(fig)
        written.append(path)
    return written

