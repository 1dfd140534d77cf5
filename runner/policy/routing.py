"""Global paths for episode robots: the inflated map, plus what the robot has sensed.

A robot plans on the world's grid inflated by its radius and a margin. When it replans
because its path is blocked, the obstacle points it senses now (a parked forklift, a person,
another robot) are stamped into that grid too, so the new path goes round them. A start
cell that inflation blocks (the robot stands a little close to a shelf) is moved to the
nearest free cell, so a robot that drifted near an obstacle can still plan.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from planners.registry import make_planner
from planners.smoothing import shortcut
from planners.types import PlanStatus
from worlds.grid import OccupancyGrid
from worlds.world import World

#: Extra inflation (m) over the robot's radius, so paths keep off the tightest gaps; when
#: no path keeps this margin, the next smaller one is tried (a wider gap beats a shorter
#: squeeze the local planner may not get through). Below 0.1 m, the reach of the local
#: planner's bumper, a gap is as tight as none, so the last resort is the radius alone.
PATH_MARGINS = (0.15, 0.1, 0.0)
#: How far (m) a blocked start cell may be moved to the nearest free one.
START_SEARCH = 1.0


@dataclass(frozen=True)
class Route:
    """A planned global path (metres, endpoints exact) or why there is none."""

    status: PlanStatus
    path: np.ndarray | None
    cost: float
    expansions: int
    wall_s: float

    @property
    def ok(self) -> bool:
        """True when there is a path."""
        return self.path is not None


def stamp_points(grid: OccupancyGrid, points: np.ndarray, radius: float) -> OccupancyGrid:
    """The grid with every cell whose centre lies within ``radius`` of a point blocked."""
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    if len(pts) == 0:
        return grid
    occ = grid.occupied.copy()
    res = grid.resolution
    reach = int(np.ceil(radius / res))
    offsets = np.arange(-reach, reach + 1)
    dx, dy = np.meshgrid(offsets, offsets)
    cells = grid.world_to_cell(pts)
    for (cx, cy), p in zip(cells, pts, strict=True):
        ix, iy = cx + dx, cy + dy
        centres = (np.stack([ix, iy], axis=-1) + 0.5) * res + np.asarray(grid.origin)
        near = np.hypot(centres[..., 0] - p[0], centres[..., 1] - p[1]) < radius
        ok = near & (ix >= 0) & (ix < grid.width) & (iy >= 0) & (iy < grid.height)
        occ[iy[ok], ix[ok]] = True
    return OccupancyGrid(occ, grid.resolution, grid.origin, grid.name)


def _free_start(grid: OccupancyGrid, cell: tuple[int, int]) -> tuple[int, int] | None:
    """The cell itself when free, else the nearest free cell within :data:`START_SEARCH`."""
    if grid.is_free(cell):
        return cell
    reach = int(np.ceil(START_SEARCH / grid.resolution))
    x0, y0 = max(cell[0] - reach, 0), max(cell[1] - reach, 0)
    window = grid.occupied[y0 : cell[1] + reach + 1, x0 : cell[0] + reach + 1]
    if window.size == 0 or window.all():
        return None
    dist, (iy, ix) = ndimage.distance_transform_edt(window, return_indices=True)
    ly, lx = cell[1] - y0, cell[0] - x0
    if not (0 <= ly < window.shape[0] and 0 <= lx < window.shape[1]):
        return None
    if dist[ly, lx] * grid.resolution > START_SEARCH:
        return None
    return (int(ix[ly, lx]) + x0, int(iy[ly, lx]) + y0)


def plan_route(
    world: World,
    planner: str,
    radius: float,
    start: tuple[float, float],
    goal: tuple[float, float],
    sensed: np.ndarray | None = None,
    **params: object,
) -> Route:
    """Plan from ``start`` to ``goal`` on the grid inflated by ``radius`` plus the largest of
    :data:`PATH_MARGINS` that leaves a way, with ``sensed`` points stamped in as obstacles."""
    search = make_planner(planner, **params)
    wall = 0.0
    status, expansions = PlanStatus.NO_PATH, 0
    for inflate in (radius + margin for margin in PATH_MARGINS):
        grid = world.inflated_grid(inflate)
        if sensed is not None and len(sensed):
            grid = stamp_points(grid, sensed, inflate)
        own = tuple(int(v) for v in grid.world_to_cell(start))
        a = _free_start(grid, own)
        b = tuple(int(v) for v in grid.world_to_cell(goal))
        if a is None:
            status = PlanStatus.START_OCCUPIED
            continue
        t0 = time.perf_counter()
        result = search.plan(grid, a, b)
        cells = shortcut(grid, result.cells) if result.ok else result.cells
        wall += time.perf_counter() - t0
        expansions += result.expansions
        status = result.status
        if result.ok:
            pts = grid.cell_to_world(cells)
            first = 1 if a == own else 0
            path = np.vstack([[start[0], start[1]], pts[first:-1], [goal[0], goal[1]]])
            length = float(np.sum(np.linalg.norm(np.diff(path, axis=0), axis=1)))
            return Route(PlanStatus.OK, path, length, expansions, wall)
    return Route(status, None, float("inf"), expansions, wall)
