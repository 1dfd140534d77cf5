"""Experiment 1 on grid search: Table I on the stand-in map, turn totals over random maps,
and planning times, measured with the shared path metrics."""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from planners.grid_search import warm_up
from planners.metrics import count_turns, path_length, smoothness
from planners.registry import make_planner
from planners.types import PlanResult
from worlds.grid import Cell, OccupancyGrid
from worlds.layouts import (
    PAPER_EXP1_PAIRS,
    paper_exp1_cell,
    paper_exp1_cells,
    paper_exp1_grid,
    random_rectangles_grid,
)

#: The paper's "original A*" (Manhattan on the 8-grid) and its improved A*.
ORIGINAL = "astar-manhattan"
IMPROVED = "astar-improved"
#: Global planners of the turn totals: the paper's two, then the exact fewest-turns search
#: and the search that prices each turn in metres.
TURN_PLANNERS: tuple[str, ...] = (ORIGINAL, IMPROVED, "astar-fewest-turns", "astar-turn-cost")
#: Random stand-ins: 30 x 30 cells, 28 rectangles with sides up to 5 cells.
RANDOM_SIZE = 30
RANDOM_RECTANGLES = 28
RANDOM_MAX_SIDE = 5


@dataclass(frozen=True)
class PlanFigures:
    """One plan measured: status, length, turns, smoothness, expansions, solve time, cells."""

    planner: str
    ok: bool
    length_m: float
    turns: int
    smoothness: float
    expansions: int
    time_s: float
    cells: np.ndarray

    @classmethod
    def of(cls, result: PlanResult) -> PlanFigures:
        """Measure a plan with the shared metric definitions (as `aisle plan` does)."""
        if not result.ok:
            return cls(result.planner, False, float("nan"), 0, float("nan"),
                       result.expansions, result.time_s, result.cells)  # fmt: skip
        return cls(
            result.planner, True, path_length(result.path), count_turns(result.path),
            smoothness(result.path), result.expansions, result.time_s, result.cells,
        )  # fmt: skip


@dataclass(frozen=True)
class Exp1Pair:
    """One of experiment 1's start/goal pairs (1-based, as the paper numbers cells) and the
    plans of each planner."""

    number: int
    start: tuple[int, int]
    goal: tuple[int, int]
    plans: dict[str, PlanFigures]


def exp1_pairs(planners: Sequence[str] = (ORIGINAL, IMPROVED)) -> list[Exp1Pair]:
    """Table I: each planner on the four pairs of the 30 x 30 stand-in map."""
    warm_up()
    grid = paper_exp1_grid()
    made = [make_planner(name) for name in planners]
    out = []
    for k, ((s, g), (sc, gc)) in enumerate(zip(PAPER_EXP1_PAIRS, exp1_cells(), strict=True), 1):
        out.append(Exp1Pair(k, s, g, {p.name: PlanFigures.of(p.plan(grid, sc, gc)) for p in made}))
    return out


def random_exp1_grid(seed: int) -> OccupancyGrid:
    """A random 30 x 30 stand-in from ``seed``, with experiment 1's eight cells kept free."""
    rng = np.random.default_rng(seed)
    return random_rectangles_grid(
        RANDOM_SIZE, RANDOM_SIZE, RANDOM_RECTANGLES, RANDOM_MAX_SIDE, rng,
        keep_free=paper_exp1_cells(),
    )  # fmt: skip


def exp1_cells() -> list[tuple[Cell, Cell]]:
    """Experiment 1's four pairs as 0-based grid cells."""
    return [(paper_exp1_cell(s), paper_exp1_cell(g)) for s, g in PAPER_EXP1_PAIRS]


@dataclass(frozen=True)
class TurnTotals:
    """Turns and lengths of each planner on the four pairs of random stand-ins; a map counts
    when the improved A* joins all four pairs on it."""

    planners: tuple[str, ...]
    seeds_tried: int
    turns: dict[int, dict[str, tuple[int, ...]]]
    lengths: dict[int, dict[str, tuple[float, ...]]]

    @property
    def maps(self) -> int:
        """Maps that counted."""
        return len(self.turns)

    def total(self, planner: str) -> int:
        """A planner's turns over every pair of every counted map."""
        return sum(sum(t[planner]) for t in self.turns.values())

    def pairs_with_more_turns(self, planner: str, than: str) -> int:
        """Pairs on which ``planner`` turns more often than ``than``."""
        return sum(
            a > b for t in self.turns.values() for a, b in zip(t[planner], t[than], strict=True)
        )

    def pairs_longer(self, planner: str, than: str, tol: float = 1e-6) -> int:
        """Pairs on which ``planner``'s path is longer than ``than``'s."""
        return sum(
            a > b + tol
            for m in self.lengths.values()
            for a, b in zip(m[planner], m[than], strict=True)
        )


def turn_totals(seeds: int, planners: Sequence[str] = TURN_PLANNERS) -> TurnTotals:
    """Every planner on the four pairs of the random stand-ins of seeds 0 .. ``seeds`` - 1."""
    warm_up()
    names = tuple(planners)
    made = {name: make_planner(name) for name in names}
    pairs = exp1_cells()
    best = make_planner(IMPROVED)
    turns: dict[int, dict[str, tuple[int, ...]]] = {}
    lengths: dict[int, dict[str, tuple[float, ...]]] = {}
    for seed in range(seeds):
        grid = random_exp1_grid(seed)
        if not all(best.plan(grid, s, g).ok for s, g in pairs):
            continue
        figures = {
            n: [PlanFigures.of(p.plan(grid, s, g)) for s, g in pairs] for n, p in made.items()
        }
        turns[seed] = {n: tuple(f.turns for f in fs) for n, fs in figures.items()}
        lengths[seed] = {n: tuple(f.length_m for f in fs) for n, fs in figures.items()}
    return TurnTotals(names, seeds, turns, lengths)


@dataclass(frozen=True)
class PlanTimes:
    """Solve time of ``runs`` repetitions of experiment 1's four pairs, per planner (the
    searches alone, as `aisle plan` times them), and the wall time around them."""

    runs: int
    solve_s: dict[str, float]
    wall_s: dict[str, float]


def plan_times(
    runs: Sequence[int], planners: Sequence[str] = (ORIGINAL, IMPROVED)
) -> list[PlanTimes]:
    """Table I of the paper read as: ``runs`` plans of each of the four pairs, timed."""
    warm_up()
    grid = paper_exp1_grid()
    pairs = exp1_cells()
    made = {name: make_planner(name) for name in planners}
    for planner in made.values():  # one untimed round: first calls pay for caches
        for s, g in pairs:
            planner.plan(grid, s, g)
    out = []
    for n in runs:
        solve: dict[str, float] = {}
        wall: dict[str, float] = {}
        for name, planner in made.items():
            t0 = time.perf_counter()
            solve[name] = sum(planner.plan(grid, s, g).time_s for _ in range(n) for s, g in pairs)
            wall[name] = time.perf_counter() - t0
        out.append(PlanTimes(n, solve, wall))
    return out
