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

from planners.local_types import Command
from planners.outcomes import EventKind
from planners.safety_kernel import free_distance_kernel
from robots.kinematics import UnicycleLimits, limit_command
from robots.lidar import LidarModel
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
    """The static map as the safety layer checks it: every obstacle's outline and the
    floor's edge as segments (x0, y0, x1, y1), exact, so the layer keeps its margin to the
    true surface; built once per world, shared by its robots."""

    def __init__(self, segments: np.ndarray) -> None:
        """Keep the (S, 4) segments, with the lidar model's range prefilter over them."""
        self._model = LidarModel(np.asarray(segments, dtype=float).reshape(-1, 4))
        self.segments = self._model.segments

    def near(self, x: float, y: float, reach: float) -> np.ndarray:
        """(K, 4) the segments whose bounding box meets the square of half-side ``reach``."""
        return self._model.segments_near(x, y, reach)


def bisectors(here: np.ndarray, others: np.ndarray) -> np.ndarray:
    """(K, 4) the half-planes a robot at ``here`` keeps to against moving robots at
    ``others`` (K, 2): each the perpendicular bisector of the two centres, as its midpoint
    and its unit normal toward the other robot (mx, my, nx, ny). Each robot stays on its
    own side, so two robots that both do can never meet, however either turns."""
    d = np.asarray(others, dtype=float).reshape(-1, 2) - np.asarray(here, dtype=float)
    n = np.hypot(d[:, 0], d[:, 1])
    keep = n > 1e-9
    d, n = d[keep], n[keep]
    mid = np.asarray(here, dtype=float) + 0.5 * d
    return np.column_stack([mid, d / n[:, None]])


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
        planes: np.ndarray | None = None,
    ) -> Verdict:
        """The command to drive: ``cmd`` itself when the robot can still stop in time after
        one tick of it, else slowed, or braked along the arc it is on (where the last check
        found room to stop). ``points`` (N, 2) are sensed obstacle points, ``discs`` (K, 3)
        robots standing still (x, y, r), ``planes`` (P, 4) the bisectors to moving robots
        (see :func:`bisectors`)."""
        lim, dt = self.limits, self.dt
        reached = limit_command(cmd, velocity, lim, dt)
        if reached.v <= STILL:
            return Verdict(cmd)
        reach = self.stopping_distance(reached.v) + self.params.step
        obstacles = self._obstacles(pose, points, discs, planes, reach)
        free = self._free_distance(pose, reached, obstacles, reach)
        if self.stopping_distance(reached.v) <= free:
            return Verdict(cmd)
        a = lim.max_accel
        safe = a * (math.sqrt(dt * dt + 2.0 * free / a) - dt) if free > 0 else 0.0
        braking = max(lim.min_speed, velocity.v - a * dt)
        if safe >= max(braking, STILL):
            slowed = Command(safe, cmd.omega)
            driven = limit_command(slowed, velocity, lim, dt)
            # A slower speed at the same turn rate is a tighter arc: check the one driven.
            if self.stopping_distance(driven.v) <= self._free_distance(
                pose, driven, obstacles, reach
            ):
                return Verdict(slowed, EventKind.SAFETY_SLOW, free, reached.v)
        return Verdict(self._brake(velocity, braking), EventKind.SAFETY_STOP, free, reached.v)

    def _brake(self, velocity: Command, braking: float) -> Command:
        """Brake as hard as the robot can along the arc it drives now: the curvature kept,
        so it stays on the path the last check found room to stop on."""
        if velocity.v <= STILL or braking <= STILL:
            return Command(0.0, 0.0)
        return Command(0.0, velocity.omega * braking / velocity.v)

    def _obstacles(
        self,
        pose: Pose2D,
        points: np.ndarray,
        discs: np.ndarray | None,
        planes: np.ndarray | None,
        reach: float,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Everything within reach: (N, 3) discs (sensed points with r = 0, robots standing
        still), (S, 4) the static map's segments and (P, 4) the bisectors to moving robots."""
        reach_all = reach + self.radius + self.params.margin
        parts = []
        if len(points):
            close = np.hypot(points[:, 0] - pose.x, points[:, 1] - pose.y) <= reach_all
            parts.append(np.column_stack([points[close], np.zeros(int(close.sum()))]))
        if discs is not None and len(discs):
            d = np.asarray(discs, dtype=float)
            close = np.hypot(d[:, 0] - pose.x, d[:, 1] - pose.y) <= reach_all + d[:, 2]
            parts.append(d[close])
        found = np.vstack(parts) if parts else np.empty((0, 3))
        segments = self.static.near(pose.x, pose.y, reach_all) if self.static else np.empty((0, 4))
        near_planes = np.empty((0, 4))
        if planes is not None and len(planes):
            p = np.asarray(planes, dtype=float)
            near_planes = p[_plane_gaps(np.array([[pose.x, pose.y]]), p)[0] <= reach_all]
        return found, segments, near_planes

    def _free_distance(
        self,
        pose: Pose2D,
        reached: Command,
        obstacles: tuple[np.ndarray, np.ndarray, np.ndarray],
        reach: float,
    ) -> float:
        """Arc length (m) the robot can drive along the command's arc before it would come
        closer than the margin to anything it is not already closer to."""
        discs, segments, planes = obstacles
        if len(discs) == 0 and len(segments) == 0 and len(planes) == 0:
            return math.inf
        return free_distance_kernel(
            pose.x, pose.y, pose.yaw, reached.omega / reached.v, self.params.step, reach,
            self.radius, self.params.margin, discs, segments, planes,
        )  # fmt: skip


def _plane_gaps(centres: np.ndarray, planes: np.ndarray) -> np.ndarray:
    """(M, P) distance from each centre to each bisector, on the centre's own side."""
    if len(planes) == 0:
        return np.empty((len(centres), 0))
    rel = planes[None, :, :2] - centres[:, None, :]
    return (rel * planes[None, :, 2:]).sum(axis=2)


def warm_up() -> None:
    """Compile (or load) the free-distance kernel now, so no timed tick pays for it."""
    layer = SafetyLayer(0.3, UnicycleLimits(1.0, 1.0, 1.0, 1.0), 0.05)
    point = np.array([[1.0, 0.0]])
    disc = np.array([[0.0, 1.0, 0.3]])
    plane = bisectors(np.zeros(2), np.array([[0.0, -1.0]]))
    layer.check(Pose2D(0.0, 0.0, 0.0), Command(1.0, 0.0), Command(1.0, 0.5), point, disc, plane)
