"""The plain ``APF`` step in one compiled call: the tick (:mod:`.tick_kernel`), the goal
check and the local-minimum watch over the robot's progress window, so an ordinary tick
of a robot in ``APF`` mode leaves the interpreter only to build its command.

Codes: :data:`DRIVE` (the command is the tick's), :data:`GOAL` (within the goal's
tolerance; nothing recorded) and :data:`MINIMUM` (in a minimum; the tick is recorded and
the escapes, in Python, take over).
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from planners.apf.params import ApfParams
from planners.apf.tick_kernel import apf_tick_kernel
from planners.pyfloat import py_hypot
from planners.time_window import TimeWindow, window_push

EPS = 1e-9
DRIVE, GOAL, MINIMUM = 0, 1, 2
#: The order of the values in the ``watch`` array of :func:`plain_step_kernel`.
WATCH_NAMES = (
    "goal_tolerance", "minimum_clearance", "force_floor", "progress_window", "progress_min",
)  # fmt: skip


@dataclass(frozen=True, eq=False)
class PlainStepState:
    """What :func:`plain_step_kernel` reads and updates of one planner, as it lays it out:
    the arrays are the planner's own, shared, so a caller can run its plain step."""

    params: np.ndarray
    limits: np.ndarray
    dt: float
    watch: np.ndarray
    window: TimeWindow
    force: np.ndarray


def watch_params(p: ApfParams) -> np.ndarray:
    """The values of :data:`WATCH_NAMES`: the force floor is ``min_force`` times ``k_att``
    (at least EPS), as the minimum test reads it."""
    floor = p.min_force * max(p.field_params.k_att, EPS)
    values = (p.goal_tolerance, p.minimum_clearance, floor, p.progress_window, p.progress_min)
    return np.array(values, dtype=np.float64)


@numba.njit(cache=True)
def is_minimum_kernel(
    rows: np.ndarray, meta: np.ndarray, watch: np.ndarray, t: float, x: float, y: float,
    fx: float, fy: float, to_goal: float, on_path: bool,
) -> bool:  # fmt: skip
    """planners.apf.machine.ApfPlanner._is_minimum on its progress window (t, to_goal, x,
    y): record the tick, then near-zero force or too little progress over the window."""
    start = window_push(rows, meta, t, to_goal, x, y, watch[3])
    if to_goal < watch[1]:
        return False
    if py_hypot(fx, fy) < watch[2]:
        return True
    t0, d0, x0, y0 = rows[start, 0], rows[start, 1], rows[start, 2], rows[start, 3]
    progress = py_hypot(x - x0, y - y0) if on_path else d0 - to_goal
    return t - t0 >= watch[3] - EPS and progress < watch[4]


@numba.njit(cache=True)
def plain_step_kernel(
    t: float, x: float, y: float, yaw: float, vv: float, vw: float, tx: float, ty: float,
    gx: float, gy: float, points: np.ndarray, clusters: np.ndarray, p: np.ndarray,
    limits: np.ndarray, dt: float, watch: np.ndarray, rows: np.ndarray, meta: np.ndarray,
    force: np.ndarray,
) -> tuple[int, float, float]:  # fmt: skip
    """(code, v, omega) of one plain APF tick at time ``t``; on :data:`DRIVE` the force the
    robot heads along (zero when it brakes to a stop) goes into ``force``. The progress
    window (``rows``, ``meta``) needs room for one more row."""
    out = apf_tick_kernel(x, y, yaw, vv, vw, tx, ty, gx, gy, points, clusters, p, limits, dt)
    to_goal, fx, fy, stopped, v, omega = out[0], out[1], out[2], out[3], out[4], out[5]
    if to_goal <= watch[0]:
        return GOAL, 0.0, 0.0
    on_path = tx != gx or ty != gy
    if is_minimum_kernel(rows, meta, watch, t, x, y, fx, fy, to_goal, on_path):
        return MINIMUM, 0.0, 0.0
    if stopped:
        force[0], force[1] = 0.0, 0.0
    else:
        force[0], force[1] = fx, fy
    return DRIVE, v, omega
