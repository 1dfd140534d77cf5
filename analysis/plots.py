"""Pictures of a logged episode: trajectories over the log's own map, the fleet's speed and
clearance as distributions over robots, throughput over time and where robots waited.

Every figure stays readable at 100+ robots: the fleet is drawn as a median with a 5-95 %
band and a count of robots, and one line per robot only for the robots asked for.
"""

from __future__ import annotations

from collections.abc import Sequence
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
from analysis.series import (
    FleetBand,
    clearance_band,
    fleet_counts,
    speed_band,
    throughput,
    wait_map,
)
from planners.episode_metrics import run_samples
from planners.fleet_metrics import WAIT_SPEED
from worlds.errors import AisleError

_OBSTACLE = "#8c6d4f"
_BAND = "#5a6b7b"
"""The fleet's bands are slate, so the robots' own (tab10/tab20) lines stand out on them."""
_MEDIAN = "#1b2631"
_END_MARKERS = {
    "reached": "*", "collided": "X", "stuck": "s", "timeout": "D", "shift_end": "P",
    "running": ">",
}  # fmt: skip
_EVENT_MARKERS = {
    "local_minimum": ("x", "#000000", "local minimum"),
    "annealing_escaped": ("o", "#e377c2", "SA escape"),
    "virtual_target_set": ("^", "#17becf", "virtual target"),
    "collision": ("X", "#d62728", "collision"),
    "deadlock": ("h", "#9467bd", "deadlock"),
}
_MAX_POINTS = 4000
"""Time series longer than this are thinned for drawing (figures use every sample)."""
_LABELLED = 12
"""Robots are named in a legend only up to this many lines."""


def _colour(i: int) -> tuple[float, ...]:
    """The robot's colour, the same in every figure."""
    return plt.get_cmap("tab20" if i >= 10 else "tab10")(i % 20)


def _title(a: Analysis, what: str = "") -> str:
    """What the figure shows, scenario, seed, planners and, for a cut-off log, where it
    was cut."""
    text = f"{a.scenario or 'unnamed'} (seed {a.seed}): {planner_label(dict(a.planners))}"
    if a.truncated:
        at = "?" if a.truncated_at_s is None else f"{a.truncated_at_s:.2f} s"
        text += f", truncated at t = {at}"
    return f"{what}\n{text}" if what else text


def chosen_robots(episode: Episode, robots: Sequence[str] | None) -> list[str]:
    """The robots to draw one line each for, in the fleet's order; AisleError naming
    --robots for an id the log does not have."""
    if robots is None:
        return []
    unknown = [r for r in robots if r not in episode.robots]
    if unknown:
        raise AisleError(
            f"--robots: {', '.join(unknown)} not in log '{episode.path}' "
            f"(its robots: {_id_range(episode.robots)})"
        )
    wanted = set(robots)
    return [r for r in episode.robots if r in wanted]


def _id_range(ids: Sequence[str]) -> str:
    """'r01, r02, r03' or 'r01 ... r50 (50)' for a long list."""
    return ", ".join(ids) if len(ids) <= 6 else f"{ids[0]} ... {ids[-1]} ({len(ids)})"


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


