"""Distance helpers for axis-aligned box obstacles, shared by the layout tests."""

from __future__ import annotations

import math

from worlds.scenario import BoxShape, StaticObstacle


def bounds(ob: StaticObstacle) -> tuple[float, float, float, float]:
    """(x0, y0, x1, y1) of an axis-aligned box obstacle."""
    assert isinstance(ob.shape, BoxShape)
    assert ob.pose.yaw == 0.0
    sx, sy, _ = ob.shape.size
    return (ob.pose.x - sx / 2, ob.pose.y - sy / 2, ob.pose.x + sx / 2, ob.pose.y + sy / 2)


def distance(p: tuple[float, float], ob: StaticObstacle) -> float:
    """Distance from a point to a box obstacle (0 inside)."""
    x0, y0, x1, y1 = bounds(ob)
    return math.hypot(max(x0 - p[0], p[0] - x1, 0.0), max(y0 - p[1], p[1] - y1, 0.0))
