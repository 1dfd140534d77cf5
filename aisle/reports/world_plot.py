"""A top-down picture of a scenario: obstacles, inflation, stations, robots, tasks, movers."""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.colors import ListedColormap
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Patch, Polygon

from robots.spec import SPECS
from worlds.grid import OccupancyGrid
from worlds.scenario import (
    BoxShape,
    CylinderShape,
    MovingObstacle,
    PolygonShape,
    Pose2D,
    RobotConfig,
    Scenario,
    Shape,
)

#: Background layers: free, inflation margin, blocked cell (drawn under the true shapes).
_GRID_COLOURS = ListedColormap(["#ffffff", "#e4e4ec", "#c8c8d0"])
#: Fill and edge colour of obstacles by kind; anything else uses "obstacle".
_OBSTACLE_COLOURS: dict[str, tuple[str, str]] = {
    "shelf": ("#b07a4a", "#6b4423"),
    "wall": ("#4a4a4a", "#2a2a2a"),
    "obstacle": ("#7d8fa6", "#44546a"),
}
#: Marker and colour of stations by kind.
_STATION_STYLE: dict[str, tuple[str, str]] = {
    "pick": ("^", "#2ca02c"),
    "drop": ("v", "#d62728"),
    "charge": ("P", "#e6a100"),
    "park": ("s", "#1f77b4"),
}
_MOVING_COLOUR = "#9467bd"
_DEFAULT_RADIUS = 0.3


def _box_corners(size: tuple[float, float], pose: Pose2D) -> np.ndarray:
    """The four corners of a box footprint of ``size`` (x, y) placed at ``pose``."""
    hx, hy = size[0] / 2, size[1] / 2
    local = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
    return _place(local, pose)


def _place(points: np.ndarray, pose: Pose2D) -> np.ndarray:
    """Points in an obstacle's frame rotated by its yaw and moved to its position."""
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    rot = np.array([[c, -s], [s, c]])
    return np.asarray(points, dtype=float) @ rot.T + np.array([pose.x, pose.y])


def _shape_patch(shape: Shape, pose: Pose2D, face: str, edge: str, lw: float) -> Patch | None:
    """A matplotlib patch of a shape's true footprint, or None for meshes (drawn by the grid)."""
    if isinstance(shape, BoxShape):
        return Polygon(_box_corners(shape.size[:2], pose), closed=True, fc=face, ec=edge, lw=lw)
    if isinstance(shape, CylinderShape):
        return Circle((pose.x, pose.y), shape.radius, fc=face, ec=edge, lw=lw)
    if isinstance(shape, PolygonShape):
        return Polygon(_place(np.array(shape.points), pose), closed=True, fc=face, ec=edge, lw=lw)
    return None


def _robot_colours(n: int) -> list[tuple[float, ...]]:
    """Distinct colours for ``n`` robots: tab10 for few, an even sweep of a wheel for many."""
    if n <= 10:
        cmap = plt.get_cmap("tab10")
        return [cmap(i) for i in range(n)]
    cmap = plt.get_cmap("turbo")
    return [cmap(0.05 + 0.9 * i / max(n - 1, 1)) for i in range(n)]


def _radius(robot: RobotConfig, footprints: Mapping[str, float]) -> float:
    """A robot's disc radius by its id, else by its spec name, else the default."""
    if robot.id in footprints:
        return float(footprints[robot.id])
    return float(footprints.get(robot.spec, _DEFAULT_RADIUS))


def _task_points(scenario: Scenario, robot: RobotConfig) -> list[tuple[float, float]]:
    """A robot's task points in order, skipping station names the scenario lacks."""
    names = {s.name: s.position for s in scenario.stations}
    out = []
    for t in robot.tasks:
        if isinstance(t, str):
            if t in names:
                out.append(names[t])
        else:
            out.append((float(t[0]), float(t[1])))
    return out


