"""What an episode log holds, read back: per-robot trajectories, events, timings and the map.

Everything here comes from the log alone (no scenario files, no simulator), so a log copied to
another machine gives the same figures. Arrays are numpy; times are simulation seconds.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from analysis.scene import MapShapes


@dataclass(frozen=True, eq=False)
class Trajectory:
    """One robot's logged state at every control tick (parallel arrays of one length)."""

    robot: str
    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    yaw: np.ndarray
    v: np.ndarray
    omega: np.ndarray
    cmd_v: np.ndarray
    cmd_omega: np.ndarray
    clearance: np.ndarray
    mode_codes: np.ndarray
    mode_names: tuple[str, ...]

    def __len__(self) -> int:
        return len(self.t)

    @property
    def modes(self) -> np.ndarray:
        """The planner mode (or the outcome, once ended) at every tick, as an object array."""
        return np.asarray(self.mode_names, dtype=object)[self.mode_codes]

    @property
    def xy(self) -> np.ndarray:
        """Positions as an (N, 2) array."""
        return np.column_stack([self.x, self.y])


@dataclass(frozen=True)
class LoggedEvent:
    """One /aisle/events message: kind, robot ("" for the fleet), time (s), place, details."""

    kind: str
    robot: str
    time: float
    x: float | None
    y: float | None
    detail: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True, eq=False)
class PlanningCalls:
    """Wall-clock seconds of each of one robot's global and local planning calls."""

    robot: str
    global_s: np.ndarray
    local_s: np.ndarray


@dataclass(frozen=True)
class RobotInfo:
    """A robot as the log's metadata describes it: spec, radius and tasks (name, point)."""

    robot: str
    spec: str
    radius: float
    tasks: tuple[tuple[str, tuple[float, float]], ...]


@dataclass(frozen=True, eq=False)
class Episode:
    """One episode log read back: metadata, scenario, map and every robot's record."""

    path: Path
    scenario: str
    scenario_text: str
    metadata: Mapping[str, str]
    seed: int | None
    control_dt: float | None
    max_time: float | None
    floor: tuple[float, float] | None
    planners: Mapping[str, Any]
    robots: tuple[str, ...]
    infos: Mapping[str, RobotInfo]
    trajectories: Mapping[str, Trajectory]
    events: tuple[LoggedEvent, ...]
    timings: Mapping[str, PlanningCalls]
    scene: MapShapes
    truncated: bool
    last_log_time_s: float | None
    end_time_s: float
    message_count: int | None
    live_summary: Mapping[str, Any] | None

    def robot_events(self, robot: str) -> tuple[LoggedEvent, ...]:
        """The events of one robot, in log order."""
        return tuple(e for e in self.events if e.robot == robot)
