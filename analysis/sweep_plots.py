"""Pictures of a sweep by grid point: each fleet metric's mean and 95 % confidence interval
over seeds, and box plots of the per-episode values of throughput and service time (or,
for episodes with a fixed set of tasks, tasks per hour and makespan).

Grid points run down the y axis, so long labels stay readable at many points; every box
also shows its episodes as dots, since a sweep has few seeds per point.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from analysis.sweep_stats import PointRows

_BAND = "#5a6b7b"
_MEDIAN = "#1b2631"
_DOTS = "#d62728"
#: Subplots per row of the means figure.
_COLUMNS = 3
#: Inches per grid point on a y axis.
_PER_POINT = 0.32

#: Axis labels of the metrics, with their units.
LABELS: dict[str, str] = {
    "arrived": "robots arrived",
    "arrival_rate": "share of robots arrived",
    "makespan_s": "makespan (s)",
    "sum_of_costs_s": "sum of costs (s)",
    "tasks_done": "tasks done (stops)",
    "tasks_per_hour": "tasks per hour",
    "collisions": "collisions",
    "deadlocks": "deadlock cycles",
    "duration_s": "episode duration (s)",
    "interventions": "safety interventions",
    "orders_released": "orders released",
    "orders_done": "orders done",
    "throughput_per_hour": "throughput (orders per hour)",
    "service_median_s": "service time, median (s)",
    "service_p95_s": "service time, p95 (s)",
    "utilisation": "utilisation",
    "wait_share": "wait share",
    "deadlock_time_s": "time in deadlock (s)",
    "unresolved_deadlocks": "unresolved deadlocks",
    "idle_while_waiting_s": "longest idle wait (s)",
}


def label(metric: str) -> str:
    """A metric's axis label."""
    return LABELS.get(metric, metric)


def _height(points: int) -> float:
    """Inches of a y axis that lists ``points`` grid points."""
    return max(1.8, _PER_POINT * points + 1.0)


def plot_means(
    points: Sequence[PointRows], names: Sequence[str], metrics: Sequence[str], out: Path
) -> Path:
    """One panel per metric: each grid point's mean (dot) and 95 % interval (bar), with its
    n; a point without a value of the metric is left blank."""
    rows = math.ceil(len(metrics) / _COLUMNS)
    cols = min(_COLUMNS, len(metrics))
    fig, axes = plt.subplots(
        rows, cols, figsize=(4.4 * cols + 1.5, _height(len(points)) * rows), sharey=True,
        squeeze=False,
    )  # fmt: skip
    y = np.arange(len(points))[::-1]
    for ax, metric in zip(axes.flat, metrics, strict=False):
        for yi, point in zip(y, points, strict=True):
            ci = point.interval(metric)
            if ci.n == 0:
                continue
            err = None
            if ci.low is not None and ci.high is not None:
                err = [[ci.mean - ci.low], [ci.high - ci.mean]]
            ax.errorbar(ci.mean, yi, xerr=err, fmt="o", color=_MEDIAN, ecolor=_BAND,
                        elinewidth=2.0, capsize=3, ms=4)  # fmt: skip
            ax.annotate(f"n={ci.n}", (ci.mean, yi), xytext=(0, 5), textcoords="offset points",
                        ha="center", fontsize=6, color=_BAND)  # fmt: skip
        ax.set_title(label(metric), fontsize=9)
        ax.grid(True, axis="x", alpha=0.3)
        ax.tick_params(labelsize=7)
        ax.set_ylim(-0.7, len(points) - 0.3)
    for ax in list(axes.flat)[len(metrics) :]:
        ax.set_visible(False)
    axes[0][0].set_yticks(y, names)
    fig.suptitle("mean and 95 % confidence interval over seeds, per grid point", fontsize=10)
    return _save(fig, out)


def plot_box(
    points: Sequence[PointRows], names: Sequence[str], metric: str, out: Path
) -> Path | None:
    """A box per grid point of the metric's per-episode values, the episodes as dots; None,
    and no file, when no point has a value."""
    values = [p.values_of(metric) for p in points]
    if not any(values):
        return None
    fig, ax = plt.subplots(figsize=(9.0, _height(len(points))))
    y = np.arange(len(points))[::-1]
    shown = [(yi, v) for yi, v in zip(y, values, strict=True) if v]
    ax.boxplot([v for _, v in shown], positions=[yi for yi, _ in shown], vert=False,
               widths=0.55, patch_artist=True, boxprops={"facecolor": _BAND, "alpha": 0.35},
               medianprops={"color": _MEDIAN, "lw": 1.6}, showfliers=False)  # fmt: skip
    rng = np.random.default_rng(0)
    for yi, v in shown:
        jitter = rng.uniform(-0.12, 0.12, len(v))
        ax.scatter(v, yi + jitter, s=12, color=_DOTS, zorder=3, lw=0)
    ax.set_yticks(y, [f"{name} (n={len(v)})" for name, v in zip(names, values, strict=True)])
    ax.set_ylim(-0.7, len(points) - 0.3)
    ax.tick_params(labelsize=7)
    ax.set_xlabel(label(metric))
    ax.grid(True, axis="x", alpha=0.3)
    counts = sorted({len(v) for v in values if v})
    n = str(counts[0]) if len(counts) == 1 else f"{counts[0]}-{counts[-1]}"
    ax.set_title(f"{label(metric)} by grid point (n = {n} episodes each)", fontsize=9)
    return _save(fig, out)


def _save(fig: plt.Figure, out: Path) -> Path:
    """Write the figure as PNG and free it."""
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