def _draw_moving(ax: Axes, mover: MovingObstacle, fs: float, lw: float) -> None:
    """A mover's route as a dashed line with direction arrows and its shape at the start."""
    pts = np.asarray(mover.waypoints, dtype=float)
    route = np.vstack([pts, pts[:1]]) if mover.mode == "loop" else pts
    ax.plot(route[:, 0], route[:, 1], ls="--", lw=lw, color=_MOVING_COLOUR, alpha=0.9, zorder=3)
    legs = list(itertools.pairwise(route))
    for a, b in legs:
        if np.hypot(*(b - a)) < 1e-9:
            continue
        mid = a + 0.4 * (b - a)
        tip = mid + (b - a) / np.hypot(*(b - a)) * 0.01
        ax.annotate(
            "",
            xy=tuple(tip),
            xytext=tuple(mid),
            arrowprops={
                "arrowstyle": "-|>",
                "color": _MOVING_COLOUR,
                "lw": lw,
                "mutation_scale": 10,
            },
            zorder=3,
        )
    heading = math.atan2(*(pts[1] - pts[0])[::-1]) if len(pts) > 1 else 0.0
    pose = Pose2D(float(pts[0, 0]), float(pts[0, 1]), heading)
    patch = _shape_patch(mover.shape, pose, _MOVING_COLOUR, "#4b2e6e", lw)
    if patch is not None:
        patch.set_alpha(0.75)
        patch.set_zorder(4)
        ax.add_patch(patch)
    ax.annotate(
        mover.name,
        (pts[0, 0], pts[0, 1]),
        xytext=(0, -fs - 3),
        textcoords="offset points",
        ha="center",
        fontsize=fs,
        color="#4b2e6e",
        zorder=6,
    )


@dataclass(frozen=True)
class _Style:
    """Font size, line width and task-line opacity; smaller for crowded scenarios."""

    crowded: bool
    fs: float
    lw: float
    task_alpha: float

    @classmethod
    def of(cls, scenario: Scenario) -> _Style:
        """Thinner, smaller marks when many robots or stations share the floor."""
        crowded = len(scenario.robots) > 12 or len(scenario.stations) > 24
        if crowded:
            return cls(True, 5.0, 0.6, 0.5)
        return cls(False, 7.5, 0.9, 0.8)


def _draw_grid(ax: Axes, scenario: Scenario, grid: OccupancyGrid, inflated: OccupancyGrid) -> None:
    """The blocked and inflated cells under everything, and the floor's outline."""
    fw, fh = scenario.floor.size
    layer = np.zeros(grid.occupied.shape, dtype=np.int8)
    if inflated.occupied.shape == grid.occupied.shape:
        layer[inflated.occupied] = 1
    layer[grid.occupied] = 2
    x0, y0 = grid.origin
    extent = (x0, x0 + grid.width * grid.resolution, y0, y0 + grid.height * grid.resolution)
    ax.imshow(
        layer,
        cmap=_GRID_COLOURS,
        vmin=0,
        vmax=2,
        origin="lower",
        extent=extent,
        interpolation="nearest",
        zorder=0,
    )
    ax.add_patch(
        Polygon([(0, 0), (fw, 0), (fw, fh), (0, fh)], closed=True, fill=False, ec="#222", lw=1.0)
    )


def _draw_obstacles(ax: Axes, scenario: Scenario) -> dict[str, tuple[str, str]]:
    """Every obstacle's true shape; returns the colours of the kinds drawn, for the legend."""
    kinds_seen: dict[str, tuple[str, str]] = {}
    for ob in scenario.obstacles:
        face, edge = _OBSTACLE_COLOURS.get(ob.kind, _OBSTACLE_COLOURS["obstacle"])
        kinds_seen.setdefault(ob.kind if ob.kind in _OBSTACLE_COLOURS else "obstacle", (face, edge))
        patch = _shape_patch(ob.shape, ob.pose, face, edge, 0.5)
        if patch is not None:
            patch.set_zorder(2)
            ax.add_patch(patch)
    return kinds_seen


def _draw_stations(ax: Axes, scenario: Scenario, style: _Style) -> list[str]:
    """Every station's marker and name; returns the kinds drawn in order, for the legend."""
    fs = style.fs
    station_kinds: list[str] = []
    for st in scenario.stations:
        marker, colour = _STATION_STYLE.get(st.kind, ("o", "#555555"))
        if st.kind not in station_kinds:
            station_kinds.append(st.kind)
        ax.plot(*st.position, marker=marker, color=colour, ms=fs + 1.5, mec="k", mew=0.4, zorder=5)
        ax.annotate(
            st.name,
            st.position,
            xytext=(0, fs * 0.6 + 2),
            textcoords="offset points",
            ha="center",
            fontsize=fs * 0.85,
            color=colour,
            zorder=6,
        )
    return station_kinds


