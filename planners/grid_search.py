"""One grid search that is A* and Dijkstra both, parameterised by heuristic and tie-break.

The search runs on an 8-connected grid without corner cutting (a diagonal step needs both
orthogonal neighbours free; the MovingAI convention) or a 4-connected one. The search itself
is one compiled kernel (:mod:`planners.search_kernel`); this module configures it and turns
its answer into a :class:`PlanResult`.
"""

from __future__ import annotations

import enum
import functools
import math
import time
from dataclasses import dataclass

import numpy as np

from planners.search_kernel import search_kernel
from planners.types import PlanResult, PlanStatus
from worlds.grid import Cell, OccupancyGrid


class Heuristic(enum.IntEnum):
    """h(x) to the goal: eqs. (2), (3), (4) of the paper, zero for Dijkstra, eq. (6) literally."""

    ZERO = 0
    MANHATTAN = 1
    EUCLIDEAN = 2
    OCTILE = 3
    PAPER_ANGLE = 4


class TieBreak(enum.IntEnum):
    """Order among open nodes of equal f.

    ``CROSS_TRACK`` is the paper's "draw" rule read literally: nearest the start-goal line
    first, then smaller h. ``DEPTH_CROSS_TRACK`` puts smaller h (the deeper node) first and
    uses the line only among equal h; on our maps it turns less, since hugging the line on
    an 8-grid makes staircases. With the bucket queue the order holds among the queue heads
    and successors that keep f; within one bucket nodes leave in arrival order.
    """

    NONE = 0
    CROSS_TRACK = 1
    DEPTH_CROSS_TRACK = 2


HEURISTIC_NAMES = {
    "zero": Heuristic.ZERO,
    "manhattan": Heuristic.MANHATTAN,
    "euclidean": Heuristic.EUCLIDEAN,
    "octile": Heuristic.OCTILE,
    "paper-angle": Heuristic.PAPER_ANGLE,
}
TIE_BREAK_NAMES = {
    "none": TieBreak.NONE,
    "cross-track": TieBreak.CROSS_TRACK,
    "depth-cross-track": TieBreak.DEPTH_CROSS_TRACK,
}


@dataclass(frozen=True)
class SearchConfig:
    """The parameters that make one grid search a particular planner.

    ``alpha`` weighs the paper's angle heuristic (eq. 5); ``max_expansions`` of 0 means no
    budget. ``reopen`` puts closed nodes back on the open list when a cheaper route reaches
    them, which keeps an admissible but inconsistent heuristic (eq. 6) optimal.
    """

    heuristic: Heuristic = Heuristic.OCTILE
    tie_break: TieBreak = TieBreak.DEPTH_CROSS_TRACK
    connectivity: int = 8
    alpha: float = 0.5
    max_expansions: int = 0
    reopen: bool = False

    def __post_init__(self) -> None:
        """Reject a configuration the kernel cannot run, naming the field."""
        if self.connectivity not in (4, 8):
            raise ValueError(f"connectivity must be 4 or 8, got {self.connectivity}")
        if not 0.0 <= self.alpha <= 1.0:
            raise ValueError(f"alpha must lie in [0, 1], got {self.alpha}")
        if self.max_expansions < 0:
            raise ValueError(f"max_expansions must be >= 0, got {self.max_expansions}")


#: Heuristics consistent on the 8-grid with finitely many reduced step costs: bucket queue.
_CONSISTENT = frozenset({Heuristic.ZERO, Heuristic.OCTILE})


@functools.cache
def warm_up() -> None:
    """Compile (or load from the disk cache) the kernel once, outside any timed region."""
    occ = np.zeros((2, 2), dtype=np.uint8)
    occ.setflags(write=False)
    search_kernel(occ, 0, 0, 1, 1, 3, 2, True, 0.5, 0, False, True, 16)


def empty_result(
    name: str,
    status: PlanStatus,
    expansions: int = 0,
    time_s: float = 0.0,
    expanded: np.ndarray | None = None,
) -> PlanResult:
    """A result without a path: why, and what the search did before it stopped."""
    none = np.empty((0, 2))
    return PlanResult(
        name, status, none.astype(np.int64), none, math.inf, expansions, time_s, expanded
    )


def endpoint_failure(grid: OccupancyGrid, start: Cell, goal: Cell, name: str) -> PlanResult | None:
    """Why no search can start: an end off the grid or on an obstacle (None: both fine)."""
    if not (grid.in_bounds(start) and grid.in_bounds(goal)):
        return empty_result(name, PlanStatus.OUT_OF_BOUNDS)
    if not grid.is_free(start):
        return empty_result(name, PlanStatus.START_OCCUPIED)
    if not grid.is_free(goal):
        return empty_result(name, PlanStatus.GOAL_OCCUPIED)
    return None


def found_result(
    grid: OccupancyGrid,
    name: str,
    nodes: np.ndarray,
    cost_cells: float,
    expansions: int,
    time_s: float,
    expanded: np.ndarray | None,
) -> PlanResult:
    """A found path from the kernel's flat cell indices, goal first; ``cost_cells`` is its
    length in cell lengths."""
    nodes = nodes[::-1]
    cells = np.stack([nodes % grid.width, nodes // grid.width], axis=1)
    return PlanResult(
        planner=name,
        status=PlanStatus.OK,
        cells=cells,
        path=grid.cell_to_world(cells),
        cost=cost_cells * grid.resolution,
        expansions=expansions,
        time_s=time_s,
        expanded=expanded,
    )


def _run_kernel(
    occ: np.ndarray, start: Cell, goal: Cell, config: SearchConfig, cells: int
) -> tuple[np.ndarray, float, int, np.ndarray, int]:
    """The kernel's answer, retried with room for more open entries, or with the heap,
    until it needs neither."""
    # Untouched pages of np.empty cost nothing, so start with room for every cell.
    capacity = cells + 8
    # The literal draw rule orders all equal-f nodes by cross-track distance: heap only.
    buckets = (
        config.heuristic in _CONSISTENT
        and config.tie_break is not TieBreak.CROSS_TRACK
        and not config.reopen
    )
    while True:
        out = search_kernel(
            occ,
            start[0],
            start[1],
            goal[0],
            goal[1],
            int(config.heuristic),
            int(config.tie_break),
            config.connectivity == 8,
            float(config.alpha),
            int(config.max_expansions),
            bool(config.reopen),
            buckets,
            capacity,
        )
        code = out[4]
        if code == 3:
            capacity *= 4
        elif code == 4:
            buckets = False
        else:
            return out


def grid_search(
    grid: OccupancyGrid, start: Cell, goal: Cell, config: SearchConfig, name: str = "search"
) -> PlanResult:
    """Plan from ``start`` to ``goal`` cells; failures come back as a status, not an error."""
    start = (int(start[0]), int(start[1]))
    goal = (int(goal[0]), int(goal[1]))
    refused = endpoint_failure(grid, start, goal, name)
    if refused is not None:
        return refused
    warm_up()
    occ = grid.occupied.view(np.uint8)
    t0 = time.perf_counter()
    padded = (grid.width + 2) * (grid.height + 2)
    nodes, cost, expansions, expanded, code = _run_kernel(occ, start, goal, config, padded)
    elapsed = time.perf_counter() - t0
    if code != 0:
        status = PlanStatus.BUDGET if code == 2 else PlanStatus.NO_PATH
        return empty_result(name, status, int(expansions), elapsed, expanded)
    return found_result(grid, name, nodes, float(cost), int(expansions), elapsed, expanded)
