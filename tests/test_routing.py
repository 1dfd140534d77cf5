"""Global routes for episode robots: the floor's edge as a wall, sensed points, margins."""

from __future__ import annotations

import numpy as np

from planners.types import PlanStatus
from runner.policy.routing import plan_route, stamp_points
from worlds.grid import OccupancyGrid
from worlds.scenario import BoxShape, Floor, Pose2D, Scenario, StaticObstacle
from worlds.world import build_world


def _world(*boxes: tuple[float, float, float, float], size=(10.0, 6.0)):
    """A floor with boxes given as (x0, y0, x1, y1)."""
    obstacles = tuple(
        StaticObstacle(
            f"b{i}", BoxShape((x1 - x0, y1 - y0, 1.0)), Pose2D((x0 + x1) / 2, (y0 + y1) / 2)
        )
        for i, (x0, y0, x1, y1) in enumerate(boxes)
    )
    return build_world(Scenario("routes", 0, Floor(size, 0.05), obstacles, (), ()))


def test_the_floor_edge_is_inflated_like_a_wall():
    world = _world()
    grid = world.inflated_grid(0.3)
    centres_x = (np.arange(grid.width) + 0.5) * grid.resolution
    free_cols = (~grid.occupied).any(axis=0)
    assert centres_x[free_cols].min() >= 0.3 and centres_x[free_cols].max() <= 10.0 - 0.3
    assert grid.occupied[:, 0].all() and grid.occupied[0, :].all()
    assert not world.grid.occupied.any()  # the raw grid has no obstacles at all


def test_a_wall_with_a_wide_and_a_narrow_gap_is_passed_at_the_wide_one():
    # A wall across x = 5 with a 0.8 m gap near the straight line and a 1.4 m gap far off it.
    world = _world((4.8, 0.0, 5.2, 2.6), (4.8, 3.4, 5.2, 4.3), (4.8, 5.7, 5.2, 6.0))
    route = plan_route(world, "astar-improved", 0.3, (1.0, 3.0), (9.0, 3.0))
    assert route.ok
    crossing = np.interp(5.0, route.path[:, 0], route.path[:, 1])
    assert 4.3 < crossing < 5.7  # through the 1.4 m gap
    narrow_only = _world((4.8, 0.0, 5.2, 2.6), (4.8, 3.4, 5.2, 6.0))
    squeeze = plan_route(narrow_only, "astar-improved", 0.3, (1.0, 3.0), (9.0, 3.0))
    assert squeeze.ok  # the 0.8 m gap is still a way when it is the only one
    assert 2.6 < np.interp(5.0, squeeze.path[:, 0], squeeze.path[:, 1]) < 3.4


def test_sensed_points_are_planned_round_and_the_map_explains_its_own():
    world = _world((4.0, 0.0, 6.0, 2.0))
    on_shelf = np.array([[4.0, 1.0], [5.0, 2.0]])  # on the box's faces
    at_edge = np.array([[0.0, 3.0], [10.0, 4.0]])  # on the floor's edge
    a_person = np.array([[5.0, 4.0]])
    assert world.on_the_map(np.vstack([on_shelf, at_edge])).all()
    assert not world.on_the_map(a_person).any()
    clear = plan_route(world, "astar-improved", 0.3, (1.0, 4.0), (9.0, 4.0))
    blocked = plan_route(world, "astar-improved", 0.3, (1.0, 4.0), (9.0, 4.0), a_person)
    assert clear.ok and blocked.ok
    d = np.hypot(blocked.path[:, 0] - 5.0, blocked.path[:, 1] - 4.0)
    assert d.min() > 0.3 and blocked.cost > clear.cost


def test_stamping_blocks_the_cells_near_each_point_only():
    grid = OccupancyGrid(np.zeros((20, 20), dtype=bool), 0.1)
    stamped = stamp_points(grid, np.array([[1.0, 1.0]]), 0.25)
    centres = grid.cell_to_world(np.argwhere(stamped.occupied)[:, ::-1])
    assert len(centres) > 0
    assert np.hypot(centres[:, 0] - 1.0, centres[:, 1] - 1.0).max() < 0.25
    assert stamp_points(grid, np.empty((0, 2)), 0.25) is grid


def test_a_start_inside_the_inflation_is_moved_to_the_nearest_free_cell():
    world = _world((4.0, 0.0, 6.0, 3.0))
    route = plan_route(world, "astar-improved", 0.3, (3.8, 1.0), (9.0, 4.5))  # 0.2 m off the box
    assert route.ok
    assert tuple(route.path[0]) == (3.8, 1.0)  # the path still starts where the robot is
    assert route.path[1][0] < 3.6  # and steps out of the inflation first
    inside = plan_route(world, "astar-improved", 0.3, (5.0, 1.5), (9.0, 4.5))  # deep in the box
    assert not inside.ok and inside.status is PlanStatus.START_OCCUPIED
