"""A sweep's report, ``DIR/report.md`` and its plots in ``DIR/plots/``, from the sweep's
results alone: what ran per grid point, the errors, each fleet metric's mean and 95 %
confidence interval over seeds, and box plots of throughput and service time.

The report holds no clock time, so rebuilding it from the same results gives the same file.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from analysis.sweep_plots import label, plot_box, plot_means
from analysis.sweep_stats import LEVEL, METRICS, Interval, PointRows, group, shown_metrics
from analysis.sweep_table import SweepTable, read_sweep

REPORT_NAME = "report.md"
PLOTS_DIR = "plots"
#: Box plots for sweeps with orders, and for sweeps with fixed tasks.
ORDER_BOXES = ("throughput_per_hour", "service_median_s")
TASK_BOXES = ("tasks_per_hour", "makespan_s")
#: An error message in the table is cut to this many characters.
ERROR_CHARS = 160


@dataclass(frozen=True)
class ReportFiles:
    """What a report wrote: the Markdown file and each plot."""

    report: Path
    plots: tuple[Path, ...]


def _text(value: object) -> str:
    """A grid value as the report shows it (text as it is, the rest as JSON)."""
    return value if isinstance(value, str) else json.dumps(value)


def point_names(table: SweepTable, points: Sequence[PointRows]) -> list[str]:
    """Each point's label: its grid values, prefixed by its scenario when there are more."""
    several = len({p.scenario for p in points}) > 1 or not table.grid_keys
    out = []
    for p in points:
        values = " / ".join(_text(v) for v in p.values)
        out.append(f"{p.scenario}: {values}" if several and values else values or p.scenario)
    return out


def number(value: float) -> str:
    """A mean or bound with the digits it deserves."""
    size = abs(value)
    if size >= 1000:
        return f"{value:.0f}"
    if size >= 100:
        return f"{value:.1f}"
    if size >= 1 or value == 0:
        return f"{value:.2f}"
    return f"{value:.3g}"


def _ci(ci: Interval) -> str:
    """An interval's cell: ``[low, high]``, or why there is none."""
    if ci.low is None or ci.high is None:
        return "- (n < 2)"
    return f"[{number(ci.low)}, {number(ci.high)}]"


def _cell(text: str) -> str:
    """Text safe inside a Markdown table cell."""
    return text.replace("|", "\\|").replace("\n", " ")


