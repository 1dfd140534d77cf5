"""A top-down picture of an episode as an RGB array: floor, shelves, robots, movers, goals.

Drawn straight into the occupancy grid's pixels with numpy, so an RL loop can record it
every step without a plotting library or a window.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from planners.outcomes import Outcome
from runner.env.movers import mover_radius
from runner.env.state import RobotState
from worlds.scenario import MovingObstacle, Pose2D
from worlds.world import World

FLOOR_RGB = (235, 235, 230)
OBSTACLE_RGB = (120, 110, 100)
ROBOT_RGB = (40, 90, 200)
DONE_RGB = (150, 150, 150)
COLLIDED_RGB = (210, 30, 30)
MOVER_RGB = (240, 140, 20)
GOAL_RGB = (30, 160, 60)
#: Goals are drawn as squares of this half-size (m).
GOAL_HALF = 0.15


def _disc(img: np.ndarray, world: World, x: float, y: float, r: float, rgb) -> None:
    """Paint the pixels whose centres lie within ``r`` of (x, y)."""
    g = world.grid
    h, w = img.shape[:2]
    res = g.resolution
    cx, cy = (x - g.origin[0]) / res, (y - g.origin[1]) / res
    rr = r / res
    x0, x1 = max(0, int(cx - rr)), min(w, int(cx + rr) + 2)
    y0, y1 = max(0, int(cy - rr)), min(h, int(cy + rr) + 2)
    if x0 >= x1 or y0 >= y1:
        return
    ys, xs = np.mgrid[y0:y1, x0:x1]
    inside = (xs + 0.5 - cx) ** 2 + (ys + 0.5 - cy) ** 2 <= rr * rr
    img[ys[inside], xs[inside]] = rgb


def top_down(
    world: World,
    robots: Sequence[RobotState],
    movers: Mapping[str, Pose2D],
    moving: Sequence[MovingObstacle],
) -> np.ndarray:
    """(H, W, 3) uint8, north up: one pixel per grid cell."""
    occ = world.grid.occupied
    img = np.empty((*occ.shape, 3), dtype=np.uint8)
    img[:] = FLOOR_RGB
    img[occ] = OBSTACLE_RGB
    for r in robots:
        if r.goal is not None and r.active:
            _disc(img, world, r.goal[0], r.goal[1], GOAL_HALF, GOAL_RGB)
    for ob in moving:
        p = movers[ob.name]
        _disc(img, world, p.x, p.y, mover_radius(ob), MOVER_RGB)
    for r in robots:
        if r.left:
            continue
        rgb = ROBOT_RGB if r.active else COLLIDED_RGB if r.outcome is Outcome.COLLIDED else DONE_RGB
        _disc(img, world, r.pose.x, r.pose.y, r.spec.radius, rgb)
    return img[::-1].copy()
