"""Pictures of a logged episode: trajectories over the log's own map, speed and clearance."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.collections import PatchCollection, PolyCollection
from matplotlib.patches import Circle, Rectangle

from analysis.episode import Episode
from analysis.metrics import Analysis
from analysis.report import planner_label
from analysis.scene import box_corners, extent
from planners.episode_metrics import run_samples

_OBSTACLE = "#8c6d4f"
_END_MARKERS = {"reached": "*", "collided": "X", "stuck": "s", "timeout": "D", "running": ">"}
_EVENT_MARKERS = {
    "local_minimum": ("x", "#000000", "local minimum"),
    "annealing_escaped": ("o", "#e377c2", "SA escape"),
    "virtual_target_set": ("^", "#17becf", "virtual target"),
    "collision": ("X", "#d62728", "collision"),
}
_MAX_POINTS = 4000
"""Time series longer than this are thinned for drawing (figures use every sample)."""


def _colour(i: int) -> tuple[float, ...]:
    """The robot's colour, the same in both figures."""
    return plt.get_cmap("tab20" if i >= 10 else "tab10")(i % 20)


def _title(a: Analysis) -> str:
    """Scenario, seed, planners and, for a cut-off log, where it was cut."""
    text = f"{a.scenario or 'unnamed'} (seed {a.seed}): {planner_label(dict(a.planners))}"
    if a.truncated:
        at = "?" if a.truncated_at_s is None else f"{a.truncated_at_s:.2f} s"
        text += f", truncated at t = {at}"
    return text


def _draw_map(ax: plt.Axes, episode: Episode) -> None:
    """The floor outline and every static obstacle footprint from the log's /scene."""
    if episode.floor is not None:
        w, h = episode.floor
        ax.add_patch(Rectangle((0, 0), w, h, fill=False, ec="#606060", lw=1.0))
    s = episode.scene
    polys = [*box_corners(s.boxes), *s.triangles]
    if polys:
        ax.add_collection(PolyCollection(polys, fc=_OBSTACLE, ec=_OBSTACLE, lw=0.3, alpha=0.8))
    if len(s.circles):
        circles = [Circle((x, y), r) for x, y, r in s.circles]
        ax.add_collection(PatchCollection(circles, fc=_OBSTACLE, ec=_OBSTACLE, alpha=0.8))


def plot_trajectories(episode: Episode, analysis: Analysis, out: Path) -> Path:
    """Top-down map with each robot's driven path, start (o), goals (+), end (by outcome)
    and where it met local minima, escaped, set virtual targets or collided."""
    tracks = [episode.trajectories[r] for r in episode.robots if r in episode.trajectories]
    floor = [np.array([[0.0, 0.0], episode.floor])] if episode.floor else []
    x0, x1, y0, y1 = extent(episode.scene, [t.xy for t in tracks] + floor)
    aspect = (y1 - y0) / max(x1 - x0, 1e-9)
    fig, ax = plt.subplots(figsize=(9.0, min(max(9.0 * aspect, 3.0), 12.0) + 1.2))
    _draw_map(ax, episode)
    outcome = {r.robot: r.outcome for r in analysis.robots}
    for i, robot in enumerate(episode.robots):
        colour = _colour(i)
        track = episode.trajectories.get(robot)
        if track is not None and len(track):
            ax.plot(track.x, track.y, color=colour, lw=1.4, label=robot)
            ax.plot(track.x[0], track.y[0], "o", color=colour, ms=6)
            marker = _END_MARKERS.get(outcome.get(robot, "running"), ">")
            ax.plot(track.x[-1], track.y[-1], marker, color=colour, mec="#000000", ms=10)
        info = episode.infos.get(robot)
        for _, (gx, gy) in info.tasks if info is not None else ():
            ax.plot(gx, gy, "+", color=colour, ms=9, mew=2)
    for kind, (marker, colour, _) in _EVENT_MARKERS.items():
        pts = [(e.x, e.y) for e in episode.events if e.kind == kind and e.x is not None]
        if pts:
            xy = np.array(pts, dtype=float)
            ax.plot(xy[:, 0], xy[:, 1], marker, color=colour, mfc="none", ms=8, ls="")
    handles = [
        plt.Line2D([], [], ls="", marker=m, color=c, mfc="none", label=label)
        for m, c, label in _EVENT_MARKERS.values()
    ]
    handles += [
        plt.Line2D([], [], ls="", marker=m, color="#606060", label=k)
        for k, m in _END_MARKERS.items()
    ]
    if len(episode.robots) <= 12:
        handles = ax.get_legend_handles_labels()[0] + handles
    fig.legend(
        handles=handles, loc="lower center", ncol=min(len(handles), 8), fontsize=7, frameon=False
    )
    pad = 0.5
    ax.set_xlim(x0 - pad, x1 + pad)
    ax.set_ylim(y0 - pad, y1 + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(_title(analysis), fontsize=9)
    return _save(fig, out, rect=(0, 0.07, 1, 1))


def _thin(index: np.ndarray) -> np.ndarray:
    """Every sample of a short series; evenly spaced ones and the last of a long one."""
    if len(index) <= _MAX_POINTS:
        return index
    return np.unique(np.append(index[:: -(-len(index) // _MAX_POINTS)], index[-1]))


def plot_speed_clearance(episode: Episode, analysis: Analysis, out: Path) -> Path:
    """Speed and clearance over simulation time, one line per robot up to where it ended
    (marked by its outcome); an infinite clearance (nothing near) leaves a gap."""
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(10.0, 6.5), sharex=True)
    outcome = {r.robot: r.outcome for r in analysis.robots}
    for i, robot in enumerate(episode.robots):
        track = episode.trajectories.get(robot)
        if track is None or not len(track):
            continue
        keep = _thin(np.flatnonzero(run_samples(track.modes)))
        t, v = track.t[keep], track.v[keep]
        clearance = track.clearance[keep]
        clearance = np.where(np.isfinite(clearance), clearance, np.nan)
        colour = _colour(i)
        top.plot(t, v, color=colour, lw=1.0, label=robot)
        bottom.plot(t, clearance, color=colour, lw=1.0, label=robot)
        marker = _END_MARKERS.get(outcome.get(robot, "running"), ">")
        if len(t):
            top.plot(t[-1], v[-1], marker, color=colour, mec="#000000", ms=8)
    bottom.axhline(0.0, color="#d62728", lw=0.8, ls="--")
    top.set_ylabel("speed (m/s)")
    bottom.set_ylabel("clearance (m)")
    bottom.set_xlabel("simulation time (s)")
    top.set_title(_title(analysis), fontsize=9)
    for ax in (top, bottom):
        ax.grid(True, alpha=0.3)
    if 0 < len(episode.robots) <= 12:
        top.legend(fontsize=7, ncol=min(len(episode.robots), 6), loc="upper right")
    return _save(fig, out)


def _save(fig: plt.Figure, out: Path, rect: tuple[float, ...] = (0, 0, 1, 1)) -> Path:
    """Write the figure as PNG and free it."""
    fig.tight_layout(rect=rect)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def plot_episode(
    episode: Episode, analysis: Analysis, folder: Path, stem: str | None = None
) -> tuple[Path, Path]:
    """Both pictures of one log in ``folder``, named ``stem`` (the log's own by default)."""
    stem = stem or episode.path.stem
    return (
        plot_trajectories(episode, analysis, folder / f"{stem}-trajectories.png"),
        plot_speed_clearance(episode, analysis, folder / f"{stem}-speed-clearance.png"),
    )
