"""The safety layer's free-distance walk, compiled (numba, cached next to the source).

It runs for every moving robot every control tick over every sample of its stopping arc
and every obstacle near it; in numpy the same walk is a dozen small array calls, whose
overhead alone was a fifth of a 50-robot tick.
"""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True, inline="always")
def _segment_distance(x: float, y: float, seg: np.ndarray, k: int) -> float:
    """Distance from (x, y) to segment k of ``seg`` (S, 4)."""
    ax, ay, bx, by = seg[k, 0], seg[k, 1], seg[k, 2], seg[k, 3]
    dx, dy = bx - ax, by - ay
    length2 = max(dx * dx + dy * dy, 1e-18)
    t = min(max(((x - ax) * dx + (y - ay) * dy) / length2, 0.0), 1.0)
    return math.hypot(x - (ax + t * dx), y - (ay + t * dy))


@numba.njit(cache=True)
def free_distance_kernel(
    x: float, y: float, yaw: float, kappa: float, step: float, reach: float, radius: float,
    margin: float, discs: np.ndarray, segments: np.ndarray, planes: np.ndarray,
) -> float:  # fmt: skip
    """Arc length along the arc of curvature ``kappa`` from (x, y, yaw) before the robot's
    disc would come closer than the margin (half of it to a bisector) to a disc (x, y, r),
    a segment or a bisector (mx, my, nx, ny) it is not already closer to; inf when none.

    One function on purpose: the walk stops at the first bad sample, and each obstacle's
    allowance (the margin, or its distance now when that is less) is worked out once.
    """
    nd, ns, npl = discs.shape[0], segments.shape[0], planes.shape[0]
    allowed = np.empty(nd + ns + npl, np.float64)
    for k in range(nd):
        now = math.hypot(discs[k, 0] - x, discs[k, 1] - y) - discs[k, 2] - radius
        allowed[k] = min(margin, now) - 1e-9
    for k in range(ns):
        allowed[nd + k] = min(margin, _segment_distance(x, y, segments, k) - radius) - 1e-9
    for k in range(npl):
        now = (planes[k, 0] - x) * planes[k, 2] + (planes[k, 1] - y) * planes[k, 3] - radius
        allowed[nd + ns + k] = min(0.5 * margin, now) - 1e-9
    count = int(reach / step + 1e-9) + 1
    for i in range(1, count + 1):
        s = i * step
        if abs(kappa) < 1e-9:
            cx, cy = x + s * math.cos(yaw), y + s * math.sin(yaw)
        else:
            turn = yaw + kappa * s
            cx = x + (math.sin(turn) - math.sin(yaw)) / kappa
            cy = y - (math.cos(turn) - math.cos(yaw)) / kappa
        for k in range(nd):
            gap = math.hypot(cx - discs[k, 0], cy - discs[k, 1]) - discs[k, 2] - radius
            if gap < allowed[k]:
                return max(0.0, s - step)
        for k in range(ns):
            if _segment_distance(cx, cy, segments, k) - radius < allowed[nd + k]:
                return max(0.0, s - step)
        for k in range(npl):
            gap = (planes[k, 0] - cx) * planes[k, 2] + (planes[k, 1] - cy) * planes[k, 3] - radius
            if gap < allowed[nd + ns + k]:
                return max(0.0, s - step)
    return math.inf
