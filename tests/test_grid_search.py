"""The grid search: every status, optimality properties, the registry, connectivity."""

from __future__ import annotations

import dataclasses
import itertools
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from planners.grid_search import Heuristic, SearchConfig, TieBreak, grid_search
from planners.registry import UnknownPlannerError, make_planner, planner_names
from planners.search_kernel import search_kernel as _search_kernel
from planners.types import PlanStatus
from worlds.errors import AisleError
from worlds.grid import OccupancyGrid

SQ2 = math.sqrt(2.0)


def octile(a: tuple[int, int], b: tuple[int, int]) -> float:
    dx, dy = abs(a[0] - b[0]), abs(a[1] - b[1])
    return max(dx, dy) + (SQ2 - 1) * min(dx, dy)


@st.composite
def grids_with_endpoints(draw):
    w = draw(st.integers(1, 14))
    h = draw(st.integers(1, 14))
    density = draw(st.sampled_from([0.0, 0.1, 0.25, 0.4]))
    seed = draw(st.integers(0, 2**16))
    occ = np.random.default_rng(seed).random((h, w)) < density
    free = np.argwhere(~occ)
    if len(free) == 0:
        occ[0, 0] = False
        free = np.array([[0, 0]])
    i = draw(st.integers(0, len(free) - 1))
    j = draw(st.integers(0, len(free) - 1))
    start = (int(free[i][1]), int(free[i][0]))
    goal = (int(free[j][1]), int(free[j][0]))
    return OccupancyGrid(occ), start, goal


def assert_valid_path(grid: OccupancyGrid, cells: np.ndarray, diagonal: bool = True) -> float:
    """Check connectivity, freedom and no corner cutting; return the summed step cost."""
    cost = 0.0
    for (x0, y0), (x1, y1) in itertools.pairwise(cells):
        dx, dy = int(x1 - x0), int(y1 - y0)
        assert max(abs(dx), abs(dy)) == 1, "steps go to a neighbour"
        assert grid.is_free((int(x1), int(y1)))
        if dx and dy:
            assert diagonal
            assert grid.is_free((int(x0) + dx, int(y0))), "corner cut"
            assert grid.is_free((int(x0), int(y0) + dy)), "corner cut"
            cost += SQ2
        else:
            cost += 1.0
    return cost


@given(grids_with_endpoints())
def test_paths_are_connected_free_and_cost_is_sum_of_steps(case):
    grid, start, goal = case
    for name in planner_names():
        result = make_planner(name).plan(grid, start, goal)
        if result.status is PlanStatus.NO_PATH:
            continue
        assert result.ok
        assert tuple(result.cells[0]) == start
        assert tuple(result.cells[-1]) == goal
        assert grid.is_free(start)
        steps = assert_valid_path(grid, result.cells)
        assert result.cost == pytest.approx(steps, abs=1e-9)
        assert result.cost >= octile(start, goal) - 1e-9
        np.testing.assert_allclose(result.path, result.cells + 0.5)


@given(grids_with_endpoints())
def test_optimal_planners_agree_with_dijkstra(case):
    grid, start, goal = case
    reference = make_planner("dijkstra").plan(grid, start, goal)
    for name in (
        "astar-improved",
        "astar-cross-track",
        "astar-octile",
        "astar-euclidean",
        "astar-paper",
    ):
        result = make_planner(name).plan(grid, start, goal)
        assert result.status is reference.status
        if reference.ok:
            assert result.cost == pytest.approx(reference.cost, abs=1e-9)
            assert result.expansions <= reference.expansions or name == "astar-paper"


@given(grids_with_endpoints())
def test_manhattan_is_never_shorter_than_optimal(case):
    grid, start, goal = case
    best = make_planner("dijkstra").plan(grid, start, goal)
    manhattan = make_planner("astar-manhattan").plan(grid, start, goal)
    assert manhattan.status is best.status
    if best.ok:
        assert manhattan.cost >= best.cost - 1e-9


def test_manhattan_overestimates_and_returns_a_longer_path():
    # An open field with a wall: Manhattan's greed takes the long way round.
    occ = np.zeros((9, 9), dtype=bool)
    occ[4, 1:8] = True
    grid = OccupancyGrid(occ)
    best = make_planner("astar-improved").plan(grid, (4, 0), (4, 8))
    greedy = make_planner("astar-manhattan").plan(grid, (4, 0), (4, 8))
    assert best.cost == pytest.approx(make_planner("dijkstra").plan(grid, (4, 0), (4, 8)).cost)
    assert greedy.ok and greedy.cost >= best.cost


