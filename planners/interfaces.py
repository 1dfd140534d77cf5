"""What the runner reads from a planner: one Protocol for global, one for local planners.

Every registered planner has every member, so the episode loop reads them directly.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from planners.local_types import Command, LocalEvent, LocalObservation
from planners.types import PlanResult
from worlds.grid import Cell, OccupancyGrid


@runtime_checkable
class GlobalPlanner(Protocol):
    """A named grid planner: start and goal cells in, a :class:`PlanResult` out."""

    @property
    def name(self) -> str:
        """The registry name, as logged and reported."""
        ...

    @property
    def summary(self) -> str:
        """A one-line description for `aisle planners`."""
        ...

    def plan(self, grid: OccupancyGrid, start: Cell, goal: Cell) -> PlanResult:
        """Plan on ``grid`` from ``start`` to ``goal`` (cells ``(ix, iy)``); failures come
        back as a status, not an error."""
        ...


@runtime_checkable
class LocalPlanner(Protocol):
    """A local planner: reset per goal or path, one step per control tick."""

    def reset(self, path: np.ndarray | None = None) -> None:
        """Start toward a new goal (or along a new global path)."""
        ...

    def step(self, obs: LocalObservation) -> tuple[Command, list[LocalEvent]]:
        """One command and the events of this control tick."""
        ...

    @property
    def mode(self) -> str:
        """What the planner is doing now, as the log shows it ("apf", "escape", "dwa", ...)."""
        ...

    @property
    def force(self) -> tuple[float, float]:
        """The last resultant force, for logs and plots ((0, 0) for planners without one)."""
        ...
