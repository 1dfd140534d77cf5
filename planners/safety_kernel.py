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


@numba.njit(cache=True, inline="always")
def py_min(a: float, b: float) -> float:
    """Python's ``min(a, b)``: ``a`` unless ``b`` is smaller (so signed zeros and NaNs
    come out as they do in the interpreted code)."""
    return b if b < a else a


@numba.njit(cache=True, inline="always")
def py_max(a: float, b: float) -> float:
    """Python's ``max(a, b)``: ``a`` unless ``b`` is larger."""
    return b if b > a else a


@numba.njit(cache=True, inline="always")
def _step_toward(value: float, previous: float, lo: float, hi: float, step: float) -> float:
    """robots.kinematics._step_toward, compiled."""
    start = py_min(py_max(previous, lo), hi)
    return py_min(py_max(value, py_max(lo, start - step)), py_min(hi, start + step))


@numba.njit(cache=True)
def limit_kernel(
    v: float, omega: float, pv: float, pomega: float, limits: np.ndarray, dt: float
) -> tuple[float, float]:
    """robots.kinematics.limit_command on plain floats; ``limits`` is (min_speed, max_speed,
    max_accel, max_yaw_rate, max_yaw_accel)."""
    lo, hi, accel, rate, yaw_accel = limits[0], limits[1], limits[2], limits[3], limits[4]
    return (
        _step_toward(v, pv, lo, hi, accel * dt),
        _step_toward(omega, pomega, -rate, rate, yaw_accel * dt),
    )


@numba.njit(cache=True)
def fleet_neighbours(
    fleet: np.ndarray, i: int, neighbour_range: float
) -> tuple[np.ndarray, np.ndarray]:
    """Robot ``i``'s neighbours in the fleet array (x, y, yaw, v, radius, on_floor, active):
    the other robots on the floor within ``neighbour_range``, still ones as discs (x, y, r),
    moving ones as bisectors (mx, my, nx, ny), both in fleet order."""
    n = fleet.shape[0]
    hx, hy = fleet[i, 0], fleet[i, 1]
    discs = np.empty((n, 3), np.float64)
    planes = np.empty((n, 4), np.float64)
    nd = 0
    npl = 0
    for k in range(n):
        if k == i or not fleet[k, 5] > 0:
            continue
        if not math.hypot(fleet[k, 0] - hx, fleet[k, 1] - hy) <= neighbour_range:
            continue
        if fleet[k, 6] == 0:
            discs[nd, 0], discs[nd, 1], discs[nd, 2] = fleet[k, 0], fleet[k, 1], fleet[k, 4]
            nd += 1
        elif fleet[k, 6] > 0:
            dx, dy = fleet[k, 0] - hx, fleet[k, 1] - hy
            d = math.hypot(dx, dy)
            if d > 1e-9:
                planes[npl, 0], planes[npl, 1] = hx + 0.5 * dx, hy + 0.5 * dy
                planes[npl, 2], planes[npl, 3] = dx / d, dy / d
                npl += 1
    return discs[:nd], planes[:npl]


