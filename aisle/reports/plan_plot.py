"""Pictures of plans for people: the map, expanded nodes and each planner's path."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.colors import ListedColormap

from aisle.reports.plan_report import PlanReport
from worlds.grid import Cell, OccupancyGrid

_MAP_COLOURS = ListedColormap(["#ffffff", "#d9d9d9", "#f2c9a0", "#303030"])


def _draw_panel(
    ax: Axes,
    grid: OccupancyGrid,
    inflated: OccupancyGrid,
    ends: tuple[np.ndarray, np.ndarray],
    rep: PlanReport,
) -> None:
    """One planner's panel: obstacles, inflation, expanded cells, path, shortcut, start, goal."""
    x0, y0 = grid.origin
    extent = (x0, x0 + grid.width * grid.resolution, y0, y0 + grid.height * grid.resolution)
    layer = np.zeros(grid.occupied.shape, dtype=np.int8)
    if rep.result.expanded is not None:
        layer[rep.result.expanded] = 2
    layer[inflated.occupied & ~grid.occupied] = 1
    layer[grid.occupied] = 3
    ax.imshow(
        layer,
        cmap=_MAP_COLOURS,
        vmin=0,
        vmax=3,
        origin="lower",
        extent=extent,
        interpolation="nearest",
    )
    title = f"{rep.result.planner}: {rep.result.status.value}"
    if rep.figures is not None:
        p = rep.result.path
        ax.plot(p[:, 0], p[:, 1], color="#1f77b4", lw=1.8, label="path")
        title += (
            f"\n{rep.figures.length_m:.2f} m, {rep.figures.turns} turns, "
            f"{rep.result.expansions} expanded"
        )
    if rep.smoothed is not None and rep.smoothed_cells is not None:
        q = grid.cell_to_world(rep.smoothed_cells)
        ax.plot(q[:, 0], q[:, 1], color="#d62728", lw=1.4, ls="--", label="shortcut")
        title += f"\nshortcut: {rep.smoothed.length_m:.2f} m, {rep.smoothed.turns} turns"
    ax.plot(*ends[0], "o", color="#2ca02c", ms=8, label="start")
    ax.plot(*ends[1], "*", color="#d62728", ms=12, label="goal")
    ax.set_title(title, fontsize=9)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal")


def plot_plans(
    grid: OccupancyGrid,
    inflated: OccupancyGrid,
    start: Cell,
    goal: Cell,
    reports: Sequence[PlanReport],
    out: Path,
) -> Path:
    """Draw one panel per planner: obstacles, inflation, expanded cells, path and shortcut."""
    n = max(len(reports), 1)
    cols = min(n, 3)
    rows = math.ceil(n / cols)
    aspect = grid.height / grid.width
    panel_w = 6.0
    fig, axes = plt.subplots(
        rows, cols, figsize=(panel_w * cols, (panel_w * aspect + 1.3) * rows + 0.6), squeeze=False
    )
    ends = (grid.cell_to_world(start), grid.cell_to_world(goal))
    for ax, rep in zip(axes.flat, reports, strict=False):
        _draw_panel(ax, grid, inflated, ends, rep)
    for ax in list(axes.flat)[len(reports) :]:
        ax.axis("off")
    handles, labels = axes.flat[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8, frameon=False)
    fig.suptitle(
        f"{grid.name}: {grid.width} x {grid.height} cells at {grid.resolution:g} m "
        "(orange: expanded, grey: inflation)",
        fontsize=10,
    )
    fig.tight_layout(rect=(0, 0.04, 1, 0.97))
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