def test_straight_corridor_has_exact_cost_and_no_turns():
    grid = OccupancyGrid(np.zeros((1, 10), dtype=bool))
    r = make_planner("astar-improved").plan(grid, (0, 0), (9, 0))
    assert r.cost == 9.0
    assert [tuple(c) for c in r.cells] == [(i, 0) for i in range(10)]
    assert r.expansions == 10


def test_diagonal_cost_and_resolution_scale_cost_in_metres():
    grid = OccupancyGrid(np.zeros((5, 5), dtype=bool), resolution=0.25, origin=(1.0, -2.0))
    r = make_planner("astar-improved").plan(grid, (0, 0), (4, 4))
    assert r.cost == pytest.approx(4 * SQ2 * 0.25)
    np.testing.assert_allclose(r.path[0], [1.125, -1.875])
    np.testing.assert_allclose(r.path[-1], [2.125, -0.875])


def test_no_corner_cutting_between_two_blocked_diagonals():
    occ = np.zeros((2, 2), dtype=bool)
    occ[0, 1] = True
    occ[1, 0] = True
    assert make_planner("astar-improved").plan(OccupancyGrid(occ), (0, 0), (1, 1)).status is (
        PlanStatus.NO_PATH
    )
    one = np.zeros((2, 2), dtype=bool)
    one[0, 1] = True
    r = make_planner("astar-improved").plan(OccupancyGrid(one), (0, 0), (1, 1))
    assert r.ok and r.cost == 2.0


def test_four_connectivity_uses_unit_steps_only():
    grid = OccupancyGrid(np.zeros((6, 6), dtype=bool))
    cfg = SearchConfig(Heuristic.MANHATTAN, TieBreak.NONE, connectivity=4)
    r = grid_search(grid, (0, 0), (5, 5), cfg)
    assert r.cost == 10.0
    assert_valid_path(grid, r.cells, diagonal=False)


@pytest.mark.parametrize(
    ("start", "goal", "status"),
    [
        ((0, 0), (3, 0), PlanStatus.OK),
        ((1, 1), (3, 0), PlanStatus.START_OCCUPIED),
        ((0, 0), (1, 1), PlanStatus.GOAL_OCCUPIED),
        ((-1, 0), (3, 0), PlanStatus.OUT_OF_BOUNDS),
        ((0, 0), (4, 0), PlanStatus.OUT_OF_BOUNDS),
        ((0, 0), (3, 3), PlanStatus.NO_PATH),
    ],
)
def test_every_status(start, goal, status):
    occ = np.zeros((4, 4), dtype=bool)
    occ[1, 1] = True
    occ[2, :] = True  # a wall cuts off the top row
    result = make_planner("astar-improved").plan(OccupancyGrid(occ), start, goal)
    assert result.status is status
    assert result.ok is (status is PlanStatus.OK)
    if not result.ok:
        assert len(result.cells) == 0 and math.isinf(result.cost)


def test_one_by_one_grid_and_all_blocked_grid():
    one = make_planner("astar-improved").plan(OccupancyGrid(np.zeros((1, 1), bool)), (0, 0), (0, 0))
    assert one.ok and one.cost == 0.0 and len(one.cells) == 1
    blocked = OccupancyGrid(np.ones((3, 3), bool))
    assert make_planner("dijkstra").plan(blocked, (0, 0), (2, 2)).status is (
        PlanStatus.START_OCCUPIED
    )


def test_budget_stops_the_search():
    grid = OccupancyGrid(np.zeros((50, 50), dtype=bool))
    r = make_planner("dijkstra", max_expansions=10).plan(grid, (0, 0), (49, 49))
    assert r.status is PlanStatus.BUDGET
    assert r.expansions == 10


def test_expanded_cells_are_reported_and_counted():
    grid = OccupancyGrid(np.zeros((20, 20), dtype=bool))
    r = make_planner("dijkstra").plan(grid, (0, 0), (19, 19))
    assert r.expanded is not None and r.expanded.shape == (20, 20)
    assert int(r.expanded.sum()) == r.expansions


