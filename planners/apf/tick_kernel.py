"""The APF planner's everyday tick as one compiled (numba) call: the scan's surface filled
in, each obstacle's nearest point, the shaped force toward the target and the braked
command along it (:mod:`.shaping`), for a robot in plain ``APF`` mode.

It repeats the interpreted steps' float operations in their order (see
:mod:`planners.pyfloat`), so a robot decides exactly as the step-by-step code would; the
escapes, which run a few times an episode, stay in Python.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from planners.apf.kernels import densify_kernel, free_along_kernel
from planners.fields import _nearest_kernel, _repulsion_kernel
from planners.pyfloat import np_dot2, np_norm2, py_hypot, py_max, py_min
from planners.safety_kernel import limit_kernel

EPS = 1e-9
TWO_PI = 2.0 * math.pi
#: Braking looks this far (m) ahead (planners.apf.shaping.BRAKE_LOOKAHEAD).
BRAKE_LOOKAHEAD = 3.0
#: The turn gain of robots.kinematics.heading_command.
HEADING_GAIN = 2.0

#: (distance to the goal, force x, force y, stopped, v, omega, points, labels, nearest).
TickResult = tuple[float, float, float, bool, float, float, np.ndarray, np.ndarray, np.ndarray]
#: The order of the values in the ``params`` array of :func:`apf_tick_kernel`.
PARAM_NAMES = (
    "surface_spacing", "surface_join", "k_att", "k_rep", "influence", "sigma", "radius",
    "min_rho", "improved", "attraction_range", "goal_fade", "bumper", "bumper_gain",
    "slide_distance", "brake_margin", "stop_margin", "approach_speed",
)  # fmt: skip


@numba.njit(cache=True)
def wrap_angle(angle: float) -> float:
    """robots.kinematics.wrap_angle: CPython's math.remainder by 2 pi, into (-pi, pi]."""
    ax, ay = abs(angle), TWO_PI
    m = np.fmod(ax, ay)
    c = ay - m
    if m < c:
        r = m
    elif m > c:
        r = -c
    else:
        r = m - 2.0 * np.fmod(0.5 * (ax - m), ay)
    wrapped = math.copysign(1.0, angle) * r
    return wrapped + TWO_PI if wrapped <= -math.pi else wrapped


@numba.njit(cache=True)
def heading_kernel(
    yaw: float, vv: float, vw: float, heading: float, scale: float, limits: np.ndarray,
    dt: float,
) -> tuple[float, float]:  # fmt: skip
    """robots.kinematics.heading_command toward the angle ``heading``, then the limits."""
    error = wrap_angle(heading - yaw)
    size = abs(error)
    rate = py_min(py_min(HEADING_GAIN * size, math.sqrt(2.0 * limits[4] * size)), limits[3])
    omega = math.copysign(rate, error)
    v = scale * limits[1] * py_max(0.0, math.cos(error))
    return limit_kernel(v, omega, vv, vw, limits, dt)


@numba.njit(cache=True)
def _free_along(x: float, y: float, angle: float, points: np.ndarray, radius: float) -> float:
    """planners.apf.scan_geometry.free_along over ``BRAKE_LOOKAHEAD``."""
    if points.shape[0] == 0:
        return BRAKE_LOOKAHEAD
    return free_along_kernel(
        x, y, math.cos(angle), math.sin(angle), BRAKE_LOOKAHEAD, points, radius
    )


@numba.njit(cache=True)
def shaped_force_kernel(
    x: float, y: float, tx: float, ty: float, gx: float, gy: float, nearest: np.ndarray,
    p: np.ndarray,
) -> tuple[float, float]:  # fmt: skip
    """planners.apf.shaping.shaped_force: capped pull, faded repulsion, bumper, slide."""
    k_att, radius = p[2], p[6]
    dx, dy = tx - x, ty - y
    n = py_hypot(dx, dy)
    reach = p[9]
    if not n <= reach:
        tx, ty = x + dx * (reach / n), y + dy * (reach / n)
    fx, fy = k_att * (tx - x), k_att * (ty - y)
    m = nearest.shape[0]
    if m == 0:
        return fx, fy
    fade = py_min(1.0, py_hypot(gx - x, gy - y) / p[10])
    rx, ry, _ = _repulsion_kernel(x, y, nearest, p[3], p[4], p[5], radius, p[7], p[8] > 0)
    fx, fy = fx + fade * rx, fy + fade * ry
    bumper = p[11]
    sx, sy, hits = 0.0, 0.0, 0
    for k in range(m):
        d = math.hypot(nearest[k, 0] - x, nearest[k, 1] - y)
        gap = d - radius
        if gap < bumper and d > EPS:
            depth = (bumper - gap) / bumper
            ax, ay = depth * ((x - nearest[k, 0]) / d), depth * ((y - nearest[k, 1]) / d)
            if hits == 0:
                sx, sy = ax, ay
            else:
                sx, sy = sx + ax, sy + ay
            hits += 1
    gain = p[12] * k_att
    fx, fy = fx + gain * sx, fy + gain * sy
    best, kb = math.inf, 0
    for k in range(m):
        d = math.hypot(nearest[k, 0] - x, nearest[k, 1] - y)
        if d < best:
            best, kb = d, k
    if best >= p[13] + radius or best < EPS:
        return fx, fy
    nx, ny = (x - nearest[kb, 0]) / best, (y - nearest[kb, 1]) / best
    inward = np_dot2(fx, fy, nx, ny)
    if inward < 0:
        fx, fy = fx - inward * nx, fy - inward * ny
    return fx, fy


@numba.njit(cache=True)
def apf_tick_kernel(
    x: float, y: float, yaw: float, vv: float, vw: float, tx: float, ty: float, gx: float,
    gy: float, points: np.ndarray, clusters: np.ndarray, p: np.ndarray, limits: np.ndarray,
    dt: float,
) -> TickResult:  # fmt: skip
    """One plain APF tick from (x, y, yaw) at velocity (vv, vw) toward the target (tx, ty)
    for the goal (gx, gy): (distance to the goal, force x, force y, stopped, v, omega, the
    filled-in points and labels, each obstacle's nearest point). ``stopped`` means a zero
    force, so the robot brakes to a stop; ``p`` holds :data:`PARAM_NAMES`."""
    to_goal = np_norm2(gx - x, gy - y)
    pts, labels = points, clusters
    if points.shape[0] >= 2:
        pts, labels = densify_kernel(points, clusters, p[0], p[1])
    nearest = _nearest_kernel(x, y, pts, labels)
    fx, fy = shaped_force_kernel(x, y, tx, ty, gx, gy, nearest, p)
    n = py_hypot(fx, fy)
    if n < EPS:
        v, omega = limit_kernel(0.0, 0.0, vv, vw, limits, dt)
        return to_goal, fx, fy, True, v, omega, pts, labels, nearest
    dir_x, dir_y = fx / n, fy / n
    scale = py_min(1.0, n / py_max(p[2], EPS))
    heading = math.atan2(dir_y, dir_x)
    body = p[6] + p[14]
    ahead = py_min(_free_along(x, y, yaw, pts, body), _free_along(x, y, heading, pts, body))
    room = py_max(ahead - p[15], 0.0)
    a, u = limits[2], p[16]
    v_safe = math.sqrt(u * u + 2.0 * a * room) - u
    scale = py_min(scale, v_safe / limits[1])
    v, omega = heading_kernel(yaw, vv, vw, heading, scale, limits, dt)
    return to_goal, fx, fy, False, v, omega, pts, labels, nearest
