"""The reproduction's figures: experiment 1's paths on the stand-in, arrival bars per map."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import ListedColormap

from aisle.reports.reproduce_summary import Summaries
from runner.reproduce.experiments import GLOBAL_PATH, TABLE2_MAPS, Reproduction
from runner.reproduce.global_runs import IMPROVED, ORIGINAL
from worlds.layouts import paper_exp1_grid

#: Dots per inch of every figure: small files, still legible.
DPI = 72
_STYLE = {ORIGINAL: ("#ff7f0e", "--"), IMPROVED: ("#1f77b4", "-")}


def plot_exp1(r: Reproduction, out: Path) -> Path:
    """Four panels, one per pair: the stand-in map with the original and improved paths."""
    grid = paper_exp1_grid()
    fig, axes = plt.subplots(2, 2, figsize=(8.0, 8.0))
    cmap = ListedColormap(["#ffffff", "#404040"])
    for ax, pair in zip(axes.flat, r.exp1, strict=True):
        ax.imshow(grid.occupied, cmap=cmap, origin="lower", extent=(0, 30, 0, 30),
                  interpolation="nearest")  # fmt: skip
        for name in (ORIGINAL, IMPROVED):
            f = pair.plans[name]
            xy = grid.cell_to_world(f.cells)
            colour, style = _STYLE[name]
            ax.plot(xy[:, 0], xy[:, 1], style, color=colour, lw=1.8,
                    label=f"{name}: {f.length_m:.2f} m, {f.turns} turns")  # fmt: skip
        ax.plot(*xy[0], "o", color="#2ca02c", ms=7)
        ax.plot(*xy[-1], "*", color="#d62728", ms=11)
        ax.set_title(f"pair {pair.number}: {pair.start} -> {pair.goal}", fontsize=9)
        ax.legend(fontsize=7, loc="lower right")
        ax.set_aspect("equal")
        ax.tick_params(labelsize=7)
    fig.suptitle("Experiment 1 on the stand-in map (30 m x 30 m, 1 m cells)", fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=DPI)
    plt.close(fig)
    return out


def plot_arrival(r: Reproduction, s: Summaries, out: Path) -> Path:
    """One panel per Table II map: each planner's arrival rate alone and on the global path."""
    fig, axes = plt.subplots(1, len(TABLE2_MAPS), figsize=(11.0, 3.6), sharey=True)
    x = np.arange(len(r.planners))
    for ax, m in zip(np.atleast_1d(axes), TABLE2_MAPS, strict=True):
        alone = [100 * getattr(s.alone(m, p), "arrival_rate", 0.0) for p in r.planners]
        follow = [100 * getattr(s.following(m, p), "arrival_rate", 0.0) for p in r.planners]
        ax.bar(x - 0.2, alone, 0.4, color="#1f77b4", label="alone")
        ax.bar(x + 0.2, follow, 0.4, color="#2ca02c", label=f"following {GLOBAL_PATH}")
        ax.axhline(72.3, color="#d62728", lw=1, ls=":", label="paper's best (72.3 %)")
        ax.set_xticks(x, r.planners, rotation=35, ha="right", fontsize=7)
        ax.set_title(m, fontsize=9)
        ax.set_ylim(0, 105)
        ax.tick_params(axis="y", labelsize=7)
    np.atleast_1d(axes)[0].set_ylabel("arrival (%)", fontsize=8)
    np.atleast_1d(axes)[0].legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    fig.savefig(out, dpi=DPI)
    plt.close(fig)
    return out
