"""Plain result types of the global planners: a status value, never an exception, on failure."""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

import numpy as np


class PlanStatus(enum.Enum):
    """Why a plan succeeded or did not."""

    OK = "ok"
    START_OCCUPIED = "start occupied"
    GOAL_OCCUPIED = "goal occupied"
    OUT_OF_BOUNDS = "out of bounds"
    NO_PATH = "no path"
    BUDGET = "budget exhausted"


@dataclass(frozen=True, eq=False)
class PlanResult:
    """One global plan: status, path in cells and metres, cost, expansions and solve time.

    ``cells`` is ``(N, 2)`` ``(ix, iy)``; ``path`` the cell centres in metres; ``cost`` is the
    length in metres. ``expanded`` marks the cells popped from the open list (for plots).
    """

    planner: str
    status: PlanStatus
    cells: np.ndarray
    path: np.ndarray
    cost: float
    expansions: int
    time_s: float
    expanded: np.ndarray | None = field(default=None, repr=False)

    @property
    def ok(self) -> bool:
        """True when a path was found."""
        return self.status is PlanStatus.OK
