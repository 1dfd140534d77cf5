"""Optimal lengths from the MovingAI warehouse benchmarks as the oracle of the grid search."""

from __future__ import annotations

from pathlib import Path

import pytest

from planners.registry import make_planner
from worlds.mapfiles import load_movingai, load_scen

DATA = Path(__file__).parent / "data"
FULL = "warehouse-10-20-10-2-1-random-1.scen"
SAMPLED = (
    "warehouse-10-20-10-2-1-even-1.scen",
    "warehouse-10-20-10-2-2-random-1.scen",
    "warehouse-20-40-10-2-1-random-1.scen",
    "warehouse-20-40-10-2-2-random-1.scen",
)
OPTIMAL = ("astar-improved", "astar-octile", "dijkstra")


def _check(scen: str, planner: str, every: int) -> int:
    entries = load_scen(DATA / scen)[::every]
    grid = load_movingai(DATA / entries[0].map_name)
    plan = make_planner(planner).plan
    for e in entries:
        assert (grid.width, grid.height) == (e.width, e.height)
        r = plan(grid, grid.from_top_left(*e.start), grid.from_top_left(*e.goal))
        assert r.ok, f"{scen}: {e.start}->{e.goal}: {r.status.value}"
        assert abs(r.cost - e.optimal_length) <= 1e-6, (
            f"{scen}: {e.start}->{e.goal}: {r.cost!r} != optimal {e.optimal_length!r}"
        )
    return len(entries)


def test_improved_astar_is_optimal_on_every_line_of_one_map():
    assert _check(FULL, "astar-improved", every=1) == 1000


@pytest.mark.parametrize("scen", SAMPLED)
@pytest.mark.parametrize("planner", OPTIMAL)
def test_optimal_planners_on_a_sample_of_the_other_maps(scen, planner):
    assert _check(scen, planner, every=10) >= 45


def test_paper_angle_heuristic_with_reopening_stays_optimal():
    assert _check(FULL, "astar-paper", every=20) == 50


def test_manhattan_is_suboptimal_on_the_benchmark():
    entries = load_scen(DATA / FULL)[:200]
    grid = load_movingai(DATA / entries[0].map_name)
    plan = make_planner("astar-manhattan").plan
    longer = 0
    for e in entries:
        r = plan(grid, grid.from_top_left(*e.start), grid.from_top_left(*e.goal))
        assert r.cost >= e.optimal_length - 1e-6
        longer += r.cost > e.optimal_length + 1e-6
    assert longer > 0
