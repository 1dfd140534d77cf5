"""The built world of a scenario: obstacle meshes, the occupancy grid and the collision scene.

:func:`build_world` turns the scenario's data into geometry once; planners read the grid
(inflated per robot radius, cached), the simulation and checks use the collision scene, and
display and export use the meshes.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
import trimesh

from worlds.grid import OccupancyGrid
from worlds.raster import rasterise
from worlds.scenario import RobotFootprint, Scenario
from worlds.scenario_generated import expand_fleet
from worlds.shapes import merge_meshes, obstacle_mesh
from worlds.static_scene import StaticScene


@dataclass
class World:
    """A scenario's geometry: world-frame meshes, the raw grid and the static FCL scene.

    Nothing of an episode lives here, so one world serves any number of episodes."""

    scenario: Scenario
    meshes: dict[str, trimesh.Trimesh]
    static_mesh: trimesh.Trimesh | None
    grid: OccupancyGrid
    collision: StaticScene
    _inflated: dict[float, OccupancyGrid] = field(
        default_factory=dict, init=False, repr=False, compare=False
    )
    _mapped: np.ndarray | None = field(default=None, init=False, repr=False, compare=False)

    def inflated_grid(self, radius: float) -> OccupancyGrid:
        """The grid inflated by a robot radius (metres), built once per radius. The floor's
        edge is a wall too: cells whose centre is closer than ``radius`` to it are blocked."""
        key = float(radius)
        grid = self._inflated.get(key)
        if grid is None:
            grid = self.grid.inflated(key)
            w, h = self.scenario.floor.size
            ix = np.arange(grid.width)
            iy = np.arange(grid.height)
            cx = (ix + 0.5) * grid.resolution + grid.origin[0]
            cy = (iy + 0.5) * grid.resolution + grid.origin[1]
            near_x = (cx < key) | (cx > w - key)
            near_y = (cy < key) | (cy > h - key)
            edge = near_y[:, None] | near_x[None, :]
            if edge.any():
                grid = OccupancyGrid(grid.occupied | edge, grid.resolution, grid.origin, grid.name)
            self._inflated[key] = grid
        return grid

    def on_the_map(self, points: np.ndarray) -> np.ndarray:
        """(N,) True for sensed points the map already explains: on a static obstacle (its
        grid cell or a neighbour is blocked) or at the floor's edge. The rest are things the
        map does not know, such as people, forklifts and other robots."""
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        mapped = self._mapped_cells()
        cells = self.grid.world_to_cell(pts)
        x = np.clip(cells[:, 0], 0, mapped.shape[1] - 1)
        y = np.clip(cells[:, 1], 0, mapped.shape[0] - 1)
        return mapped[y, x]

    def _mapped_cells(self) -> np.ndarray:
        """Blocked cells grown by one cell, with the grid's outer ring: where a sensed point
        lies on known geometry (built once)."""
        if self._mapped is None:
            occ = self.grid.occupied
            grown = occ.copy()
            grown[1:, :] |= occ[:-1, :]
            grown[:-1, :] |= occ[1:, :]
            grown[:, 1:] |= grown[:, :-1].copy()
            grown[:, :-1] |= grown[:, 1:].copy()
            grown[[0, -1], :] = True
            grown[:, [0, -1]] = True
            self._mapped = grown
        return self._mapped

    def free_area_m2(self) -> float:
        """Floor area in square metres of the cells no obstacle touches."""
        free = self.grid.occupied.size - int(self.grid.occupied.sum())
        return free * self.grid.resolution**2


def build_world(
    scenario: Scenario, footprints: Mapping[str, RobotFootprint] | None = None
) -> World:
    """Build meshes, grid and the static collision scene for a scenario. With the robot
    footprints, a ``fleet:`` is expanded into robots on the built grid, so the world's
    scenario holds every robot (raises FleetError when they do not fit)."""
    meshes = {ob.name: obstacle_mesh(ob) for ob in scenario.obstacles}
    grid = rasterise(scenario.obstacles, scenario.floor, meshes)
    collision = StaticScene(scenario.obstacles, meshes)
    world = World(scenario, meshes, merge_meshes(meshes.values()), grid, collision)
    if footprints is not None and scenario.fleet is not None:
        world.scenario = expand_fleet(scenario, world.inflated_grid, footprints)
    return world