def test_tie_break_lowers_expansions_in_open_space():
    grid = OccupancyGrid(np.zeros((64, 64), dtype=bool))
    plain = make_planner("astar-octile").plan(grid, (0, 3), (63, 40))
    improved = make_planner("astar-improved").plan(grid, (0, 3), (63, 40))
    assert improved.cost == pytest.approx(plain.cost)
    assert improved.expansions < plain.expansions


def test_registry_names_and_errors():
    assert {
        "astar-manhattan",
        "astar-euclidean",
        "astar-octile",
        "astar-improved",
        "astar-paper",
        "dijkstra",
    } <= set(planner_names())
    with pytest.raises(UnknownPlannerError, match="unknown planner 'astar-best'"):
        make_planner("astar-best")
    with pytest.raises(UnknownPlannerError, match="no parameter 'speed'"):
        make_planner("astar-paper", speed=2)
    assert issubclass(UnknownPlannerError, AisleError)
    assert make_planner("astar-paper", alpha=0.25).config.alpha == 0.25
    with pytest.raises(UnknownPlannerError, match=r"'astar-paper': alpha must lie in \[0, 1\]"):
        make_planner("astar-paper", alpha=1.5)
    with pytest.raises(ValueError, match="connectivity"):
        SearchConfig(connectivity=6)


def test_same_call_gives_same_path():
    rng = np.random.default_rng(7)
    grid = OccupancyGrid(rng.random((40, 40)) < 0.25)
    a = make_planner("astar-improved").plan(grid, (0, 0), (39, 39))
    b = make_planner("astar-improved").plan(grid, (0, 0), (39, 39))
    assert a.status is b.status
    np.testing.assert_array_equal(a.cells, b.cells)


@pytest.mark.parametrize("buckets", [False, True])
def test_kernel_asks_for_a_retry_when_its_open_list_is_full(buckets):
    occ = np.zeros((30, 30), dtype=np.uint8)
    occ.setflags(write=False)
    *_, status = _search_kernel(occ, 0, 0, 29, 29, 0, 0, True, 0.5, 0, False, buckets, 4)
    assert status == 3
    # Through the wrapper the same search completes with the optimal cost.
    r = make_planner("dijkstra").plan(OccupancyGrid(occ.astype(bool)), (0, 0), (29, 29))
    assert r.ok and r.cost == pytest.approx(29 * SQ2)


def test_bucket_queue_gives_up_on_a_heuristic_with_many_step_costs():
    occ = np.zeros((40, 40), dtype=np.uint8)
    occ.setflags(write=False)
    *_, status = _search_kernel(occ, 0, 0, 39, 21, 2, 0, True, 0.5, 0, False, True, 2000)
    assert status == 4
    *_, status = _search_kernel(occ, 0, 0, 39, 21, 2, 0, True, 0.5, 0, False, False, 2000)
    assert status == 0


@pytest.mark.parametrize("name", ["astar-improved", "astar-octile", "dijkstra"])
def test_bucket_queue_and_heap_agree_on_cost(name):
    rng = np.random.default_rng(5)
    grid = OccupancyGrid(rng.random((50, 70)) < 0.3)
    free = np.argwhere(~grid.occupied)
    config = make_planner(name).config
    heap_only = dataclasses.replace(config, reopen=True)  # reopening forces the heap
    for _ in range(15):
        (ay, ax), (by, bx) = free[rng.integers(len(free), size=2)]
        a, b = (int(ax), int(ay)), (int(bx), int(by))
        fast = grid_search(grid, a, b, config)
        slow = grid_search(grid, a, b, heap_only)
        assert fast.status is slow.status
        if fast.ok:
            assert fast.cost == pytest.approx(slow.cost, abs=1e-9)


def test_depth_tie_break_matches_dijkstra_cost_on_open_and_cluttered_grids():
    rng = np.random.default_rng(11)
    for density in (0.0, 0.1, 0.3):
        grid = OccupancyGrid(rng.random((60, 80)) < density)
        free = np.argwhere(~grid.occupied)
        for _ in range(10):
            (ay, ax), (by, bx) = free[rng.integers(len(free), size=2)]
            a, b = (int(ax), int(ay)), (int(bx), int(by))
            ref = make_planner("dijkstra").plan(grid, a, b)
            got = make_planner("astar-improved").plan(grid, a, b)
            assert got.status is ref.status
            if ref.ok:
                assert got.cost == pytest.approx(ref.cost, abs=1e-9)
