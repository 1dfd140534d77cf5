"""The safety layer between every local planner and the wheels, as Nav2's collision monitor
sits between its controller and the base.

Given the robot's disc, its speed and limits, what it senses, the static map and (in a
fleet) where the other robots are heading, it lets a command through only if, after one
control tick of it, the robot can still brake to a stop before touching anything: it walks
the arc the command drives, plus the braking distance, and finds the free distance along it.
A command that asks for more is slowed to the fastest speed that still stops in time (a
``slow`` intervention) or to a stop (``stop``). Turning on the spot is always let through:
the footprint is a disc. By induction a robot that starts clear stays clear of everything
it knows about, whatever the planner asks for.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from planners.local_types import Command
from planners.outcomes import EventKind
from robots.kinematics import UnicycleLimits, limit_command
from worlds.grid import OccupancyGrid
from worlds.scenario import Pose2D

#: Speeds below this (m/s) count as standing still.
STILL = 1e-3


@dataclass(frozen=True)
class SafetyParams:
    """How much room the safety layer keeps."""

    #: Clearance (m) kept to anything the robot drives toward: room for the control tick's
    #: rounding and for sensed points a few centimetres off the true surface.
    margin: float = 0.03
    #: Spacing (m) of the checked centres along the path ahead. A point the disc would touch
    #: between two centres is within the margin of one of them while the spacing is under
    #: 2 sqrt(2 r margin) (0.19 m for the smallest robot, r = 0.15 m).
    step: float = 0.05

    def __post_init__(self) -> None:
        for name in ("margin", "step"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"SafetyParams.{name} must be a positive number, got {value!r}")


@dataclass(frozen=True)
class Verdict:
    """The command let through, and the intervention if there was one (None, or
    ``EventKind.SAFETY_SLOW`` / ``EventKind.SAFETY_STOP``) with the free distance (m) along
    the path ahead that triggered it."""

    command: Command
    kind: EventKind | None = None
    free: float = math.inf
    asked: float = 0.0


class SafetyMap:
    """The static map as discs the safety layer checks: the blocked cells that border free
    ones, each as the disc round the cell (half its diagonal, so the true surface inside the
    cell lies within it), and the floor's edge; built once per world, shared by its robots."""

    def __init__(self, grid: OccupancyGrid, floor: tuple[float, float]) -> None:
        """Outline the grid's obstacles and the floor's edge as points."""
        occ = grid.occupied
        free = ~occ
        edge = np.zeros_like(occ)
        edge[1:, :] |= free[:-1, :]
        edge[:-1, :] |= free[1:, :]
        edge[:, 1:] |= free[:, :-1]
        edge[:, :-1] |= free[:, 1:]
        iy, ix = np.nonzero(occ & edge)
        cells = np.column_stack([ix, iy])
        outline = grid.cell_to_world(cells) if len(cells) else np.empty((0, 2))
        w, h = floor
        n = max(2, math.ceil(max(w, h) / grid.resolution) + 1)
        xs, ys = np.linspace(0.0, w, n), np.linspace(0.0, h, n)
        border = np.vstack([
            np.column_stack([xs, np.zeros(n)]), np.column_stack([xs, np.full(n, h)]),
            np.column_stack([np.zeros(n), ys]), np.column_stack([np.full(n, w), ys]),
        ])  # fmt: skip
        self.points = np.vstack([np.asarray(outline, dtype=float).reshape(-1, 2), border])
        #: Every point's disc radius (m).
        self.radius = grid.resolution * math.sqrt(0.5)
        self._tree = cKDTree(self.points)

    def near(self, x: float, y: float, reach: float) -> np.ndarray:
        """(K, 2) map points within ``reach`` of (x, y)."""
        return self.points[self._tree.query_ball_point((x, y), reach)]