@numba.njit(cache=True)
def _near_obstacles(
    x: float, y: float, reach_all: float, points: np.ndarray, discs: np.ndarray,
    planes: np.ndarray, segments: np.ndarray, lo: np.ndarray, hi: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """Everything within ``reach_all``: sensed points (as discs of radius 0) then robots
    standing still, the static segments whose bounding box meets the square of that
    half-side, and the bisectors nearer than that."""
    near = np.empty((points.shape[0] + discs.shape[0], 3), np.float64)
    m = 0
    for k in range(points.shape[0]):
        if math.hypot(points[k, 0] - x, points[k, 1] - y) <= reach_all:
            near[m, 0], near[m, 1], near[m, 2] = points[k, 0], points[k, 1], 0.0
            m += 1
    for k in range(discs.shape[0]):
        if math.hypot(discs[k, 0] - x, discs[k, 1] - y) <= reach_all + discs[k, 2]:
            near[m, 0], near[m, 1], near[m, 2] = discs[k, 0], discs[k, 1], discs[k, 2]
            m += 1
    keep = np.empty(segments.shape[0], np.int64)
    s = 0
    for k in range(segments.shape[0]):
        if (
            lo[k, 0] <= x + reach_all
            and hi[k, 0] >= x - reach_all
            and lo[k, 1] <= y + reach_all
            and hi[k, 1] >= y - reach_all
        ):
            keep[s] = k
            s += 1
    near_segments = np.empty((s, 4), np.float64)
    for j in range(s):
        near_segments[j] = segments[keep[j]]
    near_planes = np.empty((planes.shape[0], 4), np.float64)
    p = 0
    for k in range(planes.shape[0]):
        gap = (planes[k, 0] - x) * planes[k, 2] + (planes[k, 1] - y) * planes[k, 3]
        if gap <= reach_all:
            near_planes[p] = planes[k]
            p += 1
    return near[:m], near_segments, near_planes[:p]


@numba.njit(cache=True)
def fleet_check_kernel(
    x: float, y: float, yaw: float, vv: float, vw: float, cv: float, cw: float,
    limits: np.ndarray, layer: np.ndarray, points: np.ndarray, fleet: np.ndarray, i: int,
    neighbour_range: float, segments: np.ndarray, lo: np.ndarray, hi: np.ndarray,
) -> tuple[int, float, float, float, float]:  # fmt: skip
    """:func:`check_kernel` for robot ``i`` of the fleet array, its neighbours found here
    (:func:`fleet_neighbours`), so a fleet's check is one call per robot."""
    discs, planes = fleet_neighbours(fleet, i, neighbour_range)
    return check_kernel(
        x, y, yaw, vv, vw, cv, cw, limits, layer, points, discs, planes, segments, lo, hi
    )


@numba.njit(cache=True)
def check_kernel(
    x: float, y: float, yaw: float, vv: float, vw: float, cv: float, cw: float,
    limits: np.ndarray, layer: np.ndarray, points: np.ndarray, discs: np.ndarray,
    planes: np.ndarray, segments: np.ndarray, lo: np.ndarray, hi: np.ndarray,
) -> tuple[int, float, float, float, float]:  # fmt: skip
    """planners.safety.SafetyLayer.check in one call: (kind, v, omega, free, asked), kind 0
    lets the command (cv, cw) through, 1 slows it to (v, omega), 2 brakes to (v, omega),
    from the pose (x, y, yaw) at the velocity (vv, vw); ``limits`` as for
    :func:`limit_kernel`, ``layer`` (dt, step, margin, radius, still)."""
    dt, step, margin, radius, still = layer[0], layer[1], layer[2], layer[3], layer[4]
    accel = limits[2]
    rv, rw = limit_kernel(cv, cw, vv, vw, limits, dt)
    if rv <= still:
        return 0, cv, cw, math.inf, 0.0
    stop_reached = rv * dt + rv * rv / (2.0 * accel)
    reach = stop_reached + step
    reach_all = reach + radius + margin
    near, near_segments, near_planes = _near_obstacles(
        x, y, reach_all, points, discs, planes, segments, lo, hi
    )
    empty = near.shape[0] == 0 and near_segments.shape[0] == 0 and near_planes.shape[0] == 0
    free = math.inf
    if not empty:
        free = free_distance_kernel(
            x, y, yaw, rw / rv, step, reach, radius, margin, near, near_segments, near_planes
        )
    if stop_reached <= free:
        return 0, cv, cw, math.inf, 0.0
    safe = accel * (math.sqrt(dt * dt + 2.0 * free / accel) - dt) if free > 0 else 0.0
    braking = py_max(limits[0], vv - accel * dt)
    if safe >= py_max(braking, still):
        dv, dw = limit_kernel(safe, cw, vv, vw, limits, dt)
        again = math.inf
        if not empty:
            again = free_distance_kernel(
                x, y, yaw, dw / dv, step, reach, radius, margin, near, near_segments, near_planes
            )
        if dv * dt + dv * dv / (2.0 * accel) <= again:
            return 1, safe, cw, free, rv
    if vv <= still or braking <= still:
        return 2, 0.0, 0.0, free, rv
    return 2, 0.0, vw * braking / vv, free, rv


@numba.njit(cache=True)
def fleet_guard_kernel(
    rows: np.ndarray, states: np.ndarray, limits: np.ndarray, layers: np.ndarray,
    points: np.ndarray, offsets: np.ndarray, fleet: np.ndarray, neighbour_range: float,
    segments: np.ndarray, lo: np.ndarray, hi: np.ndarray,
) -> np.ndarray:  # fmt: skip
    """:func:`fleet_check_kernel` for several robots of the fleet array in one call: robot
    ``rows[j]`` at ``states[j]`` (x, y, yaw, v, omega, asked v, asked omega) with its sensed
    points ``points[offsets[j]:offsets[j + 1]]``, its own ``limits[j]`` and ``layers[j]``.
    Row j of the result is (kind, v, omega, free, asked); kind -1 marks a state that is not
    finite (the caller raises the limits' error), which stops the walk there."""
    n = rows.shape[0]
    out = np.zeros((n, 5), np.float64)
    for j in range(n):
        s = states[j]
        if not (
            math.isfinite(s[5]) and math.isfinite(s[6]) and math.isfinite(s[3])
            and math.isfinite(s[4])
        ):  # fmt: skip
            out[j, 0] = -1.0
            return out[: j + 1]
        i = rows[j]
        kind, v, omega, free, asked = fleet_check_kernel(
            s[0], s[1], s[2], s[3], s[4], s[5], s[6], limits[i], layers[i],
            points[offsets[j] : offsets[j + 1]], fleet, i, neighbour_range, segments, lo, hi,
        )  # fmt: skip
        out[j, 0], out[j, 1], out[j, 2], out[j, 3], out[j, 4] = kind, v, omega, free, asked
    return out