def _map_axes(episode: Episode, points: Sequence[np.ndarray]) -> tuple[plt.Figure, plt.Axes]:
    """A figure shaped like the floor, its map drawn, limits around map and ``points``."""
    floor = [np.array([[0.0, 0.0], episode.floor])] if episode.floor else []
    x0, x1, y0, y1 = extent(episode.scene, [*points, *floor])
    aspect = (y1 - y0) / max(x1 - x0, 1e-9)
    fig, ax = plt.subplots(figsize=(9.0, min(max(9.0 * aspect, 3.0), 12.0) + 1.2))
    _draw_map(ax, episode)
    pad = 0.5
    ax.set_xlim(x0 - pad, x1 + pad)
    ax.set_ylim(y0 - pad, y1 + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    return fig, ax


def _line_style(n: int) -> tuple[float, float, float]:
    """Line width, opacity and marker size for a fleet of n drawn robots."""
    if n <= _LABELLED:
        return 1.4, 1.0, 1.0
    if n <= 50:
        return 0.9, 0.8, 0.7
    return 0.5, 0.55, 0.5


def plot_trajectories(
    episode: Episode, analysis: Analysis, out: Path, robots: Sequence[str] | None = None
) -> Path:
    """Top-down map with each robot's driven path (while it was on the floor), start (o),
    goals (+), end (by outcome) and where it met local minima, escaped, set virtual targets,
    deadlocked or collided; with ``robots``, those are drawn in colour over the others in
    grey."""
    tracks = [episode.trajectories[r] for r in episode.robots if r in episode.trajectories]
    fig, ax = _map_axes(episode, [t.xy for t in tracks])
    outcome = {r.robot: r.outcome for r in analysis.robots}
    picked = set(chosen_robots(episode, robots))
    lw, alpha, ms = _line_style(len(episode.robots) if not picked else len(picked))
    for i, robot in enumerate(episode.robots):
        grey = bool(picked) and robot not in picked
        colour = "#b0b0b0" if grey else _colour(i)
        width, a = (0.5, 0.5) if grey else (lw, alpha)
        track = episode.trajectories.get(robot)
        if track is not None and len(track):
            keep = run_samples(track.modes)
            x, y = track.x[keep], track.y[keep]
            label = None if grey else robot
            ax.plot(x, y, color=colour, lw=width, alpha=a, label=label, zorder=1 if grey else 2)
            if len(x) and not grey:
                ax.plot(x[0], y[0], "o", color=colour, ms=6 * ms)
                marker = _END_MARKERS.get(outcome.get(robot, "running"), ">")
                ax.plot(x[-1], y[-1], marker, color=colour, mec="#000000", ms=10 * ms)
        info = episode.infos.get(robot)
        for _, (gx, gy) in info.tasks if info is not None and not grey else ():
            ax.plot(gx, gy, "+", color=colour, ms=9 * ms, mew=2 * ms)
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
    if len(picked or episode.robots) <= _LABELLED:
        handles = ax.get_legend_handles_labels()[0] + handles
    fig.legend(
        handles=handles, loc="lower center", ncol=min(len(handles), 8), fontsize=7, frameon=False
    )
    ax.set_title(_title(analysis, f"trajectories of {len(episode.robots)} robots"), fontsize=9)
    return _save(fig, out, rect=(0, 0.07, 1, 1))


def _thin(index: np.ndarray) -> np.ndarray:
    """Every sample of a short series; evenly spaced ones and the last of a long one."""
    if len(index) <= _MAX_POINTS:
        return index
    return np.unique(np.append(index[:: -(-len(index) // _MAX_POINTS)], index[-1]))


def _band(ax: plt.Axes, band: FleetBand, colour: str, label: str) -> None:
    """A median line over its 25-75 % and 5-95 % bands."""
    ax.fill_between(band.t, band.p5, band.p95, color=colour, alpha=0.18, lw=0,
                    label=f"{label}: 5-95 % of robots")  # fmt: skip
    ax.fill_between(band.t, band.p25, band.p75, color=colour, alpha=0.35, lw=0,
                    label="25-75 %")  # fmt: skip
    ax.plot(band.t, band.median, color=_MEDIAN, lw=1.1, label="median")


def _robot_lines(
    top: plt.Axes, middle: plt.Axes, episode: Episode, analysis: Analysis, robots: list[str]
) -> None:
    """One speed and one clearance line per chosen robot, up to where it ended."""
    outcome = {r.robot: r.outcome for r in analysis.robots}
    lw, alpha, ms = _line_style(len(robots))
    for i, robot in enumerate(episode.robots):
        track = episode.trajectories.get(robot)
        if robot not in robots or track is None or not len(track):
            continue
        keep = _thin(np.flatnonzero(run_samples(track.modes)))
        t, v = track.t[keep], np.abs(track.v[keep])
        clearance = np.where(np.isfinite(track.clearance[keep]), track.clearance[keep], np.nan)
        label = robot if len(robots) <= _LABELLED else None
        top.plot(t, v, color=_colour(i), lw=lw, alpha=alpha, label=label)
        middle.plot(t, clearance, color=_colour(i), lw=lw, alpha=alpha, label=label)
        if len(t):
            marker = _END_MARKERS.get(outcome.get(robot, "running"), ">")
            top.plot(t[-1], v[-1], marker, color=_colour(i), mec="#000000", ms=8 * ms)


def plot_speed_clearance(
    episode: Episode, analysis: Analysis, out: Path, robots: Sequence[str] | None = None
) -> Path:
    """The fleet's speed and clearance over time as median and 5-95 % band over the robots
    on the floor, and how many robots were on the floor and moving; one line per robot
    for ``robots`` only (a gap in a clearance line is a tick with nothing in range)."""
    chosen = chosen_robots(episode, robots)
    fig, (top, middle, bottom) = plt.subplots(
        3, 1, figsize=(12.0, 8.0), sharex=True, gridspec_kw={"height_ratios": [3, 3, 2]}
    )
    speed, clearance, counts = speed_band(episode), clearance_band(episode), fleet_counts(episode)
    _band(top, speed, _BAND, "speed")
    _band(middle, clearance, _BAND, "clearance")
    _robot_lines(top, middle, episode, analysis, chosen)
    middle.axhline(0.0, color="#d62728", lw=0.8, ls="--", label="contact")
    bottom.plot(counts.t, counts.on_floor, color="#7f7f7f", lw=1.2, label="on the floor")
    bottom.plot(counts.t, counts.moving, color=_MEDIAN, lw=1.2,
                label=f"moving (|v| >= {WAIT_SPEED:g} m/s)")  # fmt: skip
    bottom.set_ylim(0, max(1.0, float(np.nanmax(counts.on_floor, initial=0.0))) * 1.1)
    top.set_ylabel("speed (m/s)")
    middle.set_ylabel("clearance (m)")
    bottom.set_ylabel("robots")
    bottom.set_xlabel("simulation time (s)")
    top.set_title(_title(analysis, f"speed and clearance of {len(episode.robots)} robots"),
                  fontsize=9)  # fmt: skip
    for ax in (top, middle, bottom):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    return _save(fig, out)


def plot_throughput(episode: Episode, analysis: Analysis, out: Path) -> Path | None:
    """Orders done per minute (bars, per time bin) and cumulatively (line) over time;
    None, and no file, for a log without orders."""
    series = throughput(episode)
    if series is None:
        return None
    fig, ax = plt.subplots(figsize=(10.0, 4.5))
    left, widths = series.edges[:-1], np.diff(series.edges)
    label = f"orders done per minute ({series.bin_s:g} s bins)"
    ax.bar(left, series.per_minute, width=widths, align="edge", color=_BAND, alpha=0.6,
           ec="white", lw=0.5, label=label)  # fmt: skip
    ax.set_xlabel("simulation time (s)")
    ax.set_ylabel("orders per minute")
    ax.grid(True, alpha=0.3)
    total = ax.twinx()
    total.step(series.edges, np.append(0, series.cumulative), where="post", color="#d62728",
               lw=1.4, label="orders done, cumulative")  # fmt: skip
    total.set_ylabel("orders done")
    total.set_ylim(0, max(1, int(series.cumulative[-1]) if len(series.cumulative) else 1) * 1.1)
    f = analysis.fleet
    what = (
        f"throughput: {f.orders_done} of {f.orders_released} orders done, "
        f"{f.throughput_per_hour:.0f} per hour"
    )
    ax.set_title(_title(analysis, what), fontsize=9)
    handles = ax.get_legend_handles_labels()[0] + total.get_legend_handles_labels()[0]
    ax.legend(handles=handles, fontsize=7, loc="upper left")
    return _save(fig, out)


def plot_waits(episode: Episode, analysis: Analysis, out: Path) -> Path:
    """A heat map over the floor of where robots waited (|v| < WAIT_SPEED with work:
    holding an order, or in a log without orders, running), in robot-seconds per cell."""
    ends = {r.robot: r.time_s for r in analysis.robots}
    waits = wait_map(episode, ends)
    corners = np.array(
        [[waits.x_edges[0], waits.y_edges[0]], [waits.x_edges[-1], waits.y_edges[-1]]]
    )
    fig, ax = _map_axes(episode, [corners])
    shown = np.ma.masked_less_equal(waits.seconds.T, 0.0)
    mesh = ax.pcolormesh(waits.x_edges, waits.y_edges, shown, cmap="inferno_r", alpha=0.85,
                         zorder=0, shading="flat")  # fmt: skip
    cell = waits.x_edges[1] - waits.x_edges[0] if len(waits.x_edges) > 1 else 0.0
    fig.colorbar(mesh, ax=ax, shrink=0.8, label=f"robot-seconds waiting per {cell:.2g} m cell")
    work = "holding an order" if waits.with_orders else "running with tasks left"
    total = float(waits.seconds.sum())
    what = f"where robots waited (|v| < {WAIT_SPEED:g} m/s while {work}): {total:.0f} robot-s"
    ax.set_title(_title(analysis, what), fontsize=9)
    return _save(fig, out)


def _save(fig: plt.Figure, out: Path, rect: tuple[float, ...] = (0, 0, 1, 1)) -> Path:
    """Write the figure as PNG and free it."""
    fig.tight_layout(rect=rect)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def plot_episode(
    episode: Episode,
    analysis: Analysis,
    folder: Path,
    stem: str | None = None,
    robots: Sequence[str] | None = None,
) -> tuple[Path, ...]:
    """Every picture of one log in ``folder``, named ``stem`` (the log's own by default):
    trajectories, speed and clearance, where robots waited and, for a log with orders,
    throughput; ``robots`` get one line each."""
    stem = stem or episode.path.stem
    chosen_robots(episode, robots)  # an unknown id fails before any file is written
    written = [
        plot_trajectories(episode, analysis, folder / f"{stem}-trajectories.png", robots),
        plot_speed_clearance(episode, analysis, folder / f"{stem}-speed-clearance.png", robots),
        plot_waits(episode, analysis, folder / f"{stem}-waits.png"),
    ]
    flow = plot_throughput(episode, analysis, folder / f"{stem}-throughput.png")
    return tuple(written + ([flow] if flow is not None else []))
