"""Shortest paths that turn least, or that weigh each turn as length: one search over
(cell, heading), configured here, with its compiled kernel in :mod:`planners.turn_search_kernel`.

The grid rules are the grid search's: 8-connected without corner cutting (or 4-connected),
unit orthogonal and sqrt(2) diagonal steps, costs in metres via the grid's resolution.
"""

from __future__ import annotations

import functools
import math
import numbers
import time
from dataclasses import dataclass

import numpy as np

from planners.grid_search import empty_result, endpoint_failure, found_result
from planners.turn_costs import SQRT2
from planners.turn_search_kernel import turn_search_kernel
from planners.types import PlanResult, PlanStatus
from worlds.grid import Cell, OccupancyGrid


@dataclass(frozen=True)
class TurnSearchConfig:
    """The parameters of the (cell, heading) search.

    Unless ``weighted``, paths are ordered by length, then turns: the fewest turns among all
    shortest paths. ``weighted`` minimises ``length + turn_cost * turns`` (``turn_cost`` in
    metres per turn), for robots that slow down to turn. ``max_expansions`` of 0 means no
    budget; it counts (cell, heading) states.
    """

    weighted: bool = False
    turn_cost: float = 1.0
    connectivity: int = 8
    max_expansions: int = 0

    def __post_init__(self) -> None:
        """Reject a configuration the kernel cannot run, naming the field."""
        cost = self.turn_cost
        if (
            isinstance(cost, bool)
            or not isinstance(cost, numbers.Real)
            or not math.isfinite(cost)
            or cost < 0
        ):
            raise ValueError(f"turn_cost must be a number of metres >= 0, got {cost!r}")
        if self.connectivity not in (4, 8):
            raise ValueError(f"connectivity must be 4 or 8, got {self.connectivity!r}")
        if isinstance(self.max_expansions, bool) or not isinstance(self.max_expansions, int):
            raise ValueError(f"max_expansions must be a whole number, got {self.max_expansions!r}")
        if self.max_expansions < 0:
            raise ValueError(f"max_expansions must be >= 0, got {self.max_expansions}")


@functools.cache
def warm_up() -> None:
    """Compile (or load from the disk cache) the kernel once, outside any timed region."""
    occ = np.zeros((2, 2), dtype=np.uint8)
    occ.setflags(write=False)
    turn_search_kernel(occ, 0, 0, 1, 1, 0.0, False, True, 0, 16)


def _run_kernel(
    occ: np.ndarray, start: Cell, goal: Cell, config: TurnSearchConfig, weight: float, cells: int
) -> tuple[np.ndarray, int, int, int, int, np.ndarray, int]:
    """The kernel's answer, retried with a larger heap until it fits."""
    capacity = 2 * cells + 16
    while True:
        out = turn_search_kernel(
            occ,
            start[0],
            start[1],
            goal[0],
            goal[1],
            weight,
            bool(config.weighted),
            config.connectivity == 8,
            int(config.max_expansions),
            capacity,
        )
        if out[6] != 3:
            return out
        capacity *= 4


def turn_search(
    grid: OccupancyGrid,
    start: Cell,
    goal: Cell,
    config: TurnSearchConfig,
    name: str = "turn-search",
) -> PlanResult:
    """Plan from ``start`` to ``goal`` cells; failures come back as a status, not an error.

    ``cost`` is the path's length in metres (as for every planner), not the weighted key.
    """
    start = (int(start[0]), int(start[1]))
    goal = (int(goal[0]), int(goal[1]))
    refused = endpoint_failure(grid, start, goal, name)
    if refused is not None:
        return refused
    warm_up()
    occ = grid.occupied.view(np.uint8)
    # The kernel works in cells: a turn costs turn_cost / resolution cell lengths.
    weight = float(config.turn_cost) / grid.resolution
    t0 = time.perf_counter()
    padded = (grid.width + 2) * (grid.height + 2)
    nodes, straight, diagonal, _, expansions, expanded, code = _run_kernel(
        occ, start, goal, config, weight, padded
    )
    elapsed = time.perf_counter() - t0
    if code != 0:
        status = PlanStatus.BUDGET if code == 2 else PlanStatus.NO_PATH
        return empty_result(name, status, int(expansions), elapsed, expanded)
    length = float(straight + diagonal * SQRT2)
    return found_result(grid, name, nodes, length, int(expansions), elapsed, expanded)