def _table(head: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    """A Markdown table."""
    lines = ["| " + " | ".join(head) + " |", "|" + " --- |" * len(head)]
    lines += ["| " + " | ".join(_cell(c) for c in row) + " |" for row in rows]
    return lines


def _point_cells(table: SweepTable, point: PointRows) -> list[str]:
    """The cells that say which grid point a table row is."""
    several = len({r.get("scenario") for r in table.rows}) > 1 or not table.grid_keys
    head = [point.scenario] if several else []
    return head + [_text(v) for v in point.values]


def _point_head(table: SweepTable) -> list[str]:
    """The header cells of the grid point columns."""
    several = len({r.get("scenario") for r in table.rows}) > 1 or not table.grid_keys
    return (["scenario"] if several else []) + [f"`{k}`" for k in table.grid_keys]


def _summary(table: SweepTable, points: Sequence[PointRows]) -> list[str]:
    """The opening lines: what was read, how many rows, ok and errors."""
    ok = sum(len(p.ok) for p in points)
    errors = sum(len(p.errors) for p in points)
    seeds = sorted({r.get("seed") for r in table.rows if r.get("seed") is not None})
    grid = " x ".join(f"`{k}`" for k in table.grid_keys) or "none"
    return [
        f"# Sweep report: {table.folder.name}",
        "",
        f"Read from `{table.source.name}`: {len(table.rows)} episodes, {ok} ok, {errors} "
        f"errors, over {len(points)} grid points (grid: {grid}; {len(seeds)} seeds).",
        "",
        f"Each mean is over a grid point's ok episodes, with a t-based {LEVEL:.0%} confidence "
        "interval (mean +- t(0.975, n - 1) s / sqrt(n)); n counts the episodes with a value "
        "of the metric. Error rows are counted per point and left out of the means.",
    ]


def _points(table: SweepTable, points: Sequence[PointRows]) -> list[str]:
    """The grid points: episodes, ok, errors and mean wall time each."""
    rows = []
    for p in points:
        walls = [float(r["wall_s"]) for r in p.ok if isinstance(r.get("wall_s"), int | float)]
        wall = number(sum(walls) / len(walls)) if walls else "-"
        rows.append([*_point_cells(table, p), str(p.episodes), str(len(p.ok)),
                     str(len(p.errors)), wall])  # fmt: skip
    head = [*_point_head(table), "episodes", "ok", "errors", "wall s (mean)"]
    return ["", "## Grid points", "", *_table(head, rows)]


def _errors(table: SweepTable, points: Sequence[PointRows]) -> list[str]:
    """Every error row: its point, seed, id and message."""
    rows = []
    for p in points:
        for r in p.errors:
            message = str(r.get("error") or "")
            if len(message) > ERROR_CHARS:
                message = message[: ERROR_CHARS - 3] + "..."
            rows.append([*_point_cells(table, p), str(r.get("seed")), f"`{r.get('id')}`", message])
    if not rows:
        return []
    head = [*_point_head(table), "seed", "id", "error"]
    return ["", "## Errors", "", *_table(head, rows)]


def _metrics(table: SweepTable, points: Sequence[PointRows], metrics: Sequence[str]) -> list[str]:
    """One table per metric: each point's n, mean and interval."""
    lines = ["", "## Fleet metrics"]
    for metric in metrics:
        rows = []
        for p in points:
            ci = p.interval(metric)
            cells = [str(ci.n), number(ci.mean), _ci(ci)] if ci.n else ["0", "-", "-"]
            rows.append([*_point_cells(table, p), *cells])
        head = [*_point_head(table), "n", "mean", f"{LEVEL:.0%} CI"]
        lines += ["", f"### `{metric}`: {label(metric)}", "", *_table(head, rows)]
    left = [m for m in METRICS if m not in metrics]
    if left:
        lines += [
            "",
            "Left out, as no ok episode has a value of them (order figures need an order "
            "stream, arrival figures a fixed set of tasks): " + ", ".join(f"`{m}`" for m in left),
        ]
    return lines


def _plots(
    points: Sequence[PointRows], names: list[str], metrics: Sequence[str], folder: Path
) -> tuple[list[str], list[Path]]:
    """Draw the plots (dropping those of an earlier report this one has not); the Markdown
    lines that show them, and their files."""
    plots_dir = folder / PLOTS_DIR
    for stale in ("means", *(f"box-{m}" for m in (*ORDER_BOXES, *TASK_BOXES))):
        (plots_dir / f"{stale}.png").unlink(missing_ok=True)
    files: list[Path] = []
    if metrics:
        files.append(plot_means(points, names, metrics, plots_dir / "means.png"))
    for metric in (*ORDER_BOXES, *TASK_BOXES):
        if metric in metrics:
            box = plot_box(points, names, metric, plots_dir / f"box-{metric}.png")
            if box is not None:
                files.append(box)
    lines = ["", "## Plots"] if files else []
    for f in files:
        lines += ["", f"![{f.stem}]({PLOTS_DIR}/{f.name})"]
    return lines, files


def write_report(folder: Path) -> ReportFiles:
    """Read a sweep folder's results and write its report and plots there; a
    SweepResultsError when the folder holds no results."""
    table = read_sweep(folder)
    points = group(table)
    names = point_names(table, points)
    metrics = shown_metrics(points)
    plot_lines, files = _plots(points, names, metrics, folder)
    lines = _summary(table, points) + _points(table, points) + _errors(table, points)
    lines += _metrics(table, points, metrics) + plot_lines
    path = folder / REPORT_NAME
    scratch = path.with_name(path.name + ".tmp")
    scratch.write_text("\n".join(lines) + "\n", encoding="utf-8")
    scratch.replace(path)
    return ReportFiles(path, tuple(files))
