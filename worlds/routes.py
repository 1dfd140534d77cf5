"""Where a moving obstacle is at a sim time: constant speed along its waypoints.

A route runs through the waypoints in order; with ``mode == "loop"`` it closes back to the
first waypoint and repeats every ``length / speed`` seconds, with ``"once"`` it stops at the
last waypoint. The obstacle faces along the leg it is on (the leg starting at a waypoint it
stands on; the last leg once stopped). Repeated waypoints make no leg. Pure and deterministic.
"""

from __future__ import annotations

import math
from bisect import bisect_right
from dataclasses import dataclass
from functools import lru_cache
from itertools import pairwise

from worlds.errors import AisleError
from worlds.scenario import MovingObstacle, Pose2D


class RouteError(AisleError):
    """A moving obstacle's route or the time asked for is unusable."""


@dataclass(frozen=True)
class Route:
    """A route's legs: start points, unit directions, headings and distances where each starts."""

    starts: tuple[tuple[float, float], ...]
    directions: tuple[tuple[float, float], ...]
    headings: tuple[float, ...]
    offsets: tuple[float, ...]
    end: tuple[float, float]
    length: float
    loop: bool


@lru_cache(maxsize=256)
def _route(name: str, waypoints: tuple[tuple[float, float], ...], mode: str) -> Route:
    """The legs of a waypoint list, built once per route."""
    if mode not in ("loop", "once"):
        raise RouteError(f"moving obstacle {name!r}: mode must be 'loop' or 'once', got {mode!r}")
    pts = [(float(x), float(y)) for x, y in waypoints]
    if not all(math.isfinite(c) for p in pts for c in p):
        raise RouteError(f"moving obstacle {name!r}: waypoints must be finite")
    if mode == "loop":
        pts.append(pts[0])
    starts, directions, headings, offsets = [], [], [], []
    length = 0.0
    for (x0, y0), (x1, y1) in pairwise(pts):
        leg = math.hypot(x1 - x0, y1 - y0)
        if leg == 0.0:
            continue
        starts.append((x0, y0))
        directions.append(((x1 - x0) / leg, (y1 - y0) / leg))
        headings.append(math.atan2(y1 - y0, x1 - x0))
        offsets.append(length)
        length += leg
    if not starts:
        raise RouteError(f"moving obstacle {name!r}: needs two different waypoints")
    legs = (tuple(starts), tuple(directions), tuple(headings), tuple(offsets))
    return Route(*legs, end=pts[-1], length=length, loop=mode == "loop")


def route_of(ob: MovingObstacle) -> Route:
    """The legs of a moving obstacle's route (RouteError when it has none)."""
    return _route(ob.name, tuple(tuple(p) for p in ob.waypoints), ob.mode)


def route_length(ob: MovingObstacle) -> float:
    """Length in metres of one pass: the closed polygon for a loop, the polyline for once."""
    return route_of(ob).length


def route_pose(ob: MovingObstacle, t: float) -> Pose2D:
    """Where the obstacle is at sim time ``t`` seconds (t >= 0), facing along its leg."""
    t = float(t)
    if not (math.isfinite(t) and t >= 0.0):
        raise RouteError(f"moving obstacle {ob.name!r}: time must be finite and >= 0, got {t}")
    speed = float(ob.speed)
    if not (math.isfinite(speed) and speed > 0.0):
        raise RouteError(f"moving obstacle {ob.name!r}: speed must be positive, got {ob.speed}")
    route = route_of(ob)
    s = speed * t
    if route.loop:
        s = math.fmod(s, route.length)
    elif s >= route.length:
        return Pose2D(route.end[0], route.end[1], route.headings[-1])
    i = bisect_right(route.offsets, s) - 1
    (x, y), (dx, dy) = route.starts[i], route.directions[i]
    along = s - route.offsets[i]
    return Pose2D(x + along * dx, y + along * dy, route.headings[i])