def _draw_robot(
    ax: Axes, scenario: Scenario, robot: RobotConfig, colour: object, r: float, style: _Style
) -> None:
    """A robot's disc, heading arrow and id at its start, and its tasks joined in order."""
    fs, lw = style.fs, style.lw
    sx, sy = robot.start.x, robot.start.y
    pts = [(sx, sy), *_task_points(scenario, robot)]
    if len(pts) > 1:
        xy = np.asarray(pts)
        ax.plot(
            xy[:, 0], xy[:, 1], ls="--", lw=lw * 0.8, color=colour, alpha=style.task_alpha, zorder=3
        )
        ax.plot(xy[1:, 0], xy[1:, 1], "x", color=colour, ms=fs, mew=lw * 1.5, zorder=5)
        ax.plot(*xy[-1], "*", color=colour, ms=fs + 3, mec="k", mew=0.3, zorder=5)
    ax.add_patch(Circle((sx, sy), r, fc=colour, ec="k", lw=0.6, alpha=0.9, zorder=7))
    tip = (sx + 1.6 * r * math.cos(robot.start.yaw), sy + 1.6 * r * math.sin(robot.start.yaw))
    ax.annotate(
        "",
        xy=tip,
        xytext=(sx, sy),
        arrowprops={"arrowstyle": "-|>", "color": "k", "lw": lw, "mutation_scale": 8},
        zorder=8,
    )
    ax.annotate(
        robot.id,
        (sx, sy - r),
        xytext=(0, -1.5),
        textcoords="offset points",
        ha="center",
        va="top",
        fontsize=fs,
        fontweight="bold",
        zorder=9,
    )


def _legend(
    ax: Axes, scenario: Scenario, kinds_seen: dict[str, tuple[str, str]], station_kinds: list[str]
) -> None:
    """One entry per kind of thing drawn, below the floor."""
    handles: list[object] = [Patch(fc="#e4e4ec", ec="#c8c8d0", label="inflated grid")]
    handles += [Patch(fc=f, ec=e, label=k) for k, (f, e) in kinds_seen.items()]
    for kind in station_kinds:
        marker, colour = _STATION_STYLE.get(kind, ("o", "#555555"))
        handles.append(
            Line2D([], [], ls="", marker=marker, color=colour, mec="k", mew=0.4, label=kind)
        )
    if scenario.robots:
        handles.append(
            Line2D([], [], ls="", marker="o", color="#888", mec="k", ms=8, label="robot (start)")
        )
        handles.append(Line2D([], [], ls="--", marker="x", color="#888", label="tasks, in order"))
        handles.append(Line2D([], [], ls="", marker="*", color="#888", mec="k", label="last goal"))
    if scenario.moving:
        handles.append(Line2D([], [], ls="--", color=_MOVING_COLOUR, label="moving route"))
    ax.legend(
        handles=handles,
        loc="upper center",
        bbox_to_anchor=(0.5, -0.06),
        ncol=min(len(handles), 6),
        fontsize=8,
        frameon=False,
    )


def plot_world(
    scenario: Scenario,
    grid: OccupancyGrid,
    inflated: OccupancyGrid,
    out: Path,
    footprints: Mapping[str, float] | None = None,
) -> Path:
    """Draw a scenario from above and save it to ``out`` (PNG or any matplotlib format).

    The inflated grid is shaded under the obstacles' true shapes; robots are discs of their
    radius (``footprints`` maps a robot id or spec name to it) with a heading arrow, their
    tasks joined in order by a dashed line; stations are marked by kind and moving obstacles
    show their route and their shape at the first waypoint.
    """
    radii = {name: spec.radius for name, spec in SPECS.items()}
    if footprints is not None:
        radii.update(footprints)
    fw, fh = scenario.floor.size
    style = _Style.of(scenario)
    fig_w = 14.0 if max(fw, fh) > 40 else 10.0
    fig, ax = plt.subplots(figsize=(fig_w, fig_w * fh / fw + 1.6))
    _draw_grid(ax, scenario, grid, inflated)
    kinds_seen = _draw_obstacles(ax, scenario)
    station_kinds = _draw_stations(ax, scenario, style)
    for mover in scenario.moving:
        _draw_moving(ax, mover, style.fs, style.lw)
    colours = _robot_colours(len(scenario.robots))
    for robot, colour in zip(scenario.robots, colours, strict=True):
        _draw_robot(ax, scenario, robot, colour, _radius(robot, radii), style)
    _legend(ax, scenario, kinds_seen, station_kinds)
    ax.set_xlim(-0.02 * fw, fw * 1.02)
    ax.set_ylim(-0.02 * fh, fh * 1.02)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(
        f"{scenario.name}: {fw:g} x {fh:g} m floor at {scenario.floor.resolution:g} m, "
        f"{len(scenario.obstacles)} obstacles, {len(scenario.stations)} stations, "
        f"{len(scenario.robots)} robots, {len(scenario.moving)} moving",
        fontsize=10,
    )
    fig.tight_layout()
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=130 if style.crowded else 110, bbox_inches="tight")
    plt.close(fig)
    return out