def stopping_discs(
    xy: np.ndarray, yaw: np.ndarray, speed: np.ndarray, radius: np.ndarray,
    accel: np.ndarray, dt: float,
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """Discs (K, 3) x, y, r covering where each robot can be before it stops: from where it
    is along its heading, one tick at its speed and then its braking distance, a disc every
    radius; and (K,) the index of the robot each disc belongs to."""
    v = np.maximum(np.asarray(speed, dtype=float), 0.0)
    r = np.asarray(radius, dtype=float)
    reach = v * dt + v * v / (2.0 * np.asarray(accel, dtype=float))
    count = np.ceil(reach / r).astype(np.int64) + 1
    owner = np.repeat(np.arange(len(v)), count)
    k = np.arange(len(owner)) - np.repeat(np.cumsum(count) - count, count)
    s = np.minimum(k * r[owner], reach[owner])
    c, si = np.cos(np.asarray(yaw)[owner]), np.sin(np.asarray(yaw)[owner])
    discs = np.column_stack([xy[owner, 0] + s * c, xy[owner, 1] + s * si, r[owner]])
    return discs, owner


class SafetyLayer:
    """One robot's safety layer."""

    def __init__(
        self,
        radius: float,
        limits: UnicycleLimits,
        dt: float,
        params: SafetyParams = SafetyParams(),
        static: SafetyMap | None = None,
    ) -> None:
        """For a disc of ``radius`` with these limits, stepping every ``dt`` seconds."""
        self.radius = float(radius)
        self.limits = limits
        self.dt = float(dt)
        self.params = params
        self.static = static

    def stopping_distance(self, v: float) -> float:
        """How far (m) the robot travels in one tick at ``v`` and then braking to a stop."""
        return v * self.dt + v * v / (2.0 * self.limits.max_accel)

    def check(
        self,
        pose: Pose2D,
        velocity: Command,
        cmd: Command,
        points: np.ndarray,
        discs: np.ndarray | None = None,
    ) -> Verdict:
        """The command to drive: ``cmd`` itself when the robot can still stop in time after
        one tick of it, else slowed or stopped. ``points`` (N, 2) are sensed obstacle points,
        ``discs`` (K, 3) other robots' stopping discs (x, y, r)."""
        lim, dt = self.limits, self.dt
        reached = limit_command(cmd, velocity, lim, dt)
        braking = max(lim.min_speed, velocity.v - lim.max_accel * dt)
        if reached.v <= braking + STILL or reached.v <= STILL:
            return Verdict(cmd)
        reach = self.stopping_distance(reached.v) + self.params.step
        obstacles = self._obstacles(pose, points, discs, reach)
        free = self._free_distance(pose, reached, obstacles, reach)
        if self.stopping_distance(reached.v) <= free:
            return Verdict(cmd)
        a = lim.max_accel
        safe = a * (math.sqrt(dt * dt + 2.0 * free / a) - dt) if free > 0 else 0.0
        kind = EventKind.SAFETY_STOP if safe < STILL else EventKind.SAFETY_SLOW
        v = max(braking, min(safe, reached.v)) if safe >= STILL else braking
        return Verdict(Command(v, cmd.omega), kind, free, reached.v)

    def _obstacles(
        self, pose: Pose2D, points: np.ndarray, discs: np.ndarray | None, reach: float
    ) -> np.ndarray:
        """(N, 3) everything within reach as discs: sensed and map points (r = 0) and the
        other robots' stopping discs."""
        reach_all = reach + self.radius + self.params.margin
        parts = []
        if len(points):
            close = np.hypot(points[:, 0] - pose.x, points[:, 1] - pose.y) <= reach_all
            parts.append(np.column_stack([points[close], np.zeros(int(close.sum()))]))
        if self.static is not None:
            near = self.static.near(pose.x, pose.y, reach_all + self.static.radius)
            if len(near):
                parts.append(np.column_stack([near, np.full(len(near), self.static.radius)]))
        if discs is not None and len(discs):
            parts.append(np.asarray(discs, dtype=float))
        return np.vstack(parts) if parts else np.empty((0, 3))

    def _free_distance(
        self, pose: Pose2D, reached: Command, obstacles: np.ndarray, reach: float
    ) -> float:
        """Arc length (m) the robot can drive along the command's arc before it would come
        closer than the margin to anything it is not already closer to."""
        if len(obstacles) == 0:
            return math.inf
        step = self.params.step
        s = np.arange(step, reach + step, step)
        kappa = reached.omega / reached.v
        centres = _arc(pose, kappa, s)
        ox, oy, orad = obstacles[:, 0], obstacles[:, 1], obstacles[:, 2]
        now = np.hypot(ox - pose.x, oy - pose.y) - orad - self.radius
        allowed = np.minimum(self.params.margin, now) - 1e-9
        gaps = (
            np.hypot(centres[:, 0, None] - ox[None, :], centres[:, 1, None] - oy[None, :])
            - orad[None, :]
            - self.radius
        )
        bad = (gaps < allowed[None, :]).any(axis=1)
        if not bad.any():
            return math.inf
        first = int(np.argmax(bad))
        return max(0.0, float(s[first]) - step)


def _arc(pose: Pose2D, kappa: float, s: np.ndarray) -> np.ndarray:
    """(M, 2) centres after driving arc lengths ``s`` with curvature ``kappa`` from ``pose``."""
    yaw = pose.yaw
    if abs(kappa) < 1e-9:
        return np.column_stack([pose.x + s * math.cos(yaw), pose.y + s * math.sin(yaw)])
    turn = yaw + kappa * s
    return np.column_stack(
        [
            pose.x + (np.sin(turn) - math.sin(yaw)) / kappa,
            pose.y - (np.cos(turn) - math.cos(yaw)) / kappa,
        ]
    )
