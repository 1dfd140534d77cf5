"""The built world of a scenario: obstacle meshes, the occupancy grid and the collision scene.

:func:`build_world` turns the scenario's data into geometry once; planners read the grid
(inflated per robot radius, cached), the simulation and checks use the collision scene, and
display and export use the meshes.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import trimesh

from worlds.collision import CollisionScene
from worlds.grid import OccupancyGrid
from worlds.raster import rasterise
from worlds.scenario import RobotFootprint, Scenario
from worlds.shapes import merge_meshes, obstacle_mesh


@dataclass
class World:
    """A scenario's geometry: world-frame meshes, the raw grid and the FCL scene."""

    scenario: Scenario
    meshes: dict[str, trimesh.Trimesh]
    static_mesh: trimesh.Trimesh | None
    grid: OccupancyGrid
    collision: CollisionScene
    _inflated: dict[float, OccupancyGrid] = field(
        default_factory=dict, init=False, repr=False, compare=False
    )

    def inflated_grid(self, radius: float) -> OccupancyGrid:
        """The grid inflated by a robot radius (metres), built once per radius."""
        key = float(radius)
        grid = self._inflated.get(key)
        if grid is None:
            grid = self.grid.inflated(key)
            self._inflated[key] = grid
        return grid

    def free_area_m2(self) -> float:
        """Floor area in square metres of the cells no obstacle touches."""
        free = self.grid.occupied.size - int(self.grid.occupied.sum())
        return free * self.grid.resolution**2


def build_world(
    scenario: Scenario, footprints: Mapping[str, RobotFootprint] | None = None
) -> World:
    """Build meshes, grid and collision scene for a scenario.

    With ``footprints`` (by robot spec name) the robots are added to the collision scene at
    their start poses, and moving obstacles at their first waypoint; without it the scene
    holds the static obstacles only, for callers that add robots themselves. A moving
    obstacle starts facing its second waypoint.
    """
    meshes = {ob.name: obstacle_mesh(ob) for ob in scenario.obstacles}
    grid = rasterise(scenario.obstacles, scenario.floor, meshes)
    collision = CollisionScene(scenario.obstacles, meshes)
    if footprints is not None:
        for robot in scenario.robots:
            collision.add_robot(robot.id, footprints[robot.spec], robot.start.x, robot.start.y)
        for moving in scenario.moving:
            (x, y), (nx, ny) = moving.waypoints[0], moving.waypoints[1]
            collision.add_moving(moving, x, y, math.atan2(ny - y, nx - x))
    return World(scenario, meshes, merge_meshes(meshes.values()), grid, collision)
