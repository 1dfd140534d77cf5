"""Pictures of local-planner runs: trajectories over the map, where minima were met and left."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.colors import ListedColormap

from runner.local_run import LocalRun
from worlds.world import World

_OUTCOME_COLOURS = {
    "reached": "#1f77b4",
    "collided": "#d62728",
    "gave_up": "#ff7f0e",
    "timeout": "#9467bd",
    "no_path": "#7f7f7f",
}


def plot_local(
    world: World,
    results: Mapping[str, Sequence[LocalRun]],
    out: Path,
    how: str = "local planners alone",
) -> Path:
    """One panel per planner: the map, every run's trajectory coloured by outcome, minima
    (x), annealing escapes (o) and virtual targets (triangles)."""
    names = list(results)
    cols = min(len(names), 3)
    rows = math.ceil(len(names) / cols)
    g = world.grid
    extent = (0.0, g.width * g.resolution, 0.0, g.height * g.resolution)
    aspect = g.height / g.width
    fig, axes = plt.subplots(rows, cols, figsize=(5.0 * cols, (5.0 * aspect + 0.6) * rows + 1.0),
                             squeeze=False)  # fmt: skip
    cmap = ListedColormap(["#ffffff", "#404040"])
    for ax, name in zip(axes.flat, names, strict=False):
        runs = results[name]
        ax.imshow(g.occupied, cmap=cmap, origin="lower", extent=extent, interpolation="nearest")
        single = len(runs) == 1
        for run in runs:
            tr = run.trajectory
            ax.plot(tr[:, 0], tr[:, 1], color=_OUTCOME_COLOURS[run.outcome],
                    lw=1.6 if single else 0.7, alpha=1.0 if single else 0.6)  # fmt: skip
            ax.plot(run.start.x, run.start.y, "o", color="#2ca02c", ms=6 if single else 2)
            ax.plot(*run.goal, "*", color="#d62728", ms=11 if single else 3)
            for e in run.events:
                if e.kind == "local_minimum":
                    ax.plot(*e.position, "x", color="#000000", ms=8 if single else 4)
                elif e.kind == "annealing_escaped":
                    ax.plot(e.detail["x"], e.detail["y"], "o", mfc="none", color="#e377c2",
                            ms=8 if single else 4)  # fmt: skip
                elif e.kind == "virtual_target_set":
                    ax.plot(e.detail["x"], e.detail["y"], "^", mfc="none", color="#17becf",
                            ms=8 if single else 4)  # fmt: skip
        arrived = sum(r.arrived for r in runs)
        ax.set_title(f"{name}: {arrived}/{len(runs)} arrived", fontsize=9)
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
    for ax in list(axes.flat)[len(names) :]:
        ax.axis("off")
    handles = [plt.Line2D([], [], color=c, label=k) for k, c in _OUTCOME_COLOURS.items()]
    handles += [
        plt.Line2D([], [], ls="", marker="x", color="#000000", label="local minimum"),
        plt.Line2D([], [], ls="", marker="o", mfc="none", color="#e377c2", label="SA escape"),
        plt.Line2D([], [], ls="", marker="^", mfc="none", color="#17becf", label="virtual target"),
    ]
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), fontsize=8, frameon=False)
    fig.suptitle(f"{world.scenario.name}: {how}", fontsize=10)
    fig.tight_layout(rect=(0, 0.05, 1, 0.96))
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
