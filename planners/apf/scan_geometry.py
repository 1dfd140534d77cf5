"""Geometry of the sensed scan that the APF planner asks about: free space along a ray, room
inside the map's bounds, clearance, and the scan with each obstacle's surface filled in."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from planners.apf.kernels import densify_kernel, free_along_kernel
from planners.local_types import LocalObservation

#: Lengths and forces below this count as zero: a guard against dividing by zero, not a
#: tuning value.
EPS = 1e-9
#: Direction components below this count as parallel to an axis of the bounds.
_PARALLEL = 1e-12
#: A point is clear when every sensed obstacle is this much (m) beyond the robot's radius:
#: a little room, so a point the robot could only just touch does not count as free.
CLEAR_MARGIN = 0.05


def norm(v: np.ndarray) -> float:
    """Length of a 2-vector (math.hypot: faster than np.linalg.norm on two numbers)."""
    return math.hypot(float(v[0]), float(v[1]))


def clear(q: np.ndarray, nearest: np.ndarray, radius: float) -> bool:
    """True when q is at least a robot radius plus :data:`CLEAR_MARGIN` from every sensed
    obstacle (``nearest``: one point per obstacle)."""
    if len(nearest) == 0:
        return True
    d = np.hypot(nearest[:, 0] - q[0], nearest[:, 1] - q[1])
    return bool(d.min() > radius + CLEAR_MARGIN)


def densified(obs: LocalObservation, spacing: float, join: float) -> LocalObservation:
    """The observation with points filled in along each obstacle's sensed surface
    (points in scan order; neighbours with the same label less than ``join`` apart,
    wrapping round, are joined), so a corner between two beams still repels and brakes."""
    if len(obs.points) < 2:
        return obs
    pts, labels = densify_kernel(
        np.ascontiguousarray(obs.points, dtype=np.float64),
        np.ascontiguousarray(obs.clusters, dtype=np.int64),
        spacing,
        join,
    )
    return dataclasses.replace(obs, points=pts, clusters=labels)


def room_within(
    x: np.ndarray,
    angle: float,
    reach: float,
    bounds: tuple[float, float, float, float] | None,
    radius: float,
) -> float:
    """How far (up to ``reach``) from x along ``angle`` a robot of ``radius`` stays inside
    ``bounds`` (x0, y0, x1, y1); ``reach`` when there are none."""
    if bounds is None:
        return reach
    x0, y0, x1, y1 = bounds[0] + radius, bounds[1] + radius, bounds[2] - radius, bounds[3] - radius
    u = (math.cos(angle), math.sin(angle))
    room = reach
    for pos, lo, hi, du in ((x[0], x0, x1, u[0]), (x[1], y0, y1, u[1])):
        if du > _PARALLEL:
            room = min(room, (hi - pos) / du)
        elif du < -_PARALLEL:
            room = min(room, (lo - pos) / du)
    return max(room, 0.0)


def free_along(
    x: np.ndarray, angle: float, reach: float, points: np.ndarray, radius: float
) -> float:
    """How far (up to ``reach``) a disc of ``radius`` can move from x along ``angle``
    before it touches a sensed point (moving along a wall it is closer than ``radius``
    to is not blocked)."""
    if len(points) == 0:
        return reach
    return float(
        free_along_kernel(
            float(x[0]),
            float(x[1]),
            math.cos(angle),
            math.sin(angle),
            reach,
            np.ascontiguousarray(points, dtype=np.float64),
            radius,
        )
    )
