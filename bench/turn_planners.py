"""The (cell, heading) planners beside ``astar-improved``: solve time ratios and turn totals.

Used by ``bench/astar.py``; ``python bench/turn_planners.py`` prints the turn totals alone.
"""

from __future__ import annotations

import statistics
import sys
from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np
from timing import gc_paused

from planners.metrics import count_turns
from planners.registry import make_planner
from planners.types import PlanResult
from worlds.grid import Cell, OccupancyGrid
from worlds.layouts import (
    PAPER_EXP1_PAIRS,
    WarehouseGridSpec,
    paper_exp1_cell,
    paper_exp1_cells,
    random_grid,
    random_rectangles_grid,
    warehouse_grid,
)

BASE = "astar-improved"
TIMED = (BASE, "astar-fewest-turns", "astar-turn-cost")
COUNTED = ("astar-manhattan", "astar-octile", BASE, "astar-fewest-turns", "astar-turn-cost")
FEWEST = "astar-fewest-turns"
SAME_LENGTH = 1e-6
PAIRS_PER_MAP = 10
RANDOM_SEEDS = range(20)
WAREHOUSES = (
    WarehouseGridSpec(60, 40),
    WarehouseGridSpec(96, 46, block_length=12),
    WarehouseGridSpec(128, 128),
    WarehouseGridSpec(200, 120, shelf_depth=1, aisle=2, block_length=30, cross_aisle=2),
)


@dataclass
class TurnRow:
    """One planner's median solve time on one grid, beside ``astar-improved``'s."""

    grid: str
    planner: str
    runs: int
    median_ms: float
    ratio_to_improved: float | None
    expansions: int
    cost: float
    turns: int


@dataclass
class TurnTotals:
    """Turns summed over a family of maps and start-goal pairs, per planner.

    ``more_than_fewest`` counts pairs where the planner turns more than ``astar-fewest-turns``
    at the same length; ``fewer_than_fewest_same_length`` must stay 0 (it would be a bug).
    """

    family: str
    maps: int
    pairs: int
    turns: dict[str, int] = field(default_factory=dict)
    length_m: dict[str, float] = field(default_factory=dict)
    more_than_fewest: dict[str, int] = field(default_factory=dict)
    fewer_than_fewest_same_length: int = 0


def time_turn_planners(
    name: str, grid: OccupancyGrid, start: Cell, goal: Cell, repeats: int
) -> list[TurnRow]:
    """Interleave the timed planners ``repeats`` times (after one untimed call each)."""
    planners = [make_planner(p) for p in TIMED]
    for p in planners:
        p.warm_up()
    last = {p.name: p.plan(grid, start, goal) for p in planners}
    samples: dict[str, list[float]] = {p.name: [] for p in planners}
    for _ in range(repeats):
        for p in planners:
            with gc_paused():
                samples[p.name].append(p.plan(grid, start, goal).time_s)
    base = statistics.median(samples[BASE])
    rows = []
    for p in planners:
        med = statistics.median(samples[p.name])
        r = last[p.name]
        rows.append(
            TurnRow(
                name,
                p.name,
                repeats,
                med * 1e3,
                med / base if base > 0 else None,
                r.expansions,
                r.cost,
                count_turns(r.path) if r.ok else -1,
            )
        )
    return rows


def _random_pairs(grid: OccupancyGrid, rng: np.random.Generator, n: int) -> Iterator[tuple]:
    """``n`` start-goal pairs of distinct free cells drawn with ``rng``."""
    free = np.argwhere(~grid.occupied)
    for _ in range(n):
        i, j = rng.choice(len(free), size=2, replace=False)
        yield (int(free[i][1]), int(free[i][0])), (int(free[j][1]), int(free[j][0]))


