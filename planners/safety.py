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
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from planners.local_types import Command
from planners.outcomes import EventKind
from planners.safety_kernel import check_kernel, fleet_check_kernel, fleet_guard_kernel
from robots.kinematics import UnicycleLimits, limit_command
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
        """Keep the (S, 4) segments and their bounding boxes (for the range prefilter)."""
        self.segments = np.ascontiguousarray(np.asarray(segments, dtype=float).reshape(-1, 4))
        s = self.segments
        self.lo = np.ascontiguousarray(np.minimum(s[:, :2], s[:, 2:]))
        self.hi = np.ascontiguousarray(np.maximum(s[:, :2], s[:, 2:]))


_NO_SEGMENTS = SafetyMap(np.empty((0, 4)))
_NO_DISCS = np.empty((0, 3))
_NO_PLANES = np.empty((0, 4))
_KINDS: tuple[EventKind | None, ...] = (None, EventKind.SAFETY_SLOW, EventKind.SAFETY_STOP)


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
    """One robot's safety layer; each check is one compiled call
    (:mod:`planners.safety_kernel`)."""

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
        self._map = static if static is not None else _NO_SEGMENTS
        self._limits = np.array(
            [limits.min_speed, limits.max_speed, limits.max_accel, limits.max_yaw_rate,
             limits.max_yaw_accel], dtype=np.float64,
        )  # fmt: skip
        self._layer = np.array(
            [self.dt, params.step, params.margin, self.radius, STILL], dtype=np.float64
        )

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
        self._check_finite(velocity, cmd)
        m = self._map
        out = check_kernel(
            pose.x, pose.y, pose.yaw, velocity.v, velocity.omega, cmd.v, cmd.omega,
            self._limits, self._layer, _rows(points, 2), _rows(discs, 3), _rows(planes, 4),
            m.segments, m.lo, m.hi,
        )  # fmt: skip
        return _verdict(cmd, out)

    def check_in_fleet(
        self, pose: Pose2D, velocity: Command, cmd: Command, points: np.ndarray,
        fleet: np.ndarray, index: int, neighbour_range: float,
    ) -> Verdict:  # fmt: skip
        """:meth:`check` for robot ``index`` of a fleet array (x, y, yaw, v, radius,
        on_floor, active): the other robots on the floor within ``neighbour_range`` are
        discs when still and bisectors when moving, found in the same compiled call."""
        self._check_finite(velocity, cmd)
        m = self._map
        out = fleet_check_kernel(
            pose.x, pose.y, pose.yaw, velocity.v, velocity.omega, cmd.v, cmd.omega,
            self._limits, self._layer, _rows(points, 2), fleet, index, neighbour_range,
            m.segments, m.lo, m.hi,
        )  # fmt: skip
        return _verdict(cmd, out)

    def _check_finite(self, velocity: Command, cmd: Command) -> None:
        """A NaN or infinite command or velocity is the limits' error, as it would be."""
        if not (
            math.isfinite(cmd.v)
            and math.isfinite(cmd.omega)
            and math.isfinite(velocity.v)
            and math.isfinite(velocity.omega)
        ):
            limit_command(cmd, velocity, self.limits, self.dt)


class FleetSafety:
    """Every robot's safety layer over a shared map, checked for the whole fleet in one
    compiled call per tick (robot ``i`` of the fleet array is ``layers[i]``)."""

    def __init__(self, layers: Sequence[SafetyLayer]) -> None:
        """Lay the layers' limits and settings out by fleet index; they share one map."""
        self.layers = list(layers)
        maps = {id(layer._map) for layer in self.layers}
        if len(maps) > 1:
            raise ValueError("a fleet's safety layers share one map")
        self._map = self.layers[0]._map if self.layers else _NO_SEGMENTS
        self._limits = np.array([layer._limits for layer in self.layers]).reshape(-1, 5)
        self._settings = np.array([layer._layer for layer in self.layers]).reshape(-1, 5)

    def check(
        self, rows: np.ndarray, states: np.ndarray, points: np.ndarray, offsets: np.ndarray,
        fleet: np.ndarray, neighbour_range: float,
    ) -> np.ndarray:  # fmt: skip
        """(K, 5) each listed robot's (kind, v, omega, free, asked), as
        :meth:`SafetyLayer.check_in_fleet` finds them (kind 0 none, 1 slow, 2 stop):
        ``rows`` (K,) fleet indices, ``states`` (K, 7) pose, velocity and asked command,
        ``points`` the robots' sensed points one after the other, robot j's from
        ``offsets[j]`` to ``offsets[j + 1]``. A state that is not finite raises the limits'
        error, as the layer does."""
        m = self._map
        out = fleet_guard_kernel(
            rows, states, self._limits, self._settings, points, offsets, fleet,
            float(neighbour_range), m.segments, m.lo, m.hi,
        )  # fmt: skip
        if len(out) and out[-1, 0] < 0:
            s = states[len(out) - 1]
            layer = self.layers[int(rows[len(out) - 1])]
            layer._check_finite(Command(s[3], s[4]), Command(s[5], s[6]))
            raise ValueError(f"a command or velocity that is not finite: {s[3:].tolist()}")
        return out


def verdict_of(cmd: Command, row: np.ndarray) -> Verdict:
    """A row of :meth:`FleetSafety.check` as the :class:`Verdict` on ``cmd``."""
    kind = int(row[0])
    if kind == 0:
        return Verdict(cmd)
    return Verdict(Command(float(row[1]), float(row[2])), _KINDS[kind], float(row[3]),
                   float(row[4]))  # fmt: skip


def _rows(a: np.ndarray | None, width: int) -> np.ndarray:
    """``a`` as a C-contiguous float64 (K, width) array; None is no rows."""
    if a is None:
        return _NO_DISCS if width == 3 else _NO_PLANES if width == 4 else np.empty((0, width))
    return np.ascontiguousarray(np.asarray(a, dtype=np.float64).reshape(-1, width))


def _verdict(cmd: Command, out: tuple[int, float, float, float, float]) -> Verdict:
    """The kernel's (kind, v, omega, free, asked) as a :class:`Verdict`."""
    kind, v, omega, free, asked = out
    if kind == 0:
        return Verdict(cmd)
    return Verdict(Command(v, omega), _KINDS[kind], free, asked)


def warm_up() -> None:
    """Compile (or load) the free-distance kernel now, so no timed tick pays for it."""
    layer = SafetyLayer(0.3, UnicycleLimits(1.0, 1.0, 1.0, 1.0), 0.05)
    point = np.array([[1.0, 0.0]])
    disc = np.array([[0.0, 1.0, 0.3]])
    plane = bisectors(np.zeros(2), np.array([[0.0, -1.0]]))
    layer.check(Pose2D(0.0, 0.0, 0.0), Command(1.0, 0.0), Command(1.0, 0.5), point, disc, plane)
    fleet = np.array([[0.0, 0.0, 0.0, 1.0, 0.3, 1.0, 1.0], [0.0, 1.0, 0.0, 0.0, 0.3, 1.0, 0.0]])
    layer.check_in_fleet(
        Pose2D(0.0, 0.0, 0.0), Command(1.0, 0.0), Command(1.0, 0.5), point, fleet, 0, 5.0
    )
