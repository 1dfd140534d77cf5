"""What `aisle plan` reports per planner: the metrics of one plan, with and without smoothing."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planners.metrics import count_turns, path_length, smoothness
from planners.smoothing import shortcut
from planners.types import PlanResult
from worlds.grid import OccupancyGrid


@dataclass(frozen=True)
class PathFigures:
    """Length, turns and smoothness of one polyline."""

    length_m: float
    turns: int
    smoothness: float

    @classmethod
    def of(cls, path: np.ndarray) -> PathFigures:
        """Measure a path in metres with the shared metric definitions."""
        return cls(path_length(path), count_turns(path), smoothness(path))


@dataclass(frozen=True)
class PlanReport:
    """A plan result with its measured figures; ``smoothed`` only when shortcutting was asked."""

    result: PlanResult
    figures: PathFigures | None
    smoothed_cells: np.ndarray | None
    smoothed: PathFigures | None


def report(grid: OccupancyGrid, result: PlanResult, smooth: bool) -> PlanReport:
    """Measure a plan, and its line-of-sight shortcut when ``smooth`` is set."""
    if not result.ok:
        return PlanReport(result, None, None, None)
    figures = PathFigures.of(result.path)
    if not smooth:
        return PlanReport(result, figures, None, None)
    cells = shortcut(grid, result.cells)
    return PlanReport(result, figures, cells, PathFigures.of(grid.cell_to_world(cells)))