def _families() -> Iterator[tuple[str, list[tuple[OccupancyGrid, list[tuple[Cell, Cell]]]]]]:
    """The seeded map families the totals run over, each with its start-goal pairs."""
    pairs = [(paper_exp1_cell(s), paper_exp1_cell(g)) for s, g in PAPER_EXP1_PAIRS]
    stand_ins = [
        (random_rectangles_grid(30, 30, 28, 5, np.random.default_rng(s), paper_exp1_cells()), pairs)
        for s in range(40)
    ]
    yield "paper stand-ins: 30x30, 28 rectangles, seeds 0-39, the 4 pairs", stand_ins
    rng = np.random.default_rng(14)
    randoms = []
    for s in RANDOM_SEEDS:
        grid = random_grid(64, 64, 0.2, np.random.default_rng(1000 + s))
        randoms.append((grid, list(_random_pairs(grid, rng, PAIRS_PER_MAP))))
    yield f"random 64x64, density 0.2, seeds 1000-1019, {PAIRS_PER_MAP} pairs each", randoms
    houses = []
    for spec in WAREHOUSES:
        grid = warehouse_grid(spec)
        houses.append((grid, list(_random_pairs(grid, rng, 3 * PAIRS_PER_MAP))))
    sizes = ", ".join(f"{s.width}x{s.height}" for s in WAREHOUSES)
    yield f"warehouse_grid {sizes}, {3 * PAIRS_PER_MAP} pairs each", houses


def _add(totals: TurnTotals, results: dict[str, PlanResult]) -> None:
    """Count one pair in which every planner found a path."""
    turns = {name: count_turns(r.path) for name, r in results.items()}
    best = results[FEWEST]
    totals.pairs += 1
    for name, r in results.items():
        totals.turns[name] = totals.turns.get(name, 0) + turns[name]
        totals.length_m[name] = totals.length_m.get(name, 0.0) + r.cost
        same = abs(r.cost - best.cost) <= SAME_LENGTH
        more = same and turns[name] > turns[FEWEST]
        totals.more_than_fewest[name] = totals.more_than_fewest.get(name, 0) + more
        totals.fewer_than_fewest_same_length += same and turns[name] < turns[FEWEST]


def turn_totals() -> list[TurnTotals]:
    """Total turns and length of each counted planner over every family of maps."""
    planners = [make_planner(p) for p in COUNTED]
    out = []
    for family, maps in _families():
        totals = TurnTotals(family, 0, 0)
        for grid, pairs in maps:
            runs = [{p.name: p.plan(grid, a, b) for p in planners} for a, b in pairs]
            if not all(r.ok for run in runs for r in run.values()):
                continue
            totals.maps += 1
            for run in runs:
                _add(totals, run)
        out.append(totals)
    return out


def render_totals(totals: list[TurnTotals]) -> list[str]:
    """The turn totals as text lines: one block per family."""
    lines = ["Turn totals (planned cell paths, planners.metrics.count_turns):"]
    for t in totals:
        lines.append(f"  {t.family}: {t.maps} maps, {t.pairs} pairs")
        for name in COUNTED:
            lines.append(
                f"    {name:<20} turns {t.turns[name]:>6}  length {t.length_m[name]:>10.1f} m"
                f"  more turns than fewest at equal length: {t.more_than_fewest[name]} pairs"
            )
        bug = t.fewer_than_fewest_same_length
        lines.append(f"    pairs with fewer turns than fewest at equal length (must be 0): {bug}")
    return lines


def render_rows(rows: list[TurnRow]) -> list[str]:
    """The timing rows as text lines."""
    header = (
        f"{'grid':<16}{'planner':<20}{'runs':>5}{'median ms':>12}{'vs improved':>13}"
        f"{'expansions':>12}{'cost':>12}{'turns':>7}"
    )
    lines = [header, "-" * len(header)]
    for r in rows:
        ratio = "-" if r.ratio_to_improved is None else f"{r.ratio_to_improved:.1f}x"
        lines.append(
            f"{r.grid:<16}{r.planner:<20}{r.runs:>5}{r.median_ms:>12.3f}{ratio:>13}"
            f"{r.expansions:>12,}{r.cost:>12.4f}{r.turns:>7}"
        )
    return lines


if __name__ == "__main__":
    print("\n".join(render_totals(turn_totals())))
    sys.exit(0)
