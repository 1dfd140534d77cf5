"""A pilot's everyday tick as one compiled call: the stall watch, the check for sensed
things on the path ahead (on a fresh scan, when a replan is due), the lookahead target and
the APF planner's plain step (:mod:`planners.apf.plain_step`).

It stops at the first thing that needs the interpreter and says which (:data:`STALLED`,
:data:`BLOCKED`, the plain step's ``GOAL`` and ``MINIMUM``, or :data:`ROOM` when a window
must grow first); what it did up to there is what the interpreted steps would have done, so
:class:`runner.policy.pilot.RobotPilot` carries on from that point in Python.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from planners.apf.plain_step import DRIVE, plain_step_kernel
from planners.lookahead import clearance_kernel, track_kernel
from planners.pyfloat import py_hypot
from planners.time_window import window_push
from worlds.world import World

#: Codes beyond the plain step's (DRIVE 0, GOAL 1, MINIMUM 2).
STALLED, BLOCKED, ROOM = 3, 4, 5
#: The order of the values in the ``rules`` array of :func:`pilot_tick_kernel`.
RULE_NAMES = ("stall_window", "stall_distance", "replan_interval", "block_lookahead", "block_gap")


@dataclass(frozen=True, eq=False)
class MapCells:
    """The cells where a sensed point lies on known geometry (``World.on_the_map``), as a
    grid the compiled check reads; one per world, shared by its pilots."""

    mapped: np.ndarray
    origin: tuple[float, float]
    resolution: float

    @classmethod
    def of(cls, world: World) -> MapCells:
        """The world's answer for every cell, asked once at the cells' centres."""
        g = world.grid
        ix, iy = np.meshgrid(np.arange(g.width), np.arange(g.height))
        centres = g.cell_to_world(np.column_stack([ix.ravel(), iy.ravel()]))
        mapped = world.on_the_map(centres).reshape(g.height, g.width)
        origin = (float(g.origin[0]), float(g.origin[1]))
        return cls(np.ascontiguousarray(mapped, dtype=np.bool_), origin, float(g.resolution))


@numba.njit(cache=True)
def stall_kernel(rows: np.ndarray, meta: np.ndarray, t: float, x: float, y: float,
                 window: float, distance: float) -> bool:  # fmt: skip
    """RobotPilot._check_stall on its window of (t, x, y): record the tick; True when the
    robot moved less than ``distance`` over a full ``window``."""
    start = window_push(rows, meta, t, x, y, 0.0, window)
    moved = py_hypot(x - rows[start, 1], y - rows[start, 2])
    return t - rows[start, 0] >= window - 1e-9 and moved < distance


@numba.njit(cache=True)
def unmapped_kernel(
    points: np.ndarray, mapped: np.ndarray, ox: float, oy: float, res: float
) -> np.ndarray:
    """The points ``World.on_the_map`` does not explain, in their order."""
    h, w = mapped.shape
    keep = np.empty(points.shape[0], np.bool_)
    n = 0
    for k in range(points.shape[0]):
        cx = min(max(int(np.floor((points[k, 0] - ox) / res)), 0), w - 1)
        cy = min(max(int(np.floor((points[k, 1] - oy) / res)), 0), h - 1)
        keep[k] = not mapped[cy, cx]
        if keep[k]:
            n += 1
    out = np.empty((n, 2), np.float64)
    j = 0
    for k in range(points.shape[0]):
        if keep[k]:
            out[j, 0], out[j, 1] = points[k, 0], points[k, 1]
            j += 1
    return out


@numba.njit(cache=True)
def pilot_tick_kernel(
    t: float, x: float, y: float, yaw: float, vv: float, vw: float, gx: float, gy: float,
    points: np.ndarray, clusters: np.ndarray, fresh: bool, last_replan: float,
    rules: np.ndarray, stall_rows: np.ndarray, stall_meta: np.ndarray,
    mapped: np.ndarray, ox: float, oy: float, res: float,
    tracked: bool, path: np.ndarray, arc: np.ndarray, progress: np.ndarray,
    lookahead: float, reach: float,
    p: np.ndarray, limits: np.ndarray, dt: float, watch: np.ndarray, rows: np.ndarray,
    meta: np.ndarray, force: np.ndarray,
) -> tuple[int, float, float]:  # fmt: skip
    """(code, v, omega) of a pilot's tick: on ``DRIVE`` the command; on ``GOAL`` and
    ``MINIMUM`` the lookahead target (x, y) the plain step headed for; else zeros."""
    if stall_meta[1] >= stall_rows.shape[0] or meta[1] >= rows.shape[0]:
        return ROOM, 0.0, 0.0
    if stall_kernel(stall_rows, stall_meta, t, x, y, rules[0], rules[1]):
        return STALLED, 0.0, 0.0
    if tracked and fresh and t - last_replan >= rules[2] and points.shape[0] > 0:
        unmapped = unmapped_kernel(points, mapped, ox, oy, res)
        gap = clearance_kernel(path, arc, progress[0], rules[3], unmapped)
        if gap < rules[4]:
            return BLOCKED, 0.0, 0.0
    tx, ty = gx, gy
    if tracked:
        tx, ty = track_kernel(path, arc, progress, lookahead, reach, x, y)
    code, v, omega = plain_step_kernel(
        t, x, y, yaw, vv, vw, tx, ty, gx, gy, points, clusters, p, limits, dt, watch, rows,
        meta, force,
    )  # fmt: skip
    if code == DRIVE:
        return code, v, omega
    return code, tx, ty


def warm_up() -> None:
    """Compile (or load) the pilot's tick now, so no timed tick pays for it."""
    from planners.apf import ApfParams
    from planners.apf.machine import tick_params
    from planners.apf.plain_step import watch_params
    from planners.time_window import TimeWindow

    params = ApfParams()
    path = np.array([[0.0, 0.0], [3.0, 0.0]])
    points = np.array([[1.0, 0.5], [1.0, 0.6], [1.0, 0.7], [-1.0, 0.0]])
    clusters = np.array([0, 0, 0, 1], dtype=np.int64)
    rules = np.array([8.0, 0.3, 3.0, 2.0, 0.35])
    limits = np.array([0.0, 1.0, 1.0, 1.0, 1.0])
    stall, window = TimeWindow(), TimeWindow()
    pilot_tick_kernel(
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 3.0, 0.0, points, clusters, True, -math.inf, rules,
        stall.rows, stall.meta, np.zeros((4, 4), dtype=np.bool_), 0.0, 0.0, 1.0, True, path,
        np.array([0.0, 3.0]), np.zeros(1), 1.0, 3.0, tick_params(params), limits, 0.05,
        watch_params(params), window.rows, window.meta, np.zeros(2),
    )  # fmt: skip
