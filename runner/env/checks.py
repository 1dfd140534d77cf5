"""The fleet's checks after every move: FCL contacts and clearances, and the floor's edge.

A robot that touches a static obstacle, another robot, a moving obstacle or the floor's
edge ends as collided; every robot's clearance (surface distance to the nearest thing of
any kind) is measured every tick, for the log and the metrics.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from planners.outcomes import EventKind, Outcome
from runner.env.state import RobotState
from worlds.collision import CollisionScene

#: Where robots that left the floor are put in the collision scene: far off it, each in a
#: place of its own, so they meet nothing, not even each other.
OFF_FLOOR = -1e4
OFF_FLOOR_SPACING = 10.0
#: What a robot touching the floor's edge is said to have hit.
FLOOR_EDGE = "floor_edge"


def on_floor(floor: tuple[float, float], x: float, y: float, radius: float) -> bool:
    """True when a disc of ``radius`` at (x, y) lies on the floor (its edge is a wall)."""
    w, h = floor
    return radius <= x <= w - radius and radius <= y <= h - radius


def positions(robots: Sequence[RobotState]) -> np.ndarray:
    """(N, 2) where each robot physically is: its pose, or far off the floor once it left."""
    return np.array(
        [
            [OFF_FLOOR - OFF_FLOOR_SPACING * i, OFF_FLOOR] if r.left else [r.pose.x, r.pose.y]
            for i, r in enumerate(robots)
        ]
    )


def check_fleet(
    scene: CollisionScene,
    robots: Sequence[RobotState],
    floor: tuple[float, float],
    t: float,
) -> np.ndarray:
    """FCL contacts and clearance for every robot at ``t``: a contact (or the floor's edge)
    ends a running robot as collided; returns the (N,) clearances in ``robots`` order."""
    scene.set_robot_poses(positions(robots))
    static = scene.robot_static_distances()
    gaps = scene.robot_clearances(static.distances)
    by_id = {r.id: r for r in robots}
    for r, gap in zip(robots, gaps, strict=True):
        if r.active:
            r.min_clearance = min(r.min_clearance, float(gap))
    hits: dict[str, list[str]] = {}
    for robot, other in scene.robot_static_contacts():
        hits.setdefault(robot, []).append(other)
    for a_id, b_id in scene.robot_contacts():
        hits.setdefault(a_id, []).append(b_id)
        if b_id in by_id:
            hits.setdefault(b_id, []).append(a_id)
    for r in robots:
        if r.active and not on_floor(floor, r.pose.x, r.pose.y, r.spec.radius):
            hits.setdefault(r.id, []).append(FLOOR_EDGE)
    for robot_id, others in hits.items():
        r = by_id[robot_id]
        if not r.active:
            continue
        r.collisions += 1
        r.emit(EventKind.COLLISION, t, {"with": ",".join(sorted(set(others)))})
        r.end(Outcome.COLLIDED, t)
    return gaps
