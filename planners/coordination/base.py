"""What a fleet coordinator sees each tick and what it decides, the same for every one.

A coordinator reads the fleet as arrays in one fixed robot order and answers, per robot:
hold still or not, the corridor it is cleared along (when the coordinator routes robots
itself), whom it waits
for (the wait-for graph's edge) and whether it should look for another way round.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

#: No robot: a robot that waits for nobody.
NOBODY = -1


@dataclass(frozen=True)
class FleetView:
    """The fleet now, one row per robot in the coordinator's order."""

    time: float
    xy: np.ndarray
    yaw: np.ndarray
    speed: np.ndarray
    radius: np.ndarray
    accel: np.ndarray
    #: Running (not ended).
    active: np.ndarray
    #: On the floor (a robot that left is gone; an ended one still stands there).
    on_floor: np.ndarray
    #: (N, 2) the current goal; NaN for a robot with nothing to do.
    goals: np.ndarray
    #: Working on a task or an order (not idle, not parking).
    busy: np.ndarray
    #: (M, 4) the people and forklifts, which no coordinator controls: x, y, yaw, radius.
    movers: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))

    @property
    def count(self) -> int:
        """The number of robots."""
        return len(self.xy)


@dataclass
class CoordinationStep:
    """One tick's decisions; arrays have one row per robot."""

    #: The robot must brake to a stop and wait.
    hold: np.ndarray
    #: The robot the coordinator keeps each robot waiting for (:data:`NOBODY`).
    waits_for: np.ndarray
    #: Out of patience: the robot should plan another way round.
    replan: np.ndarray
    #: The coordinator routes robots itself: each follows the corridor it was last cleared
    #: along, not a global path of its own.
    routed: bool = False
    #: New clearances this tick: robot index -> the path it may now follow.
    corridors: dict[int, np.ndarray] = field(default_factory=dict)
    #: The robot stands where the coordinator told it to wait (a mode for the log).
    waiting: np.ndarray | None = None

    @classmethod
    def free(cls, n: int) -> CoordinationStep:
        """Nobody holds, waits or replans."""
        return cls(
            np.zeros(n, dtype=bool), np.full(n, NOBODY, dtype=np.int64),
            np.zeros(n, dtype=bool), False, {}, np.zeros(n, dtype=bool),
        )  # fmt: skip


class Coordinator(Protocol):
    """A fleet coordinator: built for one episode's robots, stepped every control tick."""

    name: str

    def warm_up(self) -> None:
        """Compile (or load) what the coordinator runs every tick, before the first one."""
        ...

    def reset(self, view: FleetView) -> None:
        """Start an episode with the fleet where it stands."""
        ...

    def step(self, view: FleetView) -> CoordinationStep:
        """This tick's decisions."""
        ...
